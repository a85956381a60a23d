"""What an imported network does in the dynamics, by choice (grid_bus.network.importers.dynamics,
docs/import.md): a MATPOWER case has no dynamic data, so a scenario on it is refused with how to
give some; `--machines classical`, `--slack infinite` and `--loads` give it, each stated in the
summary; a PSS/E GENCLS record is a classical machine; the classical machine swings at the
frequency of its closed form.
"""
import math
import pathlib

import numpy as np
import pytest

from grid_bus.network.case import load_case
from grid_bus.network.importers import import_network
from grid_bus.schema import ConfigError
from wind_emulator.cli import main
from wind_emulator.scenario import load_scenario
from wind_emulator.simulator import simulate

ROOT = pathlib.Path(__file__).resolve().parents[1]
TURBINE = ROOT / "config" / "turbines" / "windpact_break50.yaml"
GENERATOR = ROOT / "config" / "generators" / "ig_1p68.yaml"
W_B = 2 * math.pi * 60.0


@pytest.fixture(scope="module")
def case14():
    andes = pytest.importorskip("andes")
    return pathlib.Path(andes.get_case("matpower/case14.m"))


def park_scenario(path, network, duration_s=3.0):
    """A 21-turbine equivalent at bus 14 of case14 and a 5-cycle fault at bus 5 (the verdict issue's case)."""
    path.write_text(f"""scenario:
  name: case14_park
  network: {network}
  duration_s: {duration_s}
  devices:
    - {{name: park, bus: "14", turbine: {TURBINE}, generator: {GENERATOR}, wind_mps: 14.0, n_turbines: 21}}
  events:
    - {{kind: apply_fault, target: "5", at_s: 1.0, duration_cycles: 5}}
""")
    return path


def test_a_matpower_case_has_no_voltage_source_and_a_scenario_on_it_is_refused_with_how_to_give_one(case14, tmp_path,
                                                                                                    capsys):
    assert main(["import", str(case14), "-o", str(tmp_path / "c14.yaml")]) == 0
    out = capsys.readouterr().out
    assert "dynamics: no voltage source (a scenario on this network is refused)" in out
    with pytest.raises(ConfigError) as err:
        load_scenario(park_scenario(tmp_path / "sc.yaml", tmp_path / "c14.yaml"))
    text = str(err.value)
    assert "scenario.network: network 'case14': the network has no voltage source in the dynamics" in text
    assert "its generators at bus(es) 1, 2, 3, 6, 8 have no dynamic model" in text
    assert "--machines classical" in text and "--slack infinite" in text and "--dyr" in text


def test_classical_machines_by_the_stated_rule_hold_the_network_through_the_fault(case14, tmp_path, capsys):
    assert main(["import", str(case14), "-o", str(tmp_path / "c14.yaml"), "--machines", "classical"]) == 0
    out = capsys.readouterr().out
    assert "dynamics: voltage sources 5 classical machines (G1, G2, G3, G6, G8)" in out
    assert ("generator bus 1 without a dynamic model: a classical machine (--machines classical) with H = 5 s and "
            "x'_d = 0.3 pu on 100 MVA (typical data, not the plant's)") in out
    case = load_case(tmp_path / "c14.yaml")
    assert [(m.bus, m.model, m.h_s, m.xd_tr_pu, m.mva) for m in case.machines] == [
        (b, "classical", 5.0, 0.3, 100.0) for b in ("1", "2", "3", "6", "8")]
    assert "--machines classical" in (tmp_path / "c14.yaml").read_text()        # the header says how it was made
    shipped = ROOT / "config" / "networks" / "case14.yaml"                       # docs/import.md's example
    assert load_case(shipped) == case
    r = simulate(load_scenario(ROOT / "config" / "scenarios" / "case14_park.yaml"))
    print(r.message)
    assert r.status == "finished" and "(stable: every device within its pull-out slip" in r.message, r.message
    v = np.abs(r.v_bus[r.t_s > 1.5])
    assert r.t_s[-1] == 5.0 and v.min() > 0.8                 # the network recovers (without sources it sat at 0.25 pu)


def test_the_slack_as_an_infinite_bus(case14):
    r = import_network(case14, slack="infinite")
    assert [b.type for b in r.case.buses if b.id == "1"] == ["infinite"]
    assert any("swing bus 1 without a machine: an infinite bus at 1.06 pu, 0 deg in the dynamics (--slack infinite)"
               in c for c in r.summary.converted)
    assert r.summary.dynamics == "  dynamics: voltage sources infinite bus 1"


def test_the_load_conversion_is_an_option_stated_in_the_summary(case14):
    default = import_network(case14)
    assert all((ld.p_impedance_share, ld.q_impedance_share, ld.p_current_share) == (1.0, 1.0, 0.0)
               for ld in default.case.loads)                                  # MATPOWER's rule: constant impedance
    r = import_network(case14, machines="classical", loads=(0.5, 0.25, 0.0, 1.0))
    assert all((ld.p_current_share, ld.p_impedance_share, ld.q_current_share, ld.q_impedance_share)
               == (0.5, 0.25, 0.0, 1.0) for ld in r.case.loads)
    assert any("of the constant-power part, P 50 % constant current and 25 % constant impedance, Q 0 % and 100 %"
               in c for c in r.summary.converted)
    with pytest.raises(ConfigError, match=r"load conversion PI \+ PZ = 1.5 and QI \+ QZ = 1 must each be at most 1"):
        import_network(case14, loads=(1.0, 0.5, 0.0, 1.0))


def test_a_bad_load_conversion_on_the_command_line_names_the_option(case14, tmp_path, capsys):
    with pytest.raises(SystemExit) as ex:
        main(["import", str(case14), "-o", str(tmp_path / "c.yaml"), "--loads", "0,1,2"])
    assert ex.value.code == 2
    assert "--loads: '0,1,2': give four fractions PI,PZ,QI,QZ in [0, 1]" in capsys.readouterr().err
    assert main(["import", str(case14), "-o", str(tmp_path / "c.yaml"), "--loads", "0.5,0.6,0,1"]) == 2
    assert "load conversion PI + PZ = 1.1 and QI + QZ = 1 must each be at most 1" in capsys.readouterr().err


def test_a_classical_machine_swings_at_the_frequency_of_its_closed_form(tmp_path):
    """A classical machine (E' behind x'_d = 0.3 pu on 900 MVA = 1/30 pu on 100 MVA, H = 6.5 s, D = 0)
    at bus G generating 5 pu, |V_G| = 1, a line j0.1 to a 1 pu infinite bus. By hand: sin(theta_G) =
    5 x 0.1 = 0.5, theta_G = 30 deg; Q_G = (1 - cos 30 deg) / 0.1 = 1.3397 pu; I = conj(S / V_G);
    E' = V_G + j x'_d I; the synchronising power K_s = |E'| cos(delta_0) / (x'_d + 0.1) [pu/rad, system
    base] and f = sqrt(w_b K_s (100/900) / 2H) / 2 pi. Disturbed by a 1-step fault through j0.5 pu at G,
    the speed oscillates at f (undamped: no damper circuit acts)."""
    net = tmp_path / "omib.yaml"
    net.write_text("""network:
  name: omib_classical
  buses:
    - {id: "inf", name: infinite bus, base_kv: 230.0, type: infinite, v_pu: 1.0}
    - {id: "G", name: machine terminals, base_kv: 20.0, type: pv, v_pu: 1.0, p_gen_pu: 5.0}
  branches:
    - {id: "line", from_bus: "inf", to_bus: "G", r_pu: 0.0, x_pu: 0.1}
  machines:
    - {name: G1, bus: "G", mva: 900.0, xl_pu: 0.0, ra_pu: 0.0, xd_pu: 0.3, xd_tr_pu: 0.3, xd_st_pu: 0.3,
       td0_tr_s: 1.0, td0_st_s: 1.0, xq_pu: 0.3, xq_tr_pu: 0.3, xq_st_pu: 0.3, tq0_tr_s: 1.0, tq0_st_s: 1.0,
       h_s: 6.5}
""")
    sc = tmp_path / "omib_sc.yaml"
    sc.write_text(f"""scenario:
  name: omib_classical
  network: {net}
  duration_s: 10.0
  events:
    - {{kind: apply_fault, target: G, at_s: 0.5, duration_s: {1 / 240!r}, x_pu: 0.5}}
""")
    v_g = np.exp(1j * math.radians(30.0))
    i = np.conj((5.0 + 1j * (1.0 - math.cos(math.radians(30.0))) / 0.1) / v_g)
    e = v_g + 1j * (0.3 / 9.0) * i
    k_s = abs(e) * math.cos(np.angle(e)) / (0.3 / 9.0 + 0.1)
    f_hand = math.sqrt(W_B * k_s / 9.0 / (2 * 6.5)) / (2 * math.pi)
    r = simulate(load_scenario(sc))
    assert r.status == "finished", r.message
    assert load_case(net).machines[0].model == "classical"
    t = r.t_s
    # the terminal bus angle swings with the rotor
    ang = np.unwrap(np.angle(r.v_bus[:, r.bus_ids.index("G")]))
    x = ang[t > 0.6] - ang[t > 0.6].mean()
    tt = t[t > 0.6]
    up = np.flatnonzero((x[:-1] < 0) & (x[1:] >= 0))
    crossings = tt[up] - x[up] * (tt[up + 1] - tt[up]) / (x[up + 1] - x[up])
    f_run = (len(crossings) - 1) / (crossings[-1] - crossings[0])
    print(f"classical machine: {f_run:.4f} Hz against {f_hand:.4f} Hz by hand")
    assert f_run == pytest.approx(f_hand, rel=0.01)
