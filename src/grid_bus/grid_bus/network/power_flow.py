"""Newton-Raphson power flow in polar coordinates with slack, PV and PQ buses and Q limits.

Mismatch S_spec - V conj(Y V) on P of PV and PQ buses and Q of PQ buses; sparse Jacobian from the
complex derivatives dS/dVa = j diag(V) conj(diag(I) - Y diag(V)),
dS/dVm = diag(V) conj(Y diag(V/|V|)) + conj(diag(I)) diag(V/|V|) (Zimmerman, MATPOWER manual,
"AC power flow derivatives"). A PV bus whose Q leaves its limits becomes PQ at the limit.
pu on the system base.
"""
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla


#: networks of at most this many buses are solved with dense matrices: for them scipy.sparse's cost
#: per call, not the arithmetic, is the power flow's time (example 4, 24 buses: 4 ms against 17 ms)
DENSE_MAX_BUSES = 150


class SolveError(RuntimeError):
    """A network solution did not converge; the message names the bus and the mismatch."""


@dataclass
class PowerFlowResult:
    v: np.ndarray          # complex bus voltages [pu]
    s_bus: np.ndarray      # complex net injection V conj(Y V) per bus [pu]
    iterations: int
    max_mismatch_pu: float
    pv_to_pq: list         # bus indices switched to PQ by their Q limits


def newton_raphson(ybus, kind, v0, s_spec, q_min=None, q_max=None, tol=1e-10, max_iter=30,
                   bus_ids=None) -> PowerFlowResult:
    """Solve the power flow.

    ybus : sparse (n, n); kind : array of 'slack' | 'pv' | 'pq'; v0 : complex (n,) start (|V| set
    points at slack and PV buses, angles of slack buses); s_spec : complex (n,) specified net
    injection (generation - load) [pu]; q_min, q_max : (n,) limits of PV buses [pu].
    """
    kind = np.array(kind, dtype=object)
    n = len(kind)
    bus_ids = bus_ids if bus_ids is not None else [str(k) for k in range(n)]
    v = np.array(v0, dtype=complex)
    vm_set = np.abs(v)
    q_min = np.full(n, -np.inf) if q_min is None else np.asarray(q_min, dtype=float)
    q_max = np.full(n, np.inf) if q_max is None else np.asarray(q_max, dtype=float)
    s_spec = np.array(s_spec, dtype=complex)
    switched = []
    dense = n <= DENSE_MAX_BUSES
    if dense:
        ybus = ybus.toarray() if sp.issparse(ybus) else np.asarray(ybus)
    else:
        ybus = sp.csr_matrix(ybus)
    it_total = 0
    while True:
        pv = np.flatnonzero(kind == "pv")
        pq = np.flatnonzero(kind == "pq")
        pvpq = np.concatenate([pv, pq])
        v[pv] = vm_set[pv] * np.exp(1j * np.angle(v[pv]))
        for it in range(max_iter):
            i = ybus @ v
            s = v * np.conj(i)
            mis = s_spec - s
            f = np.concatenate([mis.real[pvpq], mis.imag[pq]])
            worst = float(np.max(np.abs(f))) if f.size else 0.0
            if worst < tol:
                break
            dva, dvm = _derivatives(ybus, v, i, dense)
            j11 = dva[pvpq][:, pvpq].real
            j12 = dvm[pvpq][:, pq].real
            j21 = dva[pq][:, pvpq].imag
            j22 = dvm[pq][:, pq].imag
            if dense:
                dx = np.linalg.solve(np.block([[j11, j12], [j21, j22]]), f)
            else:
                dx = spla.spsolve(sp.bmat([[j11, j12], [j21, j22]], format="csc"), f)
            va = np.angle(v)
            vm = np.abs(v)
            va[pvpq] += dx[:pvpq.size]
            vm[pq] += dx[pvpq.size:]
            v = vm * np.exp(1j * va)
            it_total += 1
        else:
            k = int(np.argmax(np.abs(np.concatenate([mis.real[pvpq], mis.imag[pq]]))))
            bus = np.concatenate([pvpq, pq])[k]
            raise SolveError(f"power flow did not converge in {max_iter} iterations: largest mismatch "
                             f"{worst:.3g} pu at bus {bus_ids[bus]!r}")
        q = s.imag
        over = [k for k in pv if q[k] > q_max[k] + 1e-9 or q[k] < q_min[k] - 1e-9]
        if not over:
            return PowerFlowResult(v, s, it_total, worst, switched)
        for k in over:
            kind[k] = "pq"
            s_spec[k] = complex(s_spec[k].real, min(max(q[k], q_min[k]), q_max[k]))
            switched.append(k)


def _derivatives(ybus, v, i, dense):
    """dS/dVa and dS/dVm (MATPOWER dSbus_dV, polar), dense arrays or sparse matrices as ybus is."""
    diag = np.diag if dense else sp.diags
    dv = diag(v)
    di = diag(i)
    dvn = diag(v / np.abs(v))
    dva = 1j * dv @ np.conj(di - ybus @ dv)
    dvm = dv @ np.conj(ybus @ dvn) + np.conj(di) @ dvn
    return (dva, dvm) if dense else (sp.csr_matrix(dva), sp.csr_matrix(dvm))
