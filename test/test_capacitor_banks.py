"""Switched capacitor banks (grid_bus.network.capacitor_banks, docs/protection.md): on a bus fed
through a reactance X from a 1 pu infinite bus, a bank of B alone gives V = 1 / (1 - X B)
exactly (a reactive divider), so every switching has a voltage worked out by hand; the
controller's deadband and delay (the switching steps counted by hand), switching by a scenario
event, the compiled loop against the step-by-step one, and bad banks and requests.
"""
import pytest

import wind_emulator.simulator as simulator
from grid_bus.events.queue import EventQueue, Refused
from grid_bus.network.capacitor_banks import BANK_CONTROLLER
from grid_bus.schema import ConfigError
from wind_emulator.scenario import load_scenario
from wind_emulator.simulator import simulate

H = 1.0 / 240.0
X = 0.5                       # pu on 100 MVA
STEP_MVAR = 5.0               # 0.05 pu a step


def bank_case(tmp_path, steps_on=2, controller="", events="[]", duration_s=2.0):
    net = tmp_path / "bank_net.yaml"
    net.write_text(f"""network:
  name: bank
  buses:
    - {{id: "inf", name: infinite bus, base_kv: 20.0, type: infinite, v_pu: 1.0}}
    - {{id: "pcc", name: park bus, base_kv: 20.0, type: pq}}
  branches:
    - {{id: "line", from_bus: "inf", to_bus: "pcc", r_pu: 0.0, x_pu: {X!r}}}
  capacitor_banks:
    - {{id: cb1, bus: "pcc", steps: 4, step_mvar: {STEP_MVAR!r}, steps_on: {steps_on}{controller}}}
""")
    sc = tmp_path / "bank.yaml"
    sc.write_text(f"scenario:\n  name: bank\n  network: {net}\n  duration_s: {duration_s}\n  devices: []\n"
                  f"  events: {events}\n")
    return sc


def v_hand(steps):
    return 1.0 / (1.0 - X * steps * STEP_MVAR / 100.0)


def v_pcc(r, k, stage=-1):
    import numpy as np
    return abs(r.v_bus[np.flatnonzero(r.step == k)[stage], 1])


def test_a_bank_alone_on_a_reactance_lifts_the_bus_to_one_over_one_minus_xb(tmp_path):
    r = simulate(load_scenario(bank_case(tmp_path)))
    assert v_pcc(r, 0) == pytest.approx(v_hand(2), abs=1e-12) and v_pcc(r, 480) == pytest.approx(v_hand(2), abs=1e-12)


def test_a_scenario_event_switches_the_bank_out(tmp_path):
    r = simulate(load_scenario(bank_case(tmp_path, events="[{kind: switch_bank, target: cb1, at_s: 1.0, steps: 0}]")))
    (ev,) = [e for e in r.events if e.kind == "switch_bank"]
    assert (ev.step, ev.description) == (240, "capacitor bank cb1 to 0 of 4 steps (from 2)")
    assert v_pcc(r, 240, 0) == pytest.approx(v_hand(2), abs=1e-12) and v_pcc(r, 240) == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize("v_low, expected", [
    # 1.0526 pu < 1.08: after 0.5 s (120 steps) one step in, acting at step 121: 1.0811 pu, inside the band
    (1.08, [(121, 3)]),
    # below 1.2 whatever the steps: one more each 120 steps after the last acted, up to the bank's 4
    (1.19, [(121, 3), (242, 4)]),
])
def test_the_controller_switches_one_step_per_delay_until_the_voltage_is_in_its_band(tmp_path, v_low, expected):
    ctl = f", controller: {{v_low_pu: {v_low}, v_high_pu: 1.2, delay_s: 0.5}}"
    r = simulate(load_scenario(bank_case(tmp_path, controller=ctl, duration_s=3.0)))
    switched = [(e.step, int(e.description.split()[4])) for e in r.events if e.kind == "switch_bank"]
    assert switched == expected
    assert all(e.requester == BANK_CONTROLLER for e in r.events if e.kind == "switch_bank")
    assert v_pcc(r, 720) == pytest.approx(v_hand(expected[-1][1]), abs=1e-12)


def test_the_controller_switches_out_above_its_band(tmp_path):
    ctl = ", controller: {v_low_pu: 0.9, v_high_pu: 1.04, delay_s: 0.25}"         # 1.0526 > 1.04: one out after 60
    r = simulate(load_scenario(bank_case(tmp_path, controller=ctl)))
    assert [(e.step, e.description) for e in r.events if e.kind == "switch_bank"] == [
        (61, "capacitor bank cb1 to 1 of 4 steps (from 2)")]
    assert v_pcc(r, 480) == pytest.approx(v_hand(1), abs=1e-12)


def test_the_compiled_loop_switches_as_the_step_by_step_run(tmp_path):
    ctl = ", controller: {v_low_pu: 1.19, v_high_pu: 1.2, delay_s: 0.5}"
    path = bank_case(tmp_path, controller=ctl, duration_s=3.0)
    fast = simulate(load_scenario(path))
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(simulator, "run_between_events", lambda *a: 0)
        slow = simulate(load_scenario(path))
    assert fast.counters["compiled_steps"] > 500
    assert [(e.step, e.description) for e in fast.events] == [(e.step, e.description) for e in slow.events]
    assert (fast.v_bus == slow.v_bus).all()


@pytest.mark.parametrize("bank, message", [
    ("{id: cb1, bus: pcc, steps: 4, step_mvar: 5.0, steps_on: 5}", "steps_on = 5 is more than its 4 steps"),
    ("{id: cb1, bus: nowhere, steps: 4, step_mvar: 5.0}", "capacitor_bank 'cb1' bus 'nowhere' is not a bus"),
    ("{id: cb1, bus: pcc, steps: 4, step_mvar: 5.0, controller: {v_low_pu: 1.1, v_high_pu: 1.0, delay_s: 1}}",
     "v_low_pu = 1.1 must be below v_high_pu = 1"),
    ("{id: cb1, bus: pcc, steps: 4, step_mvar: 5.0, controller: {v_low_pu: 0.9, v_high_pu: 1.1, delay_s: 1, "
     "bus: x}}", "controller.bus 'x' is not a bus"),
])
def test_bad_banks_stop_loading_with_the_field(tmp_path, bank, message):
    path = bank_case(tmp_path)
    net = tmp_path / "bank_net.yaml"
    text = net.read_text()
    net.write_text(text[:text.index("    - {id: cb1")] + f"    - {bank}\n")
    with pytest.raises(ConfigError, match="bank_net.yaml") as err:
        load_scenario(path)
    assert message in str(err.value)


def test_bad_switchings_are_refused_with_why(tmp_path):
    with pytest.raises(ConfigError, match=r"'cb9' is not a capacitor bank of network 'bank' \(banks: cb1\)"):
        load_scenario(bank_case(tmp_path, events="[{kind: switch_bank, target: cb9, at_s: 1.0, steps: 1}]"))
    with pytest.raises(ConfigError, match=r"steps = 5 is outside \[0, 4\]"):
        load_scenario(bank_case(tmp_path, events="[{kind: switch_bank, target: cb1, at_s: 1.0, steps: 5}]"))
    sc = load_scenario(bank_case(tmp_path))
    start = simulator.start_up(sc)
    queue = EventQueue(sc.case, 480, H)
    queue.grid = start.grid
    with pytest.raises(Refused, match=r"bank 'cb2' is not a capacitor bank of network 'bank' \(banks: cb1\)"):
        queue.switch_bank("cb2", 1, -1.0, 10, "test")
    with pytest.raises(Refused, match=r"steps = 7 is outside \[0, 4\] \(bank 'cb1' has 4 steps\)"):
        queue.switch_bank("cb1", 7, -1.0, 10, "test")
    assert queue.switch_bank("cb1", 3, -1.0, 10, "test") == (11, "switch_bank cb1 at t = 0.0458333 s")


def test_a_switching_by_hand_supersedes_the_controller_s_at_the_same_step(tmp_path):
    ctl = ", controller: {v_low_pu: 1.08, v_high_pu: 1.2, delay_s: 0.5}"          # decides at 120 to act at 121
    events = f"[{{kind: switch_bank, target: cb1, at_s: {121 * H!r}, steps: 0}}]"
    r = simulate(load_scenario(bank_case(tmp_path, controller=ctl, events=events, duration_s=1.0)))
    at_121 = [(e.requester, e.description) for e in r.events if e.kind == "switch_bank" and e.step == 121]
    assert at_121 == [("scenario", "capacitor bank cb1 to 0 of 4 steps (from 2)")]
    assert v_pcc(r, 121) == pytest.approx(1.0, abs=1e-12)


def test_switching_a_bank_to_the_steps_it_has_changes_nothing(tmp_path):
    (tmp_path / "quiet").mkdir()
    quiet = simulate(load_scenario(bank_case(tmp_path / "quiet")))
    same = simulate(load_scenario(bank_case(tmp_path, events="[{kind: switch_bank, target: cb1, at_s: 1.0, steps: 2}]")))
    (ev,) = [e for e in same.events if e.kind == "switch_bank"]
    assert ev.description == "capacitor bank cb1 already at 2 of 4 steps: no change"
    assert same.counters["factorisations"] == quiet.counters["factorisations"]
