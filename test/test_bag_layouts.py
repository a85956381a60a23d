"""The bag readers on both device layouts (docs/architecture.md section 4).

- Since the per-host exchange, bags hold one DeviceStates per host and exchange on
  ``/<host>/states`` (every device of the host, one array per field) and every host's
  DeviceGroup on ``/device_hosts``; bags/reference/example1_short is one (`simulate`).
- Before, they held one DeviceState per device and exchange on ``/<device>/state`` and a
  DeviceInfo on ``/<device>/info``; bags/reference/example1_short_v1 is the same run written then.

The two reference bags come from the same simulation, so `load_recording`, the `analyze` summary
and `recorded_history` must give the same from both. A DeviceStates bag of two hosts and a third
host without a DeviceGroup, written here with BagWriter from known arrays, checks the columns,
the record order, the DeviceGroup metadata and the per-host last steps.
"""
import pathlib

import numpy as np
import pytest
from wind_emulator_interfaces.msg import DeviceGroup

from grid_bus import qos
from wind_emulator import messages as dm
from wind_emulator.analysis.signals import load_recording, select_signal
from wind_emulator.bag.provenance import bag_scenario, recorded_history
from wind_emulator.bag.writer import BagWriter
from wind_emulator.cli import main
from wind_emulator.model import wind_generator as wg

ROOT = pathlib.Path(__file__).resolve().parents[1]
NEW = ROOT / "bags" / "reference" / "example1_short"
V1 = ROOT / "bags" / "reference" / "example1_short_v1"
H_S = 1.0 / 240.0
IFACE = "wind_emulator_interfaces/msg/"


def test_reference_bags_have_the_two_layouts():
    new, v1 = load_recording(NEW), load_recording(V1)
    assert {t: ty.rsplit("/", 1)[-1] for t, (ty, _) in new.topics.items()} == {
        "/grid/bus_voltages": "BusVoltages", "/grid/events": "GridEvent", "/device_hosts": "DeviceGroup",
        "/park/states": "DeviceStates"}
    assert {t: ty.rsplit("/", 1)[-1] for t, (ty, _) in v1.topics.items()} == {
        "/grid/bus_voltages": "BusVoltages", "/grid/events": "GridEvent", "/wt01/info": "DeviceInfo",
        "/wt01/state": "DeviceState"}
    assert new.devices["wt01"].topic == "/park/states" and v1.devices["wt01"].topic == "/wt01/state"


def test_both_layouts_load_to_the_same_devices_and_values():
    new, v1 = load_recording(NEW), load_recording(V1)
    assert list(new.devices) == list(v1.devices) == ["wt01"]
    a, b = v1.devices["wt01"], new.devices["wt01"]
    assert (b.bus, b.model, b.n_turbines, b.rated_mva) == (a.bus, a.model, a.n_turbines, a.rated_mva) \
        == ("1", "two_inertia", 1, 1.68)
    # 2 s at h = 1/240: 481 stage-0 records and a stage-2 record at the fault (step 240) and clearing (264)
    assert a.n == b.n == 481 + 2
    assert np.array_equal(a.step, b.step) and np.array_equal(a.stage, b.stage)
    assert np.array_equal(b.step[b.stage == 2], [240, 264])
    assert np.allclose(a.t_s, b.t_s, rtol=0, atol=1e-12)
    assert list(a.fields) == list(b.fields) == list(dm.STATE_FIELDS)
    for f in a.fields:
        assert np.allclose(a.fields[f], b.fields[f], rtol=0, atol=1e-12), f
    assert new.n_messages == v1.n_messages
    assert [(e.step, e.kind, e.target) for e in new.events] == [(e.step, e.kind, e.target) for e in v1.events] \
        == [(240, "apply_fault", "1"), (264, "clear_fault", "1")]
    # a signal by name reaches the same records
    assert np.array_equal(select_signal(new, "wt01.p_mw").values, select_signal(v1, "wt01.p_mw").values)


def test_analyze_summary_is_the_same_for_both_layouts(capsys):
    texts = []
    for bag, topic in ((V1, "/wt01/state"), (NEW, "/park/states")):
        assert main(["analyze", str(bag)]) == 0
        out = capsys.readouterr().out
        assert topic in out
        texts.append(out.replace(str(bag), "BAG").replace(topic, "TOPIC"))
    assert texts[0] == texts[1]
    assert "481 steps" in texts[1] and "wt01  1    two_inertia  1           1.68" in texts[1], texts[1]
    # docs/model.md section 5: 1.4778 MW at 15 m/s before the fault
    assert "wt01    P [MW]                     1.4778" in texts[1], texts[1]


def test_recorded_history_and_scenario_are_the_same_for_both_layouts():
    new, v1 = recorded_history(NEW), recorded_history(V1)
    assert new == v1
    events, last_state, last_step = new
    assert [(e.step, e.kind) for e in events] == [(240, "apply_fault"), (264, "clear_fault")]
    assert last_state == {"wt01": round(2.0 / H_S)} and last_step == round(2.0 / H_S)
    assert bag_scenario(NEW).scenario_yaml == bag_scenario(V1).scenario_yaml


# ------------------------------------------------------------------ a DeviceStates bag of several hosts

#: host -> its devices, in array order; park_2 is lost after step LOST_STEP; wt09 is a one-turbine
#: host whose DeviceGroup is not in the bag
HOSTS = {"park_1": ["wt01", "wt02"], "park_2": ["wt03"], "wt09": ["wt09"]}
GROUPS = {"park_1": (["17", "18"], ["two_inertia", "one_inertia"], [1, 4], [1.68, 2.0]),
          "park_2": (["19"], ["two_inertia"], [2], [1.5])}
N_STEPS, EVENT_STEP, LOST_STEP = 12, 4, 7


def value(field_index: int, device: str, step: int, stage: int) -> float:
    """A distinct value per field, device, step and stage."""
    return 1000.0 * field_index + 10.0 * int(device[2:]) + step + 0.5 * (stage == 2)


def host_steps(host):
    """(step, stage) of a host's records: stage 0 every step, stage 2 at EVENT_STEP."""
    last = LOST_STEP if host == "park_2" else N_STEPS - 1
    return [(k, s) for k in range(last + 1) for s in ((0, 2) if k == EVENT_STEP else (0,))]


def write_hosts_bag(bag_dir):
    """park_1 in time order; park_2 in reverse (records sorted by the reader); wt09 without a group."""
    with BagWriter(bag_dir, "name: layouts_test\n") as bag:
        bag.add_topic("/device_hosts", IFACE + "DeviceGroup", (qos.LATCHED_HOSTS,))
        for host, (buses, models, n, mva) in GROUPS.items():
            bag.write("/device_hosts", DeviceGroup(host=host, devices=HOSTS[host], buses=buses, models=models,
                                                   n_turbines=n, rated_mva=mva), 0)
        for host, names in HOSTS.items():
            bag.add_topic(f"/{host}/states", IFACE + "DeviceStates", (qos.OUTPUT,))
            steps = host_steps(host)
            for k, stage in (steps[::-1] if host == "park_2" else steps):
                out = np.zeros((len(wg.OUTPUT_FIELDS), len(names)))
                for i, f in enumerate(dm.STATE_FIELDS):
                    out[wg.OUT[f]] = [value(i, d, k, stage) for d in names]
                bag.write(f"/{host}/states", dm.device_states(host, names, k * H_S, k, stage, out),
                          round(k * H_S * 1e9))
    return bag_dir


@pytest.fixture(scope="module")
def hosts_bag(tmp_path_factory):
    return write_hosts_bag(tmp_path_factory.mktemp("layouts") / "hosts")


def test_every_hosts_devices_load_with_their_group_metadata(hosts_bag):
    rec = load_recording(hosts_bag)
    assert list(rec.devices) == ["wt01", "wt02", "wt03", "wt09"]
    meta = {n: (d.topic, d.bus, d.model, d.n_turbines) for n, d in rec.devices.items()}
    assert meta == {"wt01": ("/park_1/states", "17", "two_inertia", 1),
                    "wt02": ("/park_1/states", "18", "one_inertia", 4),
                    "wt03": ("/park_2/states", "19", "two_inertia", 2),
                    "wt09": ("/wt09/states", "", "", 0)}
    assert [rec.devices[n].rated_mva for n in ("wt01", "wt02", "wt03")] == [1.68, 2.0, 1.5]
    assert np.isnan(rec.devices["wt09"].rated_mva)
    for name, host in (("wt01", "park_1"), ("wt02", "park_1"), ("wt03", "park_2"), ("wt09", "wt09")):
        dev = rec.devices[name]
        steps = host_steps(host)                                     # sorted by time, then stage
        assert dev.step.tolist() == [k for k, _ in steps] and dev.stage.tolist() == [s for _, s in steps]
        assert np.allclose(dev.t_s, dev.step * H_S, rtol=0, atol=1e-9)
        assert list(dev.fields) == list(dm.STATE_FIELDS)
        for i, f in enumerate(dm.STATE_FIELDS):
            assert dev.fields[f].tolist() == [value(i, name, k, s) for k, s in steps], (name, f)
    assert rec.n_messages == len(GROUPS) + sum(len(host_steps(h)) for h in HOSTS)


def test_recorded_history_of_several_hosts(hosts_bag):
    events, last_state, last_step = recorded_history(hosts_bag)
    assert events == []
    assert last_state == {"wt01": N_STEPS - 1, "wt02": N_STEPS - 1, "wt03": LOST_STEP, "wt09": N_STEPS - 1}
    assert last_step == N_STEPS - 1


def test_a_device_name_on_two_hosts_gets_its_hosts_prefix(tmp_path):
    with BagWriter(tmp_path / "twice") as bag:
        for host in ("park_1", "park_2"):
            bag.add_topic(f"/{host}/states", IFACE + "DeviceStates")
            out = np.full((len(wg.OUTPUT_FIELDS), 1), 1.0 if host == "park_1" else 2.0)
            bag.write(f"/{host}/states", dm.device_states(host, ["wt01"], 0.0, 0, 0, out), 0)
    rec = load_recording(tmp_path / "twice")
    assert sorted(rec.devices) == ["park_2.wt01", "wt01"]
    assert rec.devices["park_2.wt01"].fields["p_mw"].tolist() == [2.0]
    assert rec.devices["wt01"].fields["p_mw"].tolist() == [1.0]


def test_group_found_by_device_when_none_is_the_hosts(tmp_path):
    """A DeviceStates whose frame_id names no DeviceGroup takes the metadata of the group that
    lists the device."""
    with BagWriter(tmp_path / "moved") as bag:
        bag.add_topic("/device_hosts", IFACE + "DeviceGroup")
        bag.write("/device_hosts", DeviceGroup(host="park", devices=["wt05"], buses=["5"], models=["one_inertia"],
                                               n_turbines=[3], rated_mva=[2.5]), 0)
        bag.add_topic("/park_3/states", IFACE + "DeviceStates")
        bag.write("/park_3/states", dm.device_states("park_3", ["wt05"], 0.0, 0, 0,
                                                     np.ones((len(wg.OUTPUT_FIELDS), 1))), 0)
    dev = load_recording(tmp_path / "moved").devices["wt05"]
    assert (dev.topic, dev.bus, dev.model, dev.n_turbines, dev.rated_mva) == ("/park_3/states", "5", "one_inertia",
                                                                             3, 2.5)


def test_a_devices_decimated_state_beside_its_hosts_states_is_not_a_second_device(tmp_path):
    """A recording of every topic of a live run holds /<host>/states (every step) and, when the
    device node published it, /<device>/state (decimated): the device is read once, from the
    DeviceStates; a DeviceState of a device no host lists is still a device."""
    with BagWriter(tmp_path / "both") as bag:
        bag.add_topic("/park/states", IFACE + "DeviceStates")
        for k in range(4):
            out = np.full((len(wg.OUTPUT_FIELDS), 1), float(k))
            bag.write("/park/states", dm.device_states("park", ["wt01"], k * H_S, k, 0, out), k)
        for name in ("wt01", "wt07"):
            bag.add_topic(f"/{name}/state", IFACE + "DeviceState")
            out = np.full((len(wg.OUTPUT_FIELDS), 1), 99.0)
            bag.write(f"/{name}/state", dm.device_state(0.0, 0, 0, name, "1", 1, "two_inertia", out, 0), 0)
    rec = load_recording(tmp_path / "both")
    assert sorted(rec.devices) == ["wt01", "wt07"]
    assert rec.devices["wt01"].topic == "/park/states"
    assert rec.devices["wt01"].fields["p_mw"].tolist() == [0.0, 1.0, 2.0, 3.0]
    assert rec.devices["wt07"].fields["p_mw"].tolist() == [99.0]


def test_grid_tables_read_from_stacked_bytes_and_when_the_ids_change(tmp_path):
    """BusVoltages and BranchFlows of one id set are read a field at a time from the stacked
    CDR bytes (analysis.signals._Stacked: 1,000 buses decoded message by message took most of a
    20 s read); a topic whose ids change (here the second message names a bus the first does
    not, of the same byte length) is decoded message by message: ids in order of appearance,
    nan where a message lacks one. Both give the values written."""
    from grid_bus import messages as gm
    v = np.array([1.0 + 0.1j, 0.9 - 0.2j])
    with BagWriter(tmp_path / "same") as bag:
        bag.add_topic("/grid/bus_voltages", IFACE + "BusVoltages")
        bag.add_topic("/grid/branch_flows", IFACE + "BranchFlows")
        for k in range(3):
            bag.write("/grid/bus_voltages", gm.bus_voltages(k * H_S, k, 0, ["a", "b"], v * (1 + k), [k == 1, False]), k)
            bag.write("/grid/branch_flows", gm.branch_flows(k * H_S, k, 0, ["ab"], ["a"], ["b"], np.array([0.5 + 0.1j]) * k,
                                                            np.array([-0.5j]), [True], base_mva=100.0), k)
    rec = load_recording(tmp_path / "same")
    assert rec.buses.ids == ("a", "b") and rec.buses.step.tolist() == [0, 1, 2]
    np.testing.assert_allclose(rec.buses.columns["v_pu"][:, 1], np.abs(v[1]) * np.array([1, 2, 3]), rtol=1e-15)
    assert rec.branches.ends == {"ab": ("a", "b")}
    assert rec.branches.columns["p_from_mw"][:, 0].tolist() == [0.0, 50.0, 100.0]
    assert rec.branches.columns["closed"][:, 0].tolist() == [1.0, 1.0, 1.0]
    with BagWriter(tmp_path / "moved") as bag:
        bag.add_topic("/grid/bus_voltages", IFACE + "BusVoltages")
        bag.write("/grid/bus_voltages", gm.bus_voltages(0.0, 0, 0, ["a", "b"], v, [False, False]), 0)
        bag.write("/grid/bus_voltages", gm.bus_voltages(H_S, 1, 0, ["a", "c"], v, [False, False]), 1)
    moved = load_recording(tmp_path / "moved").buses
    assert moved.ids == ("a", "b", "c")
    np.testing.assert_allclose(moved.columns["v_pu"], [[abs(v[0]), abs(v[1]), np.nan], [abs(v[0]), np.nan, abs(v[1])]])
