"""Live lockstep benchmark: what one exchange costs, and whether the live emulator holds real
time with recording, on this machine, in one run of this script.

A. Bare exchange cost per step (bench/bare_exchange.py: the emulator's protocol, no physics):
   one `bare_exchange.py park --n N --hosts 1` process answering every /grid/_step with one
   DeviceSources (numpy-filled CDR bytes) and `bare_exchange.py grid --n N --steps 2400
   --real-time-factor 0` publishing StepCommands with N-long arrays, free-running. Cost per step
   [us] = 1e6 / steps per second (steps per second = real-time factor / h, from the grid's
   summary line), for N = 1, 21, 100, 1000 (--n), and its ratio to N = 1: the exchange is per
   process, so the target is a flat cost (ratio within 2x).

B. Live runs with recording: `wind-emulator run SCENARIO --real-time-factor X --duration S
   --record BAG --device-processes K --run-dir D` (grid, K park processes, recorder), each row
   from the grid's summary line (real-time factor, p99 step latency, overruns):
   - config/scenarios/example4_detailed.yaml (21 two-inertia turbines) paced at real-time
     factor 1 for 60 s, three runs; and free-running (real-time factor 0) for 20 s;
   - 100 two-inertia turbines (bench/large_park.py write_park(100)) paced, 30 s, h = 1/240 s;
   - 1,000 turbines (write_park(1000)) free-running 10 s at h = 1/240 s and at h = 1/120 s (a
     copy of the scenario with `step_s: 0.008333333333333333`), with K = 1 and K = 2 device
     processes; the best real-time factor for each h is reported.
   Each row also gives the run's wall time (start-up included) and the bag's size.
   "Holds real time" (docs/architecture.md section 3): real-time factor >= 0.99, p99 latency < h, overruns < 1 %
   of the steps (a free-running run has no budget, hence no overruns: there it says whether the
   run could be paced at real time with its p99 inside h).

--quick: 10 s paced, 5 s free-running, one paced example-4 run, 1,000 turbines with K = 1 only
for 3 s. --only A|B runs one table. Every command is printed before it runs; every child of a
live run is killed by its params file (wind_emulator.live.kill_by_argument) when the run ends,
the bare processes by PID. ROS_DOMAIN_ID 120-219 (away from the test sessions' 1-100). Bags go
into a temporary directory and are deleted after each run (--keep DIR: keep run logs there);
errors and warnings in the run logs are listed at the end.

    .venv/bin/python bench/live_lockstep.py [--quick] [--only A|B] [--n 1 21 100 1000] [--keep DIR]
"""
import argparse
import datetime
import os
import pathlib
import platform
import re
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import yaml

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from large_park import write_park  # noqa: E402
from wind_emulator.live import kill_by_argument  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
VENV_BIN = ROOT / ".venv" / "bin"
WIND_EMULATOR = VENV_BIN / "wind-emulator"
PYTHON = VENV_BIN / "python"
BARE = ROOT / "bench" / "bare_exchange.py"
EXAMPLE4 = ROOT / "config" / "scenarios" / "example4_detailed.yaml"
H240, H120 = 1.0 / 240.0, 1.0 / 120.0
BARE_STEPS = 2400
#: the grid's summary line (step time; bare_exchange.py's "step latency", without p99.9)
SUMMARY = re.compile(r"real-time factor ([0-9.eE+-]+), overruns (\d+), step (?:time|latency) median ([0-9.]+) ms, "
                     r"p99 ([0-9.]+) ms, (?:p99\.9 ([0-9.]+) ms, )?max ([0-9.]+) ms")
LOG_ALERT = re.compile(r"error|traceback|exception|warn|lost|failed", re.IGNORECASE)
DOMAIN = str(120 + os.getpid() % 100)      # away from the test sessions' 1-100


def env():
    e = dict(os.environ)
    e["ROS_DOMAIN_ID"] = DOMAIN
    e.setdefault("OPENBLAS_NUM_THREADS", "1")
    e.pop("_ROS_WHEELS_BOOTSTRAP_COMPLETE", None)
    return e


def show(cmd, background=False):
    print("$ " + shlex.join(str(c) for c in cmd) + (" &" if background else ""), flush=True)


def load_average():
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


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


def short(text, n=160):
    return text if len(text) <= n else text[:n] + f" ... ({len(text)} chars)"


def failure(r, n):
    text = r.get("text", "")
    return short(text if text.startswith("failed") else f"failed: {text}", n)


def parse(code, out):
    m = SUMMARY.search(out)
    # a run that lost devices went on without them: its figures are not the park's
    ok = code == 0 and m is not None and "finished" in out and "devices lost" not in out
    if not m:
        return dict(ok=False, text=out.strip().splitlines()[-1] if out.strip() else f"exit {code}")
    rtf, overruns, med, p99, mx = float(m.group(1)), int(m.group(2)), float(m.group(3)), float(m.group(4)), float(m.group(6))
    p999 = float(m.group(5)) if m.group(5) else float("nan")
    res = dict(ok=ok, rtf=rtf, overruns=overruns, median_ms=med, p99_ms=p99, p999_ms=p999, max_ms=mx)
    if not ok:
        line = next((ln for ln in out.splitlines() if SUMMARY.search(ln)), out.strip().splitlines()[-1])
        lost = re.search(r"devices lost at t = ([0-9.]+) s: ([^(;]+)", line)
        res["text"] = f"failed: {lost.group(2).strip()} lost at t = {lost.group(1)} s" if lost else line
    return res


# ------------------------------------------------------------------ A: bare exchange
def bare(n, k, steps, rtf=0.0, h=H240):
    parks = []
    cmds = [[PYTHON, BARE, "park", "--n", n, "--hosts", k, "--host", i] for i in range(1, k + 1)]
    grid = [PYTHON, BARE, "grid", "--n", n, "--hosts", k, "--steps", steps, "--real-time-factor", rtf,
            "--step-s", repr(h)]
    for c in cmds:
        show(c, background=True)
    show(grid)
    try:
        for c in cmds:
            parks.append(subprocess.Popen([str(x) for x in c], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                          env=env(), start_new_session=True))
        code, out = bounded(grid, timeout_s=120 + 20 * steps * h)
    finally:
        for p in parks:
            if p.poll() is None:
                p.send_signal(signal.SIGINT)
        for p in parks:
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
    return parse(code, out)


def table_a(ns):
    print("\n## A. bare exchange cost per step (free-running, "
          f"{BARE_STEPS:,} steps, K = 1 device process, no physics)\n", flush=True)
    rows = []
    for n in ns:
        r = bare(n, 1, BARE_STEPS)
        print(f"#   -> {short(str(r), 400)}", flush=True)
        rows.append((n, r))
    ok = {n: r for n, r in rows if r.get("ok")}
    base_n = 1 if 1 in ok else (min(ok) if ok else None)
    us = lambda r: 1e6 * H240 / r["rtf"]
    print(f"\n| N | K | steps/s | us/step | ratio to N = {base_n} | median ms | p99 ms | max ms |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|")
    for n, r in rows:
        if not r.get("ok"):
            print(f"| {n} | 1 | {failure(r, 100)} | | | | | |")
            continue
        ratio = us(r) / us(ok[base_n])
        print(f"| {n} | 1 | {r['rtf'] / H240:,.0f} | {us(r):.0f} | {ratio:.2f} | {r['median_ms']:.3f} | "
              f"{r['p99_ms']:.3f} | {r['max_ms']:.3f} |")
    if ok:
        worst = max(us(r) for r in ok.values()) / us(ok[base_n])
        print(f"\n# us/step = 1e6 / steps per second; largest ratio {worst:.2f} "
              f"({'flat in N: within 2x' if worst <= 2.0 else 'NOT flat in N: above 2x'})", flush=True)
    return rows


# ------------------------------------------------------------------ B: live runs with recording
def with_step(src, dst, step_s):
    """A copy of scenario `src` (in the same directory, so relative paths hold) with step_s set."""
    doc = yaml.safe_load(src.read_text())
    doc["scenario"]["step_s"] = step_s
    doc["scenario"]["name"] = doc["scenario"]["name"] + "_h120"
    dst.write_text(yaml.safe_dump(doc, sort_keys=False))
    return dst


def dir_mb(path):
    if not path.exists():
        return 0.0
    return sum(f.stat().st_size for f in path.rglob("*") if f.is_file()) / 1e6


def log_alerts(run_dir, label):
    found = []
    for log in sorted(run_dir.glob("*.log")):
        for line in log.read_text(errors="replace").splitlines():
            if LOG_ALERT.search(line):
                found.append(f"{label}: {log.name}: {short(line.strip(), 240)}")
    return found


def live(label, sc, k, rtf, duration_s, tmp, keep):
    slug = re.sub(r"[^A-Za-z0-9]+", "_", label).strip("_")
    base = keep if keep else tmp
    run_dir, bag = base / f"run_{slug}", tmp / f"bag_{slug}"
    for d in (run_dir, bag):
        shutil.rmtree(d, ignore_errors=True)
    cmd = [WIND_EMULATOR, "run", sc, "--real-time-factor", f"{rtf:g}", "--duration", f"{duration_s:g}",
           "--record", bag, "--device-processes", k, "--run-dir", run_dir]
    show(cmd)
    t0 = time.monotonic()
    try:
        code, out = bounded(cmd, timeout_s=300 + 20 * duration_s)
    finally:
        kill_by_argument(str(run_dir / "params.yaml"))
    res = parse(code, out)
    res["wall_s"] = time.monotonic() - t0
    res["bag_mb"] = dir_mb(bag)
    res["alerts"] = log_alerts(run_dir, label) if run_dir.exists() else [f"{label}: no run directory"]
    shutil.rmtree(bag, ignore_errors=True)
    print(f"#   -> {short(str({x: y for x, y in res.items() if x != 'alerts'}), 400)}", flush=True)
    return res


def holds(r, h, n_steps):
    return bool(r.get("ok")) and r["rtf"] >= 0.99 and r["p99_ms"] < h * 1e3 and r["overruns"] < 0.01 * n_steps


def h_label(h):
    return f"1/{round(1.0 / h)}"


def table_b(quick, tmp, keep):
    paced_s, free_s = (10.0, 5.0) if quick else (60.0, 20.0)
    park100_s = 10.0 if quick else 30.0
    big_s, big_ks = (3.0, (1,)) if quick else (10.0, (1, 2))
    paced_runs = 1 if quick else 3
    park100 = write_park(100, tmp / "park100")
    park1000 = write_park(1000, tmp / "park1000")
    park1000_h120 = with_step(park1000, park1000.parent / "park1000_h120.yaml", 0.008333333333333333)
    print(f"# generated scenarios: {park100} and {park1000} (bench/large_park.py write_park(100 | 1000, DIR)), "
          f"{park1000_h120} (a copy of park1000.yaml with step_s: 0.008333333333333333)", flush=True)
    cases = [(f"example4_detailed paced run {i}", EXAMPLE4, 1, H240, 1.0, paced_s) for i in range(1, paced_runs + 1)]
    cases += [("example4_detailed free", EXAMPLE4, 1, H240, 0.0, free_s),
              ("park100 paced", park100, 1, H240, 1.0, park100_s)]
    cases += [(f"park1000 free h={h_label(h)} K={k}", sc, k, h, 0.0, big_s)
              for h, sc in ((H240, park1000), (H120, park1000_h120)) for k in big_ks]
    print("\n## B. live runs with recording (`wind-emulator run ... --record`)\n", flush=True)
    rows = []
    for label, sc, k, h, rtf, dur in cases:
        rows.append((label, k, h, rtf, dur, live(label, sc, k, rtf, dur, tmp, keep)))
    print("\n| case | K | h [s] | mode | RTF | p99 ms | overruns | holds real time | wall s | bag MB |")
    print("|---|---:|---|---|---:|---:|---:|---|---:|---:|")
    for label, k, h, rtf, dur, r in rows:
        n_steps = round(dur / h)
        mode = f"paced RTF {rtf:g}, {dur:g} s" if rtf > 0 else f"free-running, {dur:g} s"
        if not r.get("ok") and not r.get("rtf"):
            print(f"| {label} | {k} | {h_label(h)} | {mode} | {failure(r, 100)} | | | no | "
                  f"{r['wall_s']:.0f} | {r['bag_mb']:.1f} |")
            continue
        flag = "yes" if holds(r, h, n_steps) else "no" + ("" if r.get("ok") else " (run failed)")
        print(f"| {label} | {k} | {h_label(h)} | {mode} | {r['rtf']:.3f} | {r['p99_ms']:.2f} | "
              f"{r['overruns']} ({100 * r['overruns'] / n_steps:.1f} %) | {flag} | {r['wall_s']:.0f} | "
              f"{r['bag_mb']:.1f} |")
    print()
    for h in (H240, H120):
        big = [(label, k, r) for label, k, hh, rtf, dur, r in rows if label.startswith("park1000") and hh == h
               and r.get("ok")]
        if big:
            label, k, r = max(big, key=lambda x: x[2]["rtf"])
            print(f"# 1,000 turbines, h = {h_label(h)} s: best real-time factor {r['rtf']:.3f} (K = {k}, "
                  f"{r['rtf'] / h:,.0f} steps/s, p99 {r['p99_ms']:.2f} ms against h = {h * 1e3:.2f} ms)")
        else:
            print(f"# 1,000 turbines, h = {h_label(h)} s: no run finished")
    print("# holds real time = RTF >= 0.99, p99 < h, overruns < 1 % of the steps; free-running runs have no "
          "overruns by construction; wall s = the whole `wind-emulator run` (start-up and shut-down included)")
    alerts = [a for *_, r in rows for a in r["alerts"]]
    failed = [(label, r.get("text", "")) for label, *_, r in rows if not r.get("ok")]
    for label, text in failed:
        print(f"# FAILED {label}: {short(text if text.startswith('failed') else 'failed: ' + text, 300)}")
    if alerts:
        print(f"# {len(alerts)} error/warning line(s) in the run logs" + (" (first 40):" if len(alerts) > 40 else ":"))
        for a in alerts[:40]:
            print(f"#   {a}")
    else:
        print("# no error or warning lines in the run logs")
    return rows


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--quick", action="store_true", help="short runs (see the module docstring)")
    p.add_argument("--only", choices=("A", "B"), help="run one table")
    p.add_argument("--n", type=int, nargs="+", default=[1, 21, 100, 1000], help="table A's device counts")
    p.add_argument("--keep", type=pathlib.Path, help="keep the live runs' params and logs in this directory")
    a = p.parse_args(argv)
    started = datetime.datetime.now().astimezone()
    print(f"# live lockstep benchmark, {started:%Y-%m-%d %H:%M:%S %Z}{' (--quick)' if a.quick else ''}")
    print(f"# machine: {platform.node()}, nproc {len(os.sched_getaffinity(0))} (cpu_count {os.cpu_count()}), "
          f"{platform.platform()}, Python {platform.python_version()}; ROS_DOMAIN_ID {DOMAIN}; "
          f"load average at start {load_average()}", flush=True)
    if a.keep:
        a.keep.mkdir(parents=True, exist_ok=True)
        a.keep = a.keep.resolve()
    with tempfile.TemporaryDirectory(prefix="live_lockstep_") as tmp:
        tmp = pathlib.Path(tmp)
        if a.only in (None, "A"):
            table_a(a.n)
        if a.only in (None, "B"):
            table_b(a.quick, tmp, a.keep)
    print(f"\n# load average at end {load_average()}; took "
          f"{(datetime.datetime.now().astimezone() - started).total_seconds():.0f} s", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
