"""Live lockstep benchmark: how many turbines the live emulator steps, free-running and paced.

For N = 1, 7, 21, 42, 84, ... turbines (two-inertia, 15 m/s, all on bus "1" of
config/networks/infinite_bus.yaml; one scenario YAML per N in a temporary directory):

- free-running: `wind-emulator run --real-time-factor 0 --duration FREE_S` (default 5 s
  simulated): achieved step rate = real-time factor x 240 steps/s;
- paced: `wind-emulator run --real-time-factor 1 --duration PACED_S` (default 30 s) at the
  default h = 1/240 s: achieved real-time factor, p99 step latency, overruns;

each from the grid's summary line, and the same two for the bare exchange (bench/bare_exchange.py:
StepCommand out, N DeviceSource replies back, no physics, no state/bus/clock topics) as the
baseline, in the same run of this script. No recorder (it would compete for the two cores).
The park process hosts all N devices (the default of `wind-emulator run`).

"Holds real time" (architecture 3): real-time factor >= 0.99, p99 latency < h, overruns < 1 %.
The sweep stops after the first N whose free-running run fails or runs below half real time
(120 steps/s, --stop-below 0.5: it "breaks", paced real time is then out of reach by 2x), unless --all.

    .venv/bin/python bench/live_lockstep.py [--n 1 7 21 42 84 168] [--free-s 5] [--paced-s 30]
"""
import argparse
import datetime
import os
import pathlib
import platform
import re
import signal
import subprocess
import sys
import tempfile
import time

import yaml

from wind_emulator.live import kill_by_argument

ROOT = pathlib.Path(__file__).resolve().parents[1]
VENV_BIN = ROOT / ".venv" / "bin"
WIND_EMULATOR = VENV_BIN / "wind-emulator"
PYTHON = VENV_BIN / "python"
BARE = ROOT / "bench" / "bare_exchange.py"
H = 1.0 / 240.0
SUMMARY = re.compile(r"real-time factor ([0-9.eE+-]+), overruns (\d+), step latency median ([0-9.]+) ms, "
                     r"p99 ([0-9.]+) ms, max ([0-9.]+) ms")


def env():
    e = dict(os.environ)
    e["ROS_DOMAIN_ID"] = str(120 + os.getpid() % 100)     # away from the test sessions' 1-100
    e.pop("_ROS_WHEELS_BOOTSTRAP_COMPLETE", None)
    return e


def scenario(n, path, duration_s):
    cfg = ROOT / "config"
    devices = [{"name": f"wt{j + 1:03d}", "bus": "1", "model": "two_inertia",
                "turbine": str(cfg / "turbines" / "windpact_break50.yaml"),
                "generator": str(cfg / "generators" / "ig_1p68.yaml"), "wind_mps": 15.0} for j in range(n)]
    doc = {"scenario": {"name": f"bench_n{n}", "network": str(cfg / "networks" / "infinite_bus.yaml"),
                        "duration_s": float(duration_s), "devices": devices, "events": []}}
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


def bounded(cmd, timeout_s):
    """Run to completion (own session); on timeout kill its group. Returns (code, stdout)."""
    p = subprocess.Popen([str(c) for c in cmd], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                         env=env(), start_new_session=True)
    try:
        out, _ = p.communicate(timeout=timeout_s)
        return p.returncode, out
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        out, _ = p.communicate()
        return None, out + f"\n(timed out after {timeout_s:g} s)"


def parse(code, out):
    m = SUMMARY.search(out)
    ok = code == 0 and m is not None and "finished" in out
    if not m:
        return dict(ok=False, text=out.strip().splitlines()[-1] if out.strip() else f"exit {code}")
    rtf, overruns, med, p99, mx = float(m.group(1)), int(m.group(2)), *map(float, m.groups()[2:])
    return dict(ok=ok, rtf=rtf, overruns=overruns, median_ms=med, p99_ms=p99, max_ms=mx)


def live(n, tmp, rtf, duration_s):
    sc = scenario(n, tmp / f"n{n}.yaml", duration_s)
    run_dir = tmp / f"run_n{n}_rtf{rtf:g}"
    t0 = time.monotonic()
    try:
        code, out = bounded([WIND_EMULATOR, "run", sc, "--real-time-factor", rtf, "--duration", duration_s,
                             "--run-dir", run_dir], timeout_s=300 + 20 * duration_s + 2 * n)
    finally:
        kill_by_argument(str(run_dir / "params.yaml"))
    res = parse(code, out)
    res["wall_s"] = time.monotonic() - t0
    return res


def bare(n, rtf, steps):
    park = subprocess.Popen([str(PYTHON), str(BARE), "park", "--n", str(n)], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, env=env(), start_new_session=True)
    try:
        code, out = bounded([PYTHON, BARE, "grid", "--n", n, "--steps", steps, "--real-time-factor", rtf],
                            timeout_s=120 + 20 * steps * H)
    finally:
        park.send_signal(signal.SIGINT)
        try:
            park.wait(timeout=10)
        except subprocess.TimeoutExpired:
            park.kill()
            park.wait()
    return parse(code, out)


def holds(r, n_steps):
    return r.get("ok") and r["rtf"] >= 0.99 and r["p99_ms"] < H * 1e3 and r["overruns"] < 0.01 * n_steps


def cell_rate(r):
    return f"{r['rtf'] / H:8.0f}" if r.get("ok") else "  failed"


def cell_paced(r, n_steps):
    if not r.get("ok"):
        return f"{'failed':>33}"
    return (f"{r['rtf']:6.3f} {r['p99_ms']:8.2f} {r['overruns']:6d} {100 * r['overruns'] / n_steps:5.1f}% "
            f"{'yes' if holds(r, n_steps) else 'no':>3}")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--n", type=int, nargs="+", default=[1, 7, 21, 42, 84, 168, 336])
    p.add_argument("--free-s", type=float, default=5.0, help="simulated time of the free-running runs [s]")
    p.add_argument("--paced-s", type=float, default=30.0, help="simulated (= wall) time of the paced runs [s]")
    p.add_argument("--stop-below", type=float, default=0.5,
                   help="stop after the first N whose free-running real-time factor is below this (default 0.5)")
    p.add_argument("--all", action="store_true", help="do not stop at the first N that breaks")
    a = p.parse_args(argv)
    started = datetime.datetime.now().astimezone()
    print(f"# live lockstep benchmark, {started:%Y-%m-%d %H:%M:%S %Z}")
    print(f"# machine: {platform.node()}, nproc {len(os.sched_getaffinity(0))} (cpu_count {os.cpu_count()}), "
          f"{platform.platform()}, Python {platform.python_version()}; load average at start "
          f"{' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print(f"# h = 1/240 s; free-running {a.free_s:g} s simulated, paced {a.paced_s:g} s at real-time factor 1; "
          "devices in one park process, no recorder; ROS_DOMAIN_ID " + env()["ROS_DOMAIN_ID"], flush=True)
    rows = []
    n_paced = round(a.paced_s / H)
    with tempfile.TemporaryDirectory(prefix="live_lockstep_") as tmp:
        tmp = pathlib.Path(tmp)
        for n in a.n:
            r = dict(n=n)
            r["live_free"] = live(n, tmp, 0, a.free_s)
            print(f"N={n}: live free {r['live_free']}", file=sys.stderr, flush=True)
            r["bare_free"] = bare(n, 0, round(a.free_s / H))
            print(f"N={n}: bare free {r['bare_free']}", file=sys.stderr, flush=True)
            r["live_paced"] = live(n, tmp, 1, a.paced_s)
            print(f"N={n}: live paced {r['live_paced']}", file=sys.stderr, flush=True)
            r["bare_paced"] = bare(n, 1, n_paced)
            print(f"N={n}: bare paced {r['bare_paced']}", file=sys.stderr, flush=True)
            rows.append(r)
            lf = r["live_free"]
            if not a.all and (not lf.get("ok") or lf["rtf"] < a.stop_below):
                break
    print()
    part = lambda who: f"{who + ' RTF':>9} {'p99 ms':>8} {'overr':>6} {'%':>6} {'ok':>3}"
    print(f"{'':5} {'free-running':^26} | {'paced: real-time factor 1, ' + format(a.paced_s, 'g') + ' s simulated':^75}")
    print(f"{'N':>5} {'live/s':>8} {'bare/s':>8} {'startup':>8} | {part('live')} | {part('bare')}")
    for r in rows:
        lf = r["live_free"]
        startup = lf["wall_s"] - (a.free_s / lf["rtf"] if lf.get("ok") and lf["rtf"] > 0 else 0.0)
        print(f"{r['n']:5d} {cell_rate(lf)} {cell_rate(r['bare_free'])} {startup:7.1f}s | "
              f"   {cell_paced(r['live_paced'], n_paced)} |    {cell_paced(r['bare_paced'], n_paced)}")
    print("# live/s, bare/s: steps per second achieved free-running (real-time factor 0)")
    print(f"# live: the emulator (grid solve + N devices' physics + DeviceState, BusVoltages, /clock); "
          f"bare: bench/bare_exchange.py; startup: wall time of the free-running `wind-emulator run` "
          f"minus its stepping")
    print(f"# 'ok' = holds real time: RTF >= 0.99, p99 < {H * 1e3:.2f} ms, overruns < 1 %; "
          f"load average at end {' '.join(f'{x:.2f}' for x in os.getloadavg())}; "
          f"took {(datetime.datetime.now().astimezone() - started).total_seconds():.0f} s")
    for r in rows:
        for k in ("live_free", "bare_free", "live_paced", "bare_paced"):
            if not r[k].get("ok"):
                print(f"# N={r['n']} {k} failed: {r[k].get('text', r[k])}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
