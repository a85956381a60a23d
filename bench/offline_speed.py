"""Benchmark (not a test): offline simulated seconds per wall second, printed as a table.

For each case, in one run and one process: the lockstep simulator (computation: stepping both
halves, recording every step's states and network solution in memory, the result's arrays),
the same run with the bag written (the outputs derived and every message encoded and written
through the project's bag writer), and the monolithic DAE reference (scipy Radau, rtol 1e-8) on
the same case where it finishes within --reference-limit wall seconds (a child process, so
that a case it cannot finish is stopped). Cases: example 4 detailed (21 turbines, the
four-machine Fig. 7 grid) and generated parks of N turbines on an infinite bus through a park
transformer and collector sized to the park (bench/large_park.py), 10 s each with a 5-cycle
bolted fault. A first short run warms the compiled kernels (loading them from numba's cache
costs about 0.4 s once per process); initialisation (power flow, steady state) is shown apart.

--quick (seconds): example 4 cut to 2 s (bench/large_park.py scenario_copy) and a park of 100
turbines cut to 1 s (--parks default 100), the reference bounded by 30 s. Exit status 1 when a
case failed (a run that raised or did not finish, a reference that failed), else 0; a
reference stopped at its bound is a figure ("> N s, stopped"), not a failure.
Usage: .venv/bin/python bench/offline_speed.py [--quick] [--parks 100 1000] [--reference-limit 120]
"""
import argparse
import os
import pathlib
import platform
import shutil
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
from wind_emulator.simulator import simulate  # noqa: E402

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


def measure(path, tmp, reference_limit_s):
    """One case's row of the table; raises RuntimeError for a run that did not finish."""
    sc = load_scenario(path)
    dur = sc.data.duration_s
    simulate(sc, duration_s=0.05)                     # warm: the kernels out of numba's cache
    r = simulate(sc)
    if r.status != "finished":
        raise RuntimeError(f"the lockstep run ended {r.status}: {r.message}")
    lock = r.counters["wall_s"]                       # stepping, recording, result; not initialisation
    r2 = simulate(sc)
    t0 = time.perf_counter()
    write_run_bag(r2, tmp / f"bag_{sc.data.name}", sc)
    with_bag = r2.counters["wall_s"] + (time.perf_counter() - t0)
    shutil.rmtree(tmp / f"bag_{sc.data.name}", ignore_errors=True)
    ref, note = reference_wall(path, reference_limit_s)
    if note == "failed":
        raise RuntimeError("the DAE reference failed")
    ref_cell = f"{dur / ref:16.2f}" if ref else f"{note:>16}"
    ratio = f"{ref / lock:15.1f}" if ref else f"{'-':>15}"
    per_step = 1e6 * lock / r.counters["steps"]
    return (f"{sc.data.name:<20} {len(sc.devices):>7} {dur / lock:9.2f} {dur / with_bag:8.2f} {ref_cell} {ratio} "
            f"{per_step:11.0f} us {per_step / len(sc.devices):8.2f} us {r.counters['initialise_s']:6.2f}s")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="example 4 for 2 s and 100 turbines for 1 s (seconds)")
    ap.add_argument("--parks", type=int, nargs="*", default=None,
                    help="generated parks (default 100 1000; --quick 100)")
    ap.add_argument("--reference-limit", type=float, default=None,
                    help="wall-time bound of a DAE reference run [s] (default 120; --quick 30)")
    args = ap.parse_args(argv)
    parks = args.parks if args.parks is not None else ([100] if args.quick else [100, 1000])
    limit_s = args.reference_limit or (30.0 if args.quick else 120.0)
    tmp = pathlib.Path(tempfile.mkdtemp())
    if args.quick:
        cases = [scenario_copy(EXAMPLE4, tmp / EXAMPLE4.name, duration_s=2.0)]
        cases += [write_park(n, tmp, duration_s=1.0) for n in parks]
    else:
        cases = [EXAMPLE4] + [write_park(n, tmp) for n in parks]
    print(f"offline speed, {time.strftime('%Y-%m-%d %H:%M')}, {platform.node()}, {os.cpu_count()} CPUs, Python "
          f"{platform.python_version()}, load average {os.getloadavg()[0]:.2f} (simulated s per wall s; higher is "
          f"faster){' (--quick: example 4 2 s, parks 1 s)' if args.quick else ''}")
    print(f"{'case':<20} {'devices':>7} {'lockstep':>9} {'+ bag':>8} {'DAE ref':>16} {'lockstep / DAE':>15} "
          f"{'wall per step':>14} {'per device':>11} {'init':>7}")
    failed = []
    try:
        for path in cases:
            try:
                print(measure(path, tmp, limit_s), flush=True)
            except Exception as err:        # one case's failure, of whatever kind, is its row
                failed.append(path.stem)
                print(f"{path.stem:<20} FAILED: {type(err).__name__}: {err}", flush=True)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return int(bool(failed))


if __name__ == "__main__":
    sys.exit(main())
