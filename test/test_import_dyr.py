"""PSS/E dynamics data (DYR) imported with its RAW file (grid_bus.network.importers.psse_dyr,
wind_emulator.dyr_wind, `wind-emulator import --dyr`; docs/import.md), checked against numbers
from outside the importer:

1. config/networks/two_area_book.raw + two_area_book.dyr (GENROU, EXST1, IEEEG1 written by hand
   from config/networks/two_area_book.yaml's machines, exciters and governors): the same machine
   data field for field (the names apart) and the same `eig` modes as the YAML case, every mode
   with damping ratio < 0.3 to 1e-6 Hz.
2. The project's own turbine (windpact_break50.yaml + ig_1p68.yaml) written as WT1G1 + WT12T1
   records by hand from the equations of docs/import.md (X = Xs + Xm, X' = Xs + Xm Xr/(Xm + Xr),
   T'o = (Xr + Xm)/(w_b Rr); H = H1 + H2, HTFRAC = H1/H, FREQ1 = sqrt(w_b K (1/2H1 + 1/2H2))/2pi,
   DSHAFT = D): it imports back to the same H1, H2, K, D, X, X', T0', Rs (1e-9 relative) and the
   same shaft mode in `eig` as config/scenarios/example1_infinite_bus.yaml (the same turbine at
   the same aerodynamic power on the same infinite bus).
3. Errors: an unsupported model, a double cage, a drive train without its generator, a bad
   FREQ1, a wrong number of values name the DYR line and what to do; ignored records are listed.
"""
import dataclasses
import math
import pathlib

import numpy as np
import pytest

from grid_bus.network.case import load_case
from grid_bus.network.importers import import_network
from grid_bus.schema import ConfigError
from wind_emulator.cli import main
from wind_emulator.dyr_wind import wind_device
from wind_emulator.model import wind_generator as wg
from wind_emulator.model.induction_generator import open_circuit_time_constant, transient_reactance
from wind_emulator.model.turbine import drive_train_pu_values, load_generator, load_turbine
from wind_emulator.scenario import load_scenario
from wind_emulator.small_signal import linearise, modes

ROOT = pathlib.Path(__file__).resolve().parents[1]
CONFIG = ROOT / "config"
W_B = 2.0 * math.pi * 60.0


def oscillatory(scenario_path, zeta_max=0.3):
    a, labels = linearise(load_scenario(scenario_path))
    return sorted((m for m in modes(a, labels) if m.frequency_hz > 1e-6 and m.damping_ratio < zeta_max),
                  key=lambda m: m.frequency_hz)


# ------------------------------------------------------------------ 1. the two-area case
def test_the_two_area_raw_and_dyr_give_the_yaml_machines_and_its_modes(tmp_path):
    out = tmp_path / "two_area_dyr.yaml"
    sc_path = tmp_path / "two_area_dyr_scenario.yaml"
    assert main(["import", str(CONFIG / "networks" / "two_area_book.raw"), "--dyr",
                 str(CONFIG / "networks" / "two_area_book.dyr"), "-o", str(out), "--scenario", str(sc_path)]) == 0
    imported, book = load_case(out), load_case(CONFIG / "networks" / "two_area_book.yaml")
    assert len(imported.machines) == len(book.machines) == 4
    for got, want in zip(imported.machines, book.machines):
        assert (got.bus, got.name) == (want.bus, f"G{want.bus}-1")
        assert dataclasses.replace(got, name=want.name) == want            # every field, exciter and governor
    got, want = oscillatory(sc_path), oscillatory(CONFIG / "scenarios" / "two_area_book.yaml")
    assert len(got) == len(want) == 4                  # the inter-area and the two local modes, and the exciters'
    for g, w in zip(got, want):
        print(f"{g.frequency_hz:.9f} Hz zeta {g.damping_ratio:.6f} | YAML {w.frequency_hz:.9f} Hz zeta {w.damping_ratio:.6f}")
        assert g.frequency_hz == pytest.approx(w.frequency_hz, abs=1e-6)
        assert g.damping_ratio == pytest.approx(w.damping_ratio, abs=1e-6)


def test_the_import_summary_lists_what_the_dyr_gave_and_what_it_left_out(capsys, tmp_path):
    main(["import", str(CONFIG / "networks" / "two_area_book.raw"), "--dyr", str(CONFIG / "networks" / "two_area_book.dyr"),
          "-o", str(tmp_path / "n.yaml")])
    text = capsys.readouterr().out
    assert "with dynamic data" in text and "4 machines, 4 exciters, 4 governors" in text
    assert "two_area_book.dyr line 15 (EXST1 at bus 1 '1'): E_fd limits held at VRMIN = -5, VRMAX = 5 pu" in text
    assert "rate limits UO = 1, UC = -1 pu/s not modelled" in text
    assert "generator '1' at bus 101 has no dynamic model" in text
    assert not (tmp_path / "n_scenario.yaml").exists()        # no wind generators: no scenario unless asked for


# ------------------------------------------------------------------ 2. the project's own turbine as WT1G1 + WT12T1
def own_turbine_records():
    """WT1G1 and WT12T1 CONs of windpact_break50 + ig_1p68, worked out from the equations."""
    t, g = load_turbine(CONFIG / "turbines" / "windpact_break50.yaml"), load_generator(CONFIG / "generators" / "ig_1p68.yaml")
    h1, h2, k, d = drive_train_pu_values(t, g)
    x = g.xs_pu + g.xm_pu
    x_tr = g.xs_pu + g.xm_pu * g.xr_pu / (g.xm_pu + g.xr_pu)
    t_o = (g.xr_pu + g.xm_pu) / (W_B * g.rr_pu)
    freq1 = math.sqrt(W_B * k * (1.0 / (2.0 * h1) + 1.0 / (2.0 * h2))) / (2.0 * math.pi)
    return dict(h1=h1, h2=h2, k=k, d=d, x=x, x_tr=x_tr, t_o=t_o, rs=g.rs_pu, freq1=freq1, generator=g, turbine=t)


def infinite_bus_raw(p_mw: float, mbase: float, zr: float) -> str:
    """One 0.69 kV bus: an infinite source (GENCLS H = 0 in the DYR) and the wind generator 'W'."""
    blocks = ["0 / end of load data", "0 / end of fixed shunt data",
              f"1,'1', 0.0, 0.0, 9999.0, -9999.0, 1.0, 0, 100.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1, 100.0, 999.0, -999.0\n"
              f"1,'W', {p_mw!r}, -0.4, 0.0, 0.0, 1.0, 0, {mbase!r}, {zr!r}, 0.18, 0.0, 0.0, 1.0, 1, 100.0, 9.0, 0.0\n"
              "0 / end of generator data"] + [f"0 / end of {b} data" for b in (
                  "branch", "transformer", "area", "two-terminal dc", "vsc dc", "impedance correction",
                  "multi-terminal dc", "multi-section line", "zone", "inter-area transfer", "owner", "facts device",
                  "switched shunt")]
    return ("0, 100.0, 33, 0, 1, 60.0 / one wind generator on an infinite bus\nDYR wind test\n\n"
            "1,'INF', 0.69, 3, 1, 1, 1, 1.0, 0.0\n0 / end of bus data\n" + "\n".join(blocks) + "\nQ\n")


def own_turbine_dyr(r, extra="") -> str:
    return ("1 'GENCLS' 1  0.0 0.0 /\n"
            f"1 'WT1G1' 'W'  {r['t_o']!r} 0.0 {r['x']!r} {r['x_tr']!r} 0.0 {r['generator'].xs_pu!r}\n"
            "   1.0 0.0 1.2 0.0 /\n"
            f"1 'WT12T1' 'W' {r['h1'] + r['h2']!r} 0.0 {r['h1'] / (r['h1'] + r['h2'])!r} {r['freq1']!r} {r['d']!r} /\n"
            "1 'WT12A1' 'W' 0.02 0.4 -0.6 0.2 0.1 0.3 0.3 0.3 0.6 0.2 0.8 0.1 0.95 0.05 /\n" + extra)


@pytest.fixture(scope="module")
def own_turbine(tmp_path_factory):
    """The example-1 device's electrical output at 15 m/s on the 1 pu infinite bus as PG, and the
    DYR records of its data, imported."""
    r = own_turbine_records()
    spec = wg.DeviceSpec("wt01", "1", "two_inertia", 1, r["turbine"], r["generator"])
    p = wg.build_params([spec])
    _, s_out = wg.initial_state(np.array([1.0 + 0j]), wg.aerodynamic_power_pu(np.array([15.0]), p), p)
    tmp = tmp_path_factory.mktemp("own")
    raw, dyr = tmp / "wind.raw", tmp / "wind.dyr"
    raw.write_text(infinite_bus_raw(float(s_out[0].real) * 1.68, 1.68, r["rs"]))
    dyr.write_text(own_turbine_dyr(r))
    code = main(["import", str(raw), "--dyr", str(dyr), "-o", str(tmp / "wind.yaml")])
    return r, tmp, code


def test_the_own_turbine_imports_back_to_its_data(own_turbine):
    r, tmp, code = own_turbine
    assert code == 0
    g = load_generator(tmp / "wind_wt1_W_generator.yaml")
    t = load_turbine(tmp / "wind_wt1_W_turbine.yaml")
    dt = t.drive_train_pu
    for got, want in ((dt.h1_s, r["h1"]), (dt.h2_s, r["h2"]), (dt.k_pu, r["k"]),
                      (g.xs_pu + g.xm_pu, r["x"]), (transient_reactance(g.xs_pu, g.xm_pu, g.xr_pu), r["x_tr"]),
                      (open_circuit_time_constant(g.xm_pu, g.xr_pu, g.rr_pu), r["t_o"]), (g.rs_pu, r["rs"])):
        assert got == pytest.approx(want, rel=1e-9)
    assert dt.d_pu == r["d"] == 0.0
    own = r["generator"]                          # and the circuit itself, which the four numbers fix
    assert (g.xs_pu, g.xm_pu, g.xr_pu, g.rr_pu) == pytest.approx((own.xs_pu, own.xm_pu, own.xr_pu, own.rr_pu), rel=1e-9)
    assert (g.rated_mva, g.rated_kv) == (1.68, 0.69)
    sc = load_scenario(tmp / "wind_scenario.yaml")
    (dev,) = sc.data.devices
    assert (dev.name, dev.bus, dev.model, dev.n_turbines) == ("wt1_W", "1", "two_inertia", 1)
    assert sc.case.buses[0].type == "infinite"


def test_the_own_turbine_has_the_shaft_mode_of_example_1(own_turbine):
    """Same data, same aerodynamic power (the device's 15 m/s P_aero recovered from PG at 1 pu),
    same infinite bus: the same modes as example 1 (docs/model.md 12: 4.87 Hz, 1.98 Hz)."""
    _, tmp, _ = own_turbine
    got, want = oscillatory(tmp / "wind_scenario.yaml", 1.0), oscillatory(CONFIG / "scenarios" / "example1_infinite_bus.yaml", 1.0)
    assert len(got) == len(want) == 2
    for g, w in zip(got, want):
        print(f"imported {g.frequency_hz:.9f} Hz zeta {g.damping_ratio:.6f} | example 1 {w.frequency_hz:.9f} Hz")
        assert g.frequency_hz == pytest.approx(w.frequency_hz, rel=1e-7)
        assert g.damping_ratio == pytest.approx(w.damping_ratio, rel=1e-6)
    assert got[1].frequency_hz == pytest.approx(4.87, abs=0.005)


def test_the_summary_says_what_the_wind_import_did(own_turbine, capsys):
    r, tmp, _ = own_turbine
    main(["import", str(tmp / "wind.raw"), "--dyr", str(tmp / "wind.dyr"), "-o", str(tmp / "again.yaml")])
    text = capsys.readouterr().out
    assert "GENCLS with H = 0 s: bus 1 is an infinite bus at 1 pu, 0 deg" in text
    assert "generator 'W' at bus 1 is the wind generator of the WT1G1 record of wind.dyr line 2" in text
    assert "wind.dyr line 5 (WT12A1 at bus 1 'W'): the pseudo-governor is not modelled" in text
    assert "wind device wt1_W at bus 1 (two_inertia, 1 turbine(s))" in text
    assert "not QG = -0.4 Mvar" in text


def test_a_gencls_record_with_an_inertia_is_a_classical_machine(tmp_path):
    """GENCLS H = 6.5 s, D = 1 on the infinite-bus RAW's generator '1' (ZSORCE 0 + j1.0 pu on MBASE
    100 MVA): a classical machine, x'_d = ZSORCE X (what PSS/E's GENCLS takes), stated."""
    raw, dyr = tmp_path / "w.raw", tmp_path / "gencls.dyr"
    raw.write_text(infinite_bus_raw(1.0, 1.68, 0.0048))
    dyr.write_text("1 'GENCLS' 1 6.5 1.0 /\n")
    r = import_network(raw, dyr=dyr)
    (m,) = r.case.machines
    assert (m.model, m.mva, m.h_s, m.d_pu, m.xd_tr_pu, m.xd_st_pu, m.xq_pu, m.xl_pu, m.exciter) == \
        ("classical", 100.0, 6.5, 1.0, 1.0, 1.0, 1.0, 0.0, None)
    assert any("GENCLS: a classical machine, E' behind x'_d = ZSORCE X = 1 pu on 100 MVA, H = 6.5 s, D = 1" in c
               for c in r.summary.converted)


# ------------------------------------------------------------------ 2b. the relay records that go with WT1G1
RELAYS = ("1 'VTGTPAT' 1 1 'W' 0.75 1.3 0.2 0.05 /\n"        # MINS 'VTGTPAT' VOLTBUS GENBUS ID VL VU TP TB
          "2 'FRQTPAT' 1 1 'W' 57.5 62.0 0.3 0.05 /\n")      # MINS 'FRQTPAT' FREBUS GENBUS ID FL FU TP TB


def test_vtgtpat_and_frqtpat_records_become_the_wind_device_s_protection(own_turbine, tmp_path, capsys):
    r, tmp, _ = own_turbine
    dyr = tmp_path / "relays.dyr"
    dyr.write_text(own_turbine_dyr(r, RELAYS))
    assert main(["import", str(tmp / "wind.raw"), "--dyr", str(dyr), "-o", str(tmp_path / "wind.yaml")]) == 0
    text = capsys.readouterr().out
    assert "relays.dyr line 6 (VTGTPAT at bus 1 '1'): the protection of wind device wt1_W" in text
    sc = load_scenario(tmp_path / "wind_scenario.yaml")
    prot = sc.devices[0].protection
    assert prot.breaker_s == 0.05
    got = {(x.quantity, x.trips, x.level, x.delay_s) for x in prot.relays}
    assert got == {("voltage_pu", "below", 0.75, 0.2), ("voltage_pu", "above", 1.3, 0.2),
                   ("frequency_hz", "below", 57.5, 0.3), ("frequency_hz", "above", 62.0, 0.3)}
    assert "(VTGTPAT at bus 1 '1'): VTGTPAT, voltage below 0.75 or above 1.3 pu for TP = 0.2 s" in \
        (tmp_path / "wind_wt1_W_protection.yaml").read_text()


@pytest.mark.parametrize("relays, message", [
    ("1 'VTGTPAT' 7 1 'W' 0.75 1.3 0.2 0.05 /\n",
     r"line 6: VTGTPAT at bus 1 '7': the relay watches bus 7, its generator 'W' is at bus 1; the project's relays "
     r"measure at the device's terminals"),
    ("1 'VTGTPAT' 1 1 'W' 0.75 1.3 0.2 0.05 /\n2 'FRQTPAT' 1 1 'W' 57.5 62.0 0.3 0.1 /\n",
     r"line 7: FRQTPAT at bus 2 '1': breaker time TB = 0.1 s; the other relay of wind device wt1_W has 0.05 s"),
    ("1 'VTGTPAT' 1 1 'X' 0.75 1.3 0.2 0.05 /\n", r"the RAW file has no generator 'X' at bus 1"),
    ("1 'VTGTPAT' 1 1 'W' 0.75 1.3 /\n", r"VTGTPAT at bus 1 '1': 4 values; VTGTPAT has 6 \(GENBUS, ID, VL, VU, TP, TB\)"),
    # levels that cannot be meant
    ("1 'FRQTPAT' 1 1 'W' 0.95 1.05 0.3 0.05 /\n", r"FL = 0.95, FU = 1.05 look like pu; FRQTPAT's levels are in Hz"),
    ("1 'VTGTPAT' 1 1 'W' 1.2 0.8 0.3 0.05 /\n", r"VL = 1.2 must be below VU = 0.8"),
])
def test_bad_relay_records_are_refused_with_the_line(own_turbine, tmp_path, relays, message):
    r, tmp, _ = own_turbine
    dyr = tmp_path / "relays.dyr"
    dyr.write_text(own_turbine_dyr(r, relays))
    with pytest.raises(ConfigError, match=message):
        import_network(tmp / "wind.raw", dyr=dyr)


# ------------------------------------------------------------------ 3. errors
@pytest.mark.parametrize("dyr, message", [
    ("1 'GENTPJ' 1 8.0 0.03 0.4 0.05 6.5 0 1.8 1.7 0.3 0.55 0.25 0.2 0 0 0 /\n",
     r"line 1: GENTPJ at bus 1 '1': model GENTPJ is not supported .*remove the record"),
    ("1 'GENCLS' 1 6.5 0.0 /\n1 'SEXS' 1 0.1 10.0 100.0 0.1 -5.0 5.0 /\n",
     r"machine 'G1-1': a classical machine .* an exciter cannot act on it"),
    ("1 'WT12T1' 'W' 3.4 0 0.5 4.0 0 /\n", r"line 1: WT12T1 at bus 1 'W': a drive train without its generator"),
    ("1 'WT1G1' 'W' 0.81 0.035 3.6 0.21 0.15 0.1 1 0.025 1.2 0.14 /\n1 'WT12T1' 'W' 3.4 0 0.5 4.0 0 /\n",
     r"line 1 \(WT1G1 at bus 1 'W'\): a double-cage generator .* set T''o = X'' = 0"),
    ("1 'WT1G1' 'W' 0.99 0 3.89 0.18 0 0.09 1 0 1.2 0 /\n1 'WT12T1' 'W' 3.4 0 0.5 0.067 0 /\n",
     r"line 2 \(WT12T1 at bus 1 'W'\): FREQ1 = 0.067 Hz is outside \[0.1, 20\] Hz"),
    ("1 'WT12T1' 'W' 3.4 0 0.5 /\n", r"line 1: WT12T1 at bus 1 'W': 3 values; WT12T1 has 5 \(H, DAMP, HTFRAC, FREQ1, DSHAFT\)"),
    ("1 'WT4G1' 'W' 0.02 0.1 /\n", r"line 1: WT4G1 at bus 1 'W': only fixed-speed \(Type 1\) wind generators"),
    ("3 'WT1G1' 'W' 0.99 0 3.89 0.18 0 0.09 1 0 1.2 0 /\n", r"the RAW file has no generator 'W' at bus 3"),
    ("1 'WT1G1' 'W' 0.99 0 3.89 0.18 0 0.09 1 0 1.2 0 \n", r"line 1: the record is not ended by '/'"),
])
def test_a_dyr_record_that_cannot_be_imported_names_its_line(tmp_path, dyr, message):
    raw, path = tmp_path / "w.raw", tmp_path / "bad.dyr"
    raw.write_text(infinite_bus_raw(1.0, 1.68, 0.0048))
    path.write_text(dyr)
    with pytest.raises(ConfigError, match=message) as err:
        for rec in import_network(raw, dyr=path).wind:            # the import, then the wind devices (as `import`)
            wind_device(rec, "w")
    assert "bad.dyr" in str(err.value)


def test_an_exciter_without_a_counterpart_is_ignored_and_listed(tmp_path):
    dyr = (CONFIG / "networks" / "two_area_book.dyr").read_text().replace(
        "   1 'EXST1' 1   0.01  99.0 -99.0  0.0  0.0  200.0  0.05  5.0 -5.0  0.0  0.0  1.0 /",
        "   1 'IEEET1' 1  0.0 400.0 0.04 7.3 -7.3 1.0 0.8 0.03 1.0 0 2.47 0.035 4.5 0.47 /")
    path = tmp_path / "ieeet1.dyr"
    path.write_text(dyr)
    result = import_network(CONFIG / "networks" / "two_area_book.raw", dyr=path)
    assert result.case.machines[0].exciter is None and result.case.machines[1].exciter is not None
    assert any("ieeet1.dyr line 15 (IEEET1 at bus 1 '1'): IEEET1 (exciter) has no counterpart in the grid's models: "
               "ignored, its machine's field voltage E_fd is held constant" in i for i in result.summary.ignored)


def test_dyr_data_go_with_a_raw_file_only(tmp_path):
    path = tmp_path / "a.dyr"
    path.write_text("")
    with pytest.raises(ConfigError, match=r"PSS/E dynamics data go with a PSS/E RAW file"):
        import_network(_m_case(tmp_path), dyr=path)


def _m_case(tmp_path):
    m = tmp_path / "c.m"
    m.write_text("function mpc = c\nmpc.baseMVA = 100;\nmpc.bus = [1 3 0 0 0 0 1 1 0 230 1 1.1 0.9];\n"
                 "mpc.gen = [1 0 0 10 -10 1 100 1 10 0];\nmpc.branch = zeros(0, 13);\n")
    return m


def two_area_with(tmp_path, old: str, new: str, name="variant.dyr"):
    """two_area_book.dyr with the records of bus 1 `old` replaced by `new`; imported."""
    text = (CONFIG / "networks" / "two_area_book.dyr").read_text()
    assert old in text
    path = tmp_path / name
    path.write_text(text.replace(old, new, 1))
    return import_network(CONFIG / "networks" / "two_area_book.raw", dyr=path)


def test_gensal_maps_with_x_q_transient_equal_to_x_q_and_starts_in_steady_state(tmp_path):
    from grid_bus.grid_half import GridHalf
    from grid_bus.network import sync_machine as sm
    r = two_area_with(tmp_path, "   1 'GENROU' 1   8.0  0.03  0.4  0.05  6.5  0.0  1.8  1.7  0.30  0.55  0.25  0.2  0.0  0.0 /",
                      "   1 'GENSAL' 1   8.0  0.03  0.05  6.5  0.0  1.8  1.7  0.30  0.25  0.2  0.1  0.3 /")
    m = r.case.machines[0]
    assert (m.td0_tr_s, m.td0_st_s, m.tq0_st_s, m.h_s, m.xd_pu, m.xq_pu, m.xd_tr_pu, m.xd_st_pu, m.xq_st_pu, m.xl_pu) == \
        (8.0, 0.03, 0.05, 6.5, 1.8, 1.7, 0.30, 0.25, 0.25, 0.2)
    assert m.xq_tr_pu == m.xq_pu == 1.7                     # no q-axis transient circuit
    assert any("saturation S(1.0) = 0.1, S(1.2) = 0.3" in i for i in r.summary.ignored)
    grid = GridHalf(r.case, [], [], np.zeros(0, dtype=complex), 1.0 / 240.0)
    grid.initialise(lambda v: np.zeros(0, dtype=complex))
    assert abs(grid.x_m[sm.EDP, 0]) < 1e-12                 # E'_d = 0: the decoupled state stays at rest
    sol = grid.solve(np.zeros(0, dtype=complex))
    dx, _ = sm.derivatives(grid.x_m, sol.v_bus[grid.machine_bus], grid.machines, grid.refs)
    assert np.max(np.abs(dx)) < 1e-9


def test_sexs_is_the_type_0_exciter_and_ieeeg1_with_a_steam_chest_is_listed(tmp_path):
    r = two_area_with(tmp_path, "   1 'EXST1' 1   0.01  99.0 -99.0  0.0  0.0  200.0  0.05  5.0 -5.0  0.0  0.0  1.0 /",
                      "   1 'SEXS' 1   0.1  10.0  200.0  0.05  -5.0  5.0 /")
    ex = r.case.machines[0].exciter
    # T_C = (TA/TB) TB = 1 s, T_B = 10 s, K_A = K, T_A = TE, limits EMIN, EMAX, no transducer
    assert (ex.tc_s, ex.tb_s, ex.ka, ex.ta_s, ex.efd_min_pu, ex.efd_max_pu, ex.tr_s) == \
        pytest.approx((1.0, 10.0, 200.0, 0.05, -5.0, 5.0, 0.0), rel=1e-15)
    r = two_area_with(tmp_path, "   1 'IEEEG1' 1   0 0  25.0  0.5  0.0  0.1  1.0 -1.0  1.0  0.0   0.0",
                      "   1 'IEEEG1' 1   0 0  25.0  0.5  0.0  0.1  1.0 -1.0  1.0  0.0   0.3")
    assert r.case.machines[0].governor is None and r.case.machines[1].governor is not None
    assert any("line 19 (IEEEG1 at bus 1 '1'): the steam-chest lag T4 = 0.3 s has no counterpart in the grid's "
               "governor: ignored, its machine's mechanical power P_m is held constant" in i for i in r.summary.ignored)
