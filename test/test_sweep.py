"""Studies (wind_emulator.studies, `wind-emulator sweep`, docs/studies.md): a study file expands into
the cases it says, each a validated scenario; a case's columns follow from its run by the
definitions of docs/studies.md; the same study gives the same rows serially, on a two-worker
local Dask cluster and with a worker killed mid-study; a stopped study resumes; bad input stops
with the field named."""
import json
import math
import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from conftest import derived_scenario
from grid_bus.schema import ConfigError
from wind_emulator.studies.metrics import settling_time
from wind_emulator.studies.study import load_study
from wind_emulator.studies.sweep import JOURNAL, run_study

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "config"
WIND_EMULATOR = ROOT / ".venv" / "bin" / "wind-emulator"


def write_study(tmp_path, body: dict, name="s") -> Path:
    """A study file in tmp_path whose scenario path is absolute."""
    doc = {"study": dict({"name": name}, **body)}
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


def short_example1(tmp_path, duration_s=2.0) -> Path:
    """Example 1 (fault at 1 s for 0.1 s) cut to duration_s, a copy with absolute paths."""
    return derived_scenario(CONFIG / "scenarios" / "example1_infinite_bus.yaml", tmp_path / "example1_2s.yaml",
                            duration_s=duration_s)


# ------------------------------------------------------------------ the cases a study file says
def test_grid_axes_combine_first_slowest_and_samples_are_seeded(tmp_path):
    study = load_study(write_study(tmp_path, {
        "scenario": str(short_example1(tmp_path)),
        "grid": [{"path": "model", "values": ["two_inertia", "one_inertia"]},
                 {"path": "devices[*].wind_mps", "name": "wind_mps", "values": [9.0, 12.0, 15.0]}],
        "samples": {"n": 4, "seed": 11, "axes": [{"path": "fault.r_pu", "uniform": [0.0, 0.01]}]}}))
    points = study.points()
    assert len(points) == 2 * 3 * 4
    assert [(p["model"], p["wind_mps"]) for p in points[::4]] == [
        (m, w) for m in ("two_inertia", "one_inertia") for w in (9.0, 12.0, 15.0)]
    draws = np.random.default_rng(11).uniform(0.0, 0.01, 4)       # numpy's generator, drawn as documented
    assert [p["fault.r_pu"] for p in points[:4]] == pytest.approx(list(draws), abs=0)
    assert [p["fault.r_pu"] for p in points[4:8]] == [p["fault.r_pu"] for p in points[:4]]
    assert load_study(study.path).points() == points                # seeded: the same every time
    cases = study.cases(tmp_path)
    c = cases[5]                                                    # two_inertia, 12 m/s, draw 1
    assert c.scenario.data.devices[0].wind_mps == 12.0 and c.scenario.devices[0].model == "two_inertia"
    assert c.scenario.data.events[0].r_pu == pytest.approx(draws[1], abs=0)
    assert cases[12].scenario.devices[0].model == "one_inertia"


def test_fault_paths_move_what_clears_the_fault(tmp_path):
    """example 4's bus-15 fault is cleared by a clear_fault and a line trip at 65 cycles: its
    duration moves both; its bus moves its clear_fault."""
    study = load_study(write_study(tmp_path, {
        "scenario": str(CONFIG / "scenarios" / "example4_detailed.yaml"),
        "grid": [{"path": "fault.duration_s", "values": [0.125, 0.25]}, {"path": "fault.bus", "values": ["16"]},
                 {"path": "devices[wt01,wt02].wind_mps", "name": "wind_12", "values": [9.5]}]}))
    cases = study.cases(tmp_path)
    ev = cases[1].scenario.data.events
    assert [(e.kind, e.target) for e in ev] == [("apply_fault", "16"), ("clear_fault", "16"), ("trip_branch", "L15-16_1")]
    assert ev[1].time_s == ev[2].time_s == pytest.approx(1.25)
    assert [d.wind_mps for d in cases[0].scenario.data.devices[:3]] == [9.5, 9.5, 14.0]


def test_an_own_duration_fault_gets_its_duration_set(tmp_path):
    study = load_study(write_study(tmp_path, {"scenario": str(short_example1(tmp_path)),
                                              "grid": [{"path": "fault.duration_s", "values": [0.2]}]}))
    assert study.cases(tmp_path)[0].scenario.data.events[0].duration == pytest.approx(0.2)


@pytest.mark.parametrize("body, message", [
    ({"grid": [{"path": "devices[*].wind_mps", "name": "wind_mps", "values": [10.0, 50.0]}]},
     r"case 1 \(wind_mps = 50.0\): scenario.devices\[0\].wind_mps = 50 is outside \[3, 30\] m/s"),
    ({"grid": [{"path": "fault.duration_s", "values": [0.101]}]},
     r"case 0 .*events\[0\] \(apply_fault '1'\): end 1.101 s is not a multiple of the step"),
    ({"grid": [{"path": "devices[wt09].wind_mps", "values": [10.0]}]}, r"'wt09' is not a device of the base scenario"),
    ({"grid": [{"path": "generator.rs_pu", "values": [0.1]}]}, r"axis path 'generator.rs_pu' is not known; allowed"),
    ({"grid": [{"path": "model", "values": ["three_inertia"]}]}, r"model = 'three_inertia'; allowed: two_inertia"),
    ({"compute": ["outcome", "cct", "eigenvalues"]}, r"compute: 'eigenvalues' is not known; allowed: outcome, cct"),
    ({"compute": ["outcome", "modes"]}, r"compute: modes needs `signals`"),
    ({"samples": {"n": 2, "seed": 1, "axes": [{"path": "duration_s", "uniform": [3.0, 2.0]}]}},
     r"uniform = \[3.0, 2.0\]; give \[low, high\] with low < high"),
])
def test_bad_studies_stop_with_the_field_and_what_is_allowed(tmp_path, body, message):
    path = write_study(tmp_path, dict({"scenario": str(short_example1(tmp_path))}, **body))
    with pytest.raises(ConfigError, match=message):
        load_study(path).cases(tmp_path)


# ------------------------------------------------------------------ the columns of a case
def test_settling_time_of_an_exponential_decay():
    """y = exp(-t / tau) after t = 1 s settles into 5 % of its largest distance from the final
    value (about 0) at tau ln(1 / 0.05) = 3.0 tau after it, to one sample."""
    tau, dt = 0.4, 1e-3
    t = np.arange(0.0, 6.0, dt)
    y = np.where(t > 1.0, np.exp(-(t - 1.0) / tau), 1.0)
    expected = tau * math.log(1 / 0.05)
    got = settling_time(t, y, 1.0, 0.05)
    assert got == pytest.approx(expected, abs=2 * dt)
    assert math.isnan(settling_time(t, np.sin(2 * np.pi * t), 1.0, 0.05))      # never settles


# ------------------------------------------------------------------ running a study
STUDY_BODY = {"grid": [{"path": "devices[*].wind_mps", "name": "wind_mps", "values": [9.0, 12.0, 15.0]},
                       {"path": "fault.duration_s", "values": [0.1, 0.4]}],
              "compute": ["outcome", "first_swing", "min_voltage", "settling", "modes"],
              "signals": ["wt01.generator_speed_pu", "bus.1.v_pu"]}


def rows_without_wall(result):
    return [{k: v for k, v in r.items() if k != "wall_s"} for r in result.rows]


def same_rows(a, b):
    assert len(a) == len(b)
    for ra, rb in zip(a, b):
        assert ra.keys() == rb.keys()
        for k in ra:
            both_nan = isinstance(ra[k], float) and isinstance(rb[k], float) and math.isnan(ra[k]) and math.isnan(rb[k])
            assert both_nan or ra[k] == rb[k], (k, ra[k], rb[k])


@pytest.fixture(scope="module")
def serial_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("serial")
    study = load_study(write_study(tmp, dict({"scenario": str(short_example1(tmp))}, **STUDY_BODY)))
    return study, run_study(study, tmp / "out", serial=True, progress=False)


def test_a_serial_study_gives_one_row_per_case_in_both_formats(serial_run):
    import pyarrow.parquet as pq
    study, result = serial_run
    assert [r["case"] for r in result.rows] == list(range(6))
    assert all(r["status"] in ("finished", "unstable") and r["cause"] for r in result.rows)
    long = [r for r in result.rows if r["fault.duration_s"] == 0.4]
    short = [r for r in result.rows if r["fault.duration_s"] == 0.1]
    # a longer fault is never survived where the shorter one at the same wind was not
    assert not any(s["status"] == "unstable" and l["status"] == "finished" for l, s in zip(long, short))
    # a longer fault accelerates the generator further: a larger first swing of its speed
    assert all(l["first_swing.wt01.generator_speed_pu"] > s["first_swing.wt01.generator_speed_pu"]
               for l, s in zip(long, short))
    assert all(r["min_voltage_bus"] == "1" and r["min_voltage_pu"] == pytest.approx(1.0) for r in result.rows)
    table = pq.read_table(result.table_parquet).to_pydict()
    assert table["case"] == list(range(6)) and table["status"] == [r["status"] for r in result.rows]
    assert table["first_swing.wt01.generator_speed_pu"] == pytest.approx(
        [r["first_swing.wt01.generator_speed_pu"] for r in result.rows])
    header = result.table_csv.read_text().splitlines()[0].split(",")
    assert header[:3] == ["case", "wind_mps", "fault.duration_s"] and "settling_s.wt01.generator_speed_pu" in header


def test_two_dask_workers_give_the_serial_rows_exactly(serial_run, tmp_path):
    study, serial = serial_run
    result = run_study(study, tmp_path / "dask", workers=2, progress=False)
    assert result.ran == 6
    same_rows(rows_without_wall(result), rows_without_wall(serial))


def test_a_killed_worker_loses_no_case(serial_run, tmp_path):
    """SIGKILL of one of two local worker processes after the first case: its nanny starts another
    and the scheduler runs the lost cases again; every row equals the serial one."""
    import psutil
    study, serial = serial_run
    killed = []

    def kill_a_worker(done, total):
        if killed:
            return
        # the nannies run in this process; each worker is a child it spawned (multiprocessing spawn)
        workers = [p for p in psutil.Process().children() if "spawn_main" in " ".join(p.cmdline())]
        assert len(workers) == 2, [p.cmdline() for p in psutil.Process().children()]
        os.kill(workers[0].pid, signal.SIGKILL)
        killed.append(workers[0].pid)

    result = run_study(study, tmp_path / "killed", workers=2, progress=False, on_row=kill_a_worker)
    assert killed and result.ran == 6
    same_rows(rows_without_wall(result), rows_without_wall(serial))


def test_a_stopped_study_resumes_and_another_study_is_refused(serial_run, tmp_path):
    study, serial = serial_run
    out = tmp_path / "resumed"

    def stop_after_two(done, total):
        if done == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_study(study, out, serial=True, progress=False, on_row=stop_after_two)
    assert len((out / JOURNAL).read_text().splitlines()) == 1 + 2
    with (out / JOURNAL).open("a") as f:
        f.write('{"key": "cut sho')                              # a line a killed client left unfinished
    result = run_study(study, out, serial=True, progress=False)
    assert result.ran == 4
    same_rows(rows_without_wall(result), rows_without_wall(serial))
    other = load_study(write_study(tmp_path, dict({"scenario": str(short_example1(tmp_path, 3.0))}, **STUDY_BODY)))
    with pytest.raises(ConfigError, match=r"holds the results of another study.*--restart"):
        run_study(other, out, serial=True, progress=False)
    assert run_study(other, out, serial=True, progress=False, restart=True).ran == 6


def test_the_shipped_studies_load_and_expand():
    for path in sorted((CONFIG / "studies").glob("*.yaml")):
        study = load_study(path)
        assert len(study.points()) >= 2, path


def test_sweep_command_writes_the_table_and_the_plot(tmp_path):
    """`wind-emulator sweep` end to end: a CCT study of two winds and two models, serial, on example
    1's turbine behind a weak connection (config/scenarios/example1_weak_grid.yaml)."""
    path = write_study(tmp_path, {"scenario": str(CONFIG / "scenarios" / "example1_weak_grid.yaml"),
                                  "grid": [{"path": "model", "values": ["two_inertia", "one_inertia"]},
                                           {"path": "devices[*].wind_mps", "name": "wind_mps", "values": [13.0, 15.0]}],
                                  "compute": ["outcome", "cct"], "cct": {"tolerance_s": 0.005, "max_duration_s": 1.0}},
                       name="cct2")
    res = subprocess.run([str(WIND_EMULATOR), "sweep", str(path), "--out", str(tmp_path / "o"), "--serial",
                          "--no-progress"], capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stdout + res.stderr
    assert "4 case(s), 4 run now" in res.stdout and (tmp_path / "o" / "cct2_cct_stable_s_vs_wind_mps.png").is_file()
    items = [json.loads(line) for line in (tmp_path / "o" / JOURNAL).read_text().splitlines()[1:]]
    cct = {(i["values"]["model"], i["values"]["wind_mps"]): i["row"] for i in items}
    for r in cct.values():
        assert 0 < r["cct_unstable_s"] - r["cct_stable_s"] <= 0.005 + 1e-12, r
    # more wind, more mechanical torque to accelerate the rotor during the fault: a shorter CCT
    for model in ("two_inertia", "one_inertia"):
        assert cct[model, 15.0]["cct_stable_s"] < cct[model, 13.0]["cct_stable_s"], cct
    bad = subprocess.run([str(WIND_EMULATOR), "sweep", str(tmp_path / "none.yaml"), "--out", str(tmp_path / "x")],
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and "none.yaml" in bad.stderr, bad.stderr


DASK = ROOT / ".venv" / "bin" / "dask"


@pytest.mark.skipif(os.geteuid() != 0 or not Path("/usr/bin/unshare").exists() and not Path("/bin/unshare").exists(),
                    reason="network namespaces need root, iproute2 and unshare")
def test_a_scheduler_and_a_worker_on_two_hosts_give_the_serial_rows(serial_run, tmp_path):
    """`dask scheduler` on host 1 and `dask worker` on host 2 (network namespaces with addresses of
    their own, scripts/netns_hosts.py), `sweep --scheduler` from host 1: the cases go over the
    network to the worker, which has no scenario file but the loaded scenarios it is sent, and
    the rows equal the serial run's."""
    sys.path.insert(0, str(ROOT / "scripts"))
    import netns_hosts
    study, serial = serial_run
    bed = netns_hosts.Testbed(2, prefix=f"ws{os.getpid() % 10000}").up()
    procs = []
    try:
        address = f"tcp://{netns_hosts.address(1)}:8786"
        logs = [open(tmp_path / f"{name}.log", "w") for name in ("scheduler", "worker")]
        procs.append(subprocess.Popen(bed.command(1, [DASK, "scheduler", "--host", netns_hosts.address(1), "--port",
                                                      "8786", "--no-dashboard"]), stdout=logs[0], stderr=logs[0]))
        procs.append(subprocess.Popen(bed.command(2, [DASK, "worker", address, "--nworkers", "1", "--nthreads", "1",
                                                      "--no-dashboard", "--host", netns_hosts.address(2)]),
                                      stdout=logs[1], stderr=logs[1]))
        res = subprocess.run(bed.command(1, [WIND_EMULATOR, "sweep", study.path, "--out", tmp_path / "o",
                                             "--scheduler", address, "--no-progress"]),
                             capture_output=True, text=True, timeout=600)
        assert res.returncode == 0, res.stdout + res.stderr + (tmp_path / "worker.log").read_text()
        rows = [json.loads(line) for line in (tmp_path / "o" / JOURNAL).read_text().splitlines()[1:]]
        by_case = {item["case"]: dict(case=item["case"], **item["values"], **item["row"]) for item in rows}
        got = [{k: v for k, v in by_case[i].items() if k != "wall_s"} for i in range(len(by_case))]
        same_rows(got, rows_without_wall(serial))
        worker_log = (tmp_path / "worker.log").read_text()
        assert "Registered to" in worker_log and netns_hosts.address(1) in worker_log, worker_log
    finally:
        for p in procs:
            p.kill()
            p.wait()
        bed.down()
