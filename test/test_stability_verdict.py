"""The run's stability verdict (grid_bus.stability, docs/model.md 14) on constructed cases: a
runaway at low voltage on a weak connection (both sides of a boundary found by hand), islanded
turbines, an islanded machine group, a machine against an infinite bus, a voltage collapse, and
what a finished run's message rests on. Offline runs of a few seconds each.
"""
import contextlib
import pathlib

import numpy as np
import pytest

import grid_bus.lockstep as lockstep
import wind_emulator.simulator as simulator
from conftest import one_turbine_scenario, weak_connection
from wind_emulator.scenario import load_scenario
from wind_emulator.simulator import simulate

ROOT = pathlib.Path(__file__).resolve().parents[1]
H = 1.0 / 240.0
MACHINE = ("mva: 900.0, xl_pu: 0.2, ra_pu: 0.0025, xd_pu: 1.8, xd_tr_pu: 0.30, xd_st_pu: 0.25, td0_tr_s: 8.0, "
           "td0_st_s: 0.03, xq_pu: 1.7, xq_tr_pu: 0.55, xq_st_pu: 0.25, tq0_tr_s: 0.4, tq0_st_s: 0.05, h_s: 6.5")


@contextlib.contextmanager
def monitor_off():
    """simulate() without the verdict: what the equations do on their own."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(lockstep.StabilityMonitor, "check", lambda self, *args: None)
        mp.setattr(simulator, "run_between_events", lambda *args: False)    # its loop judges inside
        yield


def write(path, text):
    path.write_text(text)
    return path


# ------------------------------------------------------------------ a runaway at low voltage
# The boundary, found by hand with the verdict off (bisection on the fault duration, 15 s runs):
# a fault of 175 steps (0.7292 s) is survived (the slip sits near -0.107 for 4 s at 0.58 pu, then
# comes back to -0.0116 by t = 9 s), one of 176 steps is not (the slip sits near -0.118, then runs
# away: -0.30 at 15 s). Two steps on either side:
@pytest.mark.parametrize("steps, status", [(173, "finished"), (178, "unstable")])
def test_a_weak_connection_is_judged_on_both_sides_of_its_boundary(tmp_path, steps, status):
    path = weak_connection(tmp_path, steps)
    with monitor_off():
        free = simulate(load_scenario(path))
    s = free.devices["slip"][:, 0]
    v = free.devices["v_pu"][:, 0]
    if status == "finished":                            # the truth: back to its initial slip ...
        assert abs(s[-1] - s[0]) < 1e-4 and s.min() < -0.10 and v[free.t_s > 2.0].min() < 0.6
    else:                                               # ... or gone, at a terminal voltage below 0.6 pu
        assert s[-1] < -0.25 and v[-1] < 0.6
    r = simulate(load_scenario(path))
    print(f"{steps} steps: {r.status}: {r.message}")
    assert r.status == status, r.message
    if status == "unstable":
        assert r.message.startswith("unstable: wt01 ran away at t = ")
        assert "beyond its pull-out slip -0.0329 on its Thevenin source" in r.message   # docs/model.md 14.2
        j = len(r.t_s) - 1
        assert r.t_s[j] < 15.0 and r.devices["slip"][j, 0] < -0.10
    else:
        assert r.message == ("finished 3600 steps (15 s) (stable: every device within its pull-out slip, lowest bus "
                             "voltage after clearing 0.54 pu at bus gen)")


def test_a_runaway_is_judged_below_half_a_per_unit_of_terminal_voltage(tmp_path):
    """The case of the verdict issue: behind X_e = 0.25 pu with the fault held 0.5 s the generator
    runs away while its terminal voltage collapses (monitor off: slip -0.66 and 0.42 pu at 10 s);
    the rule judges it at any terminal voltage."""
    path = weak_connection(tmp_path, 120, duration_s=10.0, xe=0.25)
    with monitor_off():
        free = simulate(load_scenario(path))
    t, v = free.t_s, free.devices["v_pu"][:, 0]
    assert v[t > 5.0].max() < 0.5 and free.devices["slip"][-1, 0] < -0.5   # what the old rule (V > 0.5 pu) never judged
    r = simulate(load_scenario(path))
    assert r.status == "unstable" and r.message.startswith("unstable: wt01 ran away"), r.message
    assert r.devices["v_pu"][-1, 0] < 0.5


# ------------------------------------------------------------------ islanded turbines
def test_an_islanded_turbine_overspeeds_and_ends_the_run(tmp_path):
    """One turbine at 15 m/s behind X_e = 0.065 pu; its line opens at t = 1 s. Alone, its current is
    zero (its bus holds only its own Norton source) and it accelerates under the wind torque
    T_w = P_aero / w: w dw/dt = P_aero / 2H, so w^2 - w0^2 = P_aero t / H. P_aero = 1.5 MW / 1.68 MVA
    = 0.8929 pu, H = H1 + H2 = 3.368 s, w0 = 1.0098 (the slip at 15 m/s behind 0.065 pu): 1.1 pu at
    t = 3.368 (1.21 - 1.0197) / 0.8929 = 0.718 s after the trip: the speed of the drive train's
    centre of inertia, which the verdict judges (the shaft oscillation moves the generator side
    alone by some tens of ms)."""
    path = one_turbine_scenario(tmp_path / "island.yaml", ROOT / "config" / "networks" / "infinite_bus_xe0065.yaml",
                                ["{kind: trip_branch, target: xe, at_s: 1.0}"], 5.0)
    r = simulate(load_scenario(path))
    print(r.message)
    assert r.status == "unstable"
    assert r.message.startswith("unstable: wt01 islanded (no path to a voltage source since t = 1.0000 s) and "
                                "overspeeding: rotor speed 1.1"), r.message
    assert r.t_s[-1] == pytest.approx(1.718, abs=0.005)                  # measured 1.7167 s
    h1, h2 = 1.83563026, 1.53216769                                      # docs/model.md 9.3 (50 % break)
    w = (h1 * r.devices["blade_tip_speed_pu"][:, 0] + h2 * r.devices["generator_speed_pu"][:, 0]) / (h1 + h2)
    assert w[-1] > 1.1 > w[-2]


def test_tripping_one_feeder_of_park7_islands_its_turbine(tmp_path):
    """park7_fig7 without its fault, feeder F1703 opened at t = 2 s: wt03 alone runs away (it reached
    1.72 pu unnoticed before this rule); the other six stay."""
    src = ROOT / "config" / "scenarios" / "park7_fig7.yaml"
    text = src.read_text().replace("../", f"{ROOT / 'config'}/")
    text = text[:text.index("  events:")] + "  events:\n    - {kind: trip_branch, target: F1703, at_s: 2.0}\n"
    r = simulate(load_scenario(write(tmp_path / "park7_trip.yaml", text)))
    print(r.message)
    assert r.status == "unstable" and r.message.startswith("unstable: wt03 islanded (no path to a voltage source "
                                                           "since t = 2.0000 s) and overspeeding"), r.message
    assert 2.5 < r.t_s[-1] < 3.0                       # 14 m/s: P_aero 0.856 pu, about 0.75 s to 1.1 pu


# ------------------------------------------------------------------ synchronous machines
def machine_on_a_line(tmp_path, events, exciter=False):
    """A 900 MVA machine (Kundur's data, no exciter or governor: constant field voltage and
    mechanical power) at bus G generating 5 pu (100 MVA), a 2 pu resistive load at G, a line j0.1 to
    an infinite bus."""
    net = write(tmp_path / "omib.yaml", f"""network:
  name: omib
  buses:
    - {{id: "inf", name: infinite bus, base_kv: 230.0, type: infinite, v_pu: 1.0}}
    - {{id: "G", name: machine terminals, base_kv: 20.0, type: pv, v_pu: 1.0, p_gen_pu: 5.0}}
  branches:
    - {{id: "line", from_bus: "inf", to_bus: "G", r_pu: 0.0, x_pu: 0.1}}
  shunts:
    - {{id: load, bus: "G", g_pu: 2.0}}
  machines:
    - {{name: G1, bus: "G", {MACHINE}}}
""")
    return write(tmp_path / "omib_sc.yaml", f"""scenario:
  name: omib
  network: {net}
  duration_s: 8.0
  events:
{events}""")


def test_an_islanded_machine_group_overspeeds_and_ends_the_run(tmp_path):
    """The line opens at t = 1 s: G1 is left with 2 of its 5 pu: dw/dt = (3/9) / (2 x 6.5) = 0.0256
    pu/s (machine base, constant P_m; the load is constant impedance at ~1 pu), so its speed passes
    1.1 pu about 3.9 s later."""
    r = simulate(load_scenario(machine_on_a_line(tmp_path, "    - {kind: trip_branch, target: line, at_s: 1.0}\n")))
    print(r.message)
    assert r.status == "unstable" and r.message.startswith(
        "unstable: machine G1 islanded (cut off from the infinite bus or the largest machine group since t = 1.0000 s) "
        "and overspeeding"), r.message
    assert r.t_s[-1] == pytest.approx(1.0 + 0.1 / (3.0 / 9.0 / 13.0), abs=0.4)


def test_a_machine_against_an_infinite_bus_loses_synchronism_beyond_180_degrees(tmp_path):
    """A bolted fault at G held 0.5 s: the machine (3 pu of its 5 pu left to accelerate it... all 5
    pu with its terminals at 0) swings past 180 deg from the infinite bus; one machine has no centre
    of inertia to judge against, so this went unnoticed before the rule took its island's infinite
    bus as the reference."""
    events = "    - {kind: apply_fault, target: G, at_s: 1.0, duration_s: 0.5}\n"
    with monitor_off():
        free = simulate(load_scenario(machine_on_a_line(tmp_path, events)))
    assert free.status == "finished"
    r = simulate(load_scenario(machine_on_a_line(tmp_path, events)))
    print(r.message)
    assert r.status == "unstable"
    assert r.message.startswith("unstable: G1 lost synchronism at t = ") and \
        r.message.endswith("(rotor angle more than 180 deg from its island's infinite bus)"), r.message


# ------------------------------------------------------------------ voltage collapse
def collapse_case(tmp_path, duration_s):
    """Bus L fed from an infinite bus by two lines j0.5 (system base) with a resistive load
    R = 0.25 pu: |V_L| = 0.25 / |0.25 + j0.25| = 0.707 pu with both, 0.25 / |0.25 + j0.5| = 0.447 pu
    with one; a 5-cycle fault at L from t = 1 s cleared by opening line b (so below 0.5 pu from
    t = 1 + 1/12 s, step 260, on)."""
    net = write(tmp_path / "radial.yaml", """network:
  name: radial
  buses:
    - {id: "inf", name: infinite bus, base_kv: 69.0, type: infinite, v_pu: 1.0}
    - {id: "L", name: load bus, base_kv: 69.0}
  branches:
    - {id: "a", from_bus: "inf", to_bus: "L", r_pu: 0.0, x_pu: 0.5}
    - {id: "b", from_bus: "inf", to_bus: "L", r_pu: 0.0, x_pu: 0.5}
  shunts:
    - {id: load, bus: "L", g_pu: 4.0}
""")
    return write(tmp_path / f"collapse_{duration_s:g}.yaml", f"""scenario:
  name: collapse
  network: {net}
  duration_s: {duration_s}
  events:
    - {{kind: apply_fault, target: L, at_s: 1.0, duration_cycles: 5}}
    - {{kind: trip_branch, target: b, at_cycles: 65}}
""")


def test_a_bus_held_below_half_a_per_unit_after_clearing_is_a_voltage_collapse_named_by_its_bus(tmp_path):
    r = simulate(load_scenario(collapse_case(tmp_path, 5.0)))
    print(r.message)
    assert r.status == "unstable"
    assert r.message == ("unstable: voltage collapse at bus L at t = 3.0833 s (|V| 0.447 pu, below 0.5 pu for 2 s "
                         "with no fault in force)")          # step 260 + 480 = 740
    assert abs(r.v_bus[-1, r.bus_ids.index("L")]) == pytest.approx(0.25 / abs(0.25 + 0.5j), rel=1e-9)


def test_a_collapse_held_one_step_short_of_its_hold_finishes_and_says_how_low(tmp_path):
    r = simulate(load_scenario(collapse_case(tmp_path, 739 * H)))
    assert r.status == "finished", r.message
    assert r.message == "finished 739 steps (3.07917 s) (stable: lowest bus voltage after clearing 0.45 pu at bus L)"


def test_the_thresholds_are_the_scenarios_own(tmp_path):
    """`stability:` in the scenario: a lower collapse level leaves the same case running."""
    path = collapse_case(tmp_path, 5.0)
    path.write_text(path.read_text() + "  stability: {collapse_v_pu: 0.4}\n")
    r = simulate(load_scenario(path))
    assert r.status == "finished", r.message
    from wind_emulator.live import params_for                 # a live run's grid node gets them as parameters
    grid = params_for(load_scenario(path), 1.0, 5.0, 1.0)["/**/grid_bus"]["ros__parameters"]
    assert grid["stability"] == dict(runaway_hold_s=0.5, runaway_torque_margin=0.05, collapse_v_pu=0.4,
                                     collapse_hold_s=2.0, overspeed_pu=1.1)
    path.write_text(path.read_text().replace("collapse_v_pu: 0.4", "collapse_v_pu: 1.5"))
    with pytest.raises(ValueError, match=r"scenario.stability.collapse_v_pu = 1.5 is outside \[0, 1\] pu"):
        load_scenario(path)


def test_a_run_that_ends_with_its_fault_in_force_is_undecided(tmp_path):
    """A bolted terminal fault from t = 1 s to the end: nothing is judged while it holds, and the
    end says so rather than 'stable'."""
    path = weak_connection(tmp_path, 240, duration_s=1.5)          # the fault would clear at 2 s
    r = simulate(load_scenario(path))
    assert r.status == "finished"
    assert r.message.startswith("finished 360 steps (1.5 s) (undecided: a fault still in force at bus gen at the "
                                "end (the rules judge once it is cleared); wt01 still beyond its pull-out slip"), r.message
