"""Ride-through verdicts (wind_emulator.analysis.ride_through, docs/protection.md): the shipped
envelopes at times worked out from their points, constructed voltage traces inside, touching and
outside them, a trip permitted and one in violation, and `analyze --ride-through` on bags of
runs whose relay is too fast for the code, or that ride through.
"""
import numpy as np
import pytest

from conftest import ROOT
from test_protection import terminal_fault
from grid_bus.schema import ConfigError
from wind_emulator.analysis.ride_through import GridCode, curve_at, judge, load_grid_code
from wind_emulator.cli import main
from wind_emulator.scenario import load_scenario
from wind_emulator.simulator import simulate
from wind_emulator.run_bag import write_run_bag


def test_the_shipped_envelopes_at_times_worked_out_from_their_points():
    ferc = load_grid_code("ferc_661a")
    t = [0.0, 0.1, 0.15, 0.15 + 1e-9, 0.4, 0.625, 1.8125, 3.0, 5.0]
    # 0 V for 9 cycles (at 0.15 s itself too); 0.15 pu after, to 0.625 s; then the line to 0.9 pu at 3 s: half
    # way (1.8125 s) is 0.525 pu
    assert np.allclose(curve_at(ferc.low_time_s, ferc.low_v_pu, t), [0, 0, 0, 0.15, 0.15, 0.15, 0.525, 0.9, 0.9])
    eon = load_grid_code(ROOT / "config/grid_codes/eon_2006.yaml")
    assert np.allclose(curve_at(eon.low_time_s, eon.low_v_pu, [0.1, 0.16, 0.7, 1.1, 1.5]), [0, 0.7, 0.7, 0.8, 0.9])
    prc = load_grid_code("nerc_prc_024_2")
    assert np.allclose(curve_at(prc.high_time_s, prc.high_v_pu, [0.1, 0.21, 0.7, 2.0]), [1.2, 1.175, 1.15, 1.1])
    assert (ferc.end_s, eon.end_s, prc.end_s) == (3.0, 1.5, 3.0)


def trace(points, t_end=4.0, h=1.0 / 240.0, t0=1.0):
    """A voltage record: 1 pu, then from t0 the piecewise-linear (t since t0, V) points."""
    t = np.arange(0.0, t_end + h / 2, h)
    p = np.array(points, dtype=float)
    v = np.where(t < t0, 1.0, np.interp(t - t0, p[:, 0], p[:, 1]))
    return t, v


FERC = GridCode(name="ferc", source="test", low_time_s=(0.0, 0.15, 0.15, 0.625, 3.0),
                low_v_pu=(0.0, 0.0, 0.15, 0.15, 0.9))


H = 1.0 / 240.0


@pytest.mark.parametrize("points, left_step", [
    ([(0, 0.2), (0.15, 0.2), (0.2, 0.95), (10, 0.95)], None),                # well inside
    ([(0, 0.0), (0.15, 0.15), (0.625, 0.15), (3.0, 0.9), (10, 0.95)], None),  # on the curve's line parts: touching
    ([(0, 0.0), (0.15, 0.0), (0.15 + H, 0.95), (10, 0.95)], None),            # 0 V for exactly 9 cycles (36 steps)
    ([(0, 0.0), (0.16, 0.0), (0.2, 0.95), (10, 0.95)], 37),                   # 0 V past them: out at the 37th step
    # 0.5 pu throughout: the line 0.15 + 0.75 (t - 0.625) / 2.375 reaches it at 1.7333 s = 416 steps, exceeds it after
    ([(0, 0.5), (10, 0.5)], 417),
])
def test_constructed_traces_inside_touching_and_outside(points, left_step):
    t, v = trace(points)
    r = judge(FERC, t, v, 1.0, None)
    if left_step is None:
        assert r.left_s is None and r.verdict == "rode through"
    else:
        assert r.left_s == pytest.approx(1.0 + left_step * H, abs=1e-9)
        assert r.verdict.startswith("stayed connected")


def test_a_trip_after_the_voltage_left_is_permitted_one_inside_is_a_violation():
    t, v = trace([(0, 0.0), (0.3, 0.0), (0.35, 0.95), (10, 0.95)])          # out after 1.15 s
    assert judge(FERC, t, v, 1.0, 1.2).verdict == "tripped, permitted (the voltage had left the envelope)"
    assert judge(FERC, t, v, 1.0, 1.1).verdict.startswith("VIOLATION")       # tripped at 1.1 s, still inside
    assert "after the envelope's end" in judge(FERC, t, v, 1.0, 4.5).verdict


def test_the_high_side_of_an_envelope():
    prc = load_grid_code("nerc_prc_024_2")
    t, v = trace([(0, 1.0), (0.1, 1.0), (0.1, 1.19), (0.3, 1.19), (0.3, 1.0), (10, 1.0)])
    # 1.19 pu from 0.1 s to 0.3 s: inside the 1.2 pu to 0.2 s, above the 1.175 pu after it
    assert judge(prc, t, v, 1.0, None).left_s == pytest.approx(1.2 + H, abs=1e-9)


def test_a_grid_code_name_that_is_not_shipped_names_those_that_are(tmp_path):
    with pytest.raises(ConfigError, match=r"'ieee1547': not a grid code file, nor a shipped grid code "
                                          r"\(eon_2006, ferc_661a, nerc_prc_024_2\)"):
        load_grid_code("ieee1547")
    bad = tmp_path / "bad.yaml"
    bad.write_text("grid_code:\n  name: b\n  source: s\n  low_time_s: [0.5, 1.0]\n  low_v_pu: [0.0, 0.9]\n")
    with pytest.raises(ConfigError, match="low_time_s must start at 0"):
        load_grid_code(bad)


def bag_of(tmp_path, fault_steps, relays, breaker_s=0.05):
    tmp_path.mkdir()
    path = terminal_fault(tmp_path, fault_steps, relays, duration_s=3.0, breaker_s=breaker_s)
    sc = load_scenario(path)
    r = simulate(sc)
    write_run_bag(r, tmp_path / "bag", sc)
    return tmp_path / "bag"


def test_analyze_names_a_relay_too_fast_for_the_code_and_a_turbine_that_rode_through(tmp_path, capsys):
    # under-voltage 0.3 pu for 0.1 s, breaker 0.02 s: it opens at 1.125 s, where FERC 661-A asks for 0 V to 1.15 s
    fast = bag_of(tmp_path / "fast", 60, ["{name: uv2, quantity: voltage_pu, trips: below, level: 0.3, delay_s: 0.1}"],
                  breaker_s=0.02)
    assert main(["analyze", str(fast), "--ride-through", "ferc_661a"]) == 0
    out = capsys.readouterr().out
    assert "Ride-through against ferc_661a" in out and "t0 = 1.0000 s" in out
    row = next(line for line in out.splitlines() if line.startswith("wt01"))
    assert "1.1542" in row and "1.1208" in row and "VIOLATION" in row      # out one step after the 9 cycles and "1 devices: 1 tripped, 1 in violation" in out
    # a 0.1 s fault without a relay fast enough (0.3 pu for 0.2 s): it rides through
    slow = bag_of(tmp_path / "slow", 24, ["{name: uv2, quantity: voltage_pu, trips: below, level: 0.3, delay_s: 0.2}"])
    assert main(["analyze", str(slow), "--ride-through", "eon_2006"]) == 0
    row = next(line for line in capsys.readouterr().out.splitlines() if line.startswith("wt01"))
    assert row.endswith("rode through")
