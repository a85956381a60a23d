"""Write an offline run (RunResult) as a bag with the offline topics of architecture section 4:
`/grid/bus_voltages`, `/grid/branch_flows`, `/<device>/state`, `/<device>/info`, `/grid/events`.

The bag stores the scenario text and the resolved parameters, so it says how it was made.
Messages are logged at their sim time.
"""
import dataclasses

import numpy as np
from rclpy.serialization import serialize_message

from grid_bus import messages as gm
from grid_bus.network.case import SYSTEM_MVA
from grid_bus import qos
from wind_emulator import messages as dm
from wind_emulator.bag.cdr import encode_rows, length_function
from wind_emulator.bag.writer import BagWriter
from wind_emulator.model import wind_generator as wg

IFACE = "wind_emulator_interfaces/msg/"


def resolved_parameters(scenario, h) -> dict:
    """The scenario's resolved data: step, duration, devices with their data files' contents."""
    return dict(
        scenario=scenario.data.name, step_s=h, duration_s=scenario.data.duration_s,
        network=dataclasses.asdict(scenario.case),
        devices=[dict(name=d.name, bus=d.bus, model=d.model, n_turbines=d.n_turbines,
                      turbine=dataclasses.asdict(d.turbine), generator=dataclasses.asdict(d.generator))
                 for d in scenario.devices],
        winds_mps=list(scenario.winds_mps))


def write_run_bag(result, bag_dir, scenario, extra: dict | None = None):
    """Record `result` into a new bag directory `bag_dir`.

    Every row of the result becomes /grid/bus_voltages, /grid/branch_flows and one
    /<device>/state, encoded all at once per topic (`cdr.encode_rows` from one message of each
    built as the live nodes build theirs), events in between at their step.
    """
    with BagWriter(bag_dir, scenario.path.read_text(), resolved_parameters(scenario, result.h),
                   extra={k: str(v) for k, v in (extra or {}).items()}) as bag:
        bag.add_topic("/grid/bus_voltages", IFACE + "BusVoltages", (qos.OUTPUT,))
        has_branches = bool(result.branch_ids)   # a case without branches has no flows topic
        if has_branches:
            bag.add_topic("/grid/branch_flows", IFACE + "BranchFlows", (qos.OUTPUT,))
        bag.add_topic("/grid/events", IFACE + "GridEvent", (qos.LATCHED_EVENTS,))
        for name in result.device_names:
            bag.add_topic(f"/{name}/state", IFACE + "DeviceState", (qos.OUTPUT,))
            bag.add_topic(f"/{name}/info", IFACE + "DeviceInfo", (qos.LATCHED_INFO,))
        for name in result.device_names:
            bus, model, n, mva = result.device_meta[name]
            bag.write(f"/{name}/info", dm.device_info(name, bus, model, n, mva), 0)
        events = sorted(result.events, key=lambda e: e["step"])
        ev_i, start = 0, 0
        for r in range(result.step.size + 1):      # rows [start, r) go out before the events due at row r
            due = r < result.step.size and result.stage[r] == 0 and ev_i < len(events) \
                and events[ev_i]["step"] <= result.step[r]
            if not due and r < result.step.size:
                continue
            if r > start:
                _write_rows(bag, result, has_branches, start, r)
            while due and ev_i < len(events) and events[ev_i]["step"] <= result.step[r]:
                _write_event(bag, events[ev_i])
                ev_i += 1
            start = r
        for e in events[ev_i:]:
            _write_event(bag, e)
    return bag_dir


def _write_event(bag, e):
    bag.write("/grid/events", gm.grid_event(e["t_s"], e["step"], e["kind"], e["target"], e["description"],
                                             e["requester"]), gm.stamp_ns(e["t_s"]))


def _write_rows(bag, result, has_branches, a, b):
    """Rows [a, b) of the result: bus voltages, branch flows, device states."""
    t = result.t_s[a:b]
    ns = np.rint(t * 1e9).astype(np.int64)
    common = {"stamp.sec": ns // 1_000_000_000, "stamp.nanosec": ns % 1_000_000_000,
              "step": result.step[a:b], "stage": result.stage[a:b]}
    k0, st0, t0 = int(result.step[a]), int(result.stage[a]), float(t[0])
    topics, payloads = ["/grid/bus_voltages"], []
    v = result.v_bus[a:b]
    payloads.append(_rows("BusVoltages", gm.bus_voltages(t0, k0, st0, result.bus_ids, v[0], result.faulted[a]),
                          dict(common, v_re_pu=v.real, v_im_pu=v.imag, faulted=result.faulted[a:b])))
    if has_branches:
        s_f, s_t = result.s_from[a:b], result.s_to[a:b]
        topics.append("/grid/branch_flows")
        payloads.append(_rows("BranchFlows", gm.branch_flows(t0, k0, st0, result.branch_ids, result.branch_from,
                                                             result.branch_to, s_f[0], s_t[0], result.closed[a]),
                              dict(common, p_from_mw=s_f.real * SYSTEM_MVA, q_from_mvar=s_f.imag * SYSTEM_MVA,
                                   p_to_mw=s_t.real * SYSTEM_MVA, q_to_mvar=s_t.imag * SYSTEM_MVA,
                                   closed=result.closed[a:b])))
    fields = {f: result.devices[f][a:b] for f in dm.STATE_FIELDS}
    first = np.array([result.devices[f][a] for f in wg.OUTPUT_FIELDS])     # (field, device) at row a
    for j, name in enumerate(result.device_names):
        bus, model, n, _ = result.device_meta[name]
        topics.append(f"/{name}/state")
        payloads.append(_rows("DeviceState", dm.device_state(t0, k0, st0, name, bus, n, model, first, j),
                              dict(common, **{f: col[:, j] for f, col in fields.items()})))
    bag.write_rows(topics, payloads, ns)


def _rows(type_name, prototype, columns):
    """encode_rows for a message type of this package from one message built as usual."""
    full = IFACE + type_name
    data = serialize_message(prototype)
    return encode_rows(full, data[:length_function(full)(data)], columns)
