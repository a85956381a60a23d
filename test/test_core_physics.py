"""Core physics against independent numbers: docs/model.md tables (sections 3-5, 9.3, 9.4, 12) and
hand calculations written out next to each check.

(a) blade/drive-train data of docs/model.md 9.3 and generator constants of 9.4; (b) eq. (2) and
eq. (3) by hand; free-free frequency 4.0 Hz; (c) steady states of the docs/model.md 5 table and the
invariants P_aero = T_e (1 - s), dx/dt = 0; (d) a run without events stays flat; (e) modes of
docs/model.md 12; (f) lockstep against the DAE reference and its order in h; (g) energy balance.
"""
import dataclasses
import math
import pathlib
import types

import numpy as np
import pytest

from wind_emulator.model import wind_generator as wg
from wind_emulator.model.blade import blade_inertias, read_blade_csv
from wind_emulator.model.drive_train import (drive_train_pu_from_physical, stiffness_from_first_mode,
                                             stiffness_vs_pitch, two_inertia_natural_frequency_hz)
from grid_bus.stability import pull_out_slip, steady_state_torque
from wind_emulator.model.induction_generator import (electrical_torque, open_circuit_time_constant, steady_state_impedance,
                                                     transient_reactance)
from wind_emulator.model.turbine import (drive_train_pu_values, load_generator, load_turbine,
                                         mechanical_inertias)
from wind_emulator.reference import simulate_reference
from wind_emulator.scenario import load_scenario
from wind_emulator.simulator import simulate
from wind_emulator.small_signal import linearise, modes

CONFIG = pathlib.Path(__file__).resolve().parents[1] / "config"
SCENARIOS = CONFIG / "scenarios"
BLADE_CSV = CONFIG / "turbines" / "windpact_1p5mw_blade.csv"
GENERATOR = CONFIG / "generators" / "ig_1p68.yaml"
W_B = 2.0 * math.pi * 60.0          # docs/model.md 1: w_b = 376.991 rad/s
S_B_MVA = 1.68                      # docs/model.md 1 / 9.4: machine base


def turbine(break_pct):
    return load_turbine(CONFIG / "turbines" / f"windpact_break{break_pct}.yaml")


@pytest.fixture(scope="module")
def generator():
    return load_generator(GENERATOR)


# =============================================================================== (a) data
# docs/model.md 9.3 table, columns f = 0.43 / 0.50 / 0.56 (independent computation of the spec)
TABLE_9_3 = {
    43: dict(j1=649_952, j_root=203_990, j2=1_165_338, k_lss=1.5358e8, h1=2.108, h2=1.260, k_pu=2.642),
    50: dict(j1=565_983, j_root=287_960, j2=1_417_247, k_lss=1.6265e8, h1=1.836, h2=1.532, k_pu=2.798),
    56: dict(j1=486_362, j_root=367_580, j2=1_656_109, k_lss=1.6332e8, h1=1.577, h2=1.790, k_pu=2.810),
}


def test_blade_50_percent_break_point():
    # docs/model.md 9.3: J1 per blade tip 565,983 kg m^2 at f = 0.50 (+-0.5 % as briefed); blade mass
    # 4153 kg; whole-blade J about the rotor axis 853,943 kg m^2 (= J1 + J_root = 565,983 + 287,960)
    j1, j_root, mass = blade_inertias(read_blade_csv(BLADE_CSV), 31.7, 1.75, 0.5)
    assert j1 == pytest.approx(565_983, rel=5e-3)
    assert mass == pytest.approx(4153, rel=5e-4)              # 4153 +- 2 kg (rounding to 1 kg)
    assert j1 + j_root == pytest.approx(853_943, rel=5e-4)


def test_blade_integrals_by_independent_quadrature():
    # J = integral m(r) r^2 dr, r = 1.75 + 31.7 x, m linear between CSV stations (docs/model.md 9.3);
    # here on two 200,001-point grids with the trapezoid rule (error ~ (L/4e5)^2, far below 1e-6)
    csv = read_blade_csv(BLADE_CSV)

    def quad(x0, x1, power):
        x = np.linspace(x0, x1, 200_001)
        r = 1.75 + 31.7 * x
        return np.trapezoid(np.interp(x, csv.span_fraction, csv.mass_kg_per_m) * r**power, r)

    j_root_q, j_tip_q = quad(0.0, 0.5, 2), quad(0.5, 1.0, 2)
    mass_q = quad(0.0, 0.5, 0) + quad(0.5, 1.0, 0)
    j1, j_root, mass = blade_inertias(csv, 31.7, 1.75, 0.5)
    assert (j1, j_root, mass) == pytest.approx((j_tip_q, j_root_q, mass_q), rel=1e-6)
    # docs/model.md 9.3 check of the method on the unmodified 33.25 m WindPACT blade: 976,110 kg m^2
    j1w, jrw, _ = blade_inertias(csv, 33.25, 1.75, 0.5)
    assert j1w + jrw == pytest.approx(976_110, rel=5e-4)


@pytest.mark.parametrize("pct", [43, 50, 56])
def test_drive_train_columns_of_table_9_3(generator, pct):
    # docs/model.md 9.3 values are printed to 4-5 significant digits: compare within 0.1 %
    ref = TABLE_9_3[pct]
    m = mechanical_inertias(turbine(pct), generator)
    h1, h2, k_pu, d_pu = drive_train_pu_values(turbine(pct), generator)
    got = dict(j1=m.j1_lss_kgm2, j_root=m.j_root_lss_kgm2, j2=m.j2_lss_kgm2, k_lss=m.k_lss_nm_per_rad,
               h1=h1, h2=h2, k_pu=k_pu)
    for key, value in ref.items():
        assert got[key] == pytest.approx(value, rel=1e-3), key
    assert d_pu == 0.0                                       # docs/model.md 3: D = 0
    # one-inertia H = H1 + H2 = 3.368 s for every break point (docs/model.md 9.3)
    assert h1 + h2 == pytest.approx(3.368, abs=1e-3)


def test_pull_out_slip_is_the_thevenin_maximum(generator):
    # docs/model.md 14, eq. (14.2) on a stiff source (z_src = 0): largest air-gap torque where
    # R_r / |s| = |Z_TH + jX_r|, Z_TH = jX_m (R_s + jX_s) / (R_s + j(X_s + X_m)):
    # Z_TH = j3.80 (0.0048 + j0.09) / (0.0048 + j3.89) = 0.00458045 + j0.08792339;
    # s = -0.0104 / sqrt(0.00458045^2 + 0.17792339^2) = -0.0104 / 0.17798234 = -0.05843276.
    g = generator
    assert pull_out_slip(0j, g.rs_pu, g.xs_pu, g.xm_pu, g.rr_pu, g.xr_pu) == pytest.approx(-0.05843276, rel=1e-7)


def test_pull_out_slip_and_torque_on_a_weak_source_against_the_models_own_steady_state(generator):
    """Behind X_e = 0.15 pu (machine base) the pull-out slip, by hand: Z_1 = 0.0048 + j0.24,
    Z_TH = j3.8 Z_1 / (0.0048 + j4.04) = 0.0042466 + j0.2257480, X_TH + X_r = 0.3157480,
    s_po = -0.0104 / sqrt(0.0042466^2 + 0.3157480^2) = -0.0329347. The closed forms (14.1)-(14.2)
    against the generator model's own steady state on that source: i = V_s / (Z_s + Z(s)), V = V_s -
    Z_s i, E' = V - (R_s + jX') i, torque -Re(E' conj(i)) (eq. 6b), maximised on a fine slip grid."""
    g = generator
    circuit = (g.rs_pu, g.xs_pu, g.xm_pu, g.rr_pu, g.xr_pu)
    z_src, v_src = 0.15j, 0.97 * np.exp(0.3j)
    s_po = pull_out_slip(z_src, *circuit)
    assert s_po == pytest.approx(-0.0329347, rel=1e-5)
    slips = -np.linspace(1e-4, 0.5, 500_001)
    i = v_src / (z_src + steady_state_impedance(slips, *circuit))
    e = v_src - z_src * i - (g.rs_pu + 1j * transient_reactance(g.xs_pu, g.xm_pu, g.xr_pu)) * i
    torque = electrical_torque(e, i)
    k = np.argmax(torque)
    assert slips[k] == pytest.approx(s_po, abs=1e-6)                      # the grid is 1e-6 apart
    for j in (k, 1000, 40_000, 300_000):                                  # both branches of the curve
        assert steady_state_torque(slips[j], v_src, z_src, *circuit) == pytest.approx(torque[j], rel=1e-10)
    # the largest torque |V_TH|^2 / (2 (sqrt(R_TH^2 + X^2) - R_TH)), |V_TH| = 0.97 |j3.8 / (0.0048 + j4.04)|
    v_th = 0.97 * 3.8 / abs(0.0048 + 4.04j)
    assert torque[k] == pytest.approx(v_th ** 2 / (2 * (np.hypot(0.0042466, 0.3157480) - 0.0042466)), rel=1e-5)


def test_generator_derived_constants(generator):
    g = generator
    # docs/model.md 9.4: X' = 0.09 + 3.80 x 0.09 / 3.89 = 0.09 + 0.087918 = 0.177918 -> 0.1779
    assert transient_reactance(g.xs_pu, g.xm_pu, g.xr_pu) == pytest.approx(0.1779, abs=5e-5)
    # T0' = (0.09 + 3.80) / (376.991 x 0.0104) = 3.89 / 3.92071 = 0.99217 s -> 0.992 s
    assert open_circuit_time_constant(g.xm_pu, g.xr_pu, g.rr_pu) == pytest.approx(0.992, abs=5e-4)


# =============================================================================== (b) eq. (2), (3)
def test_eq2_simple_numbers():
    # K = w_n^2 J1 J2 / (J2 + N J1) with w_n = 2, J1 = 1, J2 = 3, N = 3: 4 x 1 x 3 / (3 + 3) = 2;
    # inverse check: K/J1 + N K/J2 = 2 + 3 x 2/3 = 4 = w_n^2
    assert stiffness_from_first_mode(2.0, 1.0, 3.0, 3) == pytest.approx(2.0, rel=1e-12)


def test_eq2_with_the_baseline_data():
    # w_n = 2 pi 4 = 25.13274 rad/s, w_n^2 = 631.6547; J1 = 565,983, J2 = 1,417,247 (docs/model.md 9.3);
    # J2 + 3 J1 = 1,417,247 + 1,697,949 = 3,115,196; J1 J2 / 3,115,196 = 257,491.9;
    # K = 631.6547 x 257,491.9 = 1.626460e8 N m/rad (docs/model.md 9.3 prints 1.6265e8)
    k = stiffness_from_first_mode(2 * math.pi * 4.0, 565_983.0, 1_417_247.0, 3)
    assert k == pytest.approx(1.626460e8, rel=1e-5)


def test_eq3_by_hand():
    k_edge, k_flat = 1.0e8, 0.43e8        # K_flat/K_edge = 0.43 (docs/model.md 4)
    # beta = 0: K = K_edge; beta = 90 deg: K = K_flat (projection form)
    assert stiffness_vs_pitch(k_edge, k_flat, 0.0) == pytest.approx(1.0e8, rel=1e-12)
    assert stiffness_vs_pitch(k_edge, k_flat, math.pi / 2) == pytest.approx(0.43e8, rel=1e-12)
    # beta = 10 deg: cos^2 = 0.9698463, sin^2 = 0.0301537;
    # K = 1e8 (0.9698463 + 0.43 x 0.0301537) = 1e8 (0.9698463 + 0.0129661) = 0.9828124e8
    k10 = stiffness_vs_pitch(k_edge, k_flat, math.radians(10.0))
    assert k10 == pytest.approx(0.9828124e8, rel=1e-6)
    # docs/model.md 4: K(10 deg)/K(0) = 0.983, K(2.6 deg)/K(0) = 0.999 (1 - 0.57 sin^2(2.6 deg) = 0.998827)
    assert k10 / k_edge == pytest.approx(0.983, abs=5e-4)
    assert stiffness_vs_pitch(k_edge, k_flat, math.radians(2.6)) / k_edge == pytest.approx(0.999, abs=5e-4)


def test_eq3_from_a_turbine_file(tmp_path, generator):
    # a turbine file with stiffness_from_pitch: K(10 deg) = K_edge (cos^2 + 0.43 sin^2) = 0.9828124 K_edge
    text = (CONFIG / "turbines" / "windpact_break50.yaml").read_text()
    text = text.replace("blade_csv: windpact_1p5mw_blade.csv", f"blade_csv: {BLADE_CSV}")
    text = text.replace("    stiffness_from_frequency:\n      first_mode_hz: 4.0",
                        "    stiffness_from_pitch: {k_edge_nm_per_rad: 1.0e+8, k_flat_nm_per_rad: 4.3e+7, pitch_deg: 10.0}")
    path = tmp_path / "pitch.yaml"
    path.write_text(text)
    assert mechanical_inertias(load_turbine(path), generator).k_lss_nm_per_rad == pytest.approx(0.9828124e8, rel=1e-6)


def test_free_free_frequency_of_derived_pu_data(generator):
    # physical data (docs/model.md 9.3): K/J1 + N K/J2 = 1.6265e8/565,983 + 3 x 1.6265e8/1,417,247
    # = 287.38 + 344.29 = 631.67 rad^2/s^2 -> sqrt = 25.133 rad/s = 4.000 Hz (eq. 2 with f_n = 4 Hz)
    h1, h2, k_pu, _ = drive_train_pu_values(turbine(50), generator)
    assert two_inertia_natural_frequency_hz(h1, h2, k_pu) == pytest.approx(4.0, rel=1e-9)
    # closed form of the pu model (docs/model.md 2.4): w^2 = w_b K_pu (1/(2 H1) + 1/(2 H2))
    assert math.sqrt(W_B * k_pu * (1 / (2 * h1) + 1 / (2 * h2))) / (2 * math.pi) == pytest.approx(4.0, rel=1e-9)
    # with the printed 9.3 pu values: 376.991 x 2.798 x (1/3.672 + 1/3.064) = 631.53 -> 3.9996 Hz
    assert two_inertia_natural_frequency_hz(1.836, 1.532, 2.798) == pytest.approx(3.9996, abs=2e-4)


def test_reflection_to_pu_by_hand():
    # N_g = w_b / W_T,rated = 376.991 / 1.905900 = 197.802 (docs/model.md 1); S_B = 1.68 MVA;
    # H1 = N J1 w_b^2 / (2 S_B N_g^2) = 3 x 565,983 x 142,122 / (2 x 1.68e6 x 39,125.7) = 1.8356 s;
    # K_pu = N K_LSS / N_g^2 / (S_B / w_b) = 3 x 1.6265e8 / 39,125.7 / 4456.3 = 2.7986 (9.3: 2.798)
    n_g = W_B / (18.2 * 2 * math.pi / 60)
    h1, h2, k_pu, d_pu = drive_train_pu_from_physical(565_983, 1_417_247, 1.6265e8, 0.0, 3, n_g, 1.68e6)
    assert h1 == pytest.approx(1.8356, abs=2e-4)
    assert h2 == pytest.approx(1.532, abs=5e-4)
    assert k_pu == pytest.approx(2.7986, abs=2e-4)
    assert d_pu == 0.0
    # blade damping D_LSS = 1e6 N m s/rad per blade (the data files have none): D_pu = N D w_b^2 / (N_g^2 S_B)
    # = 3 x 1e6 x 142,122.3 / (39,125.71 x 1.68e6) = 4.263669e11 / 6.573119e10 = 6.48652
    *_, d_pu = drive_train_pu_from_physical(565_983, 1_417_247, 1.6265e8, 1.0e6, 3, n_g, 1.68e6)
    assert d_pu == pytest.approx(6.48652, rel=2e-6)


def test_gearbox_and_hub_inertias_add_to_the_hub_side(generator):
    # docs/model.md 2.3: J2 = N J_root + J_hub + J_gear + n_gb^2 J_gen; the data have J_gear = 0: 1e5 kg m^2
    # of gearing adds exactly 1e5 to J2 and nothing to J1
    t = turbine(50)
    geared = dataclasses.replace(t, drive_train_physical=dataclasses.replace(t.drive_train_physical,
                                                                            gearbox_inertia_kgm2=1.0e5))
    plain, more = mechanical_inertias(t, generator), mechanical_inertias(geared, generator)
    assert more.j2_lss_kgm2 - plain.j2_lss_kgm2 == pytest.approx(1.0e5, rel=1e-9)
    assert more.j1_lss_kgm2 == plain.j1_lss_kgm2


# =============================================================================== (c) steady state
# docs/model.md 5 table (operating-point rule, V = 1 pu at the terminals, 50 % break, 1.68 MVA base)
STEADY = [  # v [m/s], P_aero [MW], slip [%], P_e [MW], Q absorbed [pu]
    (15.0, 1.500, -0.9825, 1.4778, 0.4079),
    (14.0, 1.438, -0.9405, 1.4176, 0.3956),
    (12.0, 1.191, -0.7749, 1.1769, 0.3521),
    (11.0, 1.031, -0.6692, 1.0203, 0.3284),
    (8.0, 0.485, -0.3137, 0.4822, 0.2732),
]


@pytest.fixture(scope="module")
def steady(generator):
    winds = np.array([row[0] for row in STEADY])
    t = turbine(50)
    p = wg.build_params([wg.DeviceSpec(f"d{k}", "1", "two_inertia", 1, t, generator) for k in range(len(winds))])
    p_aero = wg.aerodynamic_power_pu(winds, p)
    v = np.ones(len(winds), dtype=complex)
    x0, s_out = wg.initial_state(v, p_aero, p)
    u = wg.DeviceInputs(p_aero, np.zeros(len(winds)), winds)
    return dict(p=p, p_aero=p_aero, x0=x0, s_out=s_out, v=v, u=u)


def test_aerodynamic_power_of_the_table(steady):
    # 15 m/s by hand: A = pi 33.45^2 = 3515.14 m^2, W_T = 18.2 x 2 pi / 60 = 1.905900 rad/s,
    # lambda = 33.45 x 1.9059 / 15 = 4.25016, Cp = 0.2064 + (0.00016/0.30)(0.2430 - 0.2064) = 0.206420,
    # P = 0.5 x 1.225 x 3515.14 x 15^3 x 0.206420 = 1.49993 MW (docs/model.md 5: 1.500)
    assert steady["p_aero"][0] * S_B_MVA == pytest.approx(1.49993, rel=2e-5)
    for (v, p_aero_mw, *_), got in zip(STEADY, steady["p_aero"] * S_B_MVA):
        assert got == pytest.approx(p_aero_mw, rel=1e-3), v


@pytest.mark.parametrize("k", range(len(STEADY)))
def test_steady_state_table(steady, k):
    v, _, slip_pct, p_e_mw, q_abs_pu = STEADY[k]
    x0, s_out = steady["x0"], steady["s_out"]
    slip = 1.0 - x0[wg.W2, k]
    assert 100 * slip == pytest.approx(slip_pct, abs=0.005), v            # 0.005 % absolute
    assert s_out[k].real * S_B_MVA == pytest.approx(p_e_mw, rel=1e-3), v  # 0.1 %
    assert -s_out[k].imag == pytest.approx(q_abs_pu, rel=5e-3), v         # 0.5 %
    assert x0[wg.W1, k] == x0[wg.W2, k]                                   # docs/model.md 2.4: w1 = w2 = 1 - s0


def test_steady_state_invariants(steady, generator):
    p, x0, u, v = steady["p"], steady["x0"], steady["u"], steady["v"]
    out = wg.outputs(x0, v, u, p)
    s = out["slip"]
    te = out["electrical_torque_pu"]
    # docs/model.md 2.4: P_aero = T_e (1 - s) in steady state
    np.testing.assert_allclose(te * (1.0 - s), steady["p_aero"], rtol=1e-10)
    # T_w = T_e (the D term is zero) and shaft twist = T_e / K_pu (docs/model.md 2.4)
    np.testing.assert_allclose(out["aero_torque_pu"], te, rtol=1e-10)
    np.testing.assert_allclose(out["shaft_twist_rad"], te / p.drive.k_pu, rtol=1e-12)
    # MW and Mvar on the 1.68 MVA rating: the table's P_e [MW] and Q absorbed [pu] x 1.68
    np.testing.assert_allclose(out["p_mw"], [row[3] for row in STEADY], rtol=1e-3)
    np.testing.assert_allclose(out["q_mvar"], [-row[4] * S_B_MVA for row in STEADY], rtol=5e-3)
    # electrical output = P_aero - copper losses (docs/model.md 5): stator R_s |i|^2 and rotor R_r |i_r|^2
    # with i_r from the flux linkages: psi_r = -j (X_r + X_m)/X_m E', i_r = (psi_r - X_m i)/(X_r + X_m)
    i = out["i_re_pu"] + 1j * out["i_im_pu"]
    e = out["e_d_pu"] + 1j * out["e_q_pu"]
    g = generator
    i_r = rotor_current(e, i, g.xm_pu, g.xr_pu)
    losses = g.rs_pu * abs(i) ** 2 + g.rr_pu * abs(i_r) ** 2
    np.testing.assert_allclose(out["p_pu"] + losses, steady["p_aero"], rtol=1e-9)
    # rotor copper loss = s x air-gap power (motor convention: s < 0, T_e,motor = -T_e < 0)
    np.testing.assert_allclose(g.rr_pu * abs(i_r) ** 2, s * (-te), rtol=1e-9)


@pytest.mark.parametrize("model", ["two_inertia", "one_inertia"])
def test_derivatives_zero_at_initial_state(generator, model):
    winds = np.array([row[0] for row in STEADY])
    p = wg.build_params([wg.DeviceSpec(f"d{k}", "1", model, 1, turbine(50), generator) for k in range(len(winds))])
    p_aero = wg.aerodynamic_power_pu(winds, p)
    v = np.ones(len(winds), dtype=complex)
    x0, _ = wg.initial_state(v, p_aero, p)
    dx = wg.derivatives(x0, v, wg.DeviceInputs(p_aero, np.zeros(len(winds)), winds), p)
    for row in (wg.W1, wg.W2, wg.E_D, wg.E_Q):
        assert np.max(np.abs(dx[row])) < 1e-9, wg.STATE_NAMES[row]
    assert np.max(np.abs(dx[wg.THETA1] - dx[wg.THETA2])) < 1e-9          # shaft twist constant
    # the angles themselves advance at the slip speed in the synchronous frame: w_b (w - 1) = -s w_b
    np.testing.assert_allclose(dx[wg.THETA2], W_B * (x0[wg.W2] - 1.0), rtol=1e-12)


# =============================================================================== (d) flat run
FLAT_FIELDS = ("generator_speed_pu", "blade_tip_speed_pu", "e_d_pu", "e_q_pu", "shaft_twist_rad",
               "p_pu", "q_pu", "slip", "electrical_torque_pu", "v_pu")


@pytest.mark.parametrize("network, bus, wind, v_terminal", [
    ("infinite_bus", "1", 15.0, 1.0),             # terminals on the 1.0 pu infinite bus (docs/model.md 10)
    ("infinite_bus_xe0065", "gen", 12.0, 0.976),  # docs/model.md 12: |V_t| = 0.976 behind X_e at 12 m/s
])
def test_run_without_events_stays_flat(tmp_path, network, bus, wind, v_terminal):
    # example 1 (and the X_e = 0.065 case) without events: every recorded state stays at its
    # initial value (a steady state of the model, docs/model.md 2.4 / 5) within 1e-9 over 5 s
    path = tmp_path / "flat.yaml"
    path.write_text(f"""scenario:
  name: flat_{network}
  network: {CONFIG / 'networks' / (network + '.yaml')}
  duration_s: 5.0
  devices:
    - {{name: wt01, bus: "{bus}", model: two_inertia, turbine: {CONFIG / 'turbines' / 'windpact_break50.yaml'},
       generator: {GENERATOR}, wind_mps: {wind}}}
""")
    run = simulate(load_scenario(path))
    assert len(run.step) == 1201 and np.all(run.stage == 0)              # 5 s / (1/240 s) + 1 records
    assert run.t_s[-1] == pytest.approx(5.0)
    assert run.devices["v_pu"][0, 0] == pytest.approx(v_terminal, abs=5e-4)
    for name in FLAT_FIELDS:
        a = run.devices[name][:, 0]
        assert np.max(np.abs(a - a[0])) < 1e-9, name


# =============================================================================== (e) modes
# docs/model.md 12 table: (frequency Hz, damping ratio) of the oscillatory modes, high to low
MODES_12 = [
    ("example1_infinite_bus", [(4.87, 0.16), (1.98, 0.48)]),
    ("example1_one_inertia", [(2.07, 0.67)]),
    ("xe0065_two_inertia", [(4.70, 0.10), (1.76, 0.47)]),
    ("xe0065_one_inertia", [(1.90, 0.60)]),
    ("example2_break43", [(5.26, 0.18), (1.86, 0.44)]),
    ("example2_break56", [(4.60, 0.14), (2.05, 0.51)]),
]


@pytest.mark.parametrize("name, expected", MODES_12, ids=[m[0] for m in MODES_12])
def test_modes_of_section_12(name, expected):
    """Error budget: the table prints 0.01 Hz and 0.01 in damping ratio (rounding +-0.005) and was
    computed at an operating point that moves the modes by less than 0.1 % (docs/model.md 12), so a
    mode may differ by 0.005 Hz + 0.1 % of f and 0.006 in zeta. Measured over the ten modes: at
    most 0.0056 Hz (example 1 one-inertia, 2.0756 Hz: the table's 2.07 is what a linearisation with
    the wind torque held constant gives, 2.066 Hz; test_one_inertia_limit.py derives the 2.0756 Hz
    pair by hand) and 0.0041 in zeta."""
    a, labels = linearise(load_scenario(SCENARIOS / f"{name}.yaml"))
    osc = sorted([m for m in modes(a, labels) if m.frequency_hz > 0.1], key=lambda m: -m.frequency_hz)
    assert len(osc) == len(expected), [(m.frequency_hz, m.damping_ratio) for m in osc]
    for m, (f_hz, zeta) in zip(osc, expected):
        assert m.frequency_hz == pytest.approx(f_hz, abs=0.005 + 1e-3 * f_hz)
        assert m.damping_ratio == pytest.approx(zeta, abs=0.006)
    # every mode is stable (the angle reference is the one zero eigenvalue)
    assert all(m.eigenvalue.real < 1e-6 for m in modes(a, labels))


# =============================================================================== (f) accuracy
@pytest.fixture(scope="module")
def runs():
    """Lockstep at h = 1/240 s and 1/480 s and the DAE reference, for both fault cases."""
    out = {}
    for name in ("example1_infinite_bus", "xe0065_two_inertia"):
        sc = load_scenario(SCENARIOS / f"{name}.yaml")
        assert sc.h == pytest.approx(1.0 / 240.0)
        out[name] = dict(scenario=sc, lock=simulate(sc), ref=simulate_reference(sc),
                         half=simulate(sc, h=1.0 / 480.0))
    return out


def p_error_fraction(run, ref):
    """max |P - P_ref| over records with the same (step, stage) / post-fault peak |P_ref - P_ref(0)|."""
    assert np.array_equal(run.step, ref.step) and np.array_equal(run.stage, ref.stage)
    p, p_ref = run.devices["p_pu"][:, 0], ref.devices["p_pu"][:, 0]
    peak = np.max(np.abs(p_ref[ref.t_s > 1.0] - p_ref[0]))
    return np.max(np.abs(p - p_ref)) / peak, peak


def half_step_on_common_records(half, ref):
    """The h/2 run's records at the reference's (step, stage): step 2k of h/2 is step k of h."""
    where = {(int(k), int(st)): j for j, (k, st) in enumerate(zip(half.step, half.stage))}
    idx = [where[(2 * int(k), int(st))] for k, st in zip(ref.step, ref.stage)]
    assert np.allclose(half.t_s[idx], ref.t_s, atol=1e-12)
    return types.SimpleNamespace(step=ref.step, stage=ref.stage, t_s=ref.t_s,
                                 devices={"p_pu": half.devices["p_pu"][idx]})


# Error budget of the lockstep at h = 1/240 s against the DAE reference (Radau), max |P - P_ref| over
# the post-fault peak deviation: measured 4.41e-6 (example 1) and 3.95e-6 (X_e = 0.065); halving h
# divides it by 16 (the next test), so it is the lockstep's own fourth-order error and the
# reference's is below 2.7e-7. Limits: 5x and 4.8x the measured errors.
@pytest.mark.parametrize("name, limit", [("example1_infinite_bus", 2.2e-5), ("xe0065_two_inertia", 1.9e-5)])
def test_lockstep_against_dae_reference(runs, name, limit):
    r = runs[name]
    err, peak = p_error_fraction(r["lock"], r["ref"])
    print(f"\n{name}: h = 1/240 s, max |P - P_ref| = {err:.3e} of the post-fault peak deviation {peak:.4f} pu")
    # the event steps have both a stage-0 and a stage-2 record (fault on and off)
    assert np.sum(r["lock"].stage == 2) == 2
    assert err <= limit


@pytest.mark.parametrize("name", ["example1_infinite_bus", "xe0065_two_inertia"])
def test_halving_h_reduces_the_error(runs, name):
    r = runs[name]
    err1, _ = p_error_fraction(r["lock"], r["ref"])
    err2, _ = p_error_fraction(half_step_on_common_records(r["half"], r["ref"]), r["ref"])
    ratio = err1 / err2
    print(f"\n{name}: error h = 1/240: {err1:.3e}, h = 1/480: {err2:.3e}; ratio {ratio:.2f}, "
          f"observed order {math.log2(ratio):.2f}")
    # both halves step with classical RK4 and exchange at its stages: fourth order, ratio 2^4 = 16.
    # Measured 16.10 and 16.02 (orders 4.01, 4.00). The reference's own error (< 2.7e-7) enters err2:
    # at a tenth of err2 it would move the order by 0.15. Limits: order 3.7 to 4.3.
    assert 3.7 <= math.log2(ratio) <= 4.3


# =============================================================================== (g) energy
def rotor_current(e, i, xm, xr):
    """Rotor current of the flux model behind eq. (6) (motor convention, pu).

    With stator transients neglected, E' = j (X_m / X_rr) psi_r (X_rr = X_r + X_m) and
    psi_r = X_m i + X_rr i_r, so psi_r = -j (X_rr / X_m) E' and i_r = (psi_r - X_m i) / X_rr.
    (Substituting into the rotor circuit 0 = R_r i_r + (1/w_b) dpsi_r/dt + j s psi_r gives
    exactly eq. (6a) with T0' = X_rr/(w_b R_r) and X - X' = X_m^2 / X_rr.)
    """
    xrr = xm + xr
    psi_r = -1j * (xrr / xm) * e
    return (psi_r - xm * i) / xrr


def pieces(run):
    """Index ranges integrated separately: a stage-2 record (after a switch) starts a new piece,
    the stage-0 record at the same time ends the previous one."""
    cuts = list(np.flatnonzero(run.stage == 2)) + [len(run.step)]
    out, start = [], 0
    for c in cuts:
        out.append(np.arange(start, c))
        start = c
    return out


def integral(y, t, parts):
    """Trapezoid rule, piecewise."""
    return sum(np.trapezoid(y[p], t[p]) for p in parts)


def stieltjes(i_r, psi_r, parts):
    """integral of (1/w_b) Re(conj(i_r) dpsi_r) by the trapezoid rule on psi_r increments."""
    total = 0.0
    for p in parts:
        i_mid = 0.5 * (i_r[p][1:] + i_r[p][:-1])
        total += np.sum(np.real(np.conj(i_mid) * np.diff(psi_r[p]))) / W_B
    return total


@pytest.mark.parametrize("name, p_aero_mw", [("example1_infinite_bus", 1.500), ("xe0065_two_inertia", 1.191)])
def test_energy_balance(runs, generator, name, p_aero_mw):
    """Power balance of the model, integrated over the run (pu-seconds on the device base).

    Mechanical (eq. 1 in the pu form of docs/model.md 2.4, D = 0, no brake): multiplying the w1 and
    w2 equations by w1 and w2 and adding, with d(theta1 - theta2)/dt = w_b (w1 - w2):
        T_w w1 - T_e w2 = d/dt [H1 w1^2 + H2 w2^2 + K_pu (theta1 - theta2)^2 / (2 w_b)]
    Electrical, stator (eq. 6c, V = E' + (R_s + jX') i, motor convention current i):
        Re(V conj i) = R_s |i|^2 + Re(E' conj i)  ->  T_e = P_e + R_s |i|^2 (generator convention)
    Electrical, rotor (the rotor circuit behind eq. 6a, see rotor_current; real part of its
    product with conj(i_r); Im(psi_r conj i_r) = X_m Im(i conj i_r) = T_e,motor):
        s T_e,motor = -s T_e = R_r |i_r|^2 + (1/w_b) Re(conj(i_r) dpsi_r/dt)
    The last term is the rotor field's power; with stator transients neglected it is not the
    derivative of a stored energy, so it is integrated as a Stieltjes sum on the recorded psi_r.
    With T_e w2 = T_e - s T_e and T_w w1 = P_aero:
        int P_aero = int P_e + int R_s|i|^2 + int R_r|i_r|^2 + int (1/w_b) Re(conj i_r dpsi_r) + dW_mech
    """
    r = runs[name]
    run, sc = r["lock"], r["scenario"]
    g = generator
    drive = wg.build_params(sc.devices).drive
    h1, h2, k_pu = drive.h1_s[0], drive.h2_s[0], drive.k_pu[0]
    d = {key: val[:, 0] for key, val in run.devices.items()}
    t = run.t_s
    parts = pieces(run)
    assert len(parts) == 3                                     # before, during, after the fault
    i = d["i_re_pu"] + 1j * d["i_im_pu"]
    e = d["e_d_pu"] + 1j * d["e_q_pu"]
    psi_r = -1j * ((g.xm_pu + g.xr_pu) / g.xm_pu) * e
    i_r = rotor_current(e, i, g.xm_pu, g.xr_pu)
    w1, w2, twist = d["blade_tip_speed_pu"], d["generator_speed_pu"], d["shaft_twist_rad"]
    te, s = d["electrical_torque_pu"], d["slip"]

    e_aero = integral(d["p_aero_mw"] / S_B_MVA, t, parts)
    e_tw = integral(d["aero_torque_pu"] * w1, t, parts)
    e_te_w2 = integral(te * w2, t, parts)
    e_pe = integral(d["p_pu"], t, parts)
    e_stator = integral(g.rs_pu * abs(i) ** 2, t, parts)
    e_rotor = integral(g.rr_pu * abs(i_r) ** 2, t, parts)
    e_field = stieltjes(i_r, psi_r, parts)
    e_slip = integral(-s * te, t, parts)
    kinetic = h1 * w1**2 + h2 * w2**2 + k_pu * twist**2 / (2 * W_B)
    d_mech = kinetic[-1] - kinetic[0]

    mech = e_tw - e_te_w2 - d_mech
    rotor = e_slip - e_rotor - e_field
    total = e_aero - (e_pe + e_stator + e_rotor + e_field + d_mech)
    print(f"\n{name} [pu s]: int P_aero {e_aero:.6f}, int P_e {e_pe:.6f}, stator Cu {e_stator:.6f}, "
          f"rotor Cu {e_rotor:.6f}, rotor field {e_field:.6f}, d(kinetic + spring) {d_mech:.3e}; "
          f"residuals / int P_aero: mechanical {mech / e_aero:.2e}, rotor {rotor / e_aero:.2e}, "
          f"total {total / e_aero:.2e} (without the field term {(total + e_field) / e_aero:.2e})")

    # P_aero is held (no wind change): int P_aero = P_aero x 5 s with the docs/model.md 5 table power
    assert e_aero == pytest.approx(p_aero_mw / S_B_MVA * 5.0, rel=1e-3)
    assert e_tw == pytest.approx(e_aero, rel=1e-12)             # T_w w1 = P_aero (eq. 4)
    # stator identity at every record (algebraic, eq. 6c)
    np.testing.assert_allclose(te, d["p_pu"] + g.rs_pu * abs(i) ** 2, rtol=0, atol=1e-12)
    # Error budget: the integrals are trapezoid sums over the recorded steps (h = 1/240 s), second
    # order in h on each smooth piece; measured residuals / int P_aero: mechanical 3.9e-6 and 3.0e-6,
    # rotor 8.0e-6 and 6.8e-6, total 1.18e-5 and 9.8e-6 (example 1, X_e = 0.065). Limits 5x the
    # larger case's; a missing term is 100x that (the field term alone is 2.9e-3).
    for residual, limit in ((mech, 2e-5), (rotor, 4e-5), (total, 5.9e-5)):
        assert abs(residual) <= limit * e_aero
