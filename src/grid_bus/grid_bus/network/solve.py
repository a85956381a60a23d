"""The network solution at every exchange: bus voltages from Norton sources, and the Thevenin
equivalent of the rest of the network at each device's bus.

Every device and machine is a Norton source (current I_N, admittance Y_N) at its bus (PST
`red_ybus.m`, `i_simu.m`); a fault is a shunt admittance 1/(r + jx) at its bus, and a bolted
fault (r = x = 0) holds the bus at exactly 0 V: that bus is removed from the unknowns, like an
infinite bus is (known voltage). The sparse LU factorisation of the unknown-bus block and the
device buses' driving-point impedances are kept until the topology (branches, faults, devices in
service) changes.

Thevenin equivalent seen by device d at bus j (its own Norton removed): V_j = Vth + Zth I_g with
I_g = I_N - Y_N V_j the current it injects; Zth = Z_jj / (1 - Y_N Z_jj) (Sherman-Morrison on the
full-network impedance Z_jj), Vth = V_j - Zth I_g. pu on the system base.
"""
import numpy as np

from grid_bus.jit import jit
from grid_bus.network.loads import load_currents
from grid_bus.network.sparse_lu import SparseLU, lu_solve
from grid_bus.network.ybus import build_ybus

#: the loads' chord Newton (NetworkSolver.solve_with_loads): max |residual| [pu] and iterations
LOAD_TOLERANCE, LOAD_MAX_ITERATIONS = 1e-12, 40


@jit
def bus_voltages(pos, unknown, source_bus, source_on, source_i, extra_inj, rhs_known, v_template,
                  lp, li, lx, up, ui, ux, row_of, col_of):
    """Bus voltages: the injections into the unknown buses (sources in service and extra
    injections, minus the known-voltage buses' contribution Y_uk V_k) solved with the LU factors,
    the known buses at their voltages (v_template)."""
    rhs = -rhs_known
    for s in range(source_bus.size):
        k = pos[source_bus[s]]
        if source_on[s] and k >= 0:
            rhs[k] += source_i[s]
    for b in range(extra_inj.size):
        if pos[b] >= 0:
            rhs[pos[b]] += extra_inj[b]
    vu = np.empty(unknown.size, dtype=np.complex128)
    lu_solve(lp, li, lx, up, ui, ux, row_of, col_of, rhs, vu)
    v = v_template.copy()
    for k in range(unknown.size):
        v[unknown[k]] = vu[k]
    return v


@jit
def chord_newton(v0, load_bus, z_cols, zll, c, s, vl, jac_inv, tol, iterations):
    """At most `iterations` chord-Newton steps on r(V_L) = V_L - V0_L + Z_LL I_L(V_L) with a fixed
    inverse Jacobian (real 2l x 2l), from V_L = vl. Status 0: converged (max |r| < tol), and the
    bus voltages V0 - Z_:L I_L returned; 1: the residual fell by less than 4x in a step (the
    caller rebuilds the Jacobian); 2: out of iterations.
    Returns (status, bus voltages (status 0) or V0, V_L, iterations used, last max |r|)."""
    nl = vl.size
    prev = np.inf
    rr = np.empty(2 * nl)
    vl = vl.copy()
    for it in range(iterations):
        i_l = load_currents(vl, c, s)
        err = 0.0
        for a in range(nl):                     # r = V_L - V0_L + Z_LL I_L
            r = vl[a] - v0[load_bus[a]]
            for b in range(nl):
                r += zll[a, b] * i_l[b]
            rr[a], rr[nl + a] = r.real, r.imag
            err = max(err, abs(r))
        if err < tol:
            v = v0.copy()
            for k in range(v.size):             # V = V0 - Z_:L I_L
                for b in range(nl):
                    v[k] -= z_cols[k, b] * i_l[b]
            return 0, v, vl, it, err
        if err > 0.25 * prev:
            return 1, v0, vl, it, err
        prev = err
        for a in range(nl):                     # V_L -= J^-1 r (real and imaginary parts)
            d_re, d_im = 0.0, 0.0
            for b in range(2 * nl):
                d_re += jac_inv[a, b] * rr[b]
                d_im += jac_inv[nl + a, b] * rr[b]
            vl[a] -= complex(d_re, d_im)
    return 2, v0, vl, iterations, prev


class NetworkSolver:
    """Linear network solve with known-voltage buses; refactored only when `update` is called."""

    def __init__(self, n_bus, branches, shunt_y, source_bus, source_y, load_bus=()):
        """
        n_bus : int; branches : BranchArrays; shunt_y : complex (n_bus,) fixed shunts and
        constant-impedance loads [pu]; source_bus : int (m,) bus of each Norton source
        (devices and machines); source_y : complex (m,) their admittances [pu].
        """
        self.n_bus = n_bus
        self.branches = branches
        self.shunt_y = np.asarray(shunt_y, dtype=complex)
        self.source_bus = np.asarray(source_bus, dtype=int)
        self.source_y = np.asarray(source_y, dtype=complex)
        self.load_bus = np.asarray(load_bus, dtype=int)   # buses of non-impedance loads
        self.factorisations = 0
        self._last_vl = None            # the load voltages of the last solution (the next one starts there)

    def update_with_faults(self, closed, source_on, infinite: dict, faults: dict, shunts: dict | None = None):
        """`update` for infinite-bus voltages {bus: V} and faults {bus: impedance}: a bolted
        fault (impedance 0) holds its bus at 0 V, any other is the shunt admittance 1/z; shunts
        {bus: admittance}: switched ones (capacitor banks) beside the fixed shunt_y."""
        fixed = dict(infinite)
        fault_y = dict(shunts or {})
        for k, z in faults.items():
            if z == 0:
                fixed[k] = 0j
            else:
                fault_y[k] = fault_y.get(k, 0j) + 1.0 / z
        self.update(closed, source_on, fixed, fault_y)

    def update(self, closed, source_on, fixed_v: dict, fault_y: dict):
        """Rebuild and factorise for a topology.

        closed : bool (n_branch,); source_on : bool (m,) sources in service;
        fixed_v : {bus index: complex voltage} (infinite buses; bolted faults at 0);
        fault_y : {bus index: complex admittance} of impedance faults [pu].
        """
        y_sh = self.shunt_y.copy()
        on = np.asarray(source_on, dtype=bool)
        np.add.at(y_sh, self.source_bus[on], self.source_y[on])
        for k, yf in fault_y.items():
            y_sh[k] += yf
        ybus = build_ybus(self.n_bus, self.branches, closed, y_sh)
        known = np.array(sorted(fixed_v), dtype=int)
        unknown = np.setdiff1d(np.arange(self.n_bus), known)
        self.known, self.unknown = known, unknown
        self.v_known = np.array([fixed_v[k] for k in known], dtype=complex)
        self.source_on = on
        self.rhs_known = ybus[unknown][:, known] @ self.v_known if known.size else np.zeros(unknown.size, complex)
        self.v_template = np.zeros(self.n_bus, dtype=complex)
        self.unknown = self.unknown.astype(np.int64)
        self.v_template[known] = self.v_known
        self.lu = SparseLU(ybus[unknown][:, unknown])
        self.factorisations += 1
        self._jac_inv = None   # the loads' Newton Jacobian depends on the topology too
        # driving-point impedance Z_jj of every source bus among the unknowns (0 at known buses)
        pos = -np.ones(self.n_bus, dtype=int)
        pos[unknown] = np.arange(unknown.size)
        self._pos = pos
        self._no_extra = np.zeros(0, dtype=complex)
        src_pos = pos[self.source_bus]
        cols = np.unique(src_pos[src_pos >= 0])
        zjj = np.zeros(self.n_bus, dtype=complex)
        zjj[unknown[cols]] = self.lu.inverse_diagonal(cols)
        self.z_driving = zjj
        self.z_thevenin = _thevenin_impedances(self.source_bus, self.source_on, self.source_y, zjj)
        self.z_load_cols = self.impedance_columns(self.load_bus)
        self.z_ll = np.ascontiguousarray(self.z_load_cols[self.load_bus])

    def solve(self, source_i, extra_inj=None):
        """Bus voltages (complex (n_bus,)) for Norton source currents source_i (complex (m,)) and
        optional further injections per bus (complex (n_bus,), e.g. non-impedance loads) [pu]."""
        extra = self._no_extra if extra_inj is None else np.asarray(extra_inj, dtype=complex)
        return bus_voltages(self._pos, self.unknown, self.source_bus, self.source_on,
                             np.asarray(source_i, dtype=complex), extra, self.rhs_known, self.v_template,
                             *self.lu.factors)

    def kernel_network(self) -> tuple:
        """The arrays of `bus_voltages` but the injections, in its order, for a compiled loop:
        (pos, unknown, source_bus, source_on, rhs_known, v_template, *LU factors)."""
        return (self._pos, self.unknown, self.source_bus, self.source_on, self.rhs_known, self.v_template,
                *self.lu.factors)

    def kernel_loads(self, loads) -> tuple | None:
        """The arrays of `chord_newton` for a compiled loop: (load_bus, Z_:L, Z_LL, c, s, Jacobian
        inverse, a copy of the last load voltages, which the loop advances); None while no
        solution has built the Jacobian yet (the next solve runs here)."""
        if not self.load_bus.size:
            none = np.zeros(0, dtype=complex)
            return self.load_bus, self.z_load_cols, self.z_ll, none, none, np.zeros((0, 0)), none.copy()
        if self._last_vl is None or self._jac_inv is None:
            return None
        return (self.load_bus, self.z_load_cols, self.z_ll, np.asarray(loads.c, dtype=complex),
                np.asarray(loads.s, dtype=complex), self._jac_inv, self._last_vl.copy())

    def resume_loads(self, vl):
        """The load voltages a compiled loop's last solution left (kernel_loads), where the next
        solve starts."""
        if self.load_bus.size:
            self._last_vl = vl

    def impedance_columns(self, buses):
        """Columns of the bus impedance matrix Z = Y^-1 of the unknown-bus block at `buses`
        (complex (n_bus, len(buses)); rows and columns of known-voltage buses are 0) [pu]."""
        buses = np.asarray(buses, dtype=int)
        cols = np.zeros((self.n_bus, buses.size), dtype=complex)
        lp = self._pos[buses]
        on_u = lp >= 0
        if np.any(on_u):
            rhs = np.zeros((self.unknown.size, int(on_u.sum())), dtype=complex)
            rhs[lp[on_u], np.arange(int(on_u.sum()))] = 1.0
            cols[np.ix_(self.unknown, np.flatnonzero(on_u))] = self.lu.solve_columns(rhs)
        return cols

    def solve_with_loads(self, source_i, loads, tol=LOAD_TOLERANCE, max_iter=LOAD_MAX_ITERATIONS):
        """Bus voltages with loads that draw loads.current(v_load) at the load buses.

        The network is linear apart from those few buses, so V = V0 - Z_:L I_L(V_L) with V0 the
        solution without them and Z_:L the impedance columns of the load buses. The residual
        r(V_L) = V_L - V0_L + Z_LL I_L(V_L) is driven to zero by a chord Newton method: the real
        2l x 2l Jacobian (from the loads' Wirtinger derivatives,
        NonlinearLoads.current_and_derivatives) is kept while it converges and rebuilt when it
        slows; the iteration starts from the last solution's load voltages.
        Returns (v, iterations); raises RuntimeError if it does not converge.
        """
        v0 = self.solve(source_i)
        if self.load_bus.size == 0:
            return v0, 0
        vl = v0[self.load_bus] if self._last_vl is None else self._last_vl
        used = 0
        while used < max_iter:
            if self._jac_inv is None:
                self._jac_inv = self._load_jacobian_inverse(self.z_ll, loads, vl)
            status, v, vl, it, err = chord_newton(v0, self.load_bus, self.z_load_cols, self.z_ll, loads.c, loads.s, vl,
                                                  self._jac_inv, tol, max_iter - used)
            used += it
            if status == 0:
                self._last_vl = vl
                return v, used
            self._jac_inv = None            # slow convergence: rebuild the Jacobian at this point
        raise RuntimeError(f"network solve with non-impedance loads did not converge in {max_iter} iterations "
                           f"(mismatch {err:.3g} pu)")

    def _load_jacobian_inverse(self, zll, loads, vl):
        """Inverse of d r / d(Re V_L, Im V_L): dr = dV + Z (A dV + B conj(dV))."""
        nl = vl.size
        _, a, b = loads.current_and_derivatives(vl)
        za, zb = zll * a, zll * b
        jac = np.block([[np.eye(nl) + za.real + zb.real, -za.imag + zb.imag],
                        [za.imag + zb.imag, np.eye(nl) + za.real - zb.real]])
        return np.linalg.inv(jac)

    def thevenin(self, v, source_i, n):
        """Thevenin (Vth, Zth) of the rest of the network seen by the first n sources (the
        devices). Zth is fixed by the topology (kept from `update`); a source out of service or at
        a known-voltage bus sees Zth = 0 and Vth = its bus voltage."""
        vth = np.empty(n, dtype=complex)
        thevenin_voltages(v, source_i, self.source_bus, self.source_on, self.source_y, self.z_thevenin, vth)
        return vth, self.z_thevenin[:n]


@jit
def _thevenin_impedances(source_bus, source_on, source_y, z_driving):
    """Zth = Z_jj / (1 - Y_N Z_jj) of every source (module docstring): Z_jj for a source out of
    service, 0 at a bus of known voltage (Z_jj = 0 there)."""
    zth = np.empty(source_bus.size, dtype=np.complex128)
    for src in range(source_bus.size):
        y = source_y[src] if source_on[src] else 0.0
        zth[src] = z_driving[source_bus[src]] / (1.0 - y * z_driving[source_bus[src]])
    return zth


@jit
def thevenin_voltages(v, source_i, source_bus, source_on, source_y, zth, vth):
    """Vth = V_j - Zth I_g, I_g = I_N - Y_N V_j (module docstring), for the first vth.size sources."""
    for src in range(vth.size):
        bus = source_bus[src]
        i_g = source_i[src] - source_y[src] * v[bus] if source_on[src] else 0.0
        vth[src] = v[bus] - zth[src] * i_g
