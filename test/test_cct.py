"""`wind-emulator cct`: the critical clearing time by bisection on the run's verdict
(wind_emulator.studies.cct), against a boundary found by hand, and what moves with a fault's
clearing.
"""
import json
import pathlib

import pytest

from conftest import weak_connection
from wind_emulator.cli import main
from wind_emulator.scenario import load_scenario
from wind_emulator.studies.cct import fault_event, resolving_step, with_fault_duration

ROOT = pathlib.Path(__file__).resolve().parents[1]
H = 1.0 / 240.0


def weak_case(tmp_path):
    """One turbine at 15 m/s behind X_e = 0.20 pu from an infinite bus, a bolted terminal fault at 1 s
    (conftest.weak_connection). By hand (bisection with the verdict off, runs taken to 40 s,
    docs/model.md 14): at h = 1/240 s a fault of 107 steps (0.44583 s) is survived, one of 108
    (0.45 s) is not (the slip runs away to -1.16 by 25 s)."""
    return weak_connection(tmp_path, 24, duration_s=10.0, xe=0.20)


def test_the_cct_of_a_weak_connection_is_the_boundary_found_by_hand(tmp_path, capsys):
    # tolerance 2.5 ms: runs at h / 2 = 2.083 ms; the bracket must sit in the hand-found one,
    # widened by one of those steps (the finer step moves the trajectory by its own error)
    assert main(["cct", str(weak_case(tmp_path)), "--tolerance", "0.0025", "--json"]) == 0
    out = capsys.readouterr().out
    result = json.loads(out.strip().splitlines()[-1])
    print(out)
    h = H / 2
    assert result["step_s"] == pytest.approx(h)
    assert 107 * H - h <= result["stable_s"] < result["unstable_s"] <= 108 * H + h
    assert result["unstable_s"] - result["stable_s"] == pytest.approx(h)
    assert result["cause"].startswith("unstable: wt01 ran away at t = ")
    assert "cleared by its own duration; bisection to 0.0025 s with runs at h = 2.08333 ms" in out


def test_one_row_per_model(tmp_path, capsys):
    assert main(["cct", str(weak_case(tmp_path)), "--tolerance", "0.005", "--models", "two_inertia,one_inertia",
                 "--json"]) == 0
    rows = json.loads(capsys.readouterr().out.strip().splitlines()[-1])["rows"]
    assert [r["model"] for r in rows] == ["two_inertia", "one_inertia"]
    assert all(r["stable_s"] < r["unstable_s"] for r in rows)


def test_a_fault_cleared_by_events_moves_them_all():
    """park7_fig7: the bus-15 fault at 1 s is cleared by clear_fault 15 and trip_branch L15-16_1 at
    65 cycles; a duration of 0.2 s moves both to 1.2 s."""
    sc = load_scenario(ROOT / "config" / "scenarios" / "park7_fig7.yaml")
    i, clearing = fault_event(sc.data, 1)
    assert [(sc.data.events[j].kind, sc.data.events[j].target) for j in clearing] == [
        ("clear_fault", "15"), ("trip_branch", "L15-16_1")]
    moved = with_fault_duration(sc, 1, 0.2)
    assert [(e.kind, e.time_s) for e in moved.data.events] == [("apply_fault", 1.0), ("clear_fault", 1.2),
                                                               ("trip_branch", 1.2)]


def test_the_step_resolves_the_tolerance():
    assert resolving_step(H, 1e-3) == pytest.approx(H / 5)       # 0.833 ms <= 1 ms
    assert resolving_step(H, 0.01) == H                          # the scenario's own step already does


def test_bad_requests_name_what_is_allowed(tmp_path, capsys):
    path = str(weak_case(tmp_path))
    assert main(["cct", path, "--event", "2"]) == 2
    assert "--event 2: the scenario has 1 apply_fault event(s); allowed 1 to 1" in capsys.readouterr().err
    assert main(["cct", path, "--tolerance", "0"]) == 2
    assert "--tolerance 0.0: must be a finite number > 0 [s]" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["cct", path, "--models", "five_inertia"])
    assert "give a comma-separated list of two_inertia, one_inertia, equivalent" in capsys.readouterr().err
