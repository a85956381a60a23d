"""The grid half of one lockstep step (docs/architecture.md section 3).

Owns the network topology (branches, faults, devices in service), the synchronous machines and
the loads; solves the network from every Norton source at each exchange and gives each device
its terminal voltage and the Thevenin equivalent of the rest of the network (Vth, Zth, and
dVth/dt: the backward difference of Vth over the last step, zero on the first step after a
topology change, so nothing is extrapolated across a switch). It advances its machines over the
step with classical RK4, solving the network in every stage with the devices' source currents
and loads extrapolated from the last step (machine-port impedance matrix; see `advance`). The
grid-bus node and the offline simulator both call it; it knows devices only by bus, Norton
admittance and source current (it never imports wind_emulator).

Angles are referred to the reference (swing or infinite) bus angle at t = 0: the power-flow
solution is rotated once so that bus is at 0 rad.
"""
from dataclasses import dataclass

import numpy as np

from grid_bus.events import text as event_text
from grid_bus.events import GRID_EVENT_KINDS
from grid_bus.jit import jit
from grid_bus.network import sync_machine as sm
from grid_bus.network.capacitor_banks import Banks
from grid_bus.network.case import NetworkCase, islands
from grid_bus.network.loads import convert_loads
from grid_bus.network.power_flow import SolveError, newton_raphson
from grid_bus.network.solve import NetworkSolver
from grid_bus.network.ybus import BranchArrays, branch_flows, build_ybus, shunt_admittances

_NONE = np.zeros(0, dtype=complex)


@jit
def machine_rk4(x, v_m, i_m, v_prev, i_prev, z_mm, h, pk, refs):
    """Machine states x (12, m) advanced by h with classical RK4; in each stage the terminal
    voltages are V_m + Z_mm (I(x) - I_m) + dV_ext tau (see GridHalf.advance), dV_ext from the
    last step's V_m, I_m (v_prev, i_prev; empty after a topology change: dV_ext = 0)."""
    m = x.shape[1]
    dv_ext = np.zeros(m, dtype=np.complex128)
    if v_prev.size:
        for a in range(m):
            dv = v_m[a] - v_prev[a]
            for b in range(m):
                dv -= z_mm[a, b] * (i_m[b] - i_prev[b])
            dv_ext[a] = dv / h
    ks = np.empty((4, sm.N_STATES, m))
    xs = x.copy()
    v = np.empty(m, dtype=np.complex128)
    dj = np.empty(sm.N_STATES)
    for stage in range(4):
        tau = 0.0 if stage == 0 else (h if stage == 3 else 0.5 * h)
        if stage:
            xs[:] = x + tau * ks[stage - 1]
        di = sm.norton_currents(xs, pk) - i_m
        for a in range(m):
            v[a] = v_m[a] + dv_ext[a] * tau
            for b in range(m):
                v[a] += z_mm[a, b] * di[b]
        for j in range(m):
            sm.machine_rates(xs, j, v[j], pk, refs, dj)
            ks[stage, :, j] = dj
    return x + (h / 6.0) * (ks[0] + 2.0 * ks[1] + 2.0 * ks[2] + ks[3])


@jit
def thevenin_rate(vth, prev_vth, h):
    """dVth/dt, the backward difference of the Thevenin voltages over the last step of h [s] [pu/s]
    (one expression for the step by step and the compiled offline loop: numpy divides a complex
    array by a float through its reciprocal, a kernel does not)."""
    return (vth - prev_vth) / h


class EventError(ValueError):
    """An event or service request that cannot be applied (unknown bus or branch, ...)."""


@dataclass
class Islands:
    """The electrical islands of one topology (the buses joined by closed branches) and what holds
    their voltage in the dynamics: an infinite bus or a synchronous machine (a voltage source).

    bus_energised (n_bus,), device_energised (n_dev,) : in an island with a voltage source;
    machine_group (m,) : the island each machine is in, numbered 0 ..; group_anchor (n_groups,) :
    the angle [rad] of the group's infinite bus (its machines' angles are referred to it), nan
    for a group whose reference is its own centre of inertia; machine_groups_islanded : label
    ('machines G3, G4', 'machine G1') -> machine indices of each group cut off from the infinite
    bus, or from the heaviest group (H S) when the network has none.
    """
    bus_energised: np.ndarray
    device_energised: np.ndarray
    machine_group: np.ndarray
    group_anchor: np.ndarray
    machine_groups_islanded: dict


@dataclass
class Solution:
    """One network solution; device arrays follow the registration order (system base, pu)."""
    v_bus: np.ndarray
    v_dev: np.ndarray
    vth: np.ndarray
    zth: np.ndarray
    dvth: np.ndarray
    source_i: np.ndarray   # every Norton source current (devices, then machines)
    device_on: np.ndarray  # bool (n_dev,): the devices in the network (breaker closed)


@dataclass
class StepsBetweenEvents:
    """What `GridHalf.between_events` hands a compiled loop: the network's factors and the
    machines' parameters on the topology in force (read only), and the state it advances in
    place (x_m, prev_vth, prev_v_m, prev_i_m, and the loads' last voltages, loads[-1])."""
    network: tuple       # NetworkSolver: pos, unknown, source_bus, source_on, rhs_known, v_template, LU factors
    loads: tuple         # load_bus, Z_:L, Z_LL, c, s, Jacobian inverse, last V_L
    source_y: np.ndarray
    z_thevenin: np.ndarray
    machine_bus: np.ndarray
    machine_pk: np.ndarray
    machine_refs: np.ndarray
    z_mm: np.ndarray
    x_m: np.ndarray
    prev_vth: np.ndarray
    prev_v_m: np.ndarray
    prev_i_m: np.ndarray


class GridHalf:
    def __init__(self, case: NetworkCase, device_names, device_buses, device_y_sys, h: float):
        self.case = case
        self.h = h
        self.bus_ids = [b.id for b in case.buses]
        self.idx = case.bus_index()
        for name, bus in zip(device_names, device_buses):
            if bus not in self.idx:
                raise EventError(f"device {name!r}: bus {bus!r} is not a bus of network {case.name!r}")
        self.device_names = list(device_names)
        self.n_dev = len(self.device_names)
        self.device_bus = np.array([self.idx[b] for b in device_buses], dtype=int)
        self.device_y = np.asarray(device_y_sys, dtype=complex)
        self._no_rate = np.zeros(self.n_dev, dtype=complex)     # dVth/dt on the first step after a switch
        self.machines = sm.MachineArrays(case.machines, case.system)
        self.machine_bus = np.array([self.idx[b] for b in self.machines.buses], dtype=int)
        self.coi_weight = self.machines.h * self.machines.mva      # centre-of-inertia weights H S [MJ]
        self.branches = BranchArrays(case)
        self.branch_index = {b: k for k, b in enumerate(self.branches.ids)}
        self.closed = np.array([b.closed for b in case.branches], dtype=bool)
        self.device_on = np.ones(self.n_dev, dtype=bool)
        self.faults: dict[int, complex] = {}   # bus index -> fault impedance (0 = bolted)
        self.banks = Banks(case, self.idx)      # switched capacitor banks: their steps in
        self.topology_changes = 0               # events applied so far (branches, faults, devices)
        self.solver = None
        self.x_m = np.zeros((sm.N_STATES, self.machines.n))
        self.refs = None
        self._dirty = True
        self._prev_vth = None
        self._prev_mach = None
        self._islands = (None, None)           # (topology_changes, Islands)

    # ---------------------------------------------------------------- initialisation
    def initialise(self, device_power, tol=1e-10, max_outer=30):
        """Newton power flow in which the devices take part with their own P and Q, then the
        machines at steady state, loads converted, PV buses without a machine made shunts.

        device_power(v_dev) -> complex (n_dev,) power each device delivers at those terminal
        voltages [pu, system base], from its own steady state; iterated to convergence.
        Returns the bus voltages (complex (n_bus,)), angles referred to the reference bus.
        """
        n = len(self.bus_ids)
        buses = self.case.buses
        kind = np.array(["slack" if b.type in ("infinite", "swing") else b.type for b in buses], dtype=object)
        v0 = np.array([b.v_pu * np.exp(1j * np.radians(b.angle_deg)) if b.type != "pq" else 1.0 + 0j
                       for b in buses])
        s_fixed = np.array([complex(b.p_gen_pu, 0.0) if b.type == "pv" else 0j for b in buses])
        s_load = np.zeros(n, dtype=complex)
        for ld in self.case.loads:
            s_load[self.idx[ld.bus]] += complex(ld.p_pu, ld.q_pu)
        ybus = build_ybus(n, self.branches, self.closed, shunt_admittances(self.case) + self.banks.shunts(n))
        v = v0.copy()
        s_dev_prev = None
        for _ in range(max_outer):
            s_dev = np.zeros(n, dtype=complex)
            np.add.at(s_dev, self.device_bus, device_power(v[self.device_bus]))
            res = newton_raphson(ybus, kind, v, s_fixed + s_dev - s_load, tol=tol, bus_ids=self.bus_ids,
                                 q_min=[b.q_min_pu for b in buses], q_max=[b.q_max_pu for b in buses])
            v = res.v
            if s_dev_prev is not None and np.max(np.abs(s_dev - s_dev_prev), initial=0.0) < tol:
                break
            s_dev_prev = s_dev
        else:
            raise SolveError(f"power flow with the devices' own P and Q did not settle in {max_outer} rounds")
        self.power_flow_result = res
        s_gen = res.s_bus + s_load - s_dev                  # generation at each bus
        self.generation_pu = s_gen
        ref = [k for k, b in enumerate(buses) if b.type in ("infinite", "swing")][0]
        v = v * np.exp(-1j * np.angle(v[ref]))              # angles referred to the reference bus
        self.infinite = {k: v[k] for k, b in enumerate(buses) if b.type == "infinite"}
        shunt = shunt_admittances(self.case)
        machine_at = set(self.machine_bus.tolist())
        for k, b in enumerate(buses):                         # PV/swing without a machine: a shunt
            if b.type in ("pv", "swing") and k not in machine_at:
                shunt[k] += -np.conj(s_gen[k]) / abs(v[k]) ** 2
        y_load, self.loads = convert_loads(self.case, v)
        self.solver = NetworkSolver(n, self.branches, shunt + y_load,
                                    np.concatenate([self.device_bus, self.machine_bus]),
                                    np.concatenate([self.device_y, self.machines.y_sys]), self.loads.bus)
        try:
            self.x_m, self.refs = sm.initial_state(v[self.machine_bus], s_gen[self.machine_bus], self.machines)
        except ValueError as err:
            raise SolveError(str(err)) from None
        self._refs = self.refs.packed
        self._dirty = True
        return v

    # ---------------------------------------------------------------- events
    def apply(self, kind: str, target: str, r_pu=0.0, x_pu=0.0, steps=0) -> str:
        """Apply a grid event now; returns a description. Raises EventError and changes nothing
        when the request is invalid."""
        if kind == "apply_fault":
            k = self._bus(target)
            if not (np.isfinite(r_pu) and np.isfinite(x_pu)) or r_pu < 0:
                raise EventError(f"apply_fault at bus {target!r}: impedance r = {r_pu}, x = {x_pu} pu is not valid "
                                 "(finite, r >= 0)")
            self.faults[k] = complex(r_pu, x_pu)
            desc = event_text.fault(target, r_pu, x_pu)
        elif kind == "clear_fault":
            k = self._bus(target)
            if k not in self.faults:
                raise EventError(f"clear_fault: bus {target!r} has no fault applied")
            del self.faults[k]
            desc = f"fault at bus {target} cleared"
        elif kind in ("trip_branch", "close_branch"):
            if target not in self.branch_index:
                raise EventError(f"{kind}: branch {target!r} is not a branch of network {self.case.name!r} "
                                 f"(branches: {', '.join(self.branch_index)})")
            closing = kind == "close_branch"
            if self.closed[self.branch_index[target]] == closing:    # a request queued before another did it
                return f"branch {target} already {'closed' if closing else 'open'}: no change"
            self.closed[self.branch_index[target]] = closing
            desc = f"branch {target} {'closed' if closing else 'opened'}"
        elif kind == "trip_device":
            if target not in self.device_names:
                raise EventError(f"trip_device: {target!r} is not a device of this run")
            j = self.device_names.index(target)
            if not self.device_on[j]:                 # its protection and a request, or a loss, both asked
                return f"device {target} already out of the network: no change"
            self.device_on = self.device_on.copy()    # a new array: each Solution keeps the one it was solved with
            self.device_on[j] = False
            desc = f"device {target} tripped out of the network"
        elif kind == "switch_bank":
            try:
                desc = self.banks.switch(target, int(steps))
            except ValueError as err:
                raise EventError(f"switch_bank: {err}") from None
            if desc.endswith("no change"):                 # the steps it has: the network is as it was
                return desc
        else:
            raise EventError(f"unknown grid event kind {kind!r} (allowed: {', '.join(GRID_EVENT_KINDS)})")
        self._dirty = True
        self.topology_changes += 1
        return desc

    def _bus(self, bus_id: str) -> int:
        if bus_id not in self.idx:
            raise EventError(f"bus {bus_id!r} is not a bus of network {self.case.name!r}")
        return self.idx[bus_id]

    # ---------------------------------------------------------------- the exchange
    def _refactor(self):
        on = np.concatenate([self.device_on, np.ones(self.machines.n, dtype=bool)])
        self.solver.update_with_faults(self.closed, on, self.infinite, self.faults, self.bank_shunts())
        self.z_mm = self.solver.impedance_columns(self.machine_bus)[self.machine_bus]
        self._dirty = False
        self._prev_vth = None
        self._prev_mach = None

    def bank_shunts(self) -> dict:
        """{bus index: jB} of the capacitor banks' steps in now (beside the case's fixed shunts) [pu]."""
        y = self.banks.shunts(len(self.bus_ids))
        return {int(k): y[k] for k in np.flatnonzero(y)}

    def _network(self, source_i):
        """Bus voltages with the non-impedance loads solved (NetworkSolver.solve_with_loads)."""
        try:
            return self.solver.solve_with_loads(source_i, self.loads)[0]
        except RuntimeError as err:
            raise SolveError(str(err)) from None

    def solve(self, device_i) -> Solution:
        """Network solution for the devices' Norton currents (complex (n_dev,), system base)."""
        if self._dirty:
            self._refactor()
        source_i = np.empty(self.n_dev + self.machines.n, dtype=complex)
        source_i[:self.n_dev] = device_i
        source_i[self.n_dev:] = sm.norton_currents(self.x_m, self.machines.packed)
        v = self._network(source_i)
        vth, zth = self.solver.thevenin(v, source_i, self.n_dev)
        dvth = self._no_rate if self._prev_vth is None else thevenin_rate(vth, self._prev_vth, self.h)
        return Solution(v, v[self.device_bus], vth, zth, dvth, source_i, self.device_on)

    def advance(self, sol: Solution):
        """Close the step: advance the machines to t_(k+1) and remember Vth for the next step.

        Classical RK4 over the machines jointly, with their terminal voltages in every stage from
        the machine-port impedance matrix Z_mm of the network (all Norton admittances and
        impedance loads in it): V_m(t) = V_m,k + Z_mm (I_m(x(t)) - I_m,k) + dV_ext (t - t_k). The
        last term carries what the other sources (devices, non-impedance loads) do over the step,
        extrapolated from the last step (zero on the first step after a topology change).
        """
        p, h = self.machines, self.h
        if p.n:
            v_m = sol.v_bus[self.machine_bus]
            i_m = sol.source_i[self.n_dev:]
            v_prev, i_prev = (_NONE, _NONE) if self._prev_mach is None else self._prev_mach
            self.x_m = machine_rk4(self.x_m, v_m, i_m, v_prev, i_prev, self.z_mm, h, p.packed, self._refs)
            self._prev_mach = (v_m, i_m)
        self._prev_vth = sol.vth

    # ---------------------------------------------------------------- steps between events, compiled
    def between_events(self) -> "StepsBetweenEvents | None":
        """The arrays a compiled loop of `solve` and `advance` over steps of the topology in force
        runs on (the offline simulator's, wind_emulator.coupling.quiet_steps), or None when the next
        step must run through them here: the first after a topology change (no dV/dt history yet)
        or one whose loads' Newton Jacobian is not built. `resume` takes the loop's end state back."""
        if self._dirty or self._prev_vth is None or (self.machines.n and self._prev_mach is None):
            return None
        loads = self.solver.kernel_loads(self.loads)
        if loads is None:
            return None
        v_m, i_m = self._prev_mach if self._prev_mach is not None else (_NONE, _NONE)
        return StepsBetweenEvents(self.solver.kernel_network(), loads, self.solver.source_y, self.solver.z_thevenin,
                                  self.machine_bus, self.machines.packed, self._refs, self.z_mm, self.x_m.copy(),
                                  self._prev_vth.copy(), v_m.copy(), i_m.copy())

    def resume(self, steps: "StepsBetweenEvents"):
        """Take back the state a compiled loop left (`between_events`): the machines' states, the
        last step's Thevenin voltages and machine terminals, the loads' last voltages."""
        self.x_m = steps.x_m
        self._prev_vth = steps.prev_vth
        if self.machines.n:
            self._prev_mach = (steps.prev_v_m, steps.prev_i_m)
        self.solver.resume_loads(steps.loads[-1])

    # ---------------------------------------------------------------- outputs
    def branch_flows(self, v_bus, closed=None, out=None):
        """(S_from, S_to) into every branch [pu, system base], with the branches in service now or
        `closed`; v_bus (n_bus,) or recorded rows (n_rec, n_bus) with closed (n_rec, n_branch);
        out: the two arrays to fill (optional)."""
        return branch_flows(v_bus, self.branches, self.closed if closed is None else closed, out)

    def machine_outputs(self, sol: Solution) -> dict:
        """Machines message fields as arrays (m,): angle [rad], speed [pu], P, Q [MW, Mvar: pu x the
        case's base_mva], E_fd, P_m [pu, machine base]."""
        out = np.empty((len(sm.OUTPUT_FIELDS), self.machines.n))
        sm.output_columns(self.x_m, sol.v_bus[self.machine_bus], self.machines.packed, self._refs,
                          self.case.base_mva, out)
        return dict(zip(sm.OUTPUT_FIELDS, out))

    def islands(self) -> Islands:
        """The islands of the topology in force (computed once per topology change)."""
        at, isl = self._islands
        if at == self.topology_changes:
            return isl
        n_bus = len(self.bus_ids)
        label = np.empty(n_bus, dtype=np.int64)
        for g, group in enumerate(islands(self.case, self.closed)):
            label[list(group)] = g
        inf_label = {int(label[k]): np.angle(v) for k, v in self.infinite.items()}
        sourced = set(inf_label) | {int(label[b]) for b in self.machine_bus}
        bus_energised = np.array([int(g) in sourced for g in label], dtype=bool)
        m_label = label[self.machine_bus]
        groups = sorted(set(m_label.tolist()))
        machine_group = np.array([groups.index(g) for g in m_label], dtype=np.int64)
        anchor = np.array([inf_label.get(g, np.nan) for g in groups])
        weight = {g: float(np.sum(self.coi_weight[m_label == g])) for g in groups}
        main = set(inf_label) if inf_label else ({max(weight, key=weight.get)} if weight else set())
        cut_off = {}
        for g in groups:
            if g not in main:
                members = np.flatnonzero(m_label == g)
                names = ", ".join(self.machines.names[i] for i in members)
                cut_off[f"machine{'s' if members.size > 1 else ''} {names}"] = members
        isl = Islands(bus_energised, bus_energised[self.device_bus], machine_group, anchor, cut_off)
        self._islands = (self.topology_changes, isl)
        return isl

    def angle_reference_of(self, machine: str) -> str:
        """What machine `machine`'s angle is judged against (grid_bus.stability), as text."""
        isl = self.islands()
        g = isl.machine_group[self.machines.names.index(machine)]
        return "its island's infinite bus" if np.isfinite(isl.group_anchor[g]) else "its island's centre of inertia"
