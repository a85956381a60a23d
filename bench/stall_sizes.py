"""How long a device process goes silent on this machine under load: the figures behind the
default `--device-timeout` of `wind-emulator run` (live.DEFAULT_DEVICE_TIMEOUT_S).

For each load, one `wind-emulator run config/scenarios/park7_fig7.yaml --real-time-factor 1
--duration S --device-timeout 600 --run-dir D` (a timeout nothing reaches, so every stall is
measured, none cut short) while the load runs, and the grid's summary line gives the step
latency (first exchange sent -> last reply received) median, p99 and max: the max is the
longest the devices kept the grid waiting. Loads:
- idle: nothing else;
- cpu N: N busy-looping Python processes (N = 2: one per core of a 2-core VM; N = 4: twice over);
- cpu 4 + io: the same plus a process writing and fsyncing 4 MiB blocks.
The timeout must stay well above the worst max (a live run that trips a healthy park because
the machine was busy is wrong), and short enough that a host that truly stopped is noticed
before the run has lost seconds of real time (a host whose process ended is noticed at once
anyway: the grid checks its PID).

    .venv/bin/python bench/stall_sizes.py [--seconds 40]
"""
import argparse
import os
import pathlib
import re
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
WIND_EMULATOR = ROOT / ".venv" / "bin" / "wind-emulator"
PARK7 = ROOT / "config" / "scenarios" / "park7_fig7.yaml"
SUMMARY = re.compile(r"real-time factor ([0-9.]+), overruns (\d+), step latency median ([0-9.]+) ms, "
                     r"p99 ([0-9.]+) ms, max ([0-9.]+) ms")
CPU_HOG = "while True: pass"
IO_HOG = ("import os, sys\nf = open(sys.argv[1], 'wb')\nblock = os.urandom(4 << 20)\n"
          "while True:\n    f.seek(0); f.write(block); f.flush(); os.fsync(f.fileno())\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=40.0, help="simulated (= wall) seconds per run")
    args = ap.parse_args()
    loads = [("idle", 0, False), ("cpu 2", 2, False), ("cpu 4", 4, False), ("cpu 4 + io", 4, True)]
    rows = []
    work = pathlib.Path(tempfile.mkdtemp(prefix="stalls-"))
    for name, n_cpu, io in loads:
        hogs = [subprocess.Popen([sys.executable, "-c", CPU_HOG]) for _ in range(n_cpu)]
        if io:
            hogs.append(subprocess.Popen([sys.executable, "-c", IO_HOG, str(work / "io.bin")]))
        try:
            cmd = [str(WIND_EMULATOR), "run", str(PARK7), "--real-time-factor", "1", "--duration", f"{args.seconds:g}",
                   "--device-timeout", "600", "--run-dir", str(work / name.replace(" ", "_"))]
            print("$ " + " ".join(cmd) + f"    # load: {name}", flush=True)
            t0 = time.monotonic()
            res = subprocess.run(cmd, capture_output=True, text=True, timeout=args.seconds * 5 + 120)
            wall = time.monotonic() - t0
        finally:
            for p in hogs:
                p.kill()
                p.wait()
        m = SUMMARY.search(res.stdout)
        if not m:
            print(res.stdout + res.stderr)
            rows.append((name, "failed", "", "", "", "", f"{wall:.0f}"))
            continue
        rows.append((name, m.group(1), m.group(2), m.group(3), m.group(4), m.group(5), f"{wall:.0f}"))
    print(f"\npark7, {args.seconds:g} s at real time, {os.cpu_count()} cores; load average now "
          f"{os.getloadavg()[0]:.2f}")
    print("| load | real-time factor | overruns | latency median [ms] | p99 [ms] | max [ms] | wall [s] |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        print("| " + " | ".join(r) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
