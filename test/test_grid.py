"""Grid: case validation, power flow against published solutions, Kundur's modes.

1. Bad network cases (small YAML files written into tmp_path) stop the foundation loader
   (grid_bus.network.case.load_case) with a ConfigError naming the file and the element id;
   the expected texts follow the project's message format (file, field
   path, value, unit, allowed range) and of the case module's validate().
2. The PST two-area case of the book "Power System Oscillations" (config/networks/
   two_area_book.yaml): the published power flow quoted in docs/model.md 10 and in the file header,
   and power balance at every bus (KCL with branch flows computed here by hand from the pi model).
3. Kundur's textbook variant (config/networks/two_area_kundur.yaml): the published power flow
   and Table E12.3 modes quoted in docs/model.md 10 and in the file header. The textbook machines have
   saturation, which the project does not model; the differences are printed.

Run with `pytest -s` to see the measured numbers.
"""
import pathlib
import re

import numpy as np
import pytest

from grid_bus.grid_half import GridHalf
from grid_bus.network.case import load_case
from grid_bus.schema import ConfigError
from wind_emulator.scenario import load_scenario
from wind_emulator.small_signal import linearise, modes

from conftest import raises_at

ROOT = pathlib.Path(__file__).resolve().parents[1]
CONFIG = ROOT / "config"
BOOK = CONFIG / "networks" / "two_area_book.yaml"
KUNDUR = CONFIG / "networks" / "two_area_kundur.yaml"
KUNDUR_SCENARIO = CONFIG / "scenarios" / "two_area_kundur.yaml"

# a synchronous machine entry (the two-area data of docs/model.md 10), for the machine-at-pq-bus case
MACHINE = ('{name: G7, bus: "2", mva: 900.0, xl_pu: 0.2, ra_pu: 0.0, xd_pu: 1.8, xd_tr_pu: 0.3, '
           'xd_st_pu: 0.25, td0_tr_s: 8.0, td0_st_s: 0.03, xq_pu: 1.7, xq_tr_pu: 0.55, xq_st_pu: 0.25, '
           'tq0_tr_s: 0.4, tq0_st_s: 0.05, h_s: 6.5}')


def write_case(tmp_path, name, buses, branches=(), extra=""):
    """A network case file in tmp_path: `buses` and `branches` are YAML flow mappings (text)."""
    lines = ["network:", f"  name: {name}", "  buses:"] + [f"    - {b}" for b in buses]
    if branches:
        lines += ["  branches:"] + [f"    - {b}" for b in branches]
    path = tmp_path / f"{name}.yaml"
    path.write_text("\n".join(lines) + "\n" + extra)
    return path


INF = '{id: "1", base_kv: 230.0, type: infinite}'
PQ2 = '{id: "2", base_kv: 230.0}'
L12 = '{id: L1-2, from_bus: "1", to_bus: "2", r_pu: 0.0, x_pu: 0.1}'


# ================================================================== 1. case validation
def test_good_small_case_loads(tmp_path):
    case = load_case(write_case(tmp_path, "good", [INF, PQ2], [L12]))
    assert [b.id for b in case.buses] == ["1", "2"] and case.branches[0].x_pu == 0.1


def test_unknown_bus_in_branch(tmp_path):
    path = write_case(tmp_path, "unknown_bus", [INF, PQ2],
                      [L12, '{id: L2-9, from_bus: "2", to_bus: "9", r_pu: 0.0, x_pu: 0.1}'])
    with raises_at(path, "network: branches: branch 'L2-9' to_bus '9' is not a bus of the case"):
        load_case(path)


def test_unknown_from_bus_in_branch(tmp_path):
    path = write_case(tmp_path, "unknown_from", [INF, PQ2],
                      [L12, '{id: L8-2, from_bus: "8", to_bus: "2", r_pu: 0.0, x_pu: 0.1}'])
    with raises_at(path, "network: branches: branch 'L8-2' from_bus '8' is not a bus of the case"):
        load_case(path)


def test_duplicate_bus_id(tmp_path):
    path = write_case(tmp_path, "duplicate", [INF, PQ2, '{id: "2", base_kv: 69.0}'], [L12])
    with raises_at(path, "network: buses: duplicate id '2'"):
        load_case(path)


def test_duplicate_branch_id(tmp_path):
    path = write_case(tmp_path, "duplicate_branch", [INF, PQ2], [L12, L12])
    with raises_at(path, "network: branches: duplicate id 'L1-2'"):
        load_case(path)


def test_reactance_out_of_range(tmp_path):
    # Branch.x_pu: range [-1000, 1000] pu, "series reactance, system base; negative: a series capacitor" (case.py)
    path = write_case(tmp_path, "huge_x", [INF, PQ2],
                      ['{id: L1-2, from_bus: "1", to_bus: "2", r_pu: 0.01, x_pu: -1500.0}'])
    with raises_at(path, "network.branches[0].x_pu = -1500 is outside [-1000, 1000] pu "
                         "(series reactance, system base; negative: a series capacitor)"):
        load_case(path)


def test_a_series_capacitor_compensates_the_line_it_is_in_series_with(tmp_path):
    """A lossless line X_L = 0.5 pu in series with a capacitor X_C = -0.2 pu from an infinite bus
    (1 pu, 0 deg) to a PV bus (1 pu, P = 0.5 pu): the pair is X = 0.3 pu end to end, so the PV
    bus leads by asin(P X / (V1 V2)) = asin(0.15) = 8.6269 deg (by hand), where the line alone gives
    asin(0.25); the current through the capacitor raises the middle bus above the line's drop."""
    buses = [INF, '{id: "m", name: between line and capacitor, base_kv: 230.0, type: pq}',
             '{id: "2", name: PV end, base_kv: 230.0, type: pv, v_pu: 1.0, p_gen_pu: 0.5}']
    path = write_case(tmp_path, "series_capacitor", buses,
                      ['{id: L, from_bus: "1", to_bus: "m", r_pu: 0.0, x_pu: 0.5}',
                       '{id: C, from_bus: "m", to_bus: "2", r_pu: 0.0, x_pu: -0.2}'])
    grid = GridHalf(load_case(path), [], [], np.zeros(0, dtype=complex), 1.0 / 240.0)
    v = grid.initialise(lambda v_dev: np.zeros(0, dtype=complex))
    assert np.degrees(np.angle(v[2])) == pytest.approx(np.degrees(np.arcsin(0.15)), abs=1e-9)
    i = (v[2] - v[0]) / (-0.2j + 0.5j)                          # the one series current, bus 2 -> bus 1
    assert v[1] == pytest.approx(v[0] + 0.5j * i, abs=1e-12)    # V_m = V_1 + j X_L I
    assert (v[2] * np.conj(i)).real == pytest.approx(0.5, abs=1e-9)


def test_zero_impedance_branch(tmp_path):
    path = write_case(tmp_path, "zero_z", [INF, PQ2], ['{id: L1-2, from_bus: "1", to_bus: "2", r_pu: 0.0, x_pu: 0.0}'])
    with raises_at(path, "network.branches[0]: branch 'L1-2': r_pu = x_pu = 0 is a short circuit"):
        load_case(path)


def test_island_single_bus_connected_to_nothing(tmp_path):
    path = write_case(tmp_path, "lonely", [INF, PQ2, '{id: "3", base_kv: 230.0}'], [L12])
    with raises_at(path, "network: buses: the island of buses '3' has no source (no infinite or swing bus)"):
        load_case(path)


def test_island_subnetwork_cut_off_from_the_source(tmp_path):
    path = write_case(tmp_path, "cut_off", [INF, PQ2, '{id: "3", base_kv: 230.0}', '{id: "4", base_kv: 230.0}'],
                      [L12, '{id: L3-4, from_bus: "3", to_bus: "4", r_pu: 0.0, x_pu: 0.1}'])
    with raises_at(path, "network: buses: the island of buses '3', '4' has no source (no infinite or swing bus)"):
        load_case(path)


def test_island_through_an_open_branch(tmp_path):
    # the only link is out of service at t = 0 (closed: false): bus 2 has no source
    path = write_case(tmp_path, "open_link", [INF, PQ2],
                      ['{id: L1-2, from_bus: "1", to_bus: "2", r_pu: 0.0, x_pu: 0.1, closed: false}'])
    with raises_at(path, "network: buses: the island of buses '2' has no source (no infinite or swing bus)"):
        load_case(path)


def test_island_with_only_a_pv_bus(tmp_path):
    # a PV bus holds |V| but not the angle: it is not a source for the island check
    path = write_case(tmp_path, "pv_island", [INF, PQ2, '{id: "3", base_kv: 20.0, type: pv, p_gen_pu: 1.0}',
                                              '{id: "4", base_kv: 230.0}'],
                      [L12, '{id: L3-4, from_bus: "3", to_bus: "4", r_pu: 0.0, x_pu: 0.1}'])
    with raises_at(path, "network: buses: the island of buses '3', '4' has no source"):
        load_case(path)


def test_machine_at_pq_bus(tmp_path):
    path = write_case(tmp_path, "machine_pq", [INF, '{id: "2", base_kv: 20.0}'], [L12],
                      extra=f"  machines:\n    - {MACHINE}\n")
    with raises_at(path, "network: machines: machine 'G7' is at bus '2' of type 'pq'; "
                         "a machine's bus must be swing or pv"):
        load_case(path)


def test_machine_at_unknown_bus(tmp_path):
    machine = MACHINE.replace('bus: "2"', 'bus: "5"')
    path = write_case(tmp_path, "machine_unknown", [INF, PQ2], [L12], extra=f"  machines:\n    - {machine}\n")
    with raises_at(path, "network: machines: machine 'G7' bus '5' is not a bus of the case"):
        load_case(path)


def test_unknown_bus_for_a_load(tmp_path):
    path = write_case(tmp_path, "load_unknown", [INF, PQ2], [L12],
                      extra='  loads:\n    - {id: LD7, bus: "7", p_pu: 1.0, q_pu: 0.1}\n')
    with raises_at(path, "network: loads: load 'LD7' bus '7' is not a bus of the case"):
        load_case(path)


def test_unknown_bus_for_a_shunt(tmp_path):
    path = write_case(tmp_path, "shunt_unknown", [INF, PQ2], [L12],
                      extra='  shunts:\n    - {id: C7, bus: "7", b_pu: 1.0}\n')
    with raises_at(path, "network: shunts: shunt 'C7' bus '7' is not a bus of the case"):
        load_case(path)


def test_extension_case_names_the_file_and_its_base(tmp_path):
    # a case built on another (base:): the message names this file and the base it extends
    path = tmp_path / "ext.yaml"
    path.write_text(f"network:\n  name: ext\n  base: {BOOK}\n  buses:\n    - {{id: \"15\", base_kv: 69.0}}\n"
                    "  branches:\n    - {id: T3-15, from_bus: \"3\", to_bus: \"51\", r_pu: 0.0, x_pu: 0.08}\n")
    with pytest.raises(ConfigError, match=re.escape(f"{path} (with base {BOOK.name}): network: branches: "
                                                    "branch 'T3-15' to_bus '51' is not a bus of the case")):
        load_case(path)


# ================================================================== power-flow helpers
def solved(case_path):
    case = load_case(case_path)
    grid = GridHalf(case, [], [], np.zeros(0), 1.0 / 240.0)
    v_rot = grid.initialise(lambda v: np.zeros(0, complex))
    return case, grid, v_rot


def hand_flows(case, v):
    """Branch flows from the pi model (written out here, independent of ybus.py):
    series y = 1/(r + jx), charging jb/2 at each end, ratio a at the from end:
    I_f = ((y + jb/2)/a^2) V_f - (y/a) V_t, I_t = -(y/a) V_f + (y + jb/2) V_t, S = V conj(I)."""
    idx = case.bus_index()
    out = []
    for br in case.branches:
        vf, vt = v[idx[br.from_bus]], v[idx[br.to_bus]]
        y, a, half = 1.0 / complex(br.r_pu, br.x_pu), br.ratio, 0.5j * br.b_pu
        i_f = (y + half) / a**2 * vf - y / a * vt
        i_t = -y / a * vf + (y + half) * vt
        out.append((idx[br.from_bus], idx[br.to_bus], vf * np.conj(i_f), vt * np.conj(i_t)))
    return out


def bus_balance(case, v):
    """Net injection each bus needs by KCL: power into its branches plus its fixed shunts."""
    s = np.zeros(len(case.buses), dtype=complex)
    for f, t, s_f, s_t in hand_flows(case, v):
        s[f] += s_f
        s[t] += s_t
    for sh in case.shunts:
        k = case.bus_index()[sh.bus]
        s[k] += abs(v[k]) ** 2 * np.conj(complex(sh.g_pu, sh.b_pu))
    return s


@pytest.fixture(scope="module")
def book():
    return solved(BOOK)


@pytest.fixture(scope="module")
def kundur():
    return solved(KUNDUR)


# ================================================================== 2. book case power flow
# docs/model.md 10 / two_area_book.yaml header: published power flow of d2asbeg.m [pu, 100 MVA]
BOOK_GEN = {"1": 7.0721 + 1.5166j, "2": 7.00 + 1.5001j, "11": 7.16 + 1.5363j, "12": 7.00 + 1.4978j}
BOOK_VM = {"3": 0.9862, "13": 0.9866, "4": 0.9799, "14": 0.9774}
BOOK_ANGLE_DEG = {"1": 18.5, "2": 8.653, "11": -6.632, "12": -16.690}


def test_book_generation(book):
    case, grid, _ = book
    for bus, pub in BOOK_GEN.items():
        s = grid.generation_pu[grid.bus_ids.index(bus)]
        print(f"book G at bus {bus}: {s.real:.4f} + j{s.imag:.4f} pu (published {pub.real:.4f} + j{pub.imag:.4f}; "
              f"dP {100 * (s.real / pub.real - 1):+.3f} %, dQ {100 * (s.imag / pub.imag - 1):+.3f} %)")
        assert s.real == pytest.approx(pub.real, rel=5e-3)     # 0.5 %
        assert s.imag == pytest.approx(pub.imag, rel=5e-3)


def test_book_bus_101_reactive_support(book):
    case, grid, _ = book
    s = grid.generation_pu[grid.bus_ids.index("101")]
    print(f"book Q(101) = {s.imag:.4f} pu (published 0.9859), P = {s.real:.2e}")
    assert s.imag == pytest.approx(0.9859, rel=5e-3)
    assert abs(s.real) < 1e-9                                    # P set point 0 (docs/model.md 10)
    assert 0.0 <= s.imag <= 2.0                                  # within its limits, stays PV
    assert grid.power_flow_result.pv_to_pq == []


def test_book_voltage_magnitudes(book):
    case, grid, _ = book
    v = grid.power_flow_result.v
    for bus, pub in BOOK_VM.items():
        vm = abs(v[grid.bus_ids.index(bus)])
        print(f"book |V({bus})| = {vm:.5f} pu (published {pub})")
        assert vm == pytest.approx(pub, abs=1e-3)


def test_book_generator_angles(book):
    case, grid, v_rot = book
    v = grid.power_flow_result.v                                  # before the rotation to the swing bus
    for bus, pub in BOOK_ANGLE_DEG.items():
        ang = np.degrees(np.angle(v[grid.bus_ids.index(bus)]))
        print(f"book angle({bus}) = {ang:.4f} deg (published {pub})")
        assert ang == pytest.approx(pub, abs=0.05)
    # the returned voltages are the same solution rotated so that the swing bus (1) is at 0
    k1 = grid.bus_ids.index("1")
    assert np.angle(v_rot[k1]) == pytest.approx(0.0, abs=1e-12)
    np.testing.assert_allclose(v_rot, v * np.exp(-1j * np.angle(v[k1])), rtol=0, atol=1e-12)


@pytest.mark.parametrize("which", ["book", "kundur"])
def test_power_balance_after_the_solve(which, request):
    case, grid, _ = request.getfixturevalue(which)
    res = grid.power_flow_result
    v = res.v
    need = bus_balance(case, v)                                  # KCL: what each bus injects
    # the solver's own injection V conj(Y V) agrees with the hand-computed KCL
    np.testing.assert_allclose(res.s_bus, need, rtol=0, atol=1e-9)
    # specified injections: -S_load at PQ buses (P and Q), P_gen at PV buses, |V| at PV/swing
    s_load = np.zeros(len(case.buses), dtype=complex)
    for ld in case.loads:
        s_load[case.bus_index()[ld.bus]] += complex(ld.p_pu, ld.q_pu)
    for k, b in enumerate(case.buses):
        if b.type == "pq":
            assert abs(need[k] + s_load[k]) < 1e-9, f"bus {b.id}: {need[k]} vs {-s_load[k]}"
        elif b.type == "pv":
            assert abs(need[k].real - (b.p_gen_pu - s_load[k].real)) < 1e-9, b.id
            assert abs(abs(v[k]) - b.v_pu) < 1e-12, b.id
        else:
            assert abs(abs(v[k]) - b.v_pu) < 1e-12
            assert np.degrees(np.angle(v[k])) == pytest.approx(b.angle_deg, abs=1e-9)
    # sum of injections = series losses + shunt (charging, capacitor) consumption
    flows = hand_flows(case, v)
    losses = sum(s_f + s_t for _, _, s_f, s_t in flows)
    shunts = sum(abs(v[case.bus_index()[sh.bus]]) ** 2 * np.conj(complex(sh.g_pu, sh.b_pu)) for sh in case.shunts)
    total = np.sum(res.s_bus)
    print(f"{which}: sum of injections {total:.6f} pu = branch losses {losses:.6f} + shunts {shunts:.6f}")
    assert abs(total - (losses + shunts)) < 1e-9
    # active losses are the I^2 R of the series branches (line charging takes no P)
    idx = case.bus_index()
    i2r = sum(abs((v[idx[br.from_bus]] / br.ratio - v[idx[br.to_bus]]) / complex(br.r_pu, br.x_pu)) ** 2 * br.r_pu
              for br in case.branches)
    assert losses.real == pytest.approx(i2r, abs=1e-9)


# ================================================================== 3. Kundur's textbook case
# docs/model.md 10 / two_area_kundur.yaml header: Kundur Example 12.6 published power flow
KUNDUR_GEN_MW = {"1": (700.0, 185.0), "2": (700.0, 235.0), "11": (719.0, 176.0), "12": (700.0, 202.0)}
KUNDUR_ANGLE_DEG = {"1": 20.2, "2": 10.5, "11": -6.8, "12": -17.0}
# Kundur Table E12.3 (constant field voltage): inter-area, then the two local modes [1/s]
KUNDUR_MODES = [complex(-0.111, 3.430), complex(-0.492, 6.820), complex(-0.506, 7.020)]


def test_kundur_generation(kundur):
    case, grid, _ = kundur
    for bus, (p_pub, q_pub) in KUNDUR_GEN_MW.items():
        s = grid.generation_pu[grid.bus_ids.index(bus)] * 100.0          # MW, Mvar (100 MVA base)
        print(f"Kundur G at bus {bus}: {s.real:.1f} MW {s.imag:.1f} Mvar (published {p_pub:g} MW {q_pub:g} Mvar)")
        assert s.real == pytest.approx(p_pub, rel=1e-2)
        assert s.imag == pytest.approx(q_pub, rel=1e-2)


def test_kundur_angles_relative_to_g3(kundur):
    case, grid, _ = kundur
    ang = {b: np.degrees(np.angle(grid.power_flow_result.v[grid.bus_ids.index(b)])) for b in KUNDUR_ANGLE_DEG}
    for bus in ("1", "2", "12"):
        rel, pub = ang[bus] - ang["11"], KUNDUR_ANGLE_DEG[bus] - KUNDUR_ANGLE_DEG["11"]
        print(f"Kundur angle({bus}) - angle(G3) = {rel:.3f} deg (published {pub:.1f})")
        assert rel == pytest.approx(pub, abs=0.2)


@pytest.fixture(scope="module")
def kundur_modes():
    a, labels = linearise(load_scenario(KUNDUR_SCENARIO))
    return modes(a, labels)


def test_kundur_electromechanical_modes(kundur_modes):
    # rotor modes: leading participation a rotor angle or speed, oscillating above 0.1 Hz
    rotor = [m for m in kundur_modes if m.frequency_hz > 0.1
             and m.participation[0][0].split(".")[1] in ("delta_rad", "omega_pu")]
    assert len(rotor) == 3, [m.eigenvalue for m in rotor]
    for pub in KUNDUR_MODES:
        m = min(rotor, key=lambda m: abs(m.eigenvalue.imag - pub.imag))
        f_pub, zeta_pub = pub.imag / (2 * np.pi), -pub.real / abs(pub)
        print(f"Kundur mode {pub.real:+.3f} {pub.imag:+.3f}j ({f_pub:.3f} Hz, zeta {zeta_pub:.3f}): "
              f"project {m.eigenvalue.real:+.4f} {m.eigenvalue.imag:+.4f}j ({m.frequency_hz:.3f} Hz, zeta "
              f"{m.damping_ratio:.3f}); df {100 * (m.frequency_hz / f_pub - 1):+.2f} %, "
              f"dzeta {m.damping_ratio - zeta_pub:+.4f} (textbook has saturation, project does not)")
        assert m.frequency_hz == pytest.approx(f_pub, rel=0.05)
        assert m.damping_ratio == pytest.approx(zeta_pub, abs=0.03)
    # the inter-area mode is the slowest of the three and involves both areas
    inter = min(rotor, key=lambda m: m.frequency_hz)
    assert inter.frequency_hz == pytest.approx(3.430 / (2 * np.pi), rel=0.05)


# ------------------------------------------------------------------ compiled sparse solves

def test_sparse_lu_sweeps_match_a_dense_inverse():
    """SparseLU (SuperLU's factors, compiled sweeps) against numpy's dense inverse, on a
    non-symmetric complex matrix whose factorisation needs row and column permutations."""
    import scipy.sparse as sp
    from grid_bus.network.sparse_lu import SparseLU
    rng = np.random.default_rng(7)
    n = 120
    a = sp.random(n, n, density=0.04, random_state=3, format="csc").astype(complex)
    a.data *= np.exp(1j * rng.uniform(0, 2 * np.pi, a.nnz))
    a = (a + sp.diags(rng.uniform(0.1, 2.0, n) * np.exp(1j * rng.uniform(0, 2 * np.pi, n)))).tocsc()
    inv = np.linalg.inv(a.toarray())
    lu = SparseLU(a)
    b = rng.normal(size=(n, 3)) + 1j * rng.normal(size=(n, 3))
    np.testing.assert_allclose(lu.solve_columns(b), inv @ b, rtol=0, atol=1e-10 * np.abs(inv @ b).max())
    picks = np.array([0, 5, 17, n - 1])
    np.testing.assert_allclose(lu.inverse_diagonal(picks), np.diag(inv)[picks], rtol=1e-10)


# ------------------------------------------------------------------ machine controls off equilibrium
def test_machine_damping_exciter_lead_lag_and_governor_off_equilibrium():
    """The book's data have D = 0, no exciter lead-lag (T_B = 0) and no governor transient gain
    (T_3 = 0), so the steady-state and fault tests cannot see those terms. Here a 900 MVA machine
    with D = 2 pu, T_B = 10 s, T_C = 1 s, T_3 = 0.1 s is moved off its steady state and its rates
    are worked out from the equations of PST's smpexc and tg (sync_machine.py's docstring):
      err = V_ref - V_tr, dV_as/dt = (err - V_as) / T_B, V_a = (T_C/T_B) err + (1 - T_C/T_B) V_as,
      dE_fd/dt = (K_A V_a - E_fd) / T_A;
      P_m = tg3 + (T_4/T_5)(tg2 + (T_3/T_c) tg1), dtg1/dt = (P_ref + (w_f - w)/R - tg1) / T_s,
      dtg2/dt = ((1 - T_3/T_c) tg1 - tg2) / T_c, dtg3/dt = ((tg2 + (T_3/T_c) tg1)(1 - T_4/T_5) - tg3) / T_5;
    and the damping torque moves dw/dt by -D (w - 1) / 2H."""
    import dataclasses
    from grid_bus.network import sync_machine as sm
    exciter = sm.ExciterData(ka=200.0, ta_s=0.05, efd_max_pu=5.0, efd_min_pu=-5.0, tr_s=0.01, tb_s=10.0, tc_s=1.0)
    governor = sm.GovernorData(r_inv_pu=25.0, tmax_pu=1.0, ts_s=0.1, tc_s=0.5, t5_s=5.0, t3_s=0.1, t4_s=1.25)
    base = sm.MachineData(name="G", bus="1", mva=900.0, xl_pu=0.2, ra_pu=0.0025, xd_pu=1.8, xd_tr_pu=0.3,
                          xd_st_pu=0.25, td0_tr_s=8.0, td0_st_s=0.03, xq_pu=1.7, xq_tr_pu=0.55, xq_st_pu=0.25,
                          tq0_tr_s=0.4, tq0_st_s=0.05, h_s=6.5, d_pu=2.0, exciter=exciter, governor=governor)
    damped, undamped = sm.MachineArrays([base]), sm.MachineArrays([dataclasses.replace(base, d_pu=0.0)])
    v = np.array([1.02 * np.exp(1j * 0.3)])
    x0, refs = sm.initial_state(v, np.array([7.0 + 1.8j]), damped)
    dx0, s0 = sm.derivatives(x0, v, damped, refs)
    assert np.max(np.abs(dx0)) < 1e-9                                     # a steady state to start from
    x = x0.copy()
    x[sm.OMEGA] += 0.002
    x[sm.V_TR] -= 0.01
    x[sm.V_AS] += 0.003
    x[sm.TG1] += 0.02
    x[sm.TG2] -= 0.01
    dx, _ = sm.derivatives(x, v, damped, refs)
    dx_free, _ = sm.derivatives(x, v, undamped, refs)
    c = lambda row: x[row, 0]
    err = refs.v_ref[0] - c(sm.V_TR)
    v_a = (1.0 / 10.0) * err + (1.0 - 1.0 / 10.0) * c(sm.V_AS)
    assert dx[sm.V_AS, 0] == pytest.approx((err - c(sm.V_AS)) / 10.0, abs=1e-12)
    assert dx[sm.EFD, 0] == pytest.approx((200.0 * v_a - c(sm.EFD)) / 0.05, abs=1e-9)
    assert dx[sm.V_TR, 0] == pytest.approx((abs(v[0]) - c(sm.V_TR)) / 0.01, abs=1e-9)
    g1, g3 = 0.1 / 0.5, 1.25 / 5.0
    demand = refs.p_ref[0] + (1.0 - c(sm.OMEGA)) * 25.0
    assert dx[sm.TG1, 0] == pytest.approx((demand - c(sm.TG1)) / 0.1, abs=1e-9)
    assert dx[sm.TG2, 0] == pytest.approx(((1.0 - g1) * c(sm.TG1) - c(sm.TG2)) / 0.5, abs=1e-12)
    assert dx[sm.TG3, 0] == pytest.approx(((c(sm.TG2) + g1 * c(sm.TG1)) * (1.0 - g3) - c(sm.TG3)) / 5.0, abs=1e-12)
    p_m = c(sm.TG3) + g3 * (c(sm.TG2) + g1 * c(sm.TG1))
    out = np.empty((len(sm.OUTPUT_FIELDS), 1))
    sm.output_columns(x, v, damped.packed, refs.packed, 100.0, out)
    assert out[sm.OUTPUT_FIELDS.index("pm_pu"), 0] == pytest.approx(p_m, abs=1e-12)
    assert dx[sm.OMEGA, 0] - dx_free[sm.OMEGA, 0] == pytest.approx(-2.0 * 0.002 / (2 * 6.5), abs=1e-12)
    # without a transducer (T_R = 0) the exciter reads |V| itself: err = V_ref - |V|
    direct = sm.MachineArrays([dataclasses.replace(base, exciter=dataclasses.replace(exciter, tr_s=0.0))])
    x_d, refs_d = sm.initial_state(v, np.array([7.0 + 1.8j]), direct)
    x_d[sm.V_AS] += 0.003
    dx_d, _ = sm.derivatives(x_d, v, direct, refs_d)
    assert dx_d[sm.V_TR, 0] == 0.0
    assert dx_d[sm.V_AS, 0] == pytest.approx((refs_d.v_ref[0] - abs(v[0]) - x_d[sm.V_AS, 0]) / 10.0, abs=1e-12)
    # the steady state delivers the generation it was built from, in MW and Mvar on 100 MVA
    sm.output_columns(x0, v, damped.packed, refs.packed, 100.0, out)
    assert (out[sm.OUTPUT_FIELDS.index("p_mw"), 0], out[sm.OUTPUT_FIELDS.index("q_mvar"), 0]) == \
        pytest.approx((700.0, 180.0), abs=1e-9)


def test_off_nominal_transformer_ratio_in_the_power_flow(tmp_path):
    """A 1.05 ratio at the from end (the book's transformers are all at 1.0): the solved power
    flow closes KCL with the pi model written out in hand_flows, and the load bus takes its load.
    By hand, the series element alone (y = 1/j0.1 = -j10): Y_ff = y/a^2 = -j9.07029,
    Y_ft = Y_tf = -y/a = +j9.52381, Y_tt = -j10."""
    from grid_bus.network.ybus import BranchArrays
    tap = '{id: T1-2, from_bus: "1", to_bus: "2", r_pu: 0.0, x_pu: 0.1, ratio: 1.05}'
    path = write_case(tmp_path, "tap", [INF, PQ2], [tap], extra='  loads:\n    - {id: LD2, bus: "2", p_pu: 0.5, q_pu: 0.2}\n')
    case, grid, _ = solved(path)
    br = BranchArrays(case)
    assert (br.yff[0], br.yft[0], br.ytf[0], br.ytt[0]) == pytest.approx((-9.0702948j, 9.5238095j, 9.5238095j, -10j),
                                                                        abs=1e-6)
    res = grid.power_flow_result
    np.testing.assert_allclose(res.s_bus, bus_balance(case, res.v), rtol=0, atol=1e-9)
    assert res.s_bus[1] == pytest.approx(-(0.5 + 0.2j), abs=1e-9)
    # the ideal a:1 transformer divides the secondary voltage by a (MATPOWER's convention): |V2| is
    # that of a 1:1 transformer over 1.05, within the change of the drop the load causes
    _, grid1, _ = solved(write_case(tmp_path, "plain", [INF, PQ2], [tap.replace("ratio: 1.05", "ratio: 1.0")],
                                        extra='  loads:\n    - {id: LD2, bus: "2", p_pu: 0.5, q_pu: 0.2}\n'))
    assert abs(res.v[1]) == pytest.approx(abs(grid1.power_flow_result.v[1]) / 1.05, rel=2e-2)


# ------------------------------------------------------------------ loads and the network solve's derivatives
def test_load_current_is_continuous_at_v_low_and_an_admittance_below():
    """Constant-current and constant-power shares become the admittance they have at V_LOW = 0.5 pu
    (loads.py): by hand, c = 0.4 - 0.1j, s = 0.3 - 0.2j: y_low = c / 0.5 + s / 0.25 = 2.0 - 1.0j."""
    from grid_bus.network.loads import V_LOW, load_current
    c, s = 0.4 - 0.1j, 0.3 - 0.2j
    assert V_LOW == 0.5
    for angle in (0.0, 0.7, -2.0):
        u = np.exp(1j * angle)
        assert load_current(0.3 * u, c, s) == pytest.approx((2.0 - 1.0j) * 0.3 * u, abs=1e-14)
        above, below = load_current((0.5 + 1e-9) * u, c, s), load_current((0.5 - 1e-9) * u, c, s)
        assert above == pytest.approx(below, abs=1e-8)
        # above V_LOW: c V/|V| + s / conj(V)
        assert load_current(0.9 * u, c, s) == pytest.approx(c * u + s / (0.9 * np.conj(u)), abs=1e-14)


def wirtinger_by_differences(f, v, h=1e-7):
    """(dF/dV, dF/dconj(V)) of a complex function by central differences along Re and Im."""
    dx = (f(v + h) - f(v - h)) / (2 * h)
    dy = (f(v + 1j * h) - f(v - 1j * h)) / (2 * h)
    return 0.5 * (dx - 1j * dy), 0.5 * (dx + 1j * dy)


@pytest.mark.parametrize("magnitude", [0.95, 0.3], ids=["normal voltage", "below V_LOW"])
def test_load_derivatives_against_differences(magnitude):
    from grid_bus.network.loads import NonlinearLoads
    loads = NonlinearLoads(np.array([0]), np.array([0.5 + 0.2j]), np.array([0.3 - 0.1j]), np.array([1.02]))
    v = np.array([magnitude * np.exp(0.4j)])
    _, a, b = loads.current_and_derivatives(v)
    a_fd, b_fd = wirtinger_by_differences(loads.current, v)
    assert a == pytest.approx(a_fd, abs=1e-7) and b == pytest.approx(b_fd, abs=1e-7)


def test_network_solve_jacobian_against_differences(book):
    """The load buses' Newton Jacobian d r / d(Re V_L, Im V_L) of the book case (r = V_L - V0_L +
    Z_LL I_L(V_L), solve.py) against central differences of r."""
    _, grid, _ = book
    grid.solve(np.zeros(0, dtype=complex))                           # factorises the network (Z_LL)
    s, loads = grid.solver, grid.loads
    assert loads.bus.size == 2                                       # the two 50 % constant-current loads
    vl = grid.power_flow_result.v[loads.bus] * 0.97
    residual = lambda x: x + s.z_ll @ loads.current(x)               # V0_L drops out of the derivative
    jac = np.linalg.inv(s._load_jacobian_inverse(s.z_ll, loads, vl))
    n, h = vl.size, 1e-7
    fd = np.empty((2 * n, 2 * n))
    for k in range(2 * n):
        dv = np.zeros(n, dtype=complex)
        dv[k % n] = h if k < n else 1j * h
        dr = (residual(vl + dv) - residual(vl - dv)) / (2 * h)
        fd[:, k] = np.concatenate([dr.real, dr.imag])
    np.testing.assert_allclose(jac, fd, rtol=0, atol=1e-6 * np.max(np.abs(fd)))


def test_thevenin_impedance_of_a_turbine_behind_x_e():
    """One turbine behind X_e = 0.065 pu (machine base, 1.68 MVA) from a 1.0 pu infinite bus: the
    rest of the network seen from its terminals is j0.065 x 100 / 1.68 = j3.869048 pu on 100 MVA
    (solve.py: Zth = Z_jj / (1 - Y_N Z_jj) takes the device's own Norton admittance back out), and
    the terminal voltage moves with the device's current I_g = I_N - Y_N V as V = Vth + Zth I_g."""
    from wind_emulator.model import wind_generator as wg
    sc = load_scenario(CONFIG / "scenarios" / "xe0065_two_inertia.yaml")
    params = wg.build_params(sc.devices)
    grid = GridHalf(sc.case, params.names, params.buses, params.y_norton_sys, sc.h)
    grid.initialise(lambda v: np.full(1, 0.012 + 0.004j))
    y_n = params.y_norton_sys[0]
    sols = [(i, grid.solve(np.array([i]))) for i in (0.05 - 0.01j, 0.052 - 0.012j)]
    assert sols[0][1].zth[0] == pytest.approx(0.065j * 100 / 1.68, rel=1e-9)
    (i1, s1), (i2, s2) = sols
    g1, g2 = i1 - y_n * s1.v_dev[0], i2 - y_n * s2.v_dev[0]
    assert (s2.v_dev[0] - s1.v_dev[0]) / (g2 - g1) == pytest.approx(s1.zth[0], rel=1e-9)
    assert s1.v_dev[0] == pytest.approx(s1.vth[0] + s1.zth[0] * g1, abs=1e-12)


def test_branch_flows_are_the_pi_model(book):
    """ybus.branch_flows at the book case's power flow against hand_flows (the pi model written
    out above), every branch, both ends."""
    from grid_bus.network.ybus import BranchArrays, branch_flows
    case, grid, _ = book
    v = grid.power_flow_result.v
    s_from, s_to = branch_flows(v, BranchArrays(case), np.ones(len(case.branches), dtype=bool))
    for k, (_, _, s_f, s_t) in enumerate(hand_flows(case, v)):
        assert s_from[k] == pytest.approx(s_f, abs=1e-12) and s_to[k] == pytest.approx(s_t, abs=1e-12)


@pytest.mark.parametrize("dense", [False, True], ids=["sparse", "dense"])
def test_power_flow_jacobian_against_differences(book, dense):
    """power_flow._derivatives (MATPOWER's dSbus_dV in polar form), in both its forms (sparse for
    large networks, dense for small ones), against central differences of S = V conj(Y V) in the
    bus angles and magnitudes, at the book case's solution."""
    from grid_bus.network.power_flow import _derivatives
    from grid_bus.network.ybus import build_ybus
    case, grid, _ = book
    v = grid.power_flow_result.v
    ybus = build_ybus(len(case.buses), grid.branches, grid.closed, np.zeros(len(case.buses), dtype=complex))
    if dense:
        dva, dvm = _derivatives(ybus.toarray(), v, ybus @ v, True)
    else:
        dva, dvm = (m.toarray() for m in _derivatives(ybus, v, ybus @ v, False))
    s_of = lambda va, vm: (vm * np.exp(1j * va)) * np.conj(ybus @ (vm * np.exp(1j * va)))
    va, vm, h = np.angle(v), np.abs(v), 1e-6
    for k in range(0, len(v), 3):
        e = np.zeros(len(v))
        e[k] = h
        np.testing.assert_allclose(dva[:, k], (s_of(va + e, vm) - s_of(va - e, vm)) / (2 * h), rtol=0, atol=1e-6)
        np.testing.assert_allclose(dvm[:, k], (s_of(va, vm + e) - s_of(va, vm - e)) / (2 * h), rtol=0, atol=1e-6)


def test_power_flow_without_reactive_limits_keeps_the_pv_voltage():
    """A PV bus given no Q limits stays a PV bus: |V| at its set point, P as specified (by hand:
    two buses through j0.1, the PV bus at 1.02 pu exporting 0.5 pu)."""
    import scipy.sparse as sp
    from grid_bus.network.power_flow import newton_raphson
    y = 1.0 / 0.1j
    ybus = sp.csr_matrix(np.array([[y, -y], [-y, y]]))
    res = newton_raphson(ybus, ["slack", "pv"], np.array([1.0, 1.02]), np.array([0.0, 0.5]), tol=1e-12)
    assert abs(res.v[1]) == pytest.approx(1.02, abs=1e-12) and res.s_bus[1].real == pytest.approx(0.5, abs=1e-10)
    # P = |V1||V2| sin(d) / x: sin(d) = 0.5 x 0.1 / 1.02
    assert np.angle(res.v[1]) == pytest.approx(np.arcsin(0.05 / 1.02), abs=1e-10)
    assert res.pv_to_pq == []


def test_load_shares_split_at_the_initial_voltage(tmp_path):
    """convert_loads: P 1.0 = 20 % impedance + 30 % current + 50 % power, Q 0.4 = 50 % impedance +
    50 % current, at |V0| = 0.95 pu (by hand): the impedance share is a shunt conj(S_z)/|V0|^2 =
    (0.2 - 0.2j) / 0.9025; the current share 0.3 + 0.2j; the power share 0.5."""
    from grid_bus.network.loads import convert_loads
    path = write_case(tmp_path, "shares", [INF, PQ2], [L12], extra=(
        '  loads:\n    - {id: LD2, bus: "2", p_pu: 1.0, q_pu: 0.4, p_impedance_share: 0.2, p_current_share: 0.3,'
        ' q_impedance_share: 0.5, q_current_share: 0.5}\n'))
    case = load_case(path)
    y, loads = convert_loads(case, np.array([1.0, 0.95 * np.exp(-0.1j)]))
    assert y[1] == pytest.approx((0.2 - 0.2j) / 0.9025, abs=1e-12) and y[0] == 0
    assert loads.s_i[0] == pytest.approx(0.3 + 0.2j, abs=1e-12)
    assert loads.s_p[0] == pytest.approx(0.5 + 0.0j, abs=1e-12)
    assert loads.v0[0] == pytest.approx(0.95, abs=1e-12)
