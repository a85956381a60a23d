"""Turbine protection (wind_emulator.model.protection, docs/protection.md) against times and
values worked out by hand: a definite-time under-voltage stage on a bolted terminal fault (the
opening at pickup + delay + breaker time; a fault cleared in time does not trip, one cleared
after the signal still does), the rotor after the opening (its momentum driven by the wind less
the brake alone, its flux decaying with T0'), the frequency measurement on imposed angle ramps,
a voltage-time curve, over-speed, the compiled loop against the step-by-step one, and the
settings' errors.
"""
import math

import numpy as np
import pytest

import wind_emulator.simulator as simulator
from conftest import ROOT, one_turbine_scenario, weak_network
from grid_bus.events import PROTECTION, RELAY_TRIP
from grid_bus.schema import ConfigError
from wind_emulator.model import protection as relays
from wind_emulator.model import wind_generator as wg
from wind_emulator.scenario import load_scenario
from wind_emulator.simulator import simulate

H = 1.0 / 240.0
FAULT_STEP = 240                       # the bolted terminal fault of every scenario here: t = 1 s


def protection_file(directory, relay_lines, breaker_s=0.05, brake_pu=0.0):
    path = directory / "protection.yaml"
    path.write_text("protection:\n  name: test\n"
                    f"  breaker_s: {breaker_s!r}\n  brake_pu: {brake_pu!r}\n  relays:\n"
                    + "".join(f"    - {line}\n" for line in relay_lines))
    return path


def terminal_fault(directory, fault_steps, relay_lines, duration_s=2.0, **settings):
    """One turbine at 15 m/s behind 0.15 pu (its base) from an infinite bus, a bolted fault at its
    terminals at t = 1 s for fault_steps steps, with the relays of relay_lines."""
    return one_turbine_scenario(directory / "fault.yaml", weak_network(directory),
                                [f"{{kind: apply_fault, target: gen, at_s: 1.0, duration_s: {fault_steps * H!r}}}"],
                                duration_s, protection=protection_file(directory, relay_lines, **settings))


def kinds(result, kind):
    return [e for e in result.events if e.kind == kind]


@pytest.mark.parametrize("delay_s, breaker_s", [(0.1, 0.05), (0.1031, 0.02)])
def test_a_definite_time_undervoltage_stage_opens_at_pickup_plus_delay_plus_breaker_time(tmp_path, delay_s,
                                                                                          breaker_s):
    path = terminal_fault(tmp_path, 120, [f"{{name: uv2, quantity: voltage_pu, trips: below, level: 0.3, "
                                          f"delay_s: {delay_s!r}}}"], breaker_s=breaker_s)
    r = simulate(load_scenario(path))
    (trip,), (opened,) = kinds(r, RELAY_TRIP), kinds(r, "trip_device")
    # the bolted fault makes V = 0 at step 240's post-switch solution: the pickup
    signal = FAULT_STEP + math.ceil(delay_s / H - 1e-9)
    k_open = signal + max(1, round(breaker_s / H))
    assert (trip.step, opened.step, opened.requester, opened.target) == (signal, k_open, PROTECTION, "wt01")
    assert abs(k_open * H - (1.0 + delay_s + breaker_s)) <= H                      # to one step
    assert "relay uv2 of wt01 (voltage below 0.3 pu" in trip.description and "voltage = 0 pu" in trip.description
    # from the opening's post-switch row on: out of the network, no current, no power
    rows = np.flatnonzero((r.step > k_open) | ((r.step == k_open) & (r.stage == 2)))
    before = np.flatnonzero(r.step < k_open)
    assert not r.device_on[rows, 0].any() and r.device_on[before, 0].all()
    for field in ("p_pu", "q_pu", "i_re_pu", "i_im_pu", "electrical_torque_pu"):
        assert np.all(r.devices[field][rows, 0] == 0.0), field
    assert r.status == "finished"


@pytest.mark.parametrize("fault_steps, trips", [(24, False), (25, True)])
def test_a_fault_cleared_before_the_delay_ends_does_not_trip_one_cleared_after_the_signal_does(tmp_path,
                                                                                               fault_steps, trips):
    # uv2: 0.3 pu for 0.1 s = 24 steps from the pickup at 240: the signal would come at step 264's
    # sample; a fault cleared at 264 leaves that sample above 0.3 pu (reset), one cleared at 265 not
    path = terminal_fault(tmp_path, fault_steps, ["{name: uv2, quantity: voltage_pu, trips: below, level: 0.3, "
                                                  "delay_s: 0.1}"])
    r = simulate(load_scenario(path))
    assert r.devices["v_pu"][np.flatnonzero(r.step == FAULT_STEP + 24)[-1], 0] > (0.3 if fault_steps == 24 else -1)
    assert [e.step for e in kinds(r, "trip_device")] == ([FAULT_STEP + 24 + 12] if trips else [])
    assert len(kinds(r, RELAY_TRIP)) == int(trips)


def test_after_the_opening_the_rotor_answers_to_the_wind_and_the_brake_alone(tmp_path):
    brake = 0.3
    path = terminal_fault(tmp_path, 120, ["{name: uv2, quantity: voltage_pu, trips: below, level: 0.3, delay_s: 0.1}"],
                          duration_s=3.0, brake_pu=brake)
    sc = load_scenario(path)
    r = simulate(sc)
    k_open = kinds(r, "trip_device")[0].step
    p = wg.build_params(sc.devices)
    h1, h2, t0 = p.drive.h1_s[0], p.drive.h2_s[0], p.t0_tr[0]
    rows = np.flatnonzero((r.step > k_open + 1) & (r.stage == 0))
    w1, w2 = r.devices["blade_tip_speed_pu"][rows, 0], r.devices["generator_speed_pu"][rows, 0]
    tw = r.devices["aero_torque_pu"][rows, 0]
    # eq. (1) summed over both inertias with T_e = 0: 2 d/dt (H1 w1 + H2 w2) = T_w - T_brake
    momentum_rate = 2.0 * (h1 * (w1[2:] - w1[:-2]) + h2 * (w2[2:] - w2[:-2])) / (2 * H)
    assert np.max(np.abs(momentum_rate - (tw[1:-1] - brake))) < 1e-5
    assert w2[-1] > w2[0]                                   # the wind's torque exceeds the brake: it speeds up
    # eq. (6) with I = 0: dE'/dt = -E'/T0' - j s w_b E', so |E'| decays as exp(-t / T0'); RK4 loses
    # amplitude on the slip-frequency turn, 1 - |R(i theta)| = theta^6 / 144 a step (theta = s w_b h,
    # about 0.13 here: 3e-8 a step, 1.3e-5 over the 440 steps)
    e = np.hypot(r.devices["e_d_pu"][rows, 0], r.devices["e_q_pu"][rows, 0])
    t = r.t_s[rows]
    assert np.max(np.abs(e / e[0] - np.exp(-(t - t[0]) / t0))) < 3e-5
    assert np.all(r.devices["v_pu"][rows, 0] == e)         # the open terminals are at E'


ON = np.ones(1, dtype=bool)         # the device in the network


def one_device(relay_lines, window_s=0.1, f_b=60.0):
    data = relays.ProtectionData(name="t", frequency_window_s=window_s, relays=tuple(
        relays.RelaySettings(**line) for line in relay_lines))
    prot = relays.DeviceProtection([data], ["wt01"], [f_b])
    return prot, *prot.kernel(H)


def test_the_frequency_measurement_gives_an_angle_ramps_frequency_after_its_window():
    df, rate = 0.5, 1.25                             # Hz, Hz/s
    prot, settings, state = one_device([dict(name="of", quantity="frequency_hz", trips="above", level=70.0,
                                             delay_s=0.0),
                                        dict(name="rocof", quantity="rocof_hz_per_s", trips="above", level=100.0,
                                             delay_s=0.0)])
    n_w = 24                                         # 0.1 s window
    meas = state[-1]
    for k in range(200):
        t = k * H
        relays.sample(k, H, np.array([0.97 * np.exp(2j * np.pi * df * t)]), np.ones(1), ON, settings, state)
        if k >= n_w:
            assert abs(meas[0, 0] - 60.5) / 60.0 < 1e-6, k
    # a frequency ramp f = 60 + rate t (angle 2 pi (rate t^2 / 2)): its rate after two windows
    prot, settings, state = one_device([dict(name="rocof", quantity="rocof_hz_per_s", trips="above", level=100.0,
                                             delay_s=0.0)])
    meas = state[-1]
    for k in range(200):
        t = k * H
        relays.sample(k, H, np.array([np.exp(1j * np.pi * rate * t * t)]), np.ones(1), ON, settings, state)
        if k >= 2 * n_w:
            assert abs(meas[1, 0] - rate) < 1e-6, k
            assert abs(meas[0, 0] - (60.0 + rate * (t - n_w * H / 2))) < 1e-6, k   # the window's mid-point
    assert not prot.new_trips()


def test_a_blocked_frequency_measurement_skips_the_angle_jump_and_waits_for_its_window():
    prot, settings, state = one_device([dict(name="uf", quantity="frequency_hz", trips="below", level=59.9,
                                             delay_s=0.0)])
    meas, v = state[-1], 1.0 + 0j
    for k in range(120):
        # a dip to 0.1 pu on [40, 60) with the angle jumping by 1 rad at its end: the jump is never summed
        v = 0.1 if 40 <= k < 60 else (np.exp(1j) if k >= 60 else 1.0)
        relays.sample(k, H, np.array([v]), np.ones(1), ON, settings, state)
        assert abs(meas[0, 0] - 60.0) < 1e-12
    assert not prot.new_trips()


def test_a_voltage_time_curve_trips_after_its_time_at_the_present_voltage():
    # IEC 61400-27-1 form: (0, 0.15 s), (0.5, 0.15 s), (0.9, 1.5 s); at 0.7 pu: 0.15 + 1.35 x 0.5 = 0.825 s
    prot, settings, state = one_device([dict(name="uvc", quantity="voltage_pu", trips="below", level=0.9,
                                             curve_values=(0.0, 0.5, 0.9), curve_delays_s=(0.15, 0.15, 1.5))])
    for k in range(400):
        relays.sample(k, H, np.array([0.7 if k >= 10 else 1.0 + 0j]), np.ones(1), ON, settings, state)
    ((j, ev),) = prot.new_trips()
    assert ev.step == 10 + math.ceil(0.825 / H - 1e-9) and prot.open_at[0] == ev.step + 12
    assert "by its time curve" in ev.description and "voltage = 0.7 pu" in ev.description


def test_an_overspeed_relay_picks_up_above_its_level():
    prot, settings, state = one_device([dict(name="os", quantity="speed_pu", trips="above", level=1.1,
                                             delay_s=0.1)])
    for k in range(200):                               # 1.0988 at step 76, 1.1001 at 77
        relays.sample(k, H, np.ones(1, dtype=complex), np.array([1.0 + 0.0013 * k]), ON, settings, state)
    ((_, ev),) = prot.new_trips()
    assert ev.step == 77 + 24 and prot.open_at[0] == 77 + 24 + 12 and "speed = 1.1313 pu" in ev.description


def test_the_compiled_loop_trips_as_the_step_by_step_run(tmp_path):
    path = terminal_fault(tmp_path, 30, ["{name: uv2, quantity: voltage_pu, trips: below, level: 0.3, delay_s: 0.1}",
                                         "{name: of, quantity: frequency_hz, trips: above, level: 61.0, delay_s: 0.05}"],
                          brake_pu=0.2)
    fast = simulate(load_scenario(path))
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(simulator, "run_between_events", lambda *a: 0)
        slow = simulate(load_scenario(path))
    assert fast.counters["compiled_steps"] > 300
    assert [(e.step, e.kind, e.description) for e in fast.events] == [(e.step, e.kind, e.description)
                                                                      for e in slow.events]
    for field in ("p_pu", "generator_speed_pu", "v_pu", "e_d_pu"):
        assert np.array_equal(fast.devices[field], slow.devices[field]), field
    assert np.array_equal(fast.v_bus, slow.v_bus)


def test_a_scenario_without_protection_has_none():
    sc = load_scenario(ROOT / "config/scenarios/example1_short.yaml")
    assert simulator.start_up(sc).devices.protection is None


@pytest.mark.parametrize("line, message", [
    ("{name: a, quantity: voltage_pu, trips: below, level: 0.8}", "relay 'a': give either delay_s or curve_values"),
    ("{name: a, quantity: voltage_pu, trips: below, level: 0.8, delay_s: 1.0, curve_values: [0.1, 0.5], "
     "curve_delays_s: [0.1, 0.2]}", "give either delay_s or curve_values"),
    ("{name: a, quantity: voltage_pu, trips: below, level: 0.8, curve_values: [0.5, 0.1], curve_delays_s: [1, 2]}",
     "curve_values must be strictly increasing"),
    ("{name: a, quantity: rocof_hz_per_s, trips: below, level: 1.0, delay_s: 1.0}", "trips above its level"),
    ("{name: a, quantity: current, trips: below, level: 0.8, delay_s: 1.0}", "'voltage_pu', 'frequency_hz'"),
    ("{name: a, quantity: voltage_pu, trips: below, level: 0.8, delay_s: -1.0}", "is outside [0, 10000] s"),
])
def test_bad_protection_settings_stop_loading_with_the_field_and_the_allowed_values(tmp_path, line, message):
    path = terminal_fault(tmp_path, 30, [line])
    with pytest.raises(ConfigError, match="protection.yaml") as err:
        load_scenario(path)
    assert message in str(err.value)


def test_an_equivalent_carries_its_members_relays_and_refuses_mixed_ones(tmp_path):
    import yaml
    from wind_emulator.equivalent import EquivalentError, plan_equivalent, write_equivalent
    from wind_emulator.park_generator import Site, write_park
    turbine, generator = ROOT / "config/turbines/windpact_break50.yaml", ROOT / "config/generators/ig_1p68.yaml"
    prot = protection_file(tmp_path, ["{name: uv2, quantity: voltage_pu, trips: below, level: 0.3, delay_s: 0.1}"])
    sp, _ = write_park([Site(str(turbine), str(generator), 11.0, 1.0), Site(str(turbine), str(generator), 11.0, 2.0)],
                       tmp_path / "park.yaml", tmp_path / "park_net.yaml", ROOT / "config/networks/fig7.yaml")
    doc = yaml.safe_load(sp.read_text())
    for d in doc["scenario"]["devices"]:
        d["protection"] = str(prot)
    sp.write_text(yaml.safe_dump(doc, sort_keys=False))
    plan = plan_equivalent(load_scenario(sp), one_group=True)
    assert plan.groups[0].protection == relays.load_protection(prot)
    write_equivalent(plan, tmp_path / "eq.yaml")
    assert load_scenario(tmp_path / "eq.yaml").devices[0].protection == relays.load_protection(prot)
    del doc["scenario"]["devices"][1]["protection"]
    sp.write_text(yaml.safe_dump(doc, sort_keys=False))
    with pytest.raises(EquivalentError, match=r"group 1 \(wt01, wt02\): the turbines have different protection "
                                              r"settings: .*test \(wt01\).*none \(wt02\)"):
        plan_equivalent(load_scenario(sp), one_group=True)


def test_the_shipped_protection_study_scenario_is_what_its_script_writes():
    """config/scenarios/example4_protection.yaml (docs/protection_example4.md) is scripts/
    make_protection_doc.py's rendering of example 4, and it runs: no trip at its 5-cycle fault."""
    import importlib.util
    spec = importlib.util.spec_from_file_location("make_protection_doc", ROOT / "scripts/make_protection_doc.py")
    doc_script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(doc_script)
    assert (ROOT / "config/scenarios/example4_protection.yaml").read_text() == doc_script.scenario_text(), \
        "run .venv/bin/python scripts/make_protection_doc.py"
    r = simulate(load_scenario(ROOT / "config/scenarios/example4_protection.yaml"))
    assert r.status == "finished" and not kinds(r, RELAY_TRIP)
    assert all(d.protection is not None and d.turbine.capacitor_kvar == 400.0 for d in load_scenario(
        ROOT / "config/scenarios/example4_protection.yaml").devices)


def test_a_breaker_of_no_time_opens_at_the_next_step_in_the_compiled_loop_as_step_by_step(tmp_path):
    path = terminal_fault(tmp_path, 120, ["{name: uv2, quantity: voltage_pu, trips: below, level: 0.3, delay_s: 0.1}"],
                          breaker_s=0.0)
    fast = simulate(load_scenario(path))
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(simulator, "run_between_events", lambda *a: 0)
        slow = simulate(load_scenario(path))
    for r in (fast, slow):                 # the signal at 264, the opening at the next step boundary
        assert [(e.step, e.kind) for e in r.events if e.requester == PROTECTION] == [(264, RELAY_TRIP),
                                                                                     (265, "trip_device")]
    assert np.array_equal(fast.v_bus, slow.v_bus)


def test_a_device_already_out_of_the_network_is_not_tripped_by_its_relays(tmp_path):
    path = terminal_fault(tmp_path, 120, ["{name: uv2, quantity: voltage_pu, trips: below, level: 0.3, delay_s: 0.1}"])
    path.write_text(path.read_text().replace("  events:\n", "  events:\n    - {kind: trip_device, target: wt01, at_s: 0.5}\n"))
    r = simulate(load_scenario(path))           # its terminals at a decaying E' from 0.5 s: below 0.3 pu later
    assert [(e.step, e.kind, e.requester) for e in r.events if e.target == "wt01"] == [(120, "trip_device", "scenario")]
