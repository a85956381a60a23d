"""The run's stability verdict, judged at every step by one rule, offline and live
(docs/architecture.md section 3; the criteria and their defaults: docs/model.md section 14).

A run is unstable, and stops, when

* a synchronous machine loses synchronism: its rotor angle more than 180 deg from the centre of
  inertia of its island, or from the infinite bus of its island (GridHalf.lost_synchronism);
* a device runs away, at any terminal voltage, while no fault is in force: for `runaway_hold_s`
  its slip stayed beyond its generating pull-out slip on its actual Thevenin source (eq. 14.2)
  with the steady-state electrical torque it could deliver there at that slip (eq. 14.1) short of
  its driving torque by more than `runaway_torque_margin`, i.e. beyond its unstable equilibrium,
  and the slip moved further out over that window (net, so that the drive-train oscillation
  riding on it does not matter);
* a bus voltage collapses: an energised bus stays below `collapse_v_pu` for `collapse_hold_s`
  while no fault is in force;
* an islanded device (no path to a voltage source: an infinite bus or a synchronous machine) or
  an islanded machine group (cut off from the infinite bus or from the largest machine group)
  overspeeds beyond `overspeed_pu`.

A device's slip and speed here are those of its drive train's centre of inertia (the devices
send 1 - (H1 w1 + H2 w2) / (H1 + H2)): the 4-5 Hz shaft oscillation, which the generator's own
slip carries and a runaway's slip-frequency torque can drive to tenths of a pu, does not move it.

A run that ends without any of these says what its verdict rests on (`StabilityMonitor.summary`).
The grid half judges: the offline simulator gives it the devices' slips and driving torques from
the device half, the live grid node from the device hosts' replies (DeviceSources.slip,
.driving_torque_pu), with each device's steady-state circuit from start-up
(InitialiseDevices.rs_pu ...). No ROS import here.
"""
from dataclasses import dataclass

import numpy as np

from grid_bus.jit import jit
from grid_bus.network import sync_machine as sm
from grid_bus.schema import param


@dataclass(frozen=True)
class StabilityCriteria:
    """The thresholds of the verdict (scenario key `stability`; docs/model.md section 14 gives the
    reason of each default)."""
    runaway_hold_s: float = param("s", "a device beyond its unstable equilibrium this long, and moving away, has "
                                       "run away", (0.05, 60.0), default=0.5)
    runaway_torque_margin: float = param("-", "how far (fraction of its driving torque) the steady-state electrical "
                                              "torque at the device's slip must fall short for it to count as "
                                              "beyond its unstable equilibrium", (0.0, 1.0), default=0.05)
    collapse_v_pu: float = param("pu", "a bus below this voltage once every fault is cleared is collapsing",
                                 (0.0, 1.0), default=0.5)
    collapse_hold_s: float = param("s", "for this long: a voltage collapse", (0.05, 600.0), default=2.0)
    overspeed_pu: float = param("pu", "speed of an islanded device, or of an islanded machine group's centre of "
                                      "inertia, that ends the run", (1.0, 3.0), open_low=True, default=1.1)


@dataclass(frozen=True)
class InductionCircuits:
    """Each device's steady-state equivalent circuit [pu, device base] (docs/model.md 6-7): stator
    R_s + jX_s, magnetising jX_m, rotor jX_r + R_r/s; base_ratio = S_dev / S_sys (system-base
    impedances times it are on the device base); b_cap the susceptance of its terminal capacitors
    (they are part of the source its generator sees: `generator_source`)."""
    rs: np.ndarray
    xs: np.ndarray
    xm: np.ndarray
    rr: np.ndarray
    xr: np.ndarray
    base_ratio: np.ndarray
    b_cap: np.ndarray

    @classmethod
    def of(cls, rs, xs, xm, rr, xr, base_ratio, b_cap=0.0):
        rs = np.atleast_1d(np.asarray(rs, dtype=float))
        return cls(*(np.atleast_1d(np.asarray(a, dtype=float)) for a in (rs, xs, xm, rr, xr, base_ratio)),
                   np.broadcast_to(np.asarray(b_cap, dtype=float), rs.shape).copy())

    @property
    def packed(self):
        """(7, n): rs, xs, xm, rr, xr, base_ratio, b_cap (the kernels' rows)."""
        return np.ascontiguousarray(np.stack([self.rs, self.xs, self.xm, self.rr, self.xr, self.base_ratio,
                                              self.b_cap]))


@jit
def generator_source(v_src, z_src, b_cap):
    """The Thevenin source a generator sees, (V, Z) of the rest of the network (v_src, z_src)
    with its terminal capacitors jB in parallel: (V, Z) / (1 + jB Z) [pu, device base]."""
    k = 1.0 / (1.0 + 1j * b_cap * z_src)
    return v_src * k, z_src * k


@jit
def rotor_thevenin(v_src, z_src, rs, xs, xm):
    """(V_TH, Z_TH) the rotor branch sees, eq. (14.1): the source (v_src, z_src) in series with the
    stator R_s + jX_s, in parallel with jX_m [pu, device base]."""
    z1 = z_src + rs + 1j * xs
    return v_src * 1j * xm / (z1 + 1j * xm), 1j * xm * z1 / (z1 + 1j * xm)


@jit
def steady_state_torque(s, v_src, z_src, rs, xs, xm, rr, xr):
    """Generator-convention air-gap torque at slip s < 0 in steady state on the source (v_src,
    z_src), eq. (14.1): |V_TH|^2 (-R_r/s) / ((R_TH + R_r/s)^2 + (X_TH + X_r)^2) [pu, device base]."""
    v_th, z_th = rotor_thevenin(v_src, z_src, rs, xs, xm)
    r = rr / s
    return abs(v_th) ** 2 * (-r) / ((z_th.real + r) ** 2 + (z_th.imag + xr) ** 2)


@jit
def pull_out_slip(z_src, rs, xs, xm, rr, xr):
    """Generating pull-out slip on a source of impedance z_src, eq. (14.2):
    s_po = -R_r / sqrt(R_TH^2 + (X_TH + X_r)^2) (< 0; the slip of the largest steady-state torque)."""
    _, z_th = rotor_thevenin(1.0 + 0j, z_src, rs, xs, xm)
    return -rr / np.sqrt(z_th.real ** 2 + (z_th.imag + xr) ** 2)


@jit
def _pull_out_slips(z_src_sys, islanded, c, out):
    """Every device's pull-out slip on its Thevenin source (system-base z_src_sys, to device base
    by c's base_ratio row); nan for an islanded device (judged by its overspeed instead)."""
    for j in range(out.size):
        if islanded[j] or not np.isfinite(z_src_sys[j]):
            out[j] = np.nan
        else:
            _, z = generator_source(0j, z_src_sys[j] * c[5, j], c[6, j])
            out[j] = pull_out_slip(z, c[0, j], c[1, j], c[2, j], c[3, j], c[4, j])


@jit
def _runaway(slip, torque, s_po, v_src, z_src_sys, c, margin, run, window, checks):
    """One check of the runaway rule at the devices' slips and driving torques (a device with a nan
    slip or pull-out slip is not judged): update the runs beyond the unstable equilibrium and the
    slip window (ring buffer of hold + 1 checks) in place; the first device beyond for the whole
    window with its slip further out than at its start, else -1."""
    hold = window.shape[0] - 1
    slot = checks % (hold + 1)
    first = -1
    for j in range(slip.shape[0]):
        s = slip[j]
        window[slot, j] = s
        beyond = False
        if s < s_po[j]:           # False for nan
            v, z = generator_source(v_src[j], z_src_sys[j] * c[5, j], c[6, j])
            t_ss = steady_state_torque(s, v, z, c[0, j], c[1, j], c[2, j], c[3, j], c[4, j])
            beyond = t_ss < (1.0 - margin) * torque[j]
        run[j] = run[j] + 1 if beyond else 0
        oldest = window[(checks + 1) % (hold + 1), j]       # the slip hold checks ago
        if first < 0 and checks >= hold and run[j] >= hold and s < oldest:
            first = j
    return first


@jit
def _low_buses(v_bus, energised, level, low_since, step, hold):
    """One check of the collapse rule: update low_since (the step each energised bus fell below
    `level`, -1 while above) in place; (the lowest energised bus, the lowest of those held below
    for `hold` steps), each -1 if none."""
    lowest, held, v_lowest, v_held = -1, -1, np.inf, np.inf
    for b in range(v_bus.size):
        if not energised[b]:
            low_since[b] = -1
            continue
        v = np.sqrt(v_bus[b].real ** 2 + v_bus[b].imag ** 2)      # |V|; abs() (hypot) costs 4x as much
        if lowest < 0 or v < v_lowest:
            lowest, v_lowest = b, v
        if v < level:
            if low_since[b] < 0:
                low_since[b] = step
            if step - low_since[b] >= hold and (held < 0 or v < v_held):
                held, v_held = b, v
        else:
            low_since[b] = -1
    return lowest, held


#: what `judge` found at a check: nothing, or the rule that ends the run (with the index it names)
NOTHING, LOST_SYNCHRONISM, ISLANDED_DEVICE_OVERSPEED, ISLANDED_GROUP_OVERSPEED, RUNAWAY, COLLAPSE = range(6)
#: rows of a monitor's running state (one float array, so that a compiled loop carries it): the
#: largest rotor angle from its reference seen [rad], checks counted into the runaway window, a
#: fault was in force before (0/1), the lowest energised bus voltage since the last fault [pu], its
#: bus (-1: none yet) and time [s]
SWING, CHECKS, FAULTED_BEFORE, LOWEST_V, LOWEST_BUS, LOWEST_T = range(6)


@jit
def _angles_from_reference(delta, weight, group, anchor):
    """Each rotor angle minus its group's reference: the anchor angle, or the group's
    inertia-weighted centre (0 for a group of one machine without an anchor)."""
    out = np.zeros(delta.size)
    for g in range(anchor.size):
        ref, total, n = 0.0, 0.0, 0
        for i in range(delta.size):
            if group[i] == g:
                ref += weight[i] * delta[i]
                total += weight[i]
                n += 1
        if np.isfinite(anchor[g]):
            ref = anchor[g]
        elif n < 2:
            continue
        else:
            ref /= total
        for i in range(delta.size):
            if group[i] == g:
                out[i] = delta[i] - ref
    return out


@jit
def _group_speed(weight, omega, label, g):
    """Centre-of-inertia speed [pu] of the machines labelled g."""
    num, den = 0.0, 0.0
    for i in range(omega.size):
        if label[i] == g:
            num += weight[i] * omega[i]
            den += weight[i]
    return num / den


@jit
def judge(step, t_s, slip, torque, delta, omega, v_bus, vth, zth, faulted, topology, rules, c, s_po, run, window,
          low_since, state):
    """One check of every rule of the module docstring, in the order they are judged: (what ended
    the run, NOTHING ...; the index of the machine, device, islanded group or bus it names, -1).

    slip, torque (n,) : the devices' slips and driving torques at t_s [pu, device base];
    delta, omega (m,) : the machines' rotor angles [rad] and speeds [pu]; v_bus, vth, zth : the
    step's network solution; faulted : a fault in force; topology : (H S weights, machine group,
    group anchor angle, islanded devices, islanded-group label of each machine (-1: none), number
    of islanded groups, bus energised) of the topology in force; rules : (overspeed [pu], runaway
    torque margin, collapse level [pu], collapse hold [steps]); c : InductionCircuits.packed;
    s_po, run, window, low_since, state : the monitor's running state, updated in place."""
    weight, group, anchor, islanded, label, n_labels, energised = topology
    overspeed, margin, collapse_v, collapse_steps = rules
    if delta.size:
        off = np.abs(_angles_from_reference(delta, weight, group, anchor))
        k = np.argmax(off)
        state[SWING] = max(state[SWING], off[k])
        if off[k] > np.pi:
            return LOST_SYNCHRONISM, k
    for j in islanded:
        if 1.0 - slip[j] > overspeed:
            return ISLANDED_DEVICE_OVERSPEED, j
    for g in range(n_labels):
        if _group_speed(weight, omega, label, g) > overspeed:
            return ISLANDED_GROUP_OVERSPEED, g
    if faulted:                        # during a fault the slips grow and the voltages are low: not judged
        run[:] = 0
        low_since[:] = -1
        state[FAULTED_BEFORE] = 1.0
        state[LOWEST_BUS] = -1.0
        return NOTHING, -1
    j = _runaway(slip, torque, s_po, vth, zth, c, margin, run, window, int(state[CHECKS]))
    state[CHECKS] += 1.0
    if j >= 0:
        return RUNAWAY, j
    k, held = _low_buses(v_bus, energised, collapse_v, low_since, step, collapse_steps)
    if k >= 0 and (state[LOWEST_BUS] < 0 or abs(v_bus[k]) < state[LOWEST_V]):
        state[LOWEST_V], state[LOWEST_BUS], state[LOWEST_T] = abs(v_bus[k]), k, t_s
    if held >= 0:
        return COLLAPSE, held
    return NOTHING, -1


class StabilityMonitor:
    """The checks of one run: `check` once per step, on the step's last exchange; `summary` at the end.

    names : device names; circuits : InductionCircuits of the devices; h : step [s];
    criteria : StabilityCriteria (default: its defaults). The running state is in arrays
    (`judge`'s), so that the offline simulator's compiled loop carries it between events.
    """

    def __init__(self, names, circuits: InductionCircuits, h, criteria: StabilityCriteria | None = None):
        self.names = list(names)
        self.c = circuits.packed
        self.criteria = crit = criteria or StabilityCriteria()
        self.h = h
        self.hold = max(int(round(crit.runaway_hold_s / h)), 1)
        self.rules = (float(crit.overspeed_pu), float(crit.runaway_torque_margin), float(crit.collapse_v_pu),
                      max(int(round(crit.collapse_hold_s / h)), 1))
        n = len(self.names)
        self.run = np.zeros(n, dtype=np.int64)      # consecutive checks beyond the unstable equilibrium
        self.window = np.zeros((self.hold + 1, n))  # slips of the last hold + 1 checks
        self.state = np.array([0.0, 0.0, 0.0, np.inf, -1.0, 0.0])   # rows SWING ... LOWEST_T
        self.s_po = np.full(n, np.nan)              # pull-out slips on the present topology's sources
        self.topology = None                        # GridHalf.topology_changes they are for
        self.islands = None
        self.judged_topology = None                 # judge's `topology` argument for it
        self.islanded_since = {}                    # device or machine-group label -> t [s] it was cut off
        self.low_since = None                       # (n_bus,) step each bus fell below collapse_v_pu (-1: not)
        self.last = None                            # (slip, t_s) of the last check

    # ------------------------------------------------------------------ topology
    def _new_topology(self, grid, sol, t_s):
        self.topology = grid.topology_changes
        self.islands = isl = grid.islands()
        islanded = ~isl.device_energised
        _pull_out_slips(np.ascontiguousarray(sol.zth), islanded, self.c, self.s_po)
        self.s_po[~grid.device_on] = np.nan
        islanded_devices = np.flatnonzero(islanded & grid.device_on)
        now = {self.names[j] for j in islanded_devices}
        now |= set(isl.machine_groups_islanded)
        self.islanded_since = {k: self.islanded_since.get(k, t_s) for k in now}
        label = np.full(grid.machines.n, -1, dtype=np.int64)
        for g, members in enumerate(isl.machine_groups_islanded.values()):
            label[members] = g
        self.judged_topology = (grid.coi_weight, isl.machine_group, isl.group_anchor, islanded_devices.astype(np.int64),
                                label, len(isl.machine_groups_islanded), isl.bus_energised)
        self.run[:] = 0
        if self.low_since is None:
            self.low_since = np.full(len(grid.bus_ids), -1, dtype=np.int64)

    # ------------------------------------------------------------------ the check
    def check(self, grid, sol, slip, torque, t_s):
        """None, or the 'unstable: ...' message; slip, torque (n,) the devices' slips and driving
        torques [pu, device base] at t_s (nan: a device out of the run, never judged); sol the
        step's last network solution (grid_half.Solution)."""
        if self.topology != grid.topology_changes:
            self._new_topology(grid, sol, t_s)
        slip = np.asarray(slip, dtype=float)
        self.last = (slip, t_s)
        x_m = grid.x_m
        found, index = judge(int(round(t_s / self.h)), t_s, slip, np.asarray(torque, dtype=float),
                             np.ascontiguousarray(x_m[sm.DELTA]), np.ascontiguousarray(x_m[sm.OMEGA]), sol.v_bus,
                             np.ascontiguousarray(sol.vth), np.ascontiguousarray(sol.zth), bool(grid.faults),
                             self.judged_topology, self.rules, self.c, self.s_po, self.run, self.window,
                             self.low_since, self.state)
        return self.verdict(found, index, grid, sol.v_bus, slip, t_s)

    def verdict(self, found, index, grid, v_bus, slip, t_s):
        """The 'unstable: ...' message of what `judge` found at t_s (None for NOTHING); v_bus, slip
        the values it judged."""
        crit = self.criteria
        if found == NOTHING:
            return None
        if found == LOST_SYNCHRONISM:
            lost = grid.machines.names[index]
            return (f"unstable: {lost} lost synchronism at t = {t_s:.4f} s (rotor angle more than 180 deg from "
                    f"{grid.angle_reference_of(lost)})")
        if found == ISLANDED_DEVICE_OVERSPEED:
            name = self.names[index]
            return (f"unstable: {name} islanded (no path to a voltage source since t = "
                    f"{self.islanded_since[name]:.4f} s) and overspeeding: rotor speed {1.0 - slip[index]:.4f} pu at "
                    f"t = {t_s:.4f} s, beyond {crit.overspeed_pu:g} pu")
        if found == ISLANDED_GROUP_OVERSPEED:
            label = list(self.islands.machine_groups_islanded)[index]
            weight, _, _, _, labels = self.judged_topology[:5]
            speed = _group_speed(weight, np.ascontiguousarray(grid.x_m[sm.OMEGA]), labels, index)
            return (f"unstable: {label} islanded (cut off from the infinite bus or the largest machine group "
                    f"since t = {self.islanded_since[label]:.4f} s) and overspeeding: centre-of-inertia speed "
                    f"{speed:.4f} pu at t = {t_s:.4f} s, beyond {crit.overspeed_pu:g} pu")
        if found == RUNAWAY:
            return (f"unstable: {self.names[index]} ran away at t = {t_s:.4f} s (slip {slip[index]:.4f}, beyond its "
                    f"pull-out slip {self.s_po[index]:.4f} on its Thevenin source and past its unstable equilibrium, "
                    f"still moving away over {crit.runaway_hold_s:g} s)")
        return (f"unstable: voltage collapse at bus {grid.bus_ids[index]} at t = {t_s:.4f} s (|V| "
                f"{abs(v_bus[index]):.3f} pu, below {crit.collapse_v_pu:g} pu for "
                f"{crit.collapse_hold_s:g} s with no fault in force)")

    # ------------------------------------------------------------------ the end
    def summary(self, grid) -> str:
        """What a run that ended without a stop rule rests on: '(stable: ...)', or '(undecided: ...)'
        when a fault is still in force, a device is still beyond its pull-out slip or an islanded
        part is still running."""
        parts, doubts = [], []
        if grid.faults:
            buses = ", ".join(grid.bus_ids[k] for k in sorted(grid.faults))
            doubts.append(f"a fault still in force at bus {buses} at the end (the rules judge once it is cleared)")
        if self.last is not None and self.names:
            slip, t_s = self.last
            judged = np.isfinite(slip) & np.isfinite(self.s_po)
            beyond = np.flatnonzero(judged & (slip < self.s_po))
            if beyond.size:
                j = beyond[0]
                doubts.append(f"{self.names[j]} still beyond its pull-out slip at the end (slip {slip[j]:.4f}, "
                              f"pull-out {self.s_po[j]:.4f}): run longer to know")
            elif judged.any():
                parts.append("every device within its pull-out slip")
        if grid.machines.n:
            parts.append(f"every machine within 180 deg of its reference (at most "
                         f"{np.degrees(self.state[SWING]):.0f} deg from it)")
        for label, t in self.islanded_since.items():
            doubts.append(f"{label} islanded since t = {t:.4f} s")
        if self.state[LOWEST_BUS] >= 0:
            v, k, t = self.state[LOWEST_V], int(self.state[LOWEST_BUS]), self.state[LOWEST_T]
            parts.append(f"lowest bus voltage {'after clearing ' if self.state[FAULTED_BEFORE] else ''}{v:.2f} pu at bus "
                         f"{grid.bus_ids[k]}")
        if doubts:
            return f"(undecided: {'; '.join(doubts)}; {', '.join(parts)})" if parts else f"(undecided: {'; '.join(doubts)})"
        return f"(stable: {', '.join(parts)})" if parts else ""
