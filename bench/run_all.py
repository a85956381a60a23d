"""One command for the project's performance figures: runs every benchmark script of bench/ in
turn and prints their tables. The scripts are discovered (scripts(): every bench/*.py but this
one and large_park.py, the case generator the others import), so a new bench is run without
being listed here.

First, once: the offline speed of example 4 on this machine in this run (`wind-emulator simulate
config/scenarios/example4_detailed.yaml --out DIR --no-progress`, its "(N x real time)"): the
yardstick to divide live figures by when comparing them across machines. Last: each script's
exit status and wall time.

--quick: each script's quick form (seconds each; see each script's docstring). Without it the
full forms, about an hour in all (bench/soak.py alone runs 10 minutes). bench/multi_host.py
needs root (network namespaces) and exits 2 without it.
Exit status 1 when the yardstick could not be measured or a script exited non-zero, else 0.
Usage: .venv/bin/python bench/run_all.py [--quick]
"""
import argparse
import os
import pathlib
import platform
import re
import shlex
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
BENCH = ROOT / "bench"
WIND_EMULATOR = ROOT / ".venv" / "bin" / "wind-emulator"
EXAMPLE4 = ROOT / "config" / "scenarios" / "example4_detailed.yaml"
#: not benchmarks: this script, and the case generator the benchmarks import
NOT_BENCHES = ("run_all.py", "large_park.py")
SPEED = re.compile(r"\(([0-9.]+)x real time\)")


def scripts() -> list:
    """The benchmark scripts: every bench/*.py but NOT_BENCHES, by name."""
    return sorted(p for p in BENCH.glob("*.py") if p.name not in NOT_BENCHES)


def show(cmd):
    print("$ " + shlex.join(str(c) for c in cmd), flush=True)


def offline_speed(env) -> str:
    """'N' (simulated s per wall s) of `wind-emulator simulate` on example 4, with its bag; '' if it failed."""
    with tempfile.TemporaryDirectory(prefix="run_all_") as tmp:
        cmd = [WIND_EMULATOR, "simulate", EXAMPLE4, "--out", pathlib.Path(tmp) / "example4", "--no-progress"]
        show(cmd)
        res = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, env=env, timeout=600)
    m = SPEED.search(res.stdout)
    if res.returncode != 0 or not m:
        print(f"# FAILED: simulate exited with status {res.returncode}: {(res.stdout + res.stderr).strip()[-500:]}")
        return ""
    return m.group(1)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="each script's quick form (seconds each)")
    args = ap.parse_args(argv)
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    env.pop("_ROS_WHEELS_BOOTSTRAP_COMPLETE", None)
    print(f"# wind-park emulator benchmarks{' (--quick)' if args.quick else ''}, {time.strftime('%Y-%m-%d %H:%M %Z')}, "
          f"{platform.node()}, {os.cpu_count()} CPUs, {platform.platform()}, Python {platform.python_version()}",
          flush=True)
    speed = offline_speed(env)
    if speed:
        print(f"# offline example 4 (simulate, bag written): {speed}x real time on this machine in this run; "
              f"divide a live figure by it to compare machines", flush=True)
    ends = []
    for script in scripts():
        cmd = [sys.executable, script, *(["--quick"] if args.quick else [])]
        print(f"\n## bench/{script.name}", flush=True)
        show(cmd)
        t0 = time.monotonic()
        code = subprocess.run([str(c) for c in cmd], env=env, check=False).returncode
        ends.append((script.name, code, time.monotonic() - t0))
    print(f"\n# offline example 4: {speed or 'FAILED'}x real time")
    print("| script | exit status | wall s |\n|---|---:|---:|")
    for name, code, wall in ends:
        print(f"| {name} | {code} | {wall:.1f} |")
    failed = [name for name, code, _ in ends if code != 0]
    if failed:
        print(f"# FAILED: {', '.join(failed)}")
    return int(bool(failed) or not speed)


if __name__ == "__main__":
    sys.exit(main())
