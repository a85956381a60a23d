"""The offline simulator's compiled loop between events (wind_emulator.coupling.quiet_steps)
against the same runs stepped one by one through the two halves in Python: equal to the bit in
every recorded array, the events, the status and its message, for each kind of case it must hand
back on (events, device input changes, non-impedance loads, every stop rule)."""
import numpy as np
import pytest

import wind_emulator.simulator as simulator
from conftest import ROOT, one_turbine_scenario, weak_connection
from test_stability_verdict import collapse_case, machine_on_a_line
from wind_emulator.scenario import load_scenario
from wind_emulator.simulator import simulate

SCENARIOS = ROOT / "config" / "scenarios"


def stepwise(scenario):
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(simulator, "run_between_events", lambda *args: 0)
        return simulate(scenario)


def assert_same_run(path):
    """The run of `path` compiled and step by step: equal to the bit; returns the compiled run."""
    sc = load_scenario(path)
    fast, slow = simulate(sc), stepwise(sc)
    assert fast.counters["compiled_steps"] > 0.5 * fast.step[-1]               # the loop did the work ...
    assert slow.counters["compiled_steps"] == 0                                # ... and the other did none
    assert (fast.status, fast.message) == (slow.status, slow.message)
    assert [str(e) for e in fast.events] == [str(e) for e in slow.events]
    for name in ("step", "stage", "v_bus", "s_from", "s_to", "closed", "faulted"):
        assert np.array_equal(getattr(fast, name), getattr(slow, name)), name
    for field in fast.devices:
        assert np.array_equal(fast.devices[field], slow.devices[field], equal_nan=True), field
    for key in ("exchanges", "factorisations", "device_rhs_evaluations"):
        assert fast.counters[key] == slow.counters[key], key
    return fast


@pytest.mark.parametrize("name", ["example4_detailed", "case14_park", "two_area_kundur", "example1_infinite_bus"])
def test_shipped_scenarios_are_the_same_compiled(name):
    """Example 4 (21 turbines, four machines, non-impedance loads, a fault cleared by a trip), the
    IEEE 14-bus park, the two-area grid alone, example 1 (one turbine on an infinite bus)."""
    r = assert_same_run(SCENARIOS / f"{name}.yaml")
    assert r.status == "finished"


def test_example4_has_loads_that_need_the_newton_iteration():
    """The case above that runs the loads' chord Newton inside the loop (not constant impedance)."""
    sc = load_scenario(SCENARIOS / "example4_detailed.yaml")
    start = simulator.start_up(sc)
    assert start.grid.solver.load_bus.size > 0


def test_wind_ramps_and_brake_pulses_are_the_same_compiled(tmp_path):
    """Device inputs that change over steps (a ramp of 0.5 s, a step, a brake pulse) end the
    compiled stretches where they change."""
    path = one_turbine_scenario(tmp_path / "inputs.yaml", ROOT / "config" / "networks" / "infinite_bus_xe02.yaml",
                                ["{kind: set_wind, target: wt01, at_s: 0.5, wind_mps: 11.0, ramp_s: 0.5}",
                                 "{kind: brake_pulse, target: wt01, at_s: 2.0, torque_pu: 0.3, duration_s: 0.2}",
                                 "{kind: set_wind, target: wt01, at_s: 3.0, wind_mps: 14.0}"], 5.0)
    r = assert_same_run(path)
    assert r.status == "finished" and r.devices["wind_mps"][-1, 0] == 14.0


@pytest.mark.parametrize("case, verdict", [
    (lambda d: weak_connection(d, 178), "ran away"),
    (lambda d: one_turbine_scenario(d / "island.yaml", ROOT / "config" / "networks" / "infinite_bus_xe0065.yaml",
                                    ["{kind: trip_branch, target: xe, at_s: 1.0}"], 5.0), "islanded"),
    (lambda d: machine_on_a_line(d, "    - {kind: trip_branch, target: line, at_s: 1.0}\n"), "machine G1 islanded"),
    (lambda d: machine_on_a_line(d, "    - {kind: apply_fault, target: G, at_s: 1.0, duration_s: 0.5}\n"),
     "lost synchronism"),
    (lambda d: collapse_case(d, 5.0), "voltage collapse"),
], ids=["runaway", "islanded turbine", "islanded machine", "lost synchronism", "collapse"])
def test_every_stop_rule_ends_the_run_at_the_same_step_compiled(tmp_path, case, verdict):
    r = assert_same_run(case(tmp_path))
    assert r.status == "unstable" and verdict in r.message, r.message
