"""The time response agrees with the linearisation (issue: wind-generator core).

A small brake pulse (5 % of rated torque for 50 ms, docs/model.md 12: small enough that the
nonlinear response is the linear one) on example 1: the matrix-pencil fit of the generator
speed finds both modes of `eig`. For the bolted terminal fault of example 1 the fitted modes are
printed beside `eig` (docs/model.md 12 expects the large disturbance to shift the modes by up to 5 %).

Error budgets (fit against eig, measured with these windows): brake pulse 0.0 % and 0.6 % in
frequency, 0.000 and 0.003 in damping ratio; bolted fault +0.0 % and -0.4 %, 0.001 and 0.002.
The 0.6 % is the fit's: the 1.98 Hz mode decays as e^(-6.76 t), to 2e-9 over the 2.9 s window,
so the fit sees it well for about two periods. Limits: 3 % and 0.015 for the pulse, 2 % and 0.01 for the fault (5x or less).
"""
import pathlib

import numpy as np
import pytest

from wind_emulator.analysis.matrix_pencil import dominant_modes, matrix_pencil
from wind_emulator.scenario import load_scenario
from wind_emulator.simulator import simulate
from wind_emulator.small_signal import linearise, modes

CONFIG = pathlib.Path(__file__).resolve().parents[1] / "config"


def eig_modes(scenario):
    ms = [m for m in modes(*linearise(scenario)) if m.frequency_hz > 0.5]
    return sorted(ms, key=lambda m: -m.frequency_hz)      # mechanical (~4.9 Hz), electromechanical (~2 Hz)


def fitted(result, field, t0, t1):
    keep = (result.stage == 0) & (result.t_s >= t0) & (result.t_s <= t1)
    fit = matrix_pencil(result.devices[field][keep, 0], result.h, t0_s=t0)
    return fit, sorted(dominant_modes(fit, min_frequency_hz=0.5, max_modes=2), key=lambda m: -m.frequency_hz)


def brake_pulse_scenario(tmp_path):
    text = f"""scenario:
  name: example1_brake_pulse
  network: {CONFIG}/networks/infinite_bus.yaml
  duration_s: 5.0
  devices:
    - {{name: wt01, bus: "1", model: two_inertia, turbine: {CONFIG}/turbines/windpact_break50.yaml,
       generator: {CONFIG}/generators/ig_1p68.yaml, wind_mps: 15.0}}
  events:
    - {{kind: brake_pulse, target: wt01, at_s: 1.0, duration_s: 0.05, torque_pu: 0.05}}
"""
    path = tmp_path / "brake.yaml"
    path.write_text(text)
    return load_scenario(path)


def test_small_brake_pulse_fit_matches_eig(tmp_path):
    sc = brake_pulse_scenario(tmp_path)
    result = simulate(sc)
    assert result.status == "finished"
    fit, got = fitted(result, "generator_speed_pu", 1.05 + 1.0 / 240, 4.0)   # from the end of the pulse
    want = eig_modes(sc)
    assert len(got) == 2, fit
    for g, w in zip(got, want):
        print(f"brake pulse: fit {g.frequency_hz:.3f} Hz zeta {g.damping_ratio:.3f} | eig {w.frequency_hz:.3f} Hz "
              f"zeta {w.damping_ratio:.3f}")
        assert g.frequency_hz == pytest.approx(w.frequency_hz, rel=0.03)
        assert g.damping_ratio == pytest.approx(w.damping_ratio, abs=0.015)
    assert fit.explained_fraction > 0.99


def test_bolted_fault_fit_printed_beside_eig():
    sc = load_scenario(CONFIG / "scenarios/example1_infinite_bus.yaml")
    result = simulate(sc)
    fit, got = fitted(result, "generator_speed_pu", 1.5, 5.0)    # 0.4 s after clearing
    want = eig_modes(sc)
    # both modes (mechanical ~4.9 Hz, electromechanical ~2 Hz) found by the fit and by eig: a fit
    # that finds nothing must not pass
    assert len(want) == 2 and len(got) == 2, (got, want)
    for g, w in zip(got, want):
        shift = 100 * (g.frequency_hz / w.frequency_hz - 1)
        print(f"bolted fault: fit {g.frequency_hz:.3f} Hz zeta {g.damping_ratio:.3f} | eig {w.frequency_hz:.3f} Hz "
              f"zeta {w.damping_ratio:.3f} ({shift:+.1f} %)")
        assert abs(shift) < 2.0                                  # docs/model.md 12 allows up to 5 %
        assert g.damping_ratio == pytest.approx(w.damping_ratio, abs=0.01)


def test_brake_pulse_first_step_slows_the_hub_at_minus_tb_over_2h2(tmp_path):
    """The pulse starts from the steady state, where every other torque balances: over the first
    step dw2/dt = -T_b / (2 H2) = -0.05 / (2 x 1.532) = -0.01632 pu/s (eq. 1), the blades not
    yet (they feel the brake only through the shaft, after it twists). Measured: the generator
    speed's first-step slope is 0.28 % below it (the shaft and the generator torque answer within
    the step, O(h)), the blade speed's 8e-4 of it. Limits 1.4 % and 5e-3."""
    from wind_emulator.model import wind_generator as wg
    sc = brake_pulse_scenario(tmp_path)
    r = simulate(sc)
    h2 = wg.build_params(sc.devices).packed[wg.H2, 0]
    assert h2 == pytest.approx(1.532, abs=5e-4)                 # the 50 % break point's H2 (docs/model.md 9.3)
    k0, k1 = (np.flatnonzero((r.step == k) & (r.stage == 0))[0] for k in (240, 241))    # t = 1.0 s, one step on
    slope = {f: (r.devices[f][k1, 0] - r.devices[f][k0, 0]) / r.h for f in ("generator_speed_pu", "blade_tip_speed_pu")}
    want = -0.05 / (2 * h2)
    assert slope["generator_speed_pu"] == pytest.approx(want, rel=0.014)
    assert abs(slope["blade_tip_speed_pu"]) < 5e-3 * abs(want)
