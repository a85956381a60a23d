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
from wind_emulator.bag.cdr import RowEncoder, length_function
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


ROWS_PER_BATCH = 256   #: rows encoded together (bounds the memory of a large park's batch)


def _write_rows(bag, result, has_branches, a, b):
    """Rows [a, b) of the result: bus voltages, branch flows, device states (the devices grouped
    by message layout, so that a field of all of them goes in at once)."""
    encoders = _encoders(bag, result, has_branches, a)
    bus_enc, flow_enc, dev_enc = encoders[0], encoders[1] if has_branches else None, encoders[1 + has_branches:]
    by_layout = {}
    for j, enc in enumerate(dev_enc):
        by_layout.setdefault(enc.key, []).append(j)
    for a0 in range(a, b, ROWS_PER_BATCH):
        b0 = min(a0 + ROWS_PER_BATCH, b)
        ns = np.rint(result.t_s[a0:b0] * 1e9).astype(np.int64)
        common = {"stamp.sec": ns // 1_000_000_000, "stamp.nanosec": ns % 1_000_000_000,
                  "step": result.step[a0:b0], "stage": result.stage[a0:b0]}
        v = result.v_bus[a0:b0]
        groups = [(["/grid/bus_voltages"], [bus_enc], dict(common, v_re_pu=v.real, v_im_pu=v.imag,
                                                           faulted=result.faulted[a0:b0]))]
        if has_branches:
            s_f, s_t = result.s_from[a0:b0], result.s_to[a0:b0]
            groups.append((["/grid/branch_flows"], [flow_enc], dict(
                common, p_from_mw=s_f.real * SYSTEM_MVA, q_from_mvar=s_f.imag * SYSTEM_MVA,
                p_to_mw=s_t.real * SYSTEM_MVA, q_to_mvar=s_t.imag * SYSTEM_MVA, closed=result.closed[a0:b0])))
        for members in by_layout.values():
            k = len(members)
            cols = {key: np.repeat(np.asarray(val)[:, None], k, axis=1) for key, val in common.items()}
            cols.update({f: result.devices[f][a0:b0][:, members] for f in dm.STATE_FIELDS})
            groups.append(([f"/{result.device_names[j]}/state" for j in members], [dev_enc[j] for j in members], cols))
        bag.write_rows(groups, ns)


def _encoders(bag, result, has_branches, r):
    """cdr.RowEncoder of every row topic (bus voltages, branch flows, each device's state), from
    the messages of row r built as the live nodes build theirs (strings, sequence lengths)."""
    k, stage, t = int(result.step[r]), int(result.stage[r]), float(result.t_s[r])
    out = [_encoder("BusVoltages", gm.bus_voltages(t, k, stage, result.bus_ids, result.v_bus[r], result.faulted[r]))]
    if has_branches:
        out.append(_encoder("BranchFlows", gm.branch_flows(t, k, stage, result.branch_ids, result.branch_from,
                                                           result.branch_to, result.s_from[r], result.s_to[r],
                                                           result.closed[r])))
    first = np.array([result.devices[f][r] for f in wg.OUTPUT_FIELDS])     # (field, device) at row r
    for j, name in enumerate(result.device_names):
        bus, model, n, _ = result.device_meta[name]
        out.append(_encoder("DeviceState", dm.device_state(t, k, stage, name, bus, n, model, first, j)))
    return out


def _encoder(type_name, prototype):
    full = IFACE + type_name
    data = serialize_message(prototype)
    return RowEncoder(full, data[:length_function(full)(data)])
