"""50 Hz systems and any system MVA base (grid_bus.per_unit, docs/model.md 1), checked against
numbers worked out here, independently of the emulator's code:

1. A synchronous machine on an infinite bus through X_e, with x_d = x'_d = x"_d + 1e-9 and
   x_q = x'_q = x"_q + 1e-9 (so that its flux behind x" stays constant: the classical machine),
   no exciter, no governor, D = 0: its swing mode is w_n^2 = w_b P_s / (2 H), P_s = |E"| |V| cos
   delta" / (x" + X_e) from the power flow worked by hand, at w_b = 2 pi 50 and 2 pi 60 (so
   f_50 / f_60 = sqrt(50/60)); `eig` against it.
2. One two-inertia turbine (drive train in pu) with its terminals on a 1 pu infinite bus at
   50 Hz: the steady-state slip from the torque balance T_e(s)(1 - s) = P_aero solved here from
   the equivalent circuit (docs/model.md 6), and the modes of the 6th-order model of docs/model.md
   2.4 and 6 linearised here (the equations written out below with w_b = 2 pi 50) against
   `eig`; the same check at 60 Hz gives docs/model.md 12's 4.87 Hz and 1.98 Hz.
3. The physical turbine data at 50 Hz: H1 is the 60 Hz value (the blade tips' 0.5 J W_T^2 / S_B
   does not depend on f), the generator rotor's share of H2 scales with (50/60)^2, and eq. (2)
   keeps the free-free frequency at the file's 4.0 Hz.
4. Example 3 (a turbine and four machines) on a 1000 MVA base, the 100 MVA case rescaled here
   (impedances x 10, admittances and powers / 10): the same MW, Mvar, voltages, speeds and modes
   (1e-9).
5. The frequency and base reach the live device nodes (params file), the scenario refuses 60 Hz
   cycles in a 50 Hz case, a 55 Hz case names the allowed values.
6. The park equivalent of two identical turbines on a 50 Hz, 1000 MVA case is one of them.
"""
import dataclasses
import math
import pathlib

import numpy as np
import pytest
from scipy.optimize import brentq

from grid_bus.network.case import load_case
from grid_bus.schema import ConfigError
from grid_bus.yaml_text import flow
from wind_emulator.model import wind_generator as wg
from wind_emulator.model.drive_train import two_inertia_natural_frequency_hz
from wind_emulator.model.turbine import drive_train_pu_values, load_generator, load_turbine
from wind_emulator.scenario import load_scenario
from wind_emulator.simulator import simulate
from wind_emulator.small_signal import linearise, modes

ROOT = pathlib.Path(__file__).resolve().parents[1]
CONFIG = ROOT / "config"
TURBINE = CONFIG / "turbines" / "windpact_break50.yaml"
GENERATOR = CONFIG / "generators" / "ig_1p68.yaml"


def oscillatory(path, f_min=0.1):
    a, labels = linearise(load_scenario(path))
    return sorted((m for m in modes(a, labels) if m.frequency_hz > f_min), key=lambda m: m.frequency_hz)


# ------------------------------------------------------------------ 1. a classical machine on an infinite bus
X_E, P_SYS, S_M, H = 0.1, 5.0, 900.0, 6.5     # X_e [pu, 100 MVA], P [pu, 100 MVA], machine [MVA], H [s]
XPP = 0.25                                      # x" [pu, machine base]


def machine_case(tmp_path, f_hz):
    x = XPP + 1e-9
    net = tmp_path / f"smib_{f_hz:g}.yaml"
    net.write_text(f"""network:
  name: smib_{f_hz:g}
  frequency_hz: {f_hz}
  buses:
    - {{id: "1", base_kv: 20.0, type: infinite, v_pu: 1.0}}
    - {{id: "2", base_kv: 20.0, type: pv, v_pu: 1.0, p_gen_pu: {P_SYS}}}
  branches:
    - {{id: "L", from_bus: "2", to_bus: "1", r_pu: 0.0, x_pu: {X_E}}}
  machines:
    - {{name: G, bus: "2", mva: {S_M}, xl_pu: 0.1, ra_pu: 0.0, xd_pu: {x!r}, xd_tr_pu: {x!r}, xd_st_pu: {XPP},
       td0_tr_s: 8.0, td0_st_s: 0.03, xq_pu: {x!r}, xq_tr_pu: {x!r}, xq_st_pu: {XPP}, tq0_tr_s: 0.4,
       tq0_st_s: 0.05, h_s: {H}}}
""")
    sc = tmp_path / f"smib_{f_hz:g}_scenario.yaml"
    sc.write_text(f"scenario:\n  name: smib_{f_hz:g}\n  network: {net.name}\n  duration_s: 1.0\n  devices: []\n")
    return sc


def classical_swing_hz(f_hz):
    """The hand-worked swing mode: V_t = 1 at angle theta with sin(theta) = P X_e (|V_t| = |V_inf| = 1),
    I = (V_t - 1) / (j X_e), E" = V_t + j x"_sys I, P_s = |E"| cos(delta") / (x"_sys + X_e) [pu, 100 MVA],
    on the machine base x 100/900; w_n^2 = 2 pi f P_s / (2 H)."""
    theta = math.asin(P_SYS * X_E)
    vt = complex(math.cos(theta), math.sin(theta))
    i = (vt - 1.0) / (1j * X_E)
    xpp_sys = XPP * 100.0 / S_M
    e = vt + 1j * xpp_sys * i
    p_s = abs(e) * math.cos(math.atan2(e.imag, e.real)) / (xpp_sys + X_E) * 100.0 / S_M
    return math.sqrt(2.0 * math.pi * f_hz * p_s / (2.0 * H)) / (2.0 * math.pi)


def test_the_swing_mode_of_a_classical_machine_scales_with_the_square_root_of_w_s(tmp_path):
    got = {}
    for f_hz in (50.0, 60.0):
        (m,) = oscillatory(machine_case(tmp_path, f_hz))
        want = classical_swing_hz(f_hz)
        print(f"{f_hz:g} Hz system: eig {m.frequency_hz:.9f} Hz zeta {m.damping_ratio:.2e}, by hand {want:.9f} Hz")
        assert m.frequency_hz == pytest.approx(want, rel=1e-6)
        assert abs(m.damping_ratio) < 1e-6
        got[f_hz] = m.frequency_hz
    assert got[50.0] / got[60.0] == pytest.approx(math.sqrt(50.0 / 60.0), rel=1e-6)


# ------------------------------------------------------------------ 2. a turbine on an infinite bus at 50 Hz
H1, H2, K_PU = 1.8356302633599715, 1.5321676860975817, 2.798492040021661     # docs/model.md 9.3, f = 0.50
WIND = 15.0


def pu_turbine_case(tmp_path, f_hz):
    """The windpact_break50 rotor with its drive train given in pu, on a 1 pu infinite bus at f_hz."""
    text = TURBINE.read_text()
    text = text[:text.index("  drive_train_physical:")] + (
        f"  drive_train_pu: {{h1_s: {H1!r}, h2_s: {H2!r}, k_pu: {K_PU!r}, d_pu: 0.0}}\n")
    (tmp_path / "t.yaml").write_text(text)
    (tmp_path / "n.yaml").write_text(f"network:\n  name: inf_{f_hz:g}\n  frequency_hz: {f_hz}\n  buses:\n"
                                     "    - {id: \"1\", base_kv: 0.69, type: infinite, v_pu: 1.0}\n")
    sc = tmp_path / f"inf_{f_hz:g}.yaml"
    sc.write_text(f"scenario:\n  name: inf_{f_hz:g}\n  network: n.yaml\n  duration_s: 1.0\n  devices:\n"
                  f"    - {{name: wt, bus: \"1\", turbine: t.yaml, generator: {GENERATOR}, wind_mps: {WIND}}}\n")
    return sc


CIRCUIT = dict(rs=0.0048, xs=0.090, xm=3.80, rr=0.0104, xr=0.090)       # config/generators/ig_1p68.yaml


def p_aero_pu():
    """0.5 rho pi R^2 v^3 Cp(lambda) / S_B at 18.2 rpm (docs/model.md 5), the table read here."""
    t = load_turbine(TURBINE)
    r = 1.75 + 31.7
    lam = r * 18.2 * 2 * math.pi / 60.0 / WIND
    cp = np.interp(lam, t.cp_table.tip_speed_ratio, t.cp_table.cp)
    return 0.5 * 1.225 * math.pi * r**2 * WIND**3 * cp / 1.68e6


def circuit_current(s, v=1.0):
    """Motor current of the equivalent circuit at slip s: i = V / (R_s + jX_s + jX_m || (R_r/s + jX_r))."""
    c = CIRCUIT
    rotor = c["rr"] / s + 1j * c["xr"]
    return v / (c["rs"] + 1j * c["xs"] + 1j * c["xm"] * rotor / (1j * c["xm"] + rotor))


def slip_by_hand():
    """s0 < 0 of T_e(s) (1 - s) = P_aero, T_e = -Re{E' conj(i)}, E' = V - (R_s + jX') i."""
    c = CIRCUIT
    x_tr = c["xs"] + c["xm"] * c["xr"] / (c["xm"] + c["xr"])

    def excess(s):
        i = circuit_current(s)
        e = 1.0 - (c["rs"] + 1j * x_tr) * i
        return -(e * np.conj(i)).real * (1.0 - s) - p_aero_pu()
    return brentq(excess, -0.05, -1e-6, xtol=1e-15)


def rhs_by_hand(x, w_b, p_aero):
    """docs/model.md 2.4 and 6 written out: theta1, w1, theta2, w2, E'_d, E'_q at V = 1."""
    c = CIRCUIT
    th1, w1, th2, w2, ed, eq = x
    big_x = c["xs"] + c["xm"]
    x_tr = c["xs"] + c["xm"] * c["xr"] / (c["xm"] + c["xr"])
    t0 = (c["xr"] + c["xm"]) / (w_b * c["rr"])
    e = complex(ed, eq)
    i = (1.0 - e) / (c["rs"] + 1j * x_tr)
    te = -(e.real * i.real + e.imag * i.imag)
    shaft = K_PU * (th1 - th2)
    s = 1.0 - w2
    return np.array([w_b * (w1 - 1.0), (p_aero / w1 - shaft) / (2 * H1), w_b * (w2 - 1.0), (shaft - te) / (2 * H2),
                     -(ed + (big_x - x_tr) * i.imag) / t0 + s * w_b * eq,
                     -(eq - (big_x - x_tr) * i.real) / t0 - s * w_b * ed])


def modes_by_hand(f_hz):
    """Oscillatory eigenvalues of the hand linearisation at the hand steady state (central differences)."""
    w_b = 2 * math.pi * f_hz
    s0, p = slip_by_hand(), p_aero_pu()
    c = CIRCUIT
    i = circuit_current(s0)
    e = 1.0 - (c["rs"] + 1j * (c["xs"] + c["xm"] * c["xr"] / (c["xm"] + c["xr"]))) * i
    te = -(e * np.conj(i)).real
    x0 = np.array([te / K_PU, 1.0 - s0, 0.0, 1.0 - s0, e.real, e.imag])
    f0 = rhs_by_hand(x0, w_b, p)
    assert np.max(np.abs(np.r_[f0[0] - f0[2], f0[1], f0[3:]])) < 1e-9     # a steady state (the angles turn together)
    a = np.empty((6, 6))
    for k in range(6):
        dx = np.zeros(6)
        dx[k] = 1e-7
        a[:, k] = (rhs_by_hand(x0 + dx, w_b, p) - rhs_by_hand(x0 - dx, w_b, p)) / 2e-7
    lam = np.linalg.eigvals(a)
    return sorted(lam[lam.imag > 0.1], key=lambda z: z.imag)


def test_a_turbine_on_a_50_hz_infinite_bus_has_the_hand_worked_slip_and_modes(tmp_path):
    sc_path = pu_turbine_case(tmp_path, 50.0)
    sc = load_scenario(sc_path)
    r = simulate(sc, duration_s=0.25)
    slip = np.asarray(r.devices["slip"])[:, 0]
    s0 = slip_by_hand()
    assert s0 == pytest.approx(-0.009825, abs=5e-7)                     # docs/model.md 5: -0.9825 % at 15 m/s
    assert slip[0] == pytest.approx(s0, rel=1e-9)                       # the same in pu at 50 Hz as at 60 Hz
    assert np.max(np.abs(slip - slip[0])) < 1e-12                       # a steady state: nothing moves
    got = oscillatory(sc_path)
    want = modes_by_hand(50.0)
    assert len(got) == len(want) == 2
    for g, w in zip(got, want):
        print(f"50 Hz: eig {g.eigenvalue:.6f} ({g.frequency_hz:.6f} Hz) | by hand {w:.6f} ({w.imag / 2 / math.pi:.6f} Hz)")
        assert g.eigenvalue == pytest.approx(w, rel=1e-6)
    # the same hand model at 60 Hz is docs/model.md 12's example 1 (4.87 Hz, 1.98 Hz) and eig's
    at60 = [w.imag / (2 * math.pi) for w in modes_by_hand(60.0)]
    assert at60 == pytest.approx([1.98, 4.87], abs=0.005)
    assert [m.frequency_hz for m in oscillatory(pu_turbine_case(tmp_path, 60.0))] == pytest.approx(at60, rel=1e-6)
    # the free-free drive-train mode (T_e frozen), eq. (2) inverted: sqrt(w_b K (1/2H1 + 1/2H2)) / 2 pi
    ff50 = math.sqrt(2 * math.pi * 50 * K_PU * (1 / (2 * H1) + 1 / (2 * H2))) / (2 * math.pi)
    assert two_inertia_natural_frequency_hz(H1, H2, K_PU, 2 * math.pi * 50) == pytest.approx(ff50, rel=1e-15)
    assert ff50 == pytest.approx(4.0 * math.sqrt(50 / 60), rel=1e-4)   # K_PU is the 4.0 Hz stiffness at 60 Hz


# ------------------------------------------------------------------ 3. the physical turbine data at 50 Hz
def test_physical_turbine_data_at_50_hz():
    t, g = load_turbine(TURBINE), load_generator(GENERATOR)
    w50, w60 = 2 * math.pi * 50, 2 * math.pi * 60
    h1_50, h2_50, k_50, _ = drive_train_pu_values(t, g, w50)
    h1_60, h2_60, _, _ = drive_train_pu_values(t, g, w60)
    h_gen = lambda w_b: 0.5 * 53.036 * (w_b / 2) ** 2 / 1.68e6           # generator rotor on its own shaft, p = 2
    assert h_gen(w60) == pytest.approx(0.561, abs=5e-4)                 # docs/model.md 9.4
    assert h1_50 == pytest.approx(h1_60, rel=1e-12)
    assert h2_50 == pytest.approx(h2_60 - h_gen(w60) + h_gen(w50), rel=1e-12)
    assert two_inertia_natural_frequency_hz(h1_50, h2_50, k_50, w50) == pytest.approx(4.0, rel=1e-12)


# ------------------------------------------------------------------ 4. a 1000 MVA base
def rescaled_network(case, k):
    """The case on the base k x case.base_mva: z x k; y, p, q / k (a pv bus's Q limits too, unless they
    are the 'no limit' default); machines keep their own base."""
    def scaled(obj, fields):
        out = {}
        for f in dataclasses.fields(obj):
            v = getattr(obj, f.name)
            if f.name in fields and not (f.name.startswith("q_m") and v == f.default):
                v = v * k if fields[f.name] == "z" else v / k
            out[f.name] = v
        return dataclasses.replace(obj, **out)
    z = {"r_pu": "z", "x_pu": "z"}
    lines = ["network:", f"  name: {case.name}_x{k:g}", f"  base_mva: {case.base_mva * k!r}", "  buses:"]
    lines += [f"    - {flow(scaled(b, {'p_gen_pu': 'y', 'q_min_pu': 'y', 'q_max_pu': 'y'}))}" for b in case.buses]
    lines += ["  branches:"] + [f"    - {flow(scaled(b, {**z, 'b_pu': 'y'}))}" for b in case.branches]
    lines += ["  shunts:"] + [f"    - {flow(scaled(s, {'g_pu': 'y', 'b_pu': 'y'}))}" for s in case.shunts]
    lines += ["  loads:"] + [f"    - {flow(scaled(ld, {'p_pu': 'y', 'q_pu': 'y'}))}" for ld in case.loads]
    lines += ["  machines:"] + [f"    - {flow(m)}" for m in case.machines]
    return "\n".join(lines) + "\n"


def test_example_3_on_a_1000_mva_base_is_example_3(tmp_path):
    base = load_scenario(CONFIG / "scenarios" / "example3_two_inertia.yaml")
    (tmp_path / "n1000.yaml").write_text(rescaled_network(base.case, 10.0))
    text = (CONFIG / "scenarios" / "example3_two_inertia.yaml").read_text()
    text = text.replace("../networks/fig7_one_turbine.yaml", "n1000.yaml").replace("../", str(CONFIG) + "/")
    (tmp_path / "ex3_1000.yaml").write_text(text.replace("name: example3_two_inertia", "name: ex3_1000"))
    big = load_scenario(tmp_path / "ex3_1000.yaml")
    assert (base.case.base_mva, big.case.base_mva) == (100.0, 1000.0)
    a, b = simulate(base, duration_s=1.5), simulate(big, duration_s=1.5)
    assert np.array_equal(a.step, b.step) and np.array_equal(a.stage, b.stage)
    assert np.max(np.abs(b.v_bus - a.v_bus)) < 1e-9                                     # pu of each bus's kV
    assert np.max(np.abs(b.s_from * 1000.0 - a.s_from * 100.0)) < 1e-9 * 100            # MW + j Mvar
    for f in ("p_mw", "q_mvar", "generator_speed_pu", "blade_tip_speed_pu", "slip", "shaft_twist_rad"):
        assert np.max(np.abs(np.asarray(b.devices[f]) - np.asarray(a.devices[f]))) < 1e-9, f
    # modes: A is taken by central differences (step 1e-6 of each state), whose rounding error, about
    # 1e-16 / 1e-6 = 1e-10 of an entry, is what the two bases' different round-off shows, and an
    # eigenvalue moves by that times its condition number: a bound of 1e-8 Hz (damping 1e-7) is that
    # noise with room, and a base error (a factor of 10 somewhere) moves modes by far more. Measured
    # on three machines: up to 1.7e-9 Hz (the 0.10 Hz governor mode), 1.03e-9 Hz (1.55 Hz mode),
    # 2.9e-9 Hz (the 1.74 Hz mode, 2026-12-24)
    ma, mb = oscillatory(CONFIG / "scenarios" / "example3_two_inertia.yaml"), oscillatory(tmp_path / "ex3_1000.yaml")
    assert len(ma) == len(mb) == 10
    for x, y in zip(ma, mb):
        assert y.frequency_hz == pytest.approx(x.frequency_hz, abs=1e-8)
        assert y.damping_ratio == pytest.approx(x.damping_ratio, abs=1e-7)


# ------------------------------------------------------------------ 5. how the system reaches everything
def test_the_params_file_gives_each_device_the_system_of_the_network(tmp_path):
    from wind_emulator.live import params_for
    sc = load_scenario(pu_turbine_case(tmp_path, 50.0))
    params = params_for(sc, 1.0, 1.0, 1.0)
    dev = params["/**/wt"]["ros__parameters"]
    assert (dev["system_frequency_hz"], dev["system_base_mva"]) == (50.0, 100.0)
    assert sc.devices[0].system.w_base_rad_s == 2 * math.pi * 50
    assert wg.build_params(sc.devices).packed[wg.W_B, 0] == 2 * math.pi * 50


def test_cycles_are_refused_in_a_50_hz_scenario(tmp_path):
    sc = pu_turbine_case(tmp_path, 50.0)
    sc.write_text(sc.read_text() + "  events:\n    - {kind: apply_fault, target: \"1\", at_s: 0.5, duration_cycles: 5}\n")
    with pytest.raises(ConfigError, match=r"scenario.events\[0\] \(apply_fault '1'\): duration_cycles counts cycles of "
                                          r"60 Hz, but network 'inf_50' is a 50 Hz system; give the time in seconds "
                                          r"\(duration_s\)"):
        load_scenario(sc)


def test_a_case_names_the_frequencies_and_bases_it_allows(tmp_path):
    for field, value, message in (("frequency_hz", 55.0, r"network.frequency_hz = 55 is not one of 50, 60 Hz"),
                                  ("base_mva", 0.0, r"network.base_mva = 0 is outside \[0.1, 100000\] MVA")):
        path = tmp_path / f"{field}.yaml"
        path.write_text(f"network:\n  name: x\n  {field}: {value}\n  buses:\n"
                        "    - {id: \"1\", base_kv: 0.69, type: infinite}\n")
        with pytest.raises(ConfigError, match=message):
            load_case(path)


def test_the_equivalent_of_two_identical_turbines_at_50_hz_on_1000_mva_is_one_of_them(tmp_path):
    """Two identical physical turbines (windpact_break50: J, K, D in SI) behind identical feeders of a
    50 Hz case on a 1000 MVA base lump, by eq. (7), into one device whose pu drive train on the summed
    base is the single turbine's at 50 Hz (identical members: the sums scale with the base), with
    N_g = 2 pi 50 / W_T,rated, a collector Z half a feeder's on the 1000 MVA base, the members'
    mechanical frequency, and a steady state delivering twice one turbine's power."""
    from wind_emulator.equivalent import plan_equivalent, write_equivalent
    w_b = 2 * math.pi * 50.0
    z_feeder = complex(0.5714, 3.4286) * 1000.0 / 100.0 + complex(0.03, 0.06) * 10.0   # pad-mount + line, 1000 MVA
    (tmp_path / "n.yaml").write_text(f"""network:
  name: park_50hz_1000mva
  frequency_hz: 50.0
  base_mva: 1000.0
  buses:
    - {{id: inf, base_kv: 34.5, type: infinite, v_pu: 1.0}}
    - {{id: c, base_kv: 34.5}}
    - {{id: t1, base_kv: 0.69}}
    - {{id: t2, base_kv: 0.69}}
  branches:
    - {{id: park, from_bus: c, to_bus: inf, r_pu: 0.0, x_pu: 2.0}}
    - {{id: f1, from_bus: t1, to_bus: c, r_pu: {z_feeder.real!r}, x_pu: {z_feeder.imag!r}}}
    - {{id: f2, from_bus: t2, to_bus: c, r_pu: {z_feeder.real!r}, x_pu: {z_feeder.imag!r}}}
""")
    (tmp_path / "park.yaml").write_text(f"""scenario:
  name: park50
  network: n.yaml
  duration_s: 0.5
  devices:
    - {{name: a, bus: t1, turbine: {TURBINE}, generator: {GENERATOR}, wind_mps: 12.0}}
    - {{name: b, bus: t2, turbine: {TURBINE}, generator: {GENERATOR}, wind_mps: 12.0}}
""")
    sc = load_scenario(tmp_path / "park.yaml")
    plan = plan_equivalent(sc, collector="parallel")
    (g,) = plan.groups
    one = drive_train_pu_values(load_turbine(TURBINE), load_generator(GENERATOR), w_b)
    assert g.drive_pu == pytest.approx(one, rel=1e-12)
    assert g.gear_ratio == pytest.approx(w_b / (18.2 * 2 * math.pi / 60.0), rel=1e-12)      # 18.2 rpm rated
    assert g.z_collector_pu == pytest.approx(z_feeder / 2, rel=1e-12)
    assert g.equivalent_frequency_hz == pytest.approx(g.members[0].frequency_hz, rel=1e-9)
    assert g.members[0].frequency_hz != pytest.approx(
        plan_equivalent(load_scenario(pu_turbine_case(tmp_path, 60.0)), collector="parallel").groups[0].members[0]
        .frequency_hz, rel=1e-3)                                  # the 50 Hz frequency is not the 60 Hz one
    write_equivalent(plan, tmp_path / "eq.yaml")
    assert "(1000 MVA)" in (tmp_path / "eq_network.yaml").read_text()
    eq = load_scenario(tmp_path / "eq.yaml")
    assert eq.case.system == sc.case.system
    detailed, lumped = simulate(sc, duration_s=0.1), simulate(eq, duration_s=0.1)
    p_detailed = detailed.devices["p_mw"][0].sum()
    assert lumped.devices["p_mw"][0, 0] == pytest.approx(p_detailed, rel=1e-7)   # measured 5e-9: two steady states
    assert lumped.devices["p_mw"][-1, 0] == pytest.approx(detailed.devices["p_mw"][-1].sum(), rel=1e-6)


def test_a_live_run_of_a_50_hz_1000_mva_case_equals_the_offline_run(tmp_path):
    """The device processes take the system from their parameters (live.params_for writes them from
    the network): with the 60 Hz, 100 MVA defaults instead, the live run would differ at once."""
    from test_live import WIND_EMULATOR, assert_bags_agree, grid_log, run_to_end, simulate as simulate_bag
    x_e = 0.065 * 1000.0 / 1.68                       # docs/model.md 12's X_e = 0.065 pu (1.68 MVA) on 1000 MVA
    (tmp_path / "n.yaml").write_text(f"""network:
  name: xe_50hz_1000mva
  frequency_hz: 50.0
  base_mva: 1000.0
  buses:
    - {{id: "1", base_kv: 0.69, type: infinite, v_pu: 1.0}}
    - {{id: "2", base_kv: 0.69}}
  branches:
    - {{id: "X", from_bus: "2", to_bus: "1", r_pu: 0.0, x_pu: {x_e!r}}}
""")
    sc = tmp_path / "xe50.yaml"
    sc.write_text(f"scenario:\n  name: xe50\n  network: n.yaml\n  duration_s: 2.0\n  devices:\n"
                  f"    - {{name: wt01, bus: \"2\", turbine: {TURBINE}, generator: {GENERATOR}, wind_mps: 12.0}}\n"
                  "  events:\n    - {kind: apply_fault, target: \"2\", at_s: 0.5, duration_s: 0.1}\n")
    offline = simulate_bag(sc, tmp_path / "offline")
    res = run_to_end([WIND_EMULATOR, "run", sc, "--real-time-factor", "0", "--record", tmp_path / "live",
                      "--run-dir", tmp_path / "run"], tmp_path / "run")
    assert res.returncode == 0, res.stdout + res.stderr + grid_log(tmp_path / "run")
    worst = assert_bags_agree(tmp_path / "live", offline)
    print(f"largest |live - offline| {max(worst.values()):.3g} ({max(worst, key=worst.get)})")
