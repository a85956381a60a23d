"""Benchmark (not a test): offline simulated seconds per wall second, printed as a table, with the
targets of studies (docs/studies.md, "What studies cost") checked in the last lines: one
turbine's 8 s per call; example 4 and 1,000 turbines by their stepping (the lockstep column of this
bench before the compiled loop existed), with the whole call shown beside it.

For each case, in one run and one process: a whole `simulate()` call (initialisation, stepping,
recording every step's states and network solution in memory, the result's arrays: what a study
case costs; the median of --repeat calls after a warm-up run), its stepping alone (the lockstep
from step 0 to the end with the recording and the result, not initialisation, which is shown
apart), the same stepping with the compiled loop between events off (every step through both
halves in Python, as before it existed: wind_emulator.coupling.quiet_steps), the run with the bag
written (the outputs derived and every message encoded and written through the project's bag
writer), and the monolithic DAE reference (scipy Radau, rtol 1e-8) on the same case where it
finishes within --reference-limit wall seconds (a child process, so that a case it cannot finish
is stopped). Cases: example 1's turbine behind X_e = 0.2 pu for 8 s (config/scenarios/
example1_weak_grid.yaml cut to 8 s: one case of config/studies/example1_cct_vs_wind.yaml), example
4 detailed (21 turbines, the four-machine Fig. 7 grid, 10 s) and generated parks of N turbines on
an infinite bus through a park transformer and collector sized to the park (bench/large_park.py),
10 s each with a 5-cycle bolted fault. A first run warms the compiled kernels (loading them from
numba's cache costs about 0.4 s once per process).

--quick (seconds): example 1 for 2 s, example 4 cut to 2 s (bench/large_park.py scenario_copy)
and a park of 100 turbines cut to 1 s (--parks default 100), the reference bounded by 30 s, one
call per figure; no target is judged. Exit status 1 when a case failed (a run that raised or did
not finish, a reference that failed), else 0; a target missed is printed, not an exit status; a
reference stopped at its bound is a figure ("> N s, stopped"), not a failure.
Usage: .venv/bin/python bench/offline_speed.py [--quick] [--parks 100 1000] [--repeat 5] [--reference-limit 120]
"""
import argparse
import os
import pathlib
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))

from large_park import scenario_copy, write_park  # noqa: E402
from wind_emulator.run_bag import write_run_bag  # noqa: E402
from wind_emulator.scenario import load_scenario  # noqa: E402
import wind_emulator.simulator as simulator  # noqa: E402
from wind_emulator.simulator import simulate  # noqa: E402

EXAMPLE1 = ROOT / "config/scenarios/example1_weak_grid.yaml"
EXAMPLE4 = ROOT / "config/scenarios/example4_detailed.yaml"
REFERENCE_CHILD = ("import sys, time; from wind_emulator.scenario import load_scenario; "
                   "from wind_emulator.reference import simulate_reference; sc = load_scenario(sys.argv[1]); "
                   "t = time.perf_counter(); simulate_reference(sc); print(time.perf_counter() - t)")


def reference_wall(path, limit_s):
    """(wall seconds, '') of the DAE reference on `path`, or (None, why): stopped at its bound, or failed."""
    try:
        out = subprocess.run([sys.executable, "-c", REFERENCE_CHILD, str(path)], capture_output=True, text=True,
                             timeout=limit_s)
    except subprocess.TimeoutExpired:
        return None, f"> {limit_s:g} s, stopped"
    if out.returncode != 0:
        return None, "failed"
    return float(out.stdout.strip().splitlines()[-1]), ""


def stepwise(scenario):
    """simulate() with every step through both halves in Python (the compiled loop off)."""
    saved = simulator.run_between_events
    simulator.run_between_events = lambda *args: 0
    try:
        return simulate(scenario)
    finally:
        simulator.run_between_events = saved


def measure(path, tmp, reference_limit_s, repeat):
    """One case's figures (a dict: the row and what the targets judge); raises RuntimeError for a
    run that did not finish."""
    sc = load_scenario(path)
    dur = sc.data.duration_s
    r = simulate(sc)                                  # warm: the kernels out of numba's cache, the pages mapped
    if r.status != "finished":
        raise RuntimeError(f"the lockstep run ended {r.status}: {r.message}")
    calls, stepping = [], []
    for _ in range(repeat):
        t0 = time.perf_counter()
        r = simulate(sc)
        calls.append(time.perf_counter() - t0)
        stepping.append(r.counters["wall_s"])        # stepping, recording, result; not initialisation
    call, lock = statistics.median(calls), statistics.median(stepping)
    slow = stepwise(sc).counters["wall_s"]
    t0 = time.perf_counter()
    write_run_bag(r, tmp / f"bag_{sc.data.name}", sc)
    with_bag = r.counters["wall_s"] + (time.perf_counter() - t0)
    shutil.rmtree(tmp / f"bag_{sc.data.name}", ignore_errors=True)
    ref, note = reference_wall(path, reference_limit_s)
    if note == "failed":
        raise RuntimeError("the DAE reference failed")
    ref_cell = f"{dur / ref:12.2f}" if ref else f"{note:>12}"
    ratio = f"{ref / lock:10.1f}" if ref else f"{'-':>10}"
    per_step = 1e6 * lock / r.counters["steps"]
    row = (f"{sc.data.name:<20} {len(sc.devices):>7} {1e3 * call:10.1f} {dur / call:8.1f} {dur / lock:9.1f} "
           f"{dur / slow:9.1f} {slow / lock:6.1f} {dur / with_bag:8.1f} {ref_cell} {ratio} {per_step:9.1f} us "
           f"{1e3 * r.counters['initialise_s']:7.1f} ms")
    return dict(row=row, name=sc.data.name, devices=len(sc.devices), call_s=call, call_x=dur / call,
                stepping_x=dur / lock, stepwise_x=dur / slow)


def targets(rows) -> list:
    """The targets of docs/studies.md ("What studies cost") against the rows: (target, measured, met) each."""
    by = {r["name"]: r for r in rows}
    out = []
    if "example1_weak_grid" in by:
        r = by["example1_weak_grid"]
        out.append(("one turbine, 8 s: <= 20 ms of wall per run", f"{1e3 * r['call_s']:.1f} ms", r["call_s"] <= 0.020))
    if "example4_detailed" in by:
        r = by["example4_detailed"]
        out.append(("example 4, one run: >= 300x real time (stepping; per call shown too)",
                    f"{r['stepping_x']:.0f}x stepping ({r['call_x']:.0f}x per call)", r["stepping_x"] >= 300.0))
    for r in rows:
        if r["devices"] == 1000:
            out.append(("1,000 turbines: >= 50x real time (stepping; per call shown too)",
                        f"{r['stepping_x']:.0f}x stepping ({r['call_x']:.0f}x per call)", r["stepping_x"] >= 50.0))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="example 4 for 2 s and 100 turbines for 1 s (seconds)")
    ap.add_argument("--parks", type=int, nargs="*", default=None,
                    help="generated parks (default 100 1000; --quick 100)")
    ap.add_argument("--repeat", type=int, default=None, help="calls per figure, the median shown (default 5; --quick 1)")
    ap.add_argument("--reference-limit", type=float, default=None,
                    help="wall-time bound of a DAE reference run [s] (default 120; --quick 30)")
    args = ap.parse_args(argv)
    parks = args.parks if args.parks is not None else ([100] if args.quick else [100, 1000])
    limit_s = args.reference_limit or (30.0 if args.quick else 120.0)
    repeat = args.repeat or (1 if args.quick else 5)
    tmp = pathlib.Path(tempfile.mkdtemp())
    cases = [scenario_copy(EXAMPLE1, tmp / EXAMPLE1.name, duration_s=2.0 if args.quick else 8.0)]
    if args.quick:
        cases += [scenario_copy(EXAMPLE4, tmp / EXAMPLE4.name, duration_s=2.0)]
        cases += [write_park(n, tmp, duration_s=1.0) for n in parks]
    else:
        cases += [EXAMPLE4] + [write_park(n, tmp) for n in parks]
    print(f"offline speed, {time.strftime('%Y-%m-%d %H:%M')}, {platform.node()}, {os.cpu_count()} CPUs, Python "
          f"{platform.python_version()}, load average {os.getloadavg()[0]:.2f} (simulated s per wall s; higher is "
          f"faster){' (--quick: example 4 2 s, parks 1 s)' if args.quick else ''}")
    print(f"{'case':<20} {'devices':>7} {'per call':>10} {'x call':>8} {'stepping':>9} {'stepwise':>9} {'gain':>6} "
          f"{'+ bag':>8} {'DAE ref':>12} {'vs DAE':>10} {'per step':>12} {'init':>10}")
    print("(per call: one whole simulate() [ms] and x real time; stepping: without initialisation; stepwise: the same "
          "with the compiled loop off, every step in Python; gain: stepping over stepwise)")
    failed, rows = [], []
    try:
        for path in cases:
            try:
                rows.append(measure(path, tmp, limit_s, repeat))
                print(rows[-1]["row"], flush=True)
            except Exception as err:        # one case's failure, of whatever kind, is its row
                failed.append(path.stem)
                print(f"{path.stem:<20} FAILED: {type(err).__name__}: {err}", flush=True)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    if not args.quick:
        print("\n| target | measured | met |\n|---|---|---|")
        for target, measured, met in targets(rows):
            print(f"| {target} | {measured} | {'yes' if met else 'NO'} |")
    return int(bool(failed))


if __name__ == "__main__":
    sys.exit(main())
