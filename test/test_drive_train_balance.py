"""The drive train's torques away from equilibrium: blade tips and hub turning at different
speeds, a twisted shaft, blade damping and a brake on the hub (eq. 1, 4, 9).

The other physics tests check the derivatives at the steady state (w1 = w2, no brake) and with
D = 0 (every data file), where a brake torque of the wrong sign, the wind torque taken at the
hub speed w2 instead of the blade speed w1 (eq. 4: T_w = P_aero / w1), or a missing damping
term all go unseen (three mutations that survived the physics tests). Here each torque is
isolated by hand, from the pu equations alone:
  2 H1 dw1/dt = T_w - K (theta1 - theta2) - D (w1 - w2)           (blade tips, eq. 1)
  2 H2 dw2/dt = K (theta1 - theta2) + D (w1 - w2) - T_e - T_b     (hub + generator, eq. 1)
  2 (H1 + H2) dw/dt = T_w - T_e - T_b                             (one inertia, eq. 9)
  d theta/dt = w_b (w - 1), w_b = 2 pi 60 rad/s
T_e is the generator's and is left out by differences: the brake alone moves dw2/dt by
-T_b / 2H2, the damping alone moves dw1/dt by -D (w1 - w2) / 2H1 and dw2/dt by the opposite
torque over 2H2.
"""
import math
import pathlib

import numpy as np
import pytest

from wind_emulator.model import wind_generator as wg
from wind_emulator.model.turbine import load_generator, load_turbine

CONFIG = pathlib.Path(__file__).resolve().parents[1] / "config"
WIND_MPS = 12.0
TWIST_RAD, SLIP_PU = 0.02, 0.01            # extra shaft twist; blade tips faster than the hub by 1 %
DAMPING_PU, BRAKE_PU = 0.4, 0.3
W_B = 2 * math.pi * 60.0
TOL = 1e-12                               # float64 arithmetic on O(1) pu torques


def state(model):
    """(params, x, inputs without brake, inputs with BRAKE_PU) off equilibrium."""
    spec = wg.DeviceSpec("d", "1", model, 1, load_turbine(CONFIG / "turbines" / "windpact_break50.yaml"),
                         load_generator(CONFIG / "generators" / "ig_1p68.yaml"))
    p = wg.build_params([spec])
    v = np.ones(1, dtype=complex)
    p_aero = wg.aerodynamic_power_pu(np.array([WIND_MPS]), p)
    x, _ = wg.initial_state(v, p_aero, p)
    if model == "two_inertia":
        x[wg.THETA1] += TWIST_RAD
        x[wg.W1] = x[wg.W2] + SLIP_PU
    free = wg.DeviceInputs(p_aero, np.zeros(1), np.array([WIND_MPS]))
    braked = wg.DeviceInputs(p_aero, np.full(1, BRAKE_PU), np.array([WIND_MPS]))
    return p, x, v, free, braked


def rates(p, x, v, u, damping=0.0):
    p.packed[wg.D] = damping              # the data files have D = 0: the term is exercised here
    return wg.derivatives(x, v, u, p)[:, 0]


def test_blade_tips_feel_the_wind_at_their_own_speed_and_the_shaft():
    p, x, v, free, _ = state("two_inertia")
    dx = rates(p, x, v, free)
    h1, k = p.packed[wg.H1, 0], p.packed[wg.K, 0]
    t_wind = free.p_aero_pu[0] / x[wg.W1, 0]                      # eq. (4), at the blade speed w1
    t_shaft = k * (x[wg.THETA1, 0] - x[wg.THETA2, 0])
    assert 2 * h1 * dx[wg.W1] == pytest.approx(t_wind - t_shaft, abs=TOL)
    # the hub speed would give a torque 1 % lower: far outside the tolerance
    assert abs(free.p_aero_pu[0] / x[wg.W2, 0] - t_wind) > 1e3 * TOL
    assert dx[wg.THETA1] == pytest.approx(W_B * (x[wg.W1, 0] - 1.0), rel=1e-12)
    assert dx[wg.THETA2] == pytest.approx(W_B * (x[wg.W2, 0] - 1.0), rel=1e-12)


def test_brake_decelerates_the_hub_only():
    p, x, v, free, braked = state("two_inertia")
    h2 = p.packed[wg.H2, 0]
    d_free, d_braked = rates(p, x, v, free), rates(p, x, v, braked)
    assert d_braked[wg.W2] - d_free[wg.W2] == pytest.approx(-BRAKE_PU / (2 * h2), abs=TOL)
    assert d_braked[wg.W1] == pytest.approx(d_free[wg.W1], abs=TOL)       # the blades do not feel it
    assert np.allclose(d_braked[[wg.E_D, wg.E_Q]], d_free[[wg.E_D, wg.E_Q]], rtol=0, atol=TOL)


def test_blade_damping_opposes_the_speed_difference_on_both_inertias():
    p, x, v, free, _ = state("two_inertia")
    h1, h2 = p.packed[wg.H1, 0], p.packed[wg.H2, 0]
    undamped, damped = rates(p, x, v, free), rates(p, x, v, free, DAMPING_PU)
    t_damping = DAMPING_PU * (x[wg.W1, 0] - x[wg.W2, 0])           # 0.004 pu: tips faster, so it slows them
    assert damped[wg.W1] - undamped[wg.W1] == pytest.approx(-t_damping / (2 * h1), abs=TOL)
    assert damped[wg.W2] - undamped[wg.W2] == pytest.approx(t_damping / (2 * h2), abs=TOL)
    # the shaft only moves torque between the inertias: 2H1 dw1 + 2H2 dw2 is unchanged
    assert 2 * h1 * damped[wg.W1] + 2 * h2 * damped[wg.W2] == \
        pytest.approx(2 * h1 * undamped[wg.W1] + 2 * h2 * undamped[wg.W2], abs=TOL)


def test_one_inertia_brake_acts_on_the_whole_rotor():
    p, x, v, free, braked = state("one_inertia")
    h = p.packed[wg.H1, 0] + p.packed[wg.H2, 0]
    d_free, d_braked = rates(p, x, v, free), rates(p, x, v, braked)
    assert d_braked[wg.W2] - d_free[wg.W2] == pytest.approx(-BRAKE_PU / (2 * h), abs=TOL)
    assert d_braked[wg.W1] == pytest.approx(d_braked[wg.W2], abs=TOL)   # one speed


def test_flux_and_torque_rates_at_an_off_nominal_voltage():
    """eq. (6a)-(6c) and (7a)-(7c) written out here from the generator data alone, at 0.9 pu
    terminal voltage 5 degrees behind, E' 2 % larger and 1 degree ahead of its steady state and
    the shaft twisted: dE'_d/dt, dE'_q/dt and the hub's dw2/dt against the model's."""
    p, x, _, free, _ = state("two_inertia")
    g = load_generator(CONFIG / "generators" / "ig_1p68.yaml")
    v = np.array([0.9 * np.exp(-1j * math.radians(5.0))])
    e = complex(x[wg.E_D, 0], x[wg.E_Q, 0]) * 1.02 * np.exp(1j * math.radians(1.0))
    x[wg.E_D], x[wg.E_Q] = e.real, e.imag
    dx = rates(p, x, v, free)
    x_sync = g.xs_pu + g.xm_pu                                       # (7b)
    x_tr = g.xs_pu + g.xm_pu * g.xr_pu / (g.xm_pu + g.xr_pu)         # (7c)
    t0 = (g.xr_pu + g.xm_pu) / (W_B * g.rr_pu)                       # (7a)
    i = (v[0] - e) / (g.rs_pu + 1j * x_tr)                           # (6c), into the machine
    s = 1.0 - x[wg.W2, 0]
    de_d = -(e.real + (x_sync - x_tr) * i.imag) / t0 + s * W_B * e.imag     # (6a)
    de_q = -(e.imag - (x_sync - x_tr) * i.real) / t0 - s * W_B * e.real
    t_e = -(e.real * i.real + e.imag * i.imag)                       # (6b), generator convention
    h2, k = p.packed[wg.H2, 0], p.packed[wg.K, 0]
    dw2 = (k * (x[wg.THETA1, 0] - x[wg.THETA2, 0]) - t_e) / (2 * h2)        # (1), D = 0, no brake
    assert dx[wg.E_D] == pytest.approx(de_d, abs=TOL * 1e3)           # terms of size w_b ~ 377
    assert dx[wg.E_Q] == pytest.approx(de_q, abs=TOL * 1e3)
    assert dx[wg.W2] == pytest.approx(dw2, abs=TOL)
    assert abs(de_d) > 0.1 and abs(de_q) > 0.1                       # far from a steady state
