"""How long a device process goes silent on this machine under load: the figures behind the
default `--device-timeout` of `wind-emulator run` (1 s; its help text cites these figures).

For each load, one `wind-emulator run config/scenarios/park7_fig7.yaml --separate-processes
--real-time-factor 1 --duration S --device-timeout 600 --run-dir D` while the load runs: the park
in a process of its own (--separate-processes; in `run`'s default placement the grid steps it by
a direct call, and no device process can go silent), and a timeout nothing reaches, so every
stall is measured, none cut short. The grid's summary line (parsed by live_lockstep.parse) gives
the step time (a step's whole work: the grid's solution and the exchange, from the first
StepCommand sent to the last reply received) median, p99 and max: the max bounds the longest the
device process kept the grid waiting. Loads:
- idle: nothing else;
- cpu N: N busy-looping Python processes (N = 2: one per core of a 2-core VM; N = 4: twice over);
- cpu 4 + io: the same plus a process writing and fsyncing 4 MiB blocks.
The timeout must stay well above the worst max (a live run that trips a healthy park because
the machine was busy is wrong), and short enough that a host that truly stopped is noticed
before the run has lost seconds of real time (a host whose process ended is noticed at once
anyway: the grid checks its PID).

--quick: the loads idle and cpu 2 only, 2 s runs (seconds in all). Every command is printed
before it runs; the load processes are killed by PID after each run, the run's children by its
params file (wind_emulator.live.kill_by_argument). ROS_DOMAIN_ID as bench/live_lockstep.py.
Exit status 1 when a run failed (exited non-zero, lost its device, no summary line), else 0.

    .venv/bin/python bench/stall_sizes.py [--quick] [--seconds 40]
"""
import argparse
import os
import pathlib
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from live_lockstep import WIND_EMULATOR, bounded, failure, parse, show  # noqa: E402
from wind_emulator.live import kill_by_argument  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
PARK7 = ROOT / "config" / "scenarios" / "park7_fig7.yaml"
CPU_HOG = "while True: pass"
IO_HOG = ("import os, sys\nf = open(sys.argv[1], 'wb')\nblock = os.urandom(4 << 20)\n"
          "while True:\n    f.seek(0); f.write(block); f.flush(); os.fsync(f.fileno())\n")
#: (name, CPU hogs, whether an io hog)
LOADS = [("idle", 0, False), ("cpu 2", 2, False), ("cpu 4", 4, False), ("cpu 4 + io", 4, True)]
QUICK_LOADS = LOADS[:2]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="idle and cpu 2 only, 2 s runs")
    ap.add_argument("--seconds", type=float, default=None, help="simulated (= wall) seconds per run (default 40, "
                                                                 "--quick 2)")
    args = ap.parse_args(argv)
    seconds = args.seconds or (2.0 if args.quick else 40.0)
    rows = []
    with tempfile.TemporaryDirectory(prefix="stalls-") as work:
        work = pathlib.Path(work)
        for name, n_cpu, io in QUICK_LOADS if args.quick else LOADS:
            run_dir = work / name.replace(" ", "_")
            cmd = [WIND_EMULATOR, "run", PARK7, "--separate-processes", "--real-time-factor", "1", "--duration",
                   f"{seconds:g}", "--device-timeout", "600", "--run-dir", run_dir]
            hogs = [[sys.executable, "-c", CPU_HOG]] * n_cpu + ([[sys.executable, "-c", IO_HOG, work / "io.bin"]]
                                                                 if io else [])
            for h in hogs:
                show(h, background=True)
            show(cmd)
            procs = [subprocess.Popen([str(c) for c in h]) for h in hogs]
            try:
                t0 = time.monotonic()
                code, out = bounded(cmd, timeout_s=seconds * 5 + 120)
                wall = time.monotonic() - t0
            finally:
                kill_by_argument(str(run_dir / "params.yaml"))
                for p in procs:
                    p.kill()
                    p.wait()
            r = parse(code, out)
            if not r["ok"]:
                print(out.strip())
            rows.append((name, wall, r))
    print(f"\npark7, {seconds:g} s at real time, grid and park in separate processes, {os.cpu_count()} cores; "
          f"load average now {os.getloadavg()[0]:.2f}")
    print("| load | real-time factor | overruns | step time median [ms] | p99 [ms] | max [ms] | wall [s] |")
    print("|---|---|---|---|---|---|---|")
    for name, wall, r in rows:
        if r["ok"]:
            print(f"| {name} | {r['rtf']:.4g} | {r['overruns']} | {r['median_ms']:.3f} | {r['p99_ms']:.3f} | "
                  f"{r['max_ms']:.3f} | {wall:.0f} |")
        else:
            print(f"| {name} | {failure(r, 120)} | | | | | {wall:.0f} |")
    failed = [name for name, _, r in rows if not r["ok"]]
    if failed:
        print(f"# FAILED: {', '.join(failed)}")
    return int(bool(failed))


if __name__ == "__main__":
    sys.exit(main())
