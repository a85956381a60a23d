"""Benchmark (not a test): what studies cost on this machine (docs/studies.md), in one run.

A. A sweep of example 1 (config/scenarios/example1_infinite_bus.yaml cut to 4 s): fault
   durations 0.05 ... 0.5 s (10 values) x wind 8 ... 15 m/s (20 values) = 200 cases, each an
   offline run computing its outcome, first swing of the generator speed, minimum voltage,
   settling time and dominant mode (`wind_emulator.studies.sweep.run_study`, a study file written
   here), on a local Dask cluster of 2 workers, of 1 worker, and serially in this process: the
   wall time of each (the cluster's start included) and of its cases alone (first case sent to
   last row), cases per second, the 2-worker speed-up over 1 worker on the cases, and whether
   the three tables are equal (every column but wall_s).
B. `wind-emulator cct config/scenarios/example1_weak_grid.yaml --tolerance 0.001` (example 1's
   two-inertia turbine behind X_e = 0.2 pu, bolted terminal fault; on example 1's own infinite
   bus a 3 s fault is survived, docs/studies.md): the bounds, runs and wall time `cct` prints,
   and the whole command's wall time.
C. One offline run of each case, after a warm-up run: example 1 (one turbine) for 8 s and
   example 4 detailed (21 turbines, 4 machines) for 10 s, wall time and real-time factor
   (`simulate`, no bag).

--quick (seconds): A with 2 x 4 = 8 cases (2 s each) on 2 workers and serially; B with a 10 ms
tolerance; C as is. Exit status 1 when a row failed (a study that raised, a case with status
'error', tables that differ, a cct that failed), else 0; never because a figure is slow.
Usage: .venv/bin/python bench/sweep_speed.py [--quick]
"""
import argparse
import os
import pathlib
import platform
import re
import subprocess
import sys
import tempfile
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")      # before numpy loads OpenBLAS
import numpy as np  # noqa: E402
import yaml  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))
from large_park import scenario_copy  # noqa: E402

CONFIG = ROOT / "config"
EXAMPLE1 = CONFIG / "scenarios" / "example1_infinite_bus.yaml"
#: example 1's turbine behind X_e = 0.2 pu: its terminal fault has a CCT (on the infinite bus it has none below 3 s)
EXAMPLE1_WEAK = CONFIG / "scenarios" / "example1_weak_grid.yaml"
EXAMPLE4 = CONFIG / "scenarios" / "example4_detailed.yaml"
WIND_EMULATOR = ROOT / ".venv" / "bin" / "wind-emulator"


def study_file(tmp: pathlib.Path, durations, winds, run_s) -> pathlib.Path:
    base = scenario_copy(EXAMPLE1, tmp / "example1_cut.yaml", duration_s=run_s)
    study = {"study": {"name": "bench_example1", "scenario": str(base),
                       "grid": [{"path": "fault.duration_s", "values": [float(x) for x in durations]},
                                {"path": "devices[*].wind_mps", "name": "wind_mps", "values": [float(w) for w in winds]}],
                       "compute": ["outcome", "first_swing", "min_voltage", "settling", "modes"],
                       "signals": ["wt01.generator_speed_pu"]}}
    path = tmp / "bench_example1.yaml"
    path.write_text(yaml.safe_dump(study, sort_keys=False))
    return path


def table_a(tmp, quick):
    from wind_emulator.studies.study import load_study
    from wind_emulator.studies.sweep import run_study
    h = 1.0 / 240.0
    if quick:
        durations, winds, run_s = [0.1, 0.4], [8.0, 10.0, 12.0, 15.0], 2.0
    else:
        durations = [round(round(d / h) * h, 12) for d in np.linspace(0.05, 0.5, 10)]   # whole steps
        winds, run_s = list(np.linspace(8.0, 15.0, 20)), 4.0
    study = load_study(study_file(tmp, durations, winds, run_s))
    n = len(study.points())
    print(f"\n## A. a sweep of {n} example-1 cases ({len(durations)} fault durations x {len(winds)} winds, "
          f"{run_s:g} s each)\n", flush=True)
    ways = [("local cluster, 2 workers", dict(workers=2)), ("serial, this process", dict(serial=True))]
    if not quick:
        ways.insert(1, ("local cluster, 1 worker", dict(workers=1)))
    rows, failed = [], []
    for label, how in ways:
        print(f"$ run_study({study.path.name}, {', '.join(f'{k}={v}' for k, v in how.items())})", flush=True)
        t0 = time.perf_counter()
        try:
            result = run_study(study, tmp / label.replace(' ', '_').replace(',', ''), progress=False, restart=True,
                               **how)
        except Exception as err:            # a bench row that failed is a row, not the end of the bench
            failed.append(f"{label}: {type(err).__name__}: {err}")
            continue
        wall = time.perf_counter() - t0
        errors = [r for r in result.rows if r["status"] == "error"]
        if errors:
            failed.append(f"{label}: {len(errors)} case(s) with status error, e.g. {errors[0]['cause']}")
        rows.append((label, wall, result))
    print("| how | wall s | cases alone s | cases/s | unstable cases |\n|---|---:|---:|---:|---:|")
    for label, wall, result in rows:
        print(f"| {label} | {wall:.1f} | {result.cases_s:.1f} | {n / result.cases_s:.1f} | "
              f"{sum(r['status'] == 'unstable' for r in result.rows)} |")
    strip = lambda res: [{k: (None if isinstance(v, float) and np.isnan(v) else v) for k, v in r.items()
                          if k != "wall_s"} for r in res.rows]
    if len(rows) > 1:
        same = all(strip(r[2]) == strip(rows[0][2]) for r in rows[1:])
        print(f"\n# tables equal (every column but wall_s): {'yes' if same else 'NO'}")
        if not same:
            failed.append("the tables differ")
    walls = {label: (wall, result.cases_s) for label, wall, result in rows}
    if "local cluster, 1 worker" in walls and "local cluster, 2 workers" in walls:
        one, two = walls["local cluster, 1 worker"], walls["local cluster, 2 workers"]
        print(f"# 2 workers against 1: {one[1] / two[1]:.2f}x on the cases, {one[0] / two[0]:.2f}x with the "
              f"cluster's start")
    return failed


def table_b(quick):
    tol = 0.01 if quick else 0.001
    cmd = [WIND_EMULATOR, "cct", EXAMPLE1_WEAK, "--tolerance", str(tol)]
    print(f"\n## B. critical clearing time of example 1's turbine on a weak connection (tolerance {tol * 1e3:g} ms)\n",
          flush=True)
    print("$ " + " ".join(str(c) for c in cmd), flush=True)
    t0 = time.perf_counter()
    res = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, timeout=900)
    wall = time.perf_counter() - t0
    print(res.stdout.strip())
    m = re.search(r"^as given\s+([0-9.]+|-)\s+([0-9.]+|-)\s+(\d+)\s+([0-9.]+)", res.stdout, re.M)
    if res.returncode != 0 or not m:
        return [f"cct exited with status {res.returncode}: {(res.stdout + res.stderr).strip()[-300:]}"]
    print(f"\n# cct: bounds {m.group(1)} / {m.group(2)} s, {m.group(3)} runs, {m.group(4)} s of bisection, "
          f"{wall:.1f} s for the whole command (start-up included)")
    return []


def table_c():
    from wind_emulator.scenario import load_scenario
    from wind_emulator.simulator import simulate
    print("\n## C. one offline run (simulate, no bag), after a warm-up run\n", flush=True)
    print("| case | simulated s | wall s | real-time factor |\n|---|---:|---:|---:|")
    failed = []
    for path, duration in ((EXAMPLE1, 8.0), (EXAMPLE4, 10.0)):
        sc = load_scenario(path)
        simulate(sc, duration_s=0.1)                         # warm: the kernels out of numba's cache
        t0 = time.perf_counter()
        r = simulate(sc, duration_s=duration)
        wall = time.perf_counter() - t0
        if r.status != "finished":
            failed.append(f"{path.name}: {r.message}")
        print(f"| {path.stem} | {duration:g} | {wall:.3f} | {duration / wall:.1f} |")
    return failed


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="seconds, not minutes (module docstring)")
    args = ap.parse_args(argv)
    print(f"# study benchmark{' (--quick)' if args.quick else ''}, {time.strftime('%Y-%m-%d %H:%M %Z')}, "
          f"{platform.node()}, {len(os.sched_getaffinity(0))} CPUs, Python {platform.python_version()}", flush=True)
    with tempfile.TemporaryDirectory(prefix="sweep_speed_") as tmp:
        failed = table_a(pathlib.Path(tmp), args.quick) + table_b(args.quick) + table_c()
    for f in failed:
        print(f"# FAILED {f}")
    return int(bool(failed))


if __name__ == "__main__":
    sys.exit(main())
