"""Networks imported from PSS/E RAW and MATPOWER files (grid_bus.network.importers, docs/import.md),
checked against numbers from outside the code:

1. MATPOWER case14 as ANDES ships it, solved by the emulator's power flow, against ANDES's own
   power flow of the same file (its own reader and Newton solver, run here): 1e-6 pu, 1e-6 rad.
2. PSS/E RAW ieee14 as ANDES ships it: the file's own VM, VA are PSS/E's solved power flow
   (written by rawd32), with generators at their Q limits and switched shunts; our solution
   reproduces them to PSS/E's solution tolerance and the file's rounding.
3. config/networks/two_area_book.raw, the YAML case written as a RAW v33 file by hand (three
   transformer impedance and ratio codes, parallel circuits, I/Z loads at the bus voltages, fixed
   shunts, the Q-limited PV bus 101): the same elements and the same power flow (1e-8).
4. A phase-shifting transformer: lossless x, shift phi, both ends at 1 pu, bus 2 injecting P:
   sin(theta_2 + phi) = P x, Q_2 = Q_1 = (1 - cos(theta_2 + phi)) / x (derived in the test);
   through YAML, RAW (ANG1) and MATPOWER (SHIFT). The pi model with a complex ratio entry by
   entry; zero shift leaves every shipped network's Y-bus bit for bit.
5. The same network on a 250 MVA base and on 100 MVA (RAW), and case14 on 200 MVA (.mat): each
   case keeps its base (pu data scaled by hand), and the same solution in MW and Mvar.
6. Errors: an unsupported record names its line and what to do; a 50 Hz case imports, a 55 Hz one
   or a base outside the range names the field and the allowed values; an unknown suffix names the allowed ones; out-of-service and isolated
   elements are listed, never dropped silently.
"""
import dataclasses
import pathlib
import warnings

import numpy as np
import pytest

from grid_bus.network.case import Branch, Bus, NetworkCase, load_case
from grid_bus.network.importers import ImportNotice, import_network
from grid_bus.network.importers.matpower import read_mpc
from grid_bus.network.ybus import BranchArrays, build_ybus
from grid_bus.schema import ConfigError
from wind_emulator.commands.powerflow import solve_case

ROOT = pathlib.Path(__file__).resolve().parents[1]
NETWORKS = ROOT / "config" / "networks"
BOOK_RAW = NETWORKS / "two_area_book.raw"


def andes_case(name):
    andes = pytest.importorskip("andes")
    return pathlib.Path(andes.get_case(name))


def voltages(sol) -> dict:
    return dict(zip(sol.bus_ids, sol.v))


# ------------------------------------------------------------------ 1. against ANDES's power flow
def test_matpower_case14_solves_to_andes_own_power_flow():
    import andes
    path = andes_case("matpower/case14.m")
    sol = solve_case(import_network(path).case)
    andes.config_logger(stream_level=40)
    ss = andes.load(str(path), setup=True, no_output=True, default_config=True)
    ss.PFlow.config.tol = 1e-12          # its default 1e-6 pu mismatch would be the error itself
    ss.PFlow.run()
    assert ss.PFlow.converged
    # ANDES does not apply Q limits by default; ours does: no generator may be at one here
    assert sol.pv_to_pq == []
    for q, qmin, qmax in zip(ss.PV.q.v, ss.PV.qmin.v, ss.PV.qmax.v):
        assert qmin < q < qmax
    v = voltages(sol)
    assert sorted(v) == sorted(str(i) for i in ss.Bus.idx.v)
    # ANDES adds 1e-8 pu to every r and x (its Line model), a few 1e-8 in |V| and angle
    for bus, vm, va in zip(ss.Bus.idx.v, ss.Bus.v.v, ss.Bus.a.v):
        assert abs(v[str(bus)]) == pytest.approx(vm, abs=1e-6), bus
        assert np.angle(v[str(bus)]) == pytest.approx(va, abs=1e-6), bus


# ------------------------------------------------------------------ 2. against PSS/E's own solution
def test_psse_ieee14_reproduces_the_solved_voltages_written_in_the_file():
    from grid_bus.network.importers.raw_records import read_raw
    path = andes_case("ieee14/ieee14.raw")
    result = import_network(path)
    sol = solve_case(result.case)
    written = {str(r.value(0, 0)): (r.value(0, 7), r.value(0, 8)) for r in read_raw(path).blocks["bus"]}
    # the file rounds |V| to 1e-5 pu and angles to 1e-4 deg; PSS/E stops at 0.1 MW/Mvar of mismatch
    # (its default TOLN), about 1e-5 pu here: tolerances 3e-5 pu and 5e-3 deg
    for bus, v in voltages(sol).items():
        vm, va = written[bus]
        assert abs(v) == pytest.approx(vm, abs=3e-5), bus
        assert np.degrees(np.angle(v)) == pytest.approx(va, abs=5e-3), bus
    # buses 2 and 3 hold their generators' Q limits (15 Mvar both; loads 12.7 and 25 Mvar)
    s = dict(zip(sol.bus_ids, sol.s_mva))
    assert s["2"].imag == pytest.approx(15.0 - 12.7, abs=1e-6)
    assert s["3"].imag == pytest.approx(15.0 - 25.0, abs=1e-6)
    assert any("switched shunt at bus 9 held fixed at BINIT = 19 Mvar" in c for c in result.summary.converted)


# ------------------------------------------------------------------ 3. the book case as RAW
def test_two_area_book_raw_carries_the_yaml_case():
    yaml_case = load_case(NETWORKS / "two_area_book.yaml")
    raw_case = import_network(BOOK_RAW).case
    ybus = {b.id: b for b in yaml_case.buses}
    for b in raw_case.buses:
        y = ybus[b.id]
        assert (b.type, b.base_kv, b.v_pu) == (y.type, y.base_kv, y.v_pu), b.id
        assert (b.p_gen_pu, b.q_min_pu, b.q_max_pu) == pytest.approx((y.p_gen_pu, y.q_min_pu, y.q_max_pu), abs=1e-12)
        if b.type == "swing":
            assert b.angle_deg == y.angle_deg
    assert sorted(ybus) == sorted(b.id for b in raw_case.buses)

    def by_ends(case):
        return sorted((br.from_bus, br.to_bus, br.r_pu, br.x_pu, br.b_pu, br.ratio, br.shift_deg) for br in case.branches)
    for a, b in zip(by_ends(raw_case), by_ends(yaml_case), strict=True):
        assert a[:2] == b[:2] and a[2:] == pytest.approx(b[2:], rel=1e-12, abs=1e-15)
    assert sorted((s.bus, s.g_pu, s.b_pu) for s in raw_case.shunts) == sorted((s.bus, s.g_pu, s.b_pu) for s in yaml_case.shunts)
    fields = ("p_pu", "q_pu", "p_current_share", "p_impedance_share", "q_current_share", "q_impedance_share")
    loads = {ld.bus: ld for ld in yaml_case.loads}
    assert sorted(loads) == sorted(ld.bus for ld in raw_case.loads)
    for ld in raw_case.loads:   # I and Z parts at the bus VM written with 10 decimals
        assert [getattr(ld, f) for f in fields] == pytest.approx([getattr(loads[ld.bus], f) for f in fields], abs=1e-11)


def test_two_area_book_raw_has_the_power_flow_of_the_yaml_case():
    a = voltages(solve_case(load_case(NETWORKS / "two_area_book.yaml")))
    b = voltages(solve_case(import_network(BOOK_RAW).case))
    assert sorted(a) == sorted(b)
    for bus in a:
        assert abs(b[bus]) == pytest.approx(abs(a[bus]), abs=1e-8), bus
        assert np.angle(b[bus]) == pytest.approx(np.angle(a[bus]), abs=1e-8), bus


def test_two_area_book_raw_summary_names_what_it_did():
    s = import_network(BOOK_RAW).summary
    assert (s.format, s.base_mva, s.frequency_hz) == ("PSS/E RAW v33", 100.0, 60.0)
    assert dict(s.imported) == {"loads": 2, "fixed shunts": 2, "generators": 5, "buses": 13, "lines": 8,
                                "transformers": 6}
    assert "line 64: area interchange 1 'AREA1': area interchange control is not modelled" in s.ignored
    assert any(c.startswith("line 39: transformer 1-10 '1': R1-2, X1-2 from the winding base (900 MVA") for c in s.converted)


def test_a_scenario_may_name_a_raw_file_as_its_network(tmp_path):
    """The RAW file is imported on the fly (load_case), with the summary as a warning; without its
    DYR file its generators have no dynamic model, so the scenario is refused, saying so."""
    from wind_emulator.scenario import load_scenario
    sc = tmp_path / "grid.yaml"
    sc.write_text(f"scenario:\n  name: grid\n  network: {BOOK_RAW}\n  duration_s: 1.0\n  devices: []\n")
    with pytest.warns(ImportNotice, match="area interchange control is not modelled"):
        assert load_case(BOOK_RAW) == import_network(BOOK_RAW).case
    with pytest.warns(ImportNotice), pytest.raises(ConfigError, match=(
            r"grid.yaml: scenario.network: network 'two_area_book': the network has no voltage source in the "
            r"dynamics .* its generators at bus\(es\) 1, 2, 11, 12, 101 have no dynamic model")):
        load_scenario(sc)


# ------------------------------------------------------------------ 4. phase shift
def two_bus_files(tmp_path, x, shift_deg, p_mw):
    """The same two-bus case (swing 1 at 1 pu, pv 2 at 1 pu injecting p_mw, a lossless
    transformer 1 -> 2 of reactance x with phase shift shift_deg) as YAML, RAW and MATPOWER."""
    yml = tmp_path / "ps.yaml"
    yml.write_text("network:\n  name: ps\n  buses:\n"
                   "    - {id: '1', base_kv: 230.0, type: swing, v_pu: 1.0}\n"
                   f"    - {{id: '2', base_kv: 230.0, type: pv, v_pu: 1.0, p_gen_pu: {p_mw / 100}}}\n"
                   f"  branches:\n    - {{id: T, from_bus: '1', to_bus: '2', r_pu: 0.0, x_pu: {x}, shift_deg: {shift_deg}}}\n")
    raw = tmp_path / "ps.raw"
    raw.write_text("0, 100.0, 33, 0, 1, 60.0 / two buses\nphase shifter\n\n"
                   "1,'A', 230.0, 3, 1, 1, 1, 1.0, 0.0\n2,'B', 230.0, 2, 1, 1, 1, 1.0, 0.0\n0 / end of bus data\n"
                   "0 / end of load data\n0 / end of fixed shunt data\n"
                   "1,'1', 0.0, 0.0, 999.0, -999.0, 1.0, 0, 100.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1, 100.0, 999.0, -999.0\n"
                   f"2,'1', {p_mw}, 0.0, 999.0, -999.0, 1.0, 0, 100.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1, 100.0, 999.0, -999.0\n"
                   "0 / end of generator data\n0 / end of branch data\n"
                   "1, 2, 0, '1', 1, 1, 1, 0.0, 0.0, 2, 'PS', 1, 1, 1.0\n"
                   f"0.0, {x}, 100.0\n1.0, 0.0, {shift_deg}, 0.0, 0.0, 0.0, 0, 0, 1.1, 0.9, 1.1, 0.9, 33, 0, 0.0, 0.0\n"
                   "1.0, 0.0\n0 / end of transformer data\nQ\n")
    m = tmp_path / "ps.m"
    m.write_text("function mpc = ps\nmpc.version = '2';\nmpc.baseMVA = 100;\nmpc.bus = [\n"
                 "\t1\t3\t0\t0\t0\t0\t1\t1\t0\t230\t1\t1.1\t0.9;\n\t2\t2\t0\t0\t0\t0\t1\t1\t0\t230\t1\t1.1\t0.9;\n];\n"
                 f"mpc.gen = [\n\t1\t0\t0\t9999\t-9999\t1\t100\t1\t999\t0;\n\t2\t{p_mw}\t0\t9999\t-9999\t1\t100\t1\t999\t0;\n];\n"
                 f"mpc.branch = [\n\t1\t2\t0\t{x}\t0\t0\t0\t0\t1\t{shift_deg}\t1\t-360\t360;\n];\n")
    return yml, raw, m


@pytest.mark.parametrize("fmt", ["yaml", "raw", "m"])
def test_phase_shifter_power_flow_by_hand(tmp_path, fmt):
    """With t = exp(j phi) at bus 1 the transformer's internal node is at V1/t = 1 at angle -phi;
    bus 2 (at 1 pu) sends P = sin(theta_2 + phi)/x into the reactance, so theta_2 = asin(P x) - phi,
    and each end supplies (1 - cos(theta_2 + phi))/x of reactive power (equal magnitudes, lossless)."""
    x, phi_deg, p = 0.1, 10.0, 0.5
    path = dict(zip(["yaml", "raw", "m"], two_bus_files(tmp_path, x, phi_deg, p * 100)))[fmt]
    case = load_case(path) if fmt == "yaml" else import_network(path).case
    assert [b.shift_deg for b in case.branches] == [phi_deg]
    sol = solve_case(case)
    delta = np.arcsin(p * x)
    theta2 = delta - np.radians(phi_deg)
    q = (1 - np.cos(delta)) / x
    assert np.angle(sol.v[1]) == pytest.approx(theta2, abs=1e-12)
    assert sol.s_mva / 100 == pytest.approx([complex(-p, q), complex(p, q)], abs=1e-10)
    assert theta2 < 0      # a 10 deg shift pushes 0.5 pu with bus 2 lagging bus 1 by 7.1 deg


def test_pi_model_with_a_complex_ratio():
    """Y_ff = (y + jb/2)/|t|^2, Y_ft = -y/conj(t), Y_tf = -y/t, Y_tt = y + jb/2 (MATPOWER's
    branch model), t = a exp(j phi), written here with complex arithmetic on t."""
    br = Branch(id="T", from_bus="1", to_bus="2", r_pu=0.01, x_pu=0.1, b_pu=0.02, ratio=1.05, shift_deg=-30.0)
    case = NetworkCase(name="pi", buses=(Bus(id="1", base_kv=230.0, type="swing"), Bus(id="2", base_kv=230.0)),
                       branches=(br,))
    y, t = 1 / complex(0.01, 0.1), 1.05 * np.exp(-1j * np.pi / 6)
    expect = np.array([[(y + 0.01j) / abs(t) ** 2, -y / np.conj(t)], [-y / t, y + 0.01j]])
    got = build_ybus(2, BranchArrays(case), [True], np.zeros(2)).toarray()
    assert got == pytest.approx(expect, rel=1e-14)


@pytest.mark.parametrize("path", sorted(NETWORKS.glob("*.yaml")), ids=lambda p: p.stem)
def test_zero_shift_leaves_the_y_bus_bit_for_bit(path):
    case = load_case(path)
    arrays = BranchArrays(case)
    y = np.array([1.0 / complex(b.r_pu, b.x_pu) for b in case.branches], dtype=complex)
    a = np.array([b.ratio for b in case.branches])
    bc = np.array([b.b_pu for b in case.branches])
    assert all(b.shift_deg == 0.0 for b in case.branches)
    for got, old in ((arrays.yff, (y + 0.5j * bc) / a**2), (arrays.yft, -y / a), (arrays.ytf, -y / a),
                     (arrays.ytt, y + 0.5j * bc)):
        assert got.tobytes() == old.tobytes()


# ------------------------------------------------------------------ 5. other system bases
def three_bus_raw(sbase: float) -> str:
    """A three-bus RAW case on the base sbase [MVA]: the pu data are those of the same network on
    100 MVA times 100/sbase (impedances) or sbase/100 (admittances); MW, Mvar do not change."""
    kz, ky = sbase / 100.0, 100.0 / sbase
    return (f"0, {sbase}, 33, 0, 1, 60.0 / three buses\nbase test\n\n"
            "1,'A', 230.0, 3, 1, 1, 1, 1.02, 5.0\n2,'B', 230.0, 2, 1, 1, 1, 1.0, 0.0\n"
            "3,'C', 115.0, 1, 1, 1, 1, 0.98, -3.0\n0 / end of bus data\n"
            "3,'1', 1, 1, 1, 80.0, 30.0, 40.0, 0.0, 30.0, -20.0, 1, 1, 0\n0 / end of load data\n"
            "3,'1', 1, 2.0, 25.0\n0 / end of fixed shunt data\n"
            "1,'1', 0.0, 0.0, 9999.0, -9999.0, 1.02, 0, 100.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1, 100.0, 999.0, -999.0\n"
            "2,'1', 60.0, 0.0, 80.0, -30.0, 1.0, 0, 100.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1, 100.0, 999.0, -999.0\n"
            "0 / end of generator data\n"
            f"1, 2, '1', {0.01 * kz}, {0.08 * kz}, {0.1 * ky}, 0, 0, 0, {0.001 * ky}, {0.002 * ky}, 0.0, 0.0, 1\n"
            "0 / end of branch data\n"
            "2, 3, 0, '1', 1, 2, 1, 0.0, 0.0, 2, 'TR', 1, 1, 1.0\n"
            "0.002, 0.12, 150.0\n1.02, 0.0, 0.0, 0.0, 0.0, 0.0, 0, 0, 1.1, 0.9, 1.1, 0.9, 33, 0, 0.0, 0.0\n1.0, 0.0\n"
            "1, 3, 0, '1', 1, 1, 1, 0.0, 0.0, 2, 'TR2', 1, 1, 1.0\n"
            f"{0.003 * kz}, {0.2 * kz}, {sbase}\n0.98, 0.0, 0.0, 0.0, 0.0, 0.0, 0, 0, 1.1, 0.9, 1.1, 0.9, 33, 0, 0.0, 0.0\n"
            "1.0, 0.0\n0 / end of transformer data\n0 / end of area data\n0 / end of two-terminal dc data\n"
            "0 / end of vsc dc data\n0 / end of impedance correction data\n0 / end of multi-terminal dc data\n"
            "0 / end of multi-section line data\n0 / end of zone data\n0 / end of inter-area transfer data\n"
            "0 / end of owner data\n0 / end of facts device data\n"
            "2, 1, 0, 1, 1.05, 0.95, 0, 100.0, '', 15.0, 1, 15.0\n0 / end of switched shunt data\nQ\n")


def test_a_raw_case_on_250_mva_keeps_its_base_and_has_the_100_mva_solution_in_mw(tmp_path):
    """The case keeps SBASE = 250 MVA (no conversion); its pu data are the 100 MVA case's with
    impedances x 2.5, admittances and powers / 2.5, as three_bus_raw writes them."""
    (tmp_path / "b100.raw").write_text(three_bus_raw(100.0))
    (tmp_path / "b250.raw").write_text(three_bus_raw(250.0))
    r100, r250 = import_network(tmp_path / "b100.raw"), import_network(tmp_path / "b250.raw")
    assert (r100.summary.base_mva, r250.summary.base_mva, r100.case.base_mva, r250.case.base_mva) == \
        (100.0, 250.0, 100.0, 250.0)
    assert "system base 250 MVA" in r250.summary.lines()[0]
    scale = {"r_pu": 2.5, "x_pu": 2.5, "b_pu": 1 / 2.5, "g_pu": 1 / 2.5, "p_pu": 1 / 2.5, "q_pu": 1 / 2.5,
             "p_gen_pu": 1 / 2.5, "q_min_pu": 1 / 2.5, "q_max_pu": 1 / 2.5}
    for kind in ("buses", "branches", "shunts", "loads"):
        for a, b in zip(getattr(r100.case, kind), getattr(r250.case, kind), strict=True):
            for f in dataclasses.fields(a):
                va, vb = getattr(a, f.name), getattr(b, f.name)
                if f.name in ("q_min_pu", "q_max_pu") and va == f.default:
                    assert vb == va                               # no limit stays no limit
                elif isinstance(va, float):
                    assert vb == pytest.approx(va * scale.get(f.name, 1.0), rel=1e-12, abs=1e-15), (kind, f.name)
                else:
                    assert va == vb, (kind, f.name)
    s100, s250 = solve_case(r100.case), solve_case(r250.case)
    assert s250.s_mva == pytest.approx(s100.s_mva, abs=1e-8)         # MW, Mvar
    assert s250.v == pytest.approx(s100.v, abs=1e-12)
    # the line shunt, the magnetizing-free transformers and the switched shunt all came in
    ids = sorted(s.id for s in r250.case.shunts)
    assert ids == ["L1-2-1-i", "SH3-1", "SW2"]


def test_a_matpower_case_on_200_mva_has_the_same_solution_in_mw(tmp_path):
    import scipy.io
    mpc = read_mpc(andes_case("matpower/case14.m"))
    mpc200 = {k: (np.array(v, dtype=float) if k in ("bus", "gen", "branch") else v) for k, v in mpc.items()
              if k in ("bus", "gen", "branch")}
    mpc200["baseMVA"] = 200.0
    mpc200["branch"][:, 2:4] *= 2.0          # r, x in pu of 200 MVA: twice those on 100 MVA
    mpc200["branch"][:, 4] /= 2.0            # b: half
    scipy.io.savemat(tmp_path / "case14_200.mat", {"mpc": mpc200})
    a = solve_case(import_network(andes_case("matpower/case14.m")).case)
    b = solve_case(import_network(tmp_path / "case14_200.mat").case)
    assert b.s_mva == pytest.approx(a.s_mva, abs=1e-8)
    assert b.v == pytest.approx(a.v, abs=1e-12)


def test_a_mat_file_of_case14_imports_like_the_m_file(tmp_path):
    import scipy.io
    mpc = read_mpc(andes_case("matpower/case14.m"))
    variables = {k: mpc[k] for k in ("baseMVA", "bus", "gen", "branch")}      # savecase's layout without a struct
    variables["bus_name"] = np.array(list(mpc["bus_name"]), dtype=object)        # a cell array
    scipy.io.savemat(tmp_path / "c14.mat", variables)
    m = import_network(andes_case("matpower/case14.m"), name="c14").case
    assert import_network(tmp_path / "c14.mat").case == m
    assert [b.name for b in m.buses][:2] == ["Bus 1     HV", "Bus 2     HV"]


# ------------------------------------------------------------------ 6. errors and what is listed
def raw_with(tmp_path, extra_blocks: dict, name="bad.raw", header="0, 100.0, 33, 0, 1, 60.0"):
    """three_bus_raw with lines added at the start of the named block."""
    lines = three_bus_raw(100.0).splitlines()
    lines[0] = header
    text = "\n".join(lines) + "\n"
    for marker, add in extra_blocks.items():
        text = text.replace(marker, add + marker, 1)
    path = tmp_path / name
    path.write_text(text)
    return path


def test_an_unsupported_record_names_its_line_and_what_to_do(tmp_path):
    path = raw_with(tmp_path, {"0 / end of two-terminal dc data": "'DC1', 1, 5.0, 500.0, 500.0, 0, 0.0, 0.0, 'I', 0.0, 20, 1\n"
                               "1,6,25.0,20.0,5.0,5.0,0.0,0.0,0.0,0.0,1,1,0,1.5,0.51,0.0,0\n"
                               "3,6,25.0,20.0,5.0,5.0,0.0,0.0,0.0,0.0,1,1,0,1.5,0.51,0.0,0\n"})
    line = path.read_text().splitlines().index("'DC1', 1, 5.0, 500.0, 500.0, 0, 0.0, 0.0, 'I', 0.0, 20, 1") + 1
    with pytest.raises(ConfigError, match=rf"bad.raw: line {line}: two-terminal dc line data .*cannot be represented.*"
                                          "remove the block's records"):
        import_network(path)


def test_a_three_winding_transformer_names_its_line(tmp_path):
    path = raw_with(tmp_path, {"0 / end of transformer data": "1, 2, 3, '1', 1, 1, 1, 0.0, 0.0, 2, 'T3W', 1, 1, 1.0\n"
                               "0.0, 0.1, 100.0, 0.0, 0.1, 100.0, 0.0, 0.1, 100.0, 1.0, 0.0\n"
                               "1.0, 0.0, 0.0\n1.0, 0.0, 0.0\n1.0, 0.0, 0.0\n"})
    line = path.read_text().splitlines().index("1, 2, 3, '1', 1, 1, 1, 0.0, 0.0, 2, 'T3W', 1, 1, 1.0") + 1
    with pytest.raises(ConfigError, match=rf"line {line}: three-winding transformer .*two-winding transformers to a star bus"):
        import_network(path)


def test_a_value_out_of_range_names_the_record_and_the_field(tmp_path):
    path = raw_with(tmp_path, {"0 / end of branch data": "1, 3, '2', -0.01, 0.05, 0.0, 0, 0, 0, 0, 0, 0, 0, 1\n"})
    line = path.read_text().splitlines().index("1, 3, '2', -0.01, 0.05, 0.0, 0, 0, 0, 0, 0, 0, 0, 1") + 1
    with pytest.raises(ConfigError, match=rf"bad.raw line {line} \(branch 1-3 '2'\): branch.r_pu = -0.01 is outside "
                                          r"\[0, 100\] pu \(series resistance, system base\)"):
        import_network(path)


def test_a_50_hz_case_imports_at_50_hz_and_another_frequency_names_the_allowed_values(tmp_path):
    path = raw_with(tmp_path, {}, header="0, 100.0, 33, 0, 1, 50.0 / a 50 Hz system")
    result = import_network(path)
    assert (result.case.frequency_hz, result.summary.frequency_hz) == (50.0, 50.0)
    path = raw_with(tmp_path, {}, header="0, 100.0, 33, 0, 1, 55.0 / a 55 Hz system")
    with pytest.raises(ConfigError, match=r"bad.raw: line 1 \(BASFRQ\): network.frequency_hz = 55 is not one of "
                                          r"50, 60 Hz \(system frequency"):
        import_network(path)
    path = raw_with(tmp_path, {}, header="0, 0.01, 33, 0, 1, 60.0 / a 10 kVA base")
    with pytest.raises(ConfigError, match=r"bad.raw: line 1 \(SBASE\): network.base_mva = 0.01 is outside "
                                          r"\[0.1, 100000\] MVA"):
        import_network(path)


def test_a_raw_version_other_than_32_33_is_refused(tmp_path):
    path = raw_with(tmp_path, {}, header="0, 100.0, 35, 0, 1, 60.0")
    with pytest.raises(ConfigError, match=r"line 1: RAW version REV = 35 is not supported \(allowed: 32, 33\)"):
        import_network(path)


@pytest.mark.parametrize("name", ["net.psse", "net.txt", "net"])
def test_an_unknown_suffix_names_the_allowed_ones(tmp_path, name):
    (tmp_path / name).write_text("x")
    for load in (load_case, import_network):
        with pytest.raises(ConfigError, match=r"unknown network file type .*allowed: .*\.raw \(PSS/E RAW\), "
                                              r"\.m \(MATPOWER\), \.mat \(MATPOWER\)"):
            load(tmp_path / name)


def test_out_of_service_and_isolated_elements_are_listed(tmp_path):
    path = raw_with(tmp_path, {"0 / end of bus data": "4,'ISO', 115.0, 4, 1, 1, 1, 1.0, 0.0\n",
                               "0 / end of load data": "2,'9', 0, 1, 1, 10.0, 1.0, 0, 0, 0, 0, 1, 1, 0\n"
                                                       "4,'1', 1, 1, 1, 10.0, 1.0, 0, 0, 0, 0, 1, 1, 0\n",
                               "0 / end of branch data": "2, 3, '7', 0.01, 0.05, 0.0, 0, 0, 0, 0, 0, 0, 0, 0\n"
                                                         "3, 4, '1', 0.01, 0.05, 0.0, 0, 0, 0, 0, 0, 0, 0, 0\n"})
    result = import_network(path)
    text = "\n".join(result.summary.ignored)
    assert "bus 4 is isolated (type 4)" in text
    assert "load '9' at bus 2 is out of service" in text
    assert "load '1' at bus 4 is at isolated bus 4" in text
    assert "branch 3-4 '1' is at isolated bus 4" in text
    open_branch = [b for b in result.case.branches if b.id == "L2-3-7"]
    assert [b.closed for b in open_branch] == [False]         # kept, open: it can be closed by an event
    assert "4" not in {b.id for b in result.case.buses}


def test_a_generator_at_a_load_bus_is_an_error(tmp_path):
    path = raw_with(tmp_path, {"0 / end of generator data": "3,'1', 5.0, 0.0, 10.0, -10.0, 1.0, 0, 100.0, 0.0, 1.0, "
                                                            "0.0, 0.0, 1.0, 1, 100.0, 99.0, 0.0\n"})
    with pytest.raises(ConfigError, match=r"line \d+: generator '1' at bus 3 is in service at a load \(pq\) bus; make "
                                          r"the bus a generator bus \(type 2\)"):
        import_network(path)


def test_an_empty_line_names_its_line(tmp_path):
    path = raw_with(tmp_path, {"0 / end of load data": "\n"})
    line = path.read_text().splitlines().index("", 3) + 1
    with pytest.raises(ConfigError, match=rf"bad.raw: line {line}: empty line"):
        import_network(path)


def test_import_on_the_fly_warns_only_when_something_was_left_out(tmp_path):
    (tmp_path / "ok.raw").write_text(three_bus_raw(100.0))
    with pytest.warns(ImportNotice, match="switched shunt at bus 2 held fixed"):
        load_case(tmp_path / "ok.raw")
    yml, raw, m = two_bus_files(tmp_path, 0.1, 0.0, 10.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error", ImportNotice)
        load_case(raw)


def test_letters_in_a_raw_number_name_the_line_and_the_value(tmp_path):
    """A number PSS/E expects (here bus 2's BASKV, value 3 of its record) that is not one: a
    ConfigError with the file, its line and the value, not a ValueError from float()."""
    lines = BOOK_RAW.read_text().splitlines()
    n = next(i for i, ln in enumerate(lines) if ln.strip().startswith("2,'G2"))
    lines[n] = lines[n].replace("20.0000", "2O.0000", 1)             # a letter O for a zero
    bad = tmp_path / "bad.raw"
    bad.write_text("\n".join(lines) + "\n")
    with pytest.raises(ConfigError, match=rf"bad.raw: line {n + 1}: value 3 = '2O.0000' is not a number"):
        load_case(bad)


@pytest.mark.parametrize("name", ["case5.m", "case14.m", "case118.m", "case300.m"])
def test_the_m_reader_reads_what_andes_reads(name):
    """The project's own .m reader (importers.matpower.read_m_file) against ANDES's (m2mpc), an
    independent reader, on the MATPOWER cases ANDES ships: baseMVA, bus, gen and branch equal
    element for element, and the bus names."""
    from andes.io.matpower import m2mpc
    path = andes_case(f"matpower/{name}")
    theirs, ours = m2mpc(str(path)), read_mpc(path)
    for key in ("baseMVA", "bus", "gen", "branch"):
        np.testing.assert_array_equal(np.atleast_2d(np.asarray(theirs[key], dtype=float)), ours[key])
    assert list(theirs.get("bus_name", [])) == list(ours.get("bus_name", []))


@pytest.mark.parametrize("text, error", [
    ("mpc.bus = [\n 1 3 0 0 0 0 1 1 0 230 1 1.1 0.9;\n 2 1 0 0 x 0 1 1 0 230 1 1.1 0.9;\n];\n",
     r"c\.m:4: mpc\.bus: 'x' is not a number"),
    ("mpc.bus = [\n 1 3 0 0 0 0 1 1 0 230 1 1.1 0.9;\n 2 1 0 0 0 0 1 1 0 230 1 1.1;\n];\n",
     r"c\.m:4: mpc\.bus: a row of 12 values where the first has 13"),
    ("mpc.bus = [\n 1 3 0 0 0 0 1 1 0 230 1 1.1 0.9;\n", r"c\.m:2: mpc\.bus: its '\[' is never closed by '\]'"),
    ("mpc.baseMVA = one hundred;\n", r"c\.m:2: mpc\.baseMVA: 'one hundred' is not a number"),
])
def test_a_malformed_m_file_is_refused_with_its_line(tmp_path, text, error):
    """What cannot be read names the file, the line and the field (ANDES's reader raised a bare
    ValueError without either)."""
    path = tmp_path / "c.m"
    path.write_text("function mpc = c\n" + text)
    with pytest.raises(ConfigError, match=error):
        read_mpc(path)


def test_the_raw_tokens_are_andes_own_on_every_data_line():
    """raw_records._tokens (the standard library's csv reader) against ANDES's PSS/E tokeniser, an
    independent one, on every line after the case identification of the RAW files ANDES ships and
    the project's own: the same values, of the same types."""
    andes = pytest.importorskip("andes")
    from andes.io.psse import _parse_csv_with_quotes, _split_line_with_quoted_parts
    from andes.utils.misc import to_number
    from grid_bus.network.importers.raw_records import _tokens

    def theirs(text):
        parts = _split_line_with_quoted_parts(text.strip())
        return tuple(to_number(v) for v in _parse_csv_with_quotes(parts[0])) if parts and parts[0].strip() else ()
    cases = pathlib.Path(andes.get_case("matpower/case14.m")).parents[1]
    files = sorted(cases.rglob("*.raw")) + [ROOT / "config" / "networks" / "two_area_book.raw"]
    lines = 0
    for f in files:
        for text in f.read_text(errors="replace").splitlines()[3:]:
            ours = _tokens(text)
            assert ours == theirs(text) and [type(v) for v in ours] == [type(v) for v in theirs(text)], (f, text)
            lines += 1
    assert len(files) >= 10 and lines > 2000
