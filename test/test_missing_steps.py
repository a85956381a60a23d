"""A step a recording lacks is reported, never silent: `info` and `analyze` name the topic and
the missing steps (bag/coverage.py). Bags written by hand with known gaps."""
import numpy as np
from rosgraph_msgs.msg import Clock

from grid_bus import messages as gm
from grid_bus import qos
from wind_emulator import messages as dm
from wind_emulator.bag.coverage import step_coverage, step_ranges
from wind_emulator.bag.writer import BagWriter
from wind_emulator.cli import main
from wind_emulator.model import wind_generator as wg

IFACE = "wind_emulator_interfaces/msg/"
H_S = 1.0 / 240.0
N = 20                                  # steps 0 ... N
LOST_BUS, LOST_CLOCK = {5, 6, 7}, {12}


def write_gappy_bag(bag_dir):
    """Steps 0..N of /park/states; /grid/bus_voltages without LOST_BUS, /clock without LOST_CLOCK,
    an event step (stage 2) at 3, and a decimated /wt01/state (every 8th step)."""
    with BagWriter(bag_dir, "name: gaps\n", {"step_s": H_S}) as bag:
        bag.add_topic("/park/states", IFACE + "DeviceStates", (qos.OUTPUT,))
        bag.add_topic("/grid/bus_voltages", IFACE + "BusVoltages", (qos.OUTPUT,))
        bag.add_topic("/clock", "rosgraph_msgs/msg/Clock", (qos.CLOCK,))
        bag.add_topic("/wt01/state", IFACE + "DeviceState", (qos.OUTPUT,))
        out = np.ones((len(wg.OUTPUT_FIELDS), 1))
        v = np.ones(2, dtype=complex)
        for k in range(N + 1):
            t, ns = k * H_S, round(k * H_S * 1e9)
            for stage in ((0, 2) if k == 3 else (0,)):
                bag.write("/park/states", dm.device_states("park", ["wt01"], t, k, stage, out), ns)
                if k not in LOST_BUS:
                    bag.write("/grid/bus_voltages", gm.bus_voltages(t, k, stage, ["1", "2"], v, [False, False]), ns)
            if k not in LOST_CLOCK:
                bag.write("/clock", Clock(clock=gm.stamp(t)), ns)
            if k % 8 == 0:
                bag.write("/wt01/state", dm.device_state(t, k, 0, "wt01", "1", 1, "two_inertia", out, 0), ns)
    return bag_dir


def test_coverage_finds_every_missing_step_and_nothing_else(tmp_path):
    cov = step_coverage(write_gappy_bag(tmp_path / "bag"))
    assert sorted(cov) == ["/clock", "/grid/bus_voltages", "/park/states"]    # the decimated copy left out
    assert {t: c.missing.tolist() for t, c in cov.items()} == {
        "/clock": sorted(LOST_CLOCK), "/grid/bus_voltages": sorted(LOST_BUS), "/park/states": []}
    assert cov["/grid/bus_voltages"].describe() == "18 of 21 steps; missing 3: 5-7"
    assert cov["/park/states"].describe() == "21 of 21 steps"


def test_info_and_analyze_report_the_missing_steps(tmp_path, capsys):
    bag = write_gappy_bag(tmp_path / "bag")
    assert main(["info", str(bag)]) == 0
    text = capsys.readouterr().out
    assert "/grid/bus_voltages: 18 of 21 steps; missing 3: 5-7" in text
    assert "/clock: 20 of 21 steps; missing 1: 12" in text
    assert "Warning: steps are missing on /clock, /grid/bus_voltages" in text
    assert main(["analyze", str(bag)]) == 0
    text = capsys.readouterr().out
    assert "Warning: /grid/bus_voltages holds 18 of 21 steps; missing 3: 5-7" in text
    assert "Warning: /park/states" not in text


def test_step_ranges():
    assert step_ranges(np.array([1, 2, 3, 7, 9, 10])) == "1-3, 7, 9-10"
    assert step_ranges(np.arange(0, 40, 2), most=2) == "0, 2, ... (18 more ranges)"
