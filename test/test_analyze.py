"""`wind-emulator analyze` on a bag the test writes itself (with the project's BagWriter).

The bag holds two devices of the host park, bus voltages, branch flows and two events (a fault at
bus 17 applied at step 24 and cleared at step 48, each step with a stage-0 and a stage-2
record). Every test runs on both device layouts: /park/states (DeviceStates, the devices' data
in the DeviceGroup on /device_hosts), as bags are written now, and /park/wt01/state,
/park/wt02/state (DeviceState, with DeviceInfo), as they were before. After clearing, wt01's generator speed is 1.01 pu plus two damped sinusoids whose
frequencies and damping ratios are the ones synthesised here (MODES), so the fit's expected
values come from the test's own closed form, not from a previous run.
"""
import csv
import re
import sys
from pathlib import Path

import numpy as np
import pytest
from builtin_interfaces.msg import Time
from std_msgs.msg import Header
from wind_emulator_interfaces.msg import (
    BranchFlows, BusVoltages, DeviceGroup, DeviceInfo, DeviceState, DeviceStates, GridEvent,
)

from conftest import run_bounded
from wind_emulator.analysis.signals import (
    SignalError, device_signal_names, load_recording, select_signal, uniform_window,
)
from wind_emulator.bag.writer import BagWriter
from wind_emulator.cli import main
from wind_emulator.commands.analyze import fit_modes

IFACE = "wind_emulator_interfaces/msg/"
H_S = 1.0 / 240.0           # step [s]
N_STEPS = 721               # k = 0 ... 720, t = 0 ... 3 s
FAULT_STEP, CLEAR_STEP = 24, 48
T_CLEAR_S = CLEAR_STEP * H_S
#: (damped frequency [Hz], damping ratio, amplitude [pu], phase [rad]) put into wt01's speed
MODES = ((4.8, 0.15, 0.010, 0.3), (1.9, 0.45, 0.004, -1.0))
SPEED0_PU = 1.01
P0_MW = {"wt01": 1.5, "wt02": 3.0}
P_FAULT_MW = 0.2
BUS_IDS = ("1", "16", "17")
FIELDS = ("p_mw", "q_mvar", "p_pu", "q_pu", "v_pu", "generator_speed_pu", "blade_tip_speed_pu",
          "slip", "electrical_torque_pu", "aero_torque_pu", "shaft_twist_rad", "e_d_pu",
          "e_q_pu", "wind_mps", "p_aero_mw")
#: layout -> the topic of wt01's records
DEVICE_TOPIC = {"states": "/park/states", "state": "/park/wt01/state"}


def damped_sinusoid(t, frequency_hz, zeta, amplitude, phase_rad):
    """A e^(-zeta omega_n t) cos(omega_d t + phi), omega_d = 2 pi frequency_hz."""
    omega_d = 2 * np.pi * frequency_hz
    sigma = zeta * omega_d / np.sqrt(1 - zeta ** 2)
    return amplitude * np.exp(-sigma * t) * np.cos(omega_d * t + phase_rad)


def header(k: int, frame_id: str = "") -> Header:
    ns = round(k * H_S * 1e9)
    return Header(stamp=Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000), frame_id=frame_id)


def faulted(k: int, stage: int) -> bool:
    """Fault on from the stage-2 record of FAULT_STEP to the stage-0 record of CLEAR_STEP."""
    return FAULT_STEP < k < CLEAR_STEP or (k == FAULT_STEP and stage == 2) or \
        (k == CLEAR_STEP and stage == 0)


def device_values(name: str, k: int, stage: int) -> dict:
    t = k * H_S
    on = faulted(k, stage)
    if k >= CLEAR_STEP:
        speed = SPEED0_PU + sum(damped_sinusoid(t - T_CLEAR_S, *m) for m in MODES)
    elif k > FAULT_STEP or (k == FAULT_STEP and stage == 2):
        speed = SPEED0_PU + 0.02 * (t - FAULT_STEP * H_S)
    else:
        speed = SPEED0_PU
    if name == "wt02":
        speed = 2 * SPEED0_PU - speed  # a mirror image, to tell the devices apart
    values = dict.fromkeys(FIELDS, 0.0)
    values.update(p_mw=P_FAULT_MW if on else P0_MW[name], q_mvar=-0.5, v_pu=0.1 if on else 0.98,
                  generator_speed_pu=speed, blade_tip_speed_pu=SPEED0_PU, slip=1 - speed,
                  wind_mps=12.0)
    return values


def write_device_records(bag, layout: str, k: int, stage: int, ns: int):
    """The devices' records of one exchange: one DeviceStates of the host park, or one
    DeviceState per device."""
    if layout == "states":
        values = [device_values(name, k, stage) for name in P0_MW]
        bag.write("/park/states", DeviceStates(header=header(k, "park"), step=k,
                                               stage=stage, devices=list(P0_MW),
                                               **{f: [v[f] for v in values] for f in FIELDS}), ns)
        return
    for name in P0_MW:
        msg = DeviceState(header=header(k, name), step=k, stage=stage, device=name, bus="17",
                          n_turbines=1, model="two_inertia", **device_values(name, k, stage))
        bag.write(f"/park/{name}/state", msg, ns)


def write_test_bag(bag_dir, layout: str):
    """The test bag with the devices' records in ``layout``: "states" (DeviceStates) or "state"
    (DeviceState per device)."""
    events = {FAULT_STEP: ("apply_fault", "17", "r = 0 pu, x = 0.01 pu", "scenario"),
              CLEAR_STEP: ("clear_fault", "17", "fault at bus 17 cleared", "test operator")}
    with BagWriter(bag_dir, "name: analyze_test\n") as bag:
        if layout == "states":
            bag.add_topic("/device_hosts", IFACE + "DeviceGroup")
            bag.add_topic("/park/states", IFACE + "DeviceStates")
            bag.write("/device_hosts", DeviceGroup(host="park", devices=list(P0_MW), buses=["17"] * 2,
                                                   models=["two_inertia"] * 2, n_turbines=[1, 1],
                                                   rated_mva=[1.68, 1.68]), 0)
        else:
            for name in P0_MW:
                bag.add_topic(f"/park/{name}/state", IFACE + "DeviceState")
                bag.add_topic(f"/park/{name}/info", IFACE + "DeviceInfo")
                bag.write(f"/park/{name}/info", DeviceInfo(device=name, bus="17", model="two_inertia",
                                                           n_turbines=1, rated_mva=1.68), 0)
        bag.add_topic("/grid/bus_voltages", IFACE + "BusVoltages")
        bag.add_topic("/grid/branch_flows", IFACE + "BranchFlows")
        bag.add_topic("/grid/events", IFACE + "GridEvent")
        for k in range(N_STEPS):
            ns = round(k * H_S * 1e9)
            for stage in ((0, 2) if k in events else (0,)):
                if stage == 2:
                    kind, target, description, requester = events[k]
                    bag.write("/grid/events", GridEvent(header=header(k), step=k, kind=kind,
                                                        target=target, description=description,
                                                        requester=requester), ns)
                on = faulted(k, stage)
                v17 = 0.0 if on else 0.98
                bag.write("/grid/bus_voltages", BusVoltages(
                    header=header(k), step=k, stage=stage, bus_ids=list(BUS_IDS),
                    v_pu=[1.0, abs(0.99 + 0.01j), v17], angle_rad=[0.0, np.angle(0.99 + 0.01j), 0.0],
                    v_re_pu=[1.0, 0.99, v17], v_im_pu=[0.0, 0.01, 0.0],
                    faulted=[False, False, on]), ns)
                p = 0.0 if on else sum(P0_MW.values())
                bag.write("/grid/branch_flows", BranchFlows(
                    header=header(k), step=k, stage=stage, branch_ids=["L17_16"], from_bus=["17"],
                    to_bus=["16"], p_from_mw=[p], q_from_mvar=[-1.0], p_to_mw=[-0.99 * p],
                    q_to_mvar=[1.0], closed=[True]), ns)
                write_device_records(bag, layout, k, stage, ns)
    return bag_dir


@pytest.fixture(scope="module", params=sorted(DEVICE_TOPIC))
def layout(request):
    return request.param


@pytest.fixture(scope="module")
def bag_dir(tmp_path_factory, layout):
    return write_test_bag(tmp_path_factory.mktemp(f"analyze_{layout}") / "run", layout)


def analyze(capsys, *argv):
    rc = main(["analyze", *map(str, argv)])
    out, err = capsys.readouterr()
    return rc, out, err


def mode_rows(out: str):
    """(frequency, damping, amplitude) of the rows of the printed mode table."""
    rows = re.findall(r"^\s*\d+\s+([-\d.]+)\s+([-\d.na]+)\s+([-\d.e+]+)\s", out, re.M)
    return [tuple(float(x) for x in row) for row in rows]


def test_load_recording(bag_dir):
    rec = load_recording(bag_dir)
    assert list(rec.devices) == ["wt01", "wt02"]
    dev = rec.devices["wt01"]
    assert dev.n == N_STEPS + 2  # one stage-2 record at each event step
    assert (dev.bus, dev.model, dev.n_turbines, dev.rated_mva) == ("17", "two_inertia", 1, 1.68)
    assert [e.kind for e in rec.events] == ["apply_fault", "clear_fault"]
    assert len(device_signal_names(rec)) == 2 * len(FIELDS)
    v17 = select_signal(rec, "bus.17.v_pu")
    assert v17.unit == "pu" and v17.values.min() == 0.0
    # the fault step has two records at the same time, stage 0 (before) then stage 2 (after)
    at_fault = np.flatnonzero(v17.step == FAULT_STEP)
    assert v17.stage[at_fault].tolist() == [0, 2]
    assert v17.values[at_fault].tolist() == [0.98, 0.0]
    assert select_signal(rec, "branch.L17_16.p_from_mw").unit == "MW"


def test_modes_recover_synthesised_modes(bag_dir, capsys):
    rc, out, err = analyze(capsys, bag_dir, "--modes", "wt01.generator_speed_pu",
                           "--window", T_CLEAR_S, 3.0)
    assert rc == 0, err
    rows = mode_rows(out)
    oscillating = [r for r in rows if r[0] > 0.0][:2]
    assert len(oscillating) == len(MODES) == 2, out          # an empty table must not pass
    # noiseless samples: the printed 4 decimals are the limit
    for (f, zeta, amplitude), (f_true, zeta_true, a_true, _) in zip(oscillating, MODES):
        assert f == pytest.approx(f_true, abs=2e-4)
        assert zeta == pytest.approx(zeta_true, abs=2e-4)
        assert amplitude == pytest.approx(a_true, rel=1e-4)
    explained = float(re.search(r"explained fraction ([\d.]+)", out).group(1))
    assert explained > 0.999999
    # the same fit through the API, to round-off
    _, t, result = fit_modes(load_recording(bag_dir), "wt01.generator_speed_pu", T_CLEAR_S, 3.0)
    assert t.size == N_STEPS - CLEAR_STEP  # stage-0 samples only
    assert len(result.modes) >= len(MODES), result.modes
    for mode, (f_true, zeta_true, a_true, phi) in zip(result.modes[:2], MODES):
        assert mode.frequency_hz == pytest.approx(f_true, rel=1e-6)
        assert mode.damping_ratio == pytest.approx(zeta_true, abs=1e-6)


def test_summary_lists_devices_events_and_values(bag_dir, layout, capsys):
    rc, out, err = analyze(capsys, bag_dir)
    assert rc == 0, err
    for text in ("wt01", "wt02", "two_inertia", DEVICE_TOPIC[layout], "apply_fault",
                 "clear_fault", "r = 0 pu, x = 0.01 pu", "test operator", "Scenario: analyze_test"):
        assert text in out
    assert re.search(rf"^\s*0\.1\s+{FAULT_STEP}\s+apply_fault\s+17\s", out, re.M)
    # wt01 P: 1.5 MW before the fault, 0.2 MW during it (stage-2 record included), 1.5 after
    assert re.search(r"wt01\s+P \[MW\]\s+1\.5\s+0\.2\s+1\.5\s*$", out, re.M), out
    assert re.search(r"wt02\s+V \[pu\]\s+0\.98\s+0\.1\s+0\.98\s*$", out, re.M), out
    assert f"{N_STEPS} steps" in out


def test_plot_writes_png(bag_dir, tmp_path, capsys):
    path = tmp_path / "fig" / "run.png"
    rc, _, err = analyze(capsys, bag_dir, "--plot", path)
    assert rc == 0, err
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000


def test_csv_selected_signals(bag_dir, tmp_path, capsys):
    path = tmp_path / "out.csv"
    names = ["wt01.p_mw", "bus.17.v_pu", "branch.L17_16.p_from_mw"]
    rc, _, err = analyze(capsys, bag_dir, "--csv", path, "--signals", *names)
    assert rc == 0, err
    rows = list(csv.reader(path.open()))
    assert rows[0] == ["t_s", *names]
    assert len(rows) == 1 + N_STEPS  # stage-0 records: one row per step
    fault_row = rows[1 + FAULT_STEP]  # stage 0 at the fault step: still before it
    assert float(fault_row[0]) == pytest.approx(FAULT_STEP * H_S, abs=1e-9)
    assert [float(x) for x in fault_row[1:3]] == [1.5, 0.98]
    assert float(rows[1 + FAULT_STEP + 1][2]) == 0.0


def test_csv_default_is_all_device_signals(bag_dir, tmp_path, capsys):
    path = tmp_path / "all.csv"
    rc, _, err = analyze(capsys, bag_dir, "--csv", path)
    assert rc == 0, err
    header = next(csv.reader(path.open()))
    assert header == ["t_s"] + [f"{d}.{f}" for d in ("wt01", "wt02") for f in FIELDS]


def test_unknown_signal_names_close_matches(bag_dir, capsys, tmp_path):
    rc, _, err = analyze(capsys, bag_dir, "--modes", "wt01.generator_speed", "--window", 0.5, 1)
    assert rc != 0
    assert "unknown signal 'wt01.generator_speed'" in err
    assert "wt01.generator_speed_pu" in err
    rc, _, err = analyze(capsys, bag_dir, "--csv", tmp_path / "x.csv", "--signals", "bus.17.v")
    assert rc != 0 and "bus.17.v_pu" in err
    assert not (tmp_path / "x.csv").exists()


@pytest.mark.parametrize("window, message", [
    ((1.0, 1.0), r"window \[1, 1\] s of wt01.p_mw is empty"),
    ((2.0, 3.5), r"window \[2, 3.5\] s is not inside the record of wt01.p_mw, \[0, 3\] s"),
    ((-0.1, 1.0), r"is not inside the record"),
    ((1.0, 1.01), r"holds 3 stage-0 samples; at least 8 are needed"),
])
def test_window_errors(bag_dir, window, message):
    signal = select_signal(load_recording(bag_dir), "wt01.p_mw")
    with pytest.raises(SignalError, match=message):
        uniform_window(signal, *window)


def test_window_error_through_cli(bag_dir, capsys):
    rc, _, err = analyze(capsys, bag_dir, "--modes", "wt01.p_mw", "--window", 2, 4)
    assert rc == 1 and "is not inside the record" in err
    rc, _, err = analyze(capsys, bag_dir, "--modes", "wt01.p_mw")
    assert rc == 2 and "needs --window" in err


def test_missing_bag(tmp_path, capsys):
    rc, _, err = analyze(capsys, tmp_path / "nothing")
    assert rc == 1 and "no such bag directory" in err


def test_console_script(bag_dir):
    """The installed entry point dispatches to the same command."""
    script = Path(sys.executable).parent / "wind-emulator"
    done = run_bounded([str(script), "analyze", str(bag_dir), "--modes", "wt01.slipp",
                        "--window", "0.5", "1"], timeout_s=120)
    assert done.returncode == 1
    assert "close matches: wt01.slip" in done.stderr


def test_a_states_sample_of_another_layout_is_left_out_with_a_warning():
    """A stranger's DeviceStates on /park/states with other device names (it made load_recording,
    and so analyze, refuse the whole bag): the run's own messages are read, the forged one left out
    with a warning naming the topic."""
    from rclpy.serialization import deserialize_message, serialize_message
    from wind_emulator.analysis.signals import DEVICE_STATES, _host_records, _Stacked
    from wind_emulator.bag.schemas import message_definition
    from wind_emulator.messages import device_states
    own = [serialize_message(device_states("park", ["wt01", "wt02"], t_s=k / 240.0, step=k)) for k in range(5)]
    forged = serialize_message(device_states("park", ["x"], t_s=0.01, step=2))
    raw = [own[0], own[1], forged, *own[2:]]
    stacked = _Stacked("/park/states", DEVICE_STATES, raw[0], lambda b: deserialize_message(b, DeviceStates),
                       message_definition(DEVICE_STATES))
    for b in raw[1:]:
        stacked.append(b)
    with pytest.warns(UserWarning, match=r"/park/states: 1 DeviceStates message\(s\) of another layout"):
        records = _host_records(stacked, {})
    assert [r.name for r in records] == ["wt01", "wt02"]
    assert list(records[0].step) == [0, 1, 2, 3, 4]
