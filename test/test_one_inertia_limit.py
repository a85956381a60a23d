"""The one-inertia model (eq. 9) is the two-inertia model (eq. 1) with an infinitely stiff shaft,
in `eig` and in the time domain; and the one-inertia eigenvalues equal those of a state matrix
derived by hand.

Independent of how `eig` linearises either model: the two-inertia electromechanical mode
converges to the one-inertia one as O(1/K) (the shaft mode's frequency grows as sqrt(K)), so its
Richardson extrapolation from K = 100 and K = 1000 pu (first-order in 1/K: f_1000 + (f_1000 - f_100) / 9)
is the one-inertia mode. Measured: the extrapolation agrees with the one-inertia mode to 6.7e-6
relative in frequency and 4.6e-6 in damping ratio; the tolerance is 3e-5 (the O(1/K^2) remainder at
K = 100 is of order (2 Hz / 24 Hz)^4, below 1e-4). A linearisation that holds the one-inertia
wind torque P_aero / w1 at its initial speed (theta1 and w1 frozen instead of following w2)
misses by 0.33 % in frequency.

In the time domain the generator's own speed and power carry the shaft mode, which the fault's
torque steps excite and nothing damps (D = 0): its share shrinks only as K^(-1/2). The centre of
inertia (H1 w1 + H2 w2) / (H1 + H2) does not feel the shaft torque (it cancels between the two
masses), so it converges as O(1/K) like the modes, and it is what is compared.
"""
import math
import pathlib

import numpy as np
import pytest
import yaml

from wind_emulator.model import wind_generator as wg
from wind_emulator.model.induction_generator import (open_circuit_time_constant, steady_state,
                                                     synchronous_reactance, transient_reactance)
from wind_emulator.model.turbine import drive_train_pu_values, load_generator, load_turbine
from wind_emulator.scenario import load_scenario
from wind_emulator.simulator import simulate
from wind_emulator.small_signal import linearise, modes

CONFIG = pathlib.Path(__file__).resolve().parents[1] / "config"
BASE = CONFIG / "scenarios" / "xe0065_one_inertia.yaml"     # one turbine behind X_e = 0.065 pu, 12 m/s
TURBINE = CONFIG / "turbines" / "windpact_break50.yaml"
GENERATOR = CONFIG / "generators" / "ig_1p68.yaml"
STIFF_K_PU = (100.0, 1000.0)
REL_TOL = 3e-5        # measured: 6.7e-6 (frequency), 4.6e-6 (damping ratio) relative; 4.5x margin
W_B = 2 * math.pi * 60.0


def electromechanical_mode(scenario_path):
    """(frequency [Hz], damping ratio) of the slowest oscillatory mode (the 1.9 Hz swing)."""
    oscillatory = [m for m in modes(*linearise(load_scenario(scenario_path))) if m.frequency_hz > 0.1]
    m = min(oscillatory, key=lambda m: m.frequency_hz)
    return m.frequency_hz, m.damping_ratio


def two_inertia_copy(tmp_path, k_pu):
    """The base scenario with a two-inertia turbine of the same H1, H2 and shaft stiffness k_pu."""
    h1, h2, _, _ = drive_train_pu_values(load_turbine(TURBINE), load_generator(GENERATOR))
    turbine = yaml.safe_load(TURBINE.read_text())
    turbine["turbine"].pop("drive_train_physical")
    turbine["turbine"]["drive_train_pu"] = dict(h1_s=float(h1), h2_s=float(h2), k_pu=k_pu, d_pu=0.0)
    t_path = tmp_path / f"stiff_{k_pu:g}.yaml"
    t_path.write_text(yaml.safe_dump(turbine))
    doc = yaml.safe_load(BASE.read_text())
    sc = doc["scenario"]
    sc["network"] = str((BASE.parent / sc["network"]).resolve())
    sc["devices"][0].update(model="two_inertia", turbine=str(t_path), generator=str(GENERATOR))
    path = tmp_path / f"two_inertia_k{k_pu:g}.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


def test_one_inertia_eig_is_the_stiff_shaft_limit_of_the_two_inertia_eig(tmp_path):
    (f_soft, z_soft), (f_stiff, z_stiff) = (electromechanical_mode(two_inertia_copy(tmp_path, k)) for k in STIFF_K_PU)
    f_limit, z_limit = f_stiff + (f_stiff - f_soft) / 9.0, z_stiff + (z_stiff - z_soft) / 9.0
    f_one, z_one = electromechanical_mode(BASE)
    assert f_one == pytest.approx(f_limit, rel=REL_TOL), (f_one, f_limit, f_soft, f_stiff)
    assert z_one == pytest.approx(z_limit, rel=REL_TOL), (z_one, z_limit, z_soft, z_stiff)
    # the stiff-shaft runs are themselves converging (not two equal wrong numbers)
    assert abs(f_stiff - f_limit) < abs(f_soft - f_limit) / 5.0


def test_one_inertia_time_response_is_the_stiff_shaft_limit(tmp_path):
    """The bolted 5-cycle fault of the base scenario: the two-inertia centre-of-inertia speed at
    K = 100 and 1000 pu, extrapolated to K -> inf as above, is the one-inertia speed.

    Measured (h = 1/240 s, max over the run, relative to the one-inertia peak speed deviation
    0.0109 pu): K = 100: 2.7e-3, K = 1000: 2.4e-4 (ratio 11: first order in 1/K), extrapolated
    3.2e-5; the limits are 1.5e-4 (4.7x) and a ratio of 7 to 14.
    """
    h1, h2, _, _ = drive_train_pu_values(load_turbine(TURBINE), load_generator(GENERATOR))
    one = simulate(load_scenario(BASE))
    w_one = one.devices["generator_speed_pu"][:, 0]
    peak = np.max(np.abs(w_one - w_one[0]))
    error = {}
    coi = {}
    for k in STIFF_K_PU:
        r = simulate(load_scenario(two_inertia_copy(tmp_path, k)))
        assert np.array_equal(r.step, one.step) and np.array_equal(r.stage, one.stage)
        coi[k] = (h1 * r.devices["blade_tip_speed_pu"][:, 0] + h2 * r.devices["generator_speed_pu"][:, 0]) / (h1 + h2)
        error[k] = np.max(np.abs(coi[k] - w_one)) / peak
    soft, stiff = STIFF_K_PU
    limit = coi[stiff] + (coi[stiff] - coi[soft]) / 9.0
    extrapolated = np.max(np.abs(limit - w_one)) / peak
    print(f"\ncentre-of-inertia speed against one inertia, of the peak deviation {peak:.4f} pu: "
          f"K = {soft:g}: {error[soft]:.2e}, K = {stiff:g}: {error[stiff]:.2e}, extrapolated {extrapolated:.2e}")
    assert 7.0 < error[soft] / error[stiff] < 14.0
    assert extrapolated < 1.5e-4


def one_inertia_state_matrix(p_pu, h_s, g, v=1.0 + 0j):
    """A of (w, E'_d, E'_q) for one inertia on a stiff bus v, from eq. (9), (6a)-(6c) by hand.

    2H dw/dt = P/w - T_e, T_e = -(E'_d i_d + E'_q i_q), i = (v - E') (g' + j b'), s = 1 - w;
    dE'_d/dt = -(E'_d + (X - X') i_q)/T0' + s w_b E'_q, dE'_q/dt = -(E'_q - (X - X') i_d)/T0' - s w_b E'_d.
    With di_d/dE'_d = -g', di_d/dE'_q = b', di_q/dE'_d = -b', di_q/dE'_q = -g':
      dT_e/dE'_d = -(i_d - g' E'_d - b' E'_q),  dT_e/dE'_q = -(i_q + b' E'_d - g' E'_q).
    The operating point is the project's steady state, which test_core_physics checks against
    the operating-point table of the data.
    """
    x_tr = transient_reactance(g.xs_pu, g.xm_pu, g.xr_pu)
    dx = synchronous_reactance(g.xs_pu, g.xm_pu) - x_tr
    t0 = open_circuit_time_constant(g.xm_pu, g.xr_pu, g.rr_pu)
    y = 1.0 / (g.rs_pu + 1j * x_tr)
    gp, bp = y.real, y.imag
    s0, e0, i0 = (a[0] for a in steady_state(np.array([v]), np.array([p_pu]), g.rs_pu, g.xs_pu, g.xm_pu,
                                             g.rr_pu, g.xr_pu))
    w0, ed, eq, i_d, i_q = 1.0 - s0, e0.real, e0.imag, i0.real, i0.imag
    dte_ded = -(i_d - gp * ed - bp * eq)
    dte_deq = -(i_q + bp * ed - gp * eq)
    return np.array([
        [-p_pu / w0**2 / (2 * h_s), -dte_ded / (2 * h_s), -dte_deq / (2 * h_s)],
        [-W_B * eq, -(1.0 - dx * bp) / t0, dx * gp / t0 + s0 * W_B],
        [W_B * ed, -dx * gp / t0 - s0 * W_B, -(1.0 - dx * bp) / t0],
    ])


def test_one_inertia_eig_against_a_state_matrix_derived_by_hand():
    """Example 1 one-inertia (15 m/s, terminals on the 1.0 pu infinite bus): the oscillatory
    pair of the hand-derived A equals `eig`'s to 5e-10 relative (measured 7.8e-11: `eig`'s
    numerical Jacobian against the analytic one). With the wind torque held constant (dT_w/dw = 0, the error fixed
    in `small_signal`) the same A gives 2.066 Hz instead of 2.076 Hz."""
    sc = load_scenario(CONFIG / "scenarios" / "example1_one_inertia.yaml")
    g = load_generator(GENERATOR)
    h1, h2, _, _ = drive_train_pu_values(load_turbine(TURBINE), g)
    p_pu = wg.aerodynamic_power_pu(np.array([15.0]), wg.build_params(sc.devices))[0]
    a = one_inertia_state_matrix(p_pu, h1 + h2, g)
    lam = max(np.linalg.eigvals(a), key=lambda z: z.imag)
    (got,) = [m for m in modes(*linearise(sc)) if m.frequency_hz > 0.1]
    print(f"\nhand-derived {lam:.6f} ({lam.imag / (2 * math.pi):.4f} Hz), eig {got.eigenvalue:.6f}")
    assert got.eigenvalue == pytest.approx(lam, rel=5e-10)
    a[0, 0] = 0.0                                     # the wind torque as if constant
    held = max(np.linalg.eigvals(a), key=lambda z: z.imag)
    assert held.imag / (2 * math.pi) == pytest.approx(2.066, abs=5e-4)
