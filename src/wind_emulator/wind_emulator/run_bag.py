"""Write an offline run (RunResult) as a bag with the offline topics of architecture section 4:
`/grid/bus_voltages`, `/grid/branch_flows`, `/<device>/state`, `/<device>/info`, `/grid/events`.

The bag stores the scenario text and the resolved parameters, so it says how it was made.
Messages are logged at their sim time.
"""
import dataclasses

import numpy as np

from grid_bus import messages as gm
from grid_bus import qos
from wind_emulator import messages as dm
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
    """Record `result` into a new bag directory `bag_dir`."""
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
        ev_i = 0
        outputs = np.stack([result.devices[f] for f in wg.OUTPUT_FIELDS], axis=1)   # (n_rec, field, device)
        for r in range(result.step.size):
            k, stage, t = int(result.step[r]), int(result.stage[r]), float(result.t_s[r])
            ns = gm.stamp_ns(t)
            while ev_i < len(events) and events[ev_i]["step"] <= k and stage == 0:
                e = events[ev_i]
                bag.write("/grid/events", gm.grid_event(e["t_s"], e["step"], e["kind"], e["target"],
                                                         e["description"], e["requester"]), gm.stamp_ns(e["t_s"]))
                ev_i += 1
            bag.write("/grid/bus_voltages", gm.bus_voltages(t, k, stage, result.bus_ids, result.v_bus[r],
                                                            result.faulted[r]), ns)
            if has_branches:
                bag.write("/grid/branch_flows", gm.branch_flows(t, k, stage, result.branch_ids, result.branch_from,
                                                                result.branch_to, result.s_from[r], result.s_to[r],
                                                                result.closed[r]), ns)
            for j, name in enumerate(result.device_names):
                bus, model, n, _ = result.device_meta[name]
                bag.write(f"/{name}/state", dm.device_state(t, k, stage, name, bus, n, model, outputs[r], j), ns)
        for e in events[ev_i:]:
            bag.write("/grid/events", gm.grid_event(e["t_s"], e["step"], e["kind"], e["target"], e["description"],
                                                     e["requester"]), gm.stamp_ns(e["t_s"]))
    return bag_dir
