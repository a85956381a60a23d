"""One command for the project's performance figures: runs every benchmark script in turn and
prints their tables (offline speed with and without recording against the DAE reference, the
live lockstep's bare exchange cost and live runs with recording, rclpy's per-message costs, bag
writer throughput, replay rate).
Usage: .venv/bin/python bench/run_all.py [--quick]   (--quick: the quick modes of live_lockstep.py
and message_cost.py)
"""
import argparse
import os
import pathlib
import platform
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args(argv)
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    quick = ["--quick"] if args.quick else []
    print(f"# wind-park emulator benchmarks, {time.strftime('%Y-%m-%d %H:%M')}, {platform.node()}, "
          f"{os.cpu_count()} CPUs, {platform.platform()}, Python {platform.python_version()}", flush=True)
    for title, script, extra in (("offline speed", "offline_speed.py", []),
                                 ("live lockstep", "live_lockstep.py", quick),
                                 ("rclpy message cost", "message_cost.py", quick),
                                 ("bag writer throughput", "bag_throughput.py", []),
                                 ("replay rate", "replay_rate.py", [])):
        print(f"\n## {title} (bench/{script})", flush=True)
        subprocess.run([sys.executable, str(ROOT / "bench" / script), *extra], env=env, check=False)


if __name__ == "__main__":
    main()
