"""Grid-side messages (docs/architecture.md section 4) built from the grid half's arrays.

Used by the grid-bus node and by the offline bag writer, so that live and offline bags hold the
same fields. Powers in MW/Mvar = pu x the case's system base (network.base_mva), generator
convention at sources.
"""
import array

from builtin_interfaces.msg import Time
import numpy as np
from std_msgs.msg import Header
from grid_bus import run_key
from grid_bus.events import Event
from wind_emulator_interfaces.msg import BranchFlows, BusVoltages, GridEvent, Machines

from grid_bus.per_unit import NOMINAL_BASE_MVA

#: GridStatus states that end a run (a recorder closes its bag, device hosts end their process);
#: "stopped": the run was interrupted (SIGINT to the grid: Ctrl-C, or `wind-emulator run` being stopped)
FINAL_STATES = ("finished", "unstable", "failed", "stopped")


def f64(values) -> array.array:
    """A float64[] field value from an ndarray: array('d') is what rclpy stores and assigns
    without converting element by element (much faster than a list for long arrays)."""
    out = array.array("d")
    out.frombytes(np.ascontiguousarray(values, dtype=np.float64).tobytes())
    return out


def stamp(t_s: float) -> Time:
    """Sim time as builtin_interfaces/Time (nanoseconds rounded)."""
    ns = int(round(t_s * 1e9))
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def stamp_ns(t_s: float) -> int:
    return int(round(t_s * 1e9))


def header(t_s: float, frame_id: str = "") -> Header:
    """std_msgs/Header of an output message: stamp = sim time; frame_id = what the values belong to
    (a device, a device host), empty for the network's messages (docs/architecture.md section 4)."""
    return Header(stamp=stamp(t_s), frame_id=frame_id)


def bus_voltages(t_s, step, stage, bus_ids, v, faulted) -> BusVoltages:
    return BusVoltages(header=header(t_s), step=int(step), stage=int(stage), bus_ids=list(bus_ids),
                       v_pu=f64(np.abs(v)), angle_rad=f64(np.angle(v)), v_re_pu=f64(v.real), v_im_pu=f64(v.imag),
                       faulted=[bool(f) for f in faulted])


def branch_flows(t_s, step, stage, branch_ids, from_bus, to_bus, s_from, s_to, closed, *,
                 base_mva=NOMINAL_BASE_MVA) -> BranchFlows:
    """BranchFlows from the flows s_from, s_to [pu on the system base base_mva [MVA]: the case's
    network.base_mva, which the grid node and the bag writer pass] as MW, Mvar."""
    return BranchFlows(header=header(t_s), step=int(step), stage=int(stage), branch_ids=list(branch_ids),
                       from_bus=list(from_bus), to_bus=list(to_bus),
                       p_from_mw=f64(s_from.real * base_mva), q_from_mvar=f64(s_from.imag * base_mva),
                       p_to_mw=f64(s_to.real * base_mva), q_to_mvar=f64(s_to.imag * base_mva),
                       closed=[bool(c) for c in closed])


def grid_event(ev: Event, key=None, sequence: int = 0) -> GridEvent:
    """The GridEvent of an event that acted, the `sequence`-th its publisher sends, tagged with the
    run key (grid_bus.run_key; untagged without one)."""
    return GridEvent(header=header(ev.t_s), step=int(ev.step), kind=ev.kind, target=ev.target,
                     description=ev.description, requester=ev.requester, sequence=int(sequence),
                     run_tag=run_key.event_tag(key, ev.step, ev.kind, ev.target, ev.description, ev.requester,
                                               sequence))


def machines(t_s, step, stage, names, buses, out: dict) -> Machines:
    """Machines message from GridHalf.machine_outputs."""
    return Machines(header=header(t_s), step=int(step), stage=int(stage), names=list(names), buses=list(buses),
                    angle_rad=f64(out["angle_rad"]), speed_pu=f64(out["speed_pu"]), p_mw=f64(out["p_mw"]),
                    q_mvar=f64(out["q_mvar"]), efd_pu=f64(out["efd_pu"]), pm_pu=f64(out["pm_pu"]))
