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
   --record BAG --device-processes K --run-dir D [--separate-processes]` (grid, K park processes,
   recorder), each row from the grid's summary line (real-time factor, p99 step time, overruns):
   - config/scenarios/example4_detailed.yaml (21 two-inertia turbines) in both placements of
     `run`: composed (its default: the grid node steps the park in its own process by a direct
     call) and --separate-processes (grid and park apart, the exchange over DDS); each paced at
     real-time factor 1 for 60 s, three runs, and free-running (real-time factor 0) for 20 s;
   - 100 two-inertia turbines (bench/large_park.py write_park(100)) paced, 30 s, h = 1/240 s;
   - 1,000 turbines (write_park(1000)) free-running 10 s at h = 1/240 s and at h = 1/120 s (a
     copy of the scenario with `step_s: 0.008333333333333333`), with K = 1 and K = 2 device
     processes; the best real-time factor for each h is reported.
   Each row also gives the run's wall time (start-up included) and the bag's size.
   "Holds real time" (docs/architecture.md section 3): real-time factor >= 0.99, p99 step time < h, overruns < 1 %
   of the steps (a free-running run has no budget, hence no overruns: there it says whether the
   run could be paced at real time with its p99 inside h).

--quick (seconds, not minutes): table A for N = 1 and 100, 1200 steps each; table B with example
4 free-running 2 s in both placements and paced 2 s composed (one run), and 100 turbines paced
1 s; no 1,000-turbine row. --only A|B runs one table. Every command is printed before it runs; every
child of a live run is killed by its params file (wind_emulator.live.kill_by_argument) when the
run ends, the bare processes by PID. ROS_DOMAIN_ID 120-219 (away from the test sessions' 1-100).
Bags go into a temporary directory and are deleted after each run (--keep DIR: keep run logs
there); errors and warnings in the run logs are listed at the end.

Exit status 1 when a row failed (a run or bare process that failed, crashed or exited non-zero,
a summary line that could not be parsed, a bag that lacks steps: `run`'s recording report), else
0; never because a figure is slow.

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

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from large_park import scenario_copy, write_park  # noqa: E402
from wind_emulator.live import kill_by_argument  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
VENV_BIN = ROOT / ".venv" / "bin"
WIND_EMULATOR = VENV_BIN / "wind-emulator"
PYTHON = VENV_BIN / "python"
BARE = ROOT / "bench" / "bare_exchange.py"
EXAMPLE4 = ROOT / "config" / "scenarios" / "example4_detailed.yaml"
H240, H120 = 1.0 / 240.0, 1.0 / 120.0
BARE_STEPS, QUICK_BARE_STEPS = 2400, 1200
BARE_N, QUICK_BARE_N = [1, 21, 100, 1000], [1, 100]
#: `run`'s placements of example 4's park: (label, options)
PLACEMENTS = (("composed", []), ("separate processes", ["--separate-processes"]))
#: the grid's summary line (step time; bare_exchange.py's "step latency", without p99.9)
SUMMARY = re.compile(r"real-time factor ([0-9.eE+-]+), overruns (\d+), step (?:time|latency) median ([0-9.]+) ms, "
                     r"p99 ([0-9.]+) ms, (?:p99\.9 ([0-9.]+) ms, )?max ([0-9.]+) ms")
#: `run --record`'s report of a bag that holds every step on every output topic
RECORDED = re.compile(r"recorded: (\d+) of (\d+) steps")
LOG_ALERT = re.compile(r"error|traceback|exception|warn|lost|failed", re.IGNORECASE)
#: what a crashed process leaves in its log (as test/conftest.py's CRASH_SIGNS)
CRASH = re.compile(r"Fatal Python error|terminate called|Segmentation fault")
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
    """The figures of a grid's summary line in `out` (the output of a run that exited with `code`):
    dict(ok, rtf, overruns, median_ms, p99_ms, p999_ms, max_ms), and `text` saying why when not ok
    (no summary line: only ok and text)."""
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


def crashed(run_dir):
    """'' or the first crash (CRASH) in a run's process logs, as 'LOG: line'."""
    for log in sorted(pathlib.Path(run_dir).glob("*.log")):
        for line in log.read_text(errors="replace").splitlines():
            if CRASH.search(line):
                return f"{log.name}: {short(line.strip(), 200)}"
    return ""


def exit_status(rows):
    """1 when any row's result (the last item of each row) is not ok, else 0."""
    return int(any(not row[-1].get("ok") for row in rows))


# ------------------------------------------------------------------ A: bare exchange
def stop_bare(p):
    """SIGINT to a bare park process, a bounded wait, then SIGKILL; (exit status, its output)."""
    if p.poll() is None:
        p.send_signal(signal.SIGINT)
    try:
        out, _ = p.communicate(timeout=10)
    except subprocess.TimeoutExpired:
        p.kill()
        out, _ = p.communicate()
    return p.returncode, out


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
            parks.append(subprocess.Popen([str(x) for x in c], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                          text=True, env=env(), start_new_session=True))
        code, out = bounded(grid, timeout_s=120 + 20 * steps * h)
    finally:
        ends = [stop_bare(p) for p in parks]
    res = parse(code, out)
    bad = [(i, c, o) for i, (c, o) in enumerate(ends, 1) if c != 0]
    if bad and res["ok"]:
        i, c, o = bad[0]
        res.update(ok=False, text=f"failed: bare park process {i} exited with status {c}: "
                                  f"{o.strip().splitlines()[-1] if o.strip() else 'no output'}")
    return res


def table_a(ns, steps):
    print("\n## A. bare exchange cost per step (free-running, "
          f"{steps:,} steps, K = 1 device process, no physics)\n", flush=True)
    rows = []
    for n in ns:
        r = bare(n, 1, steps)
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
    for n, r in rows:
        if not r.get("ok"):
            print(f"# FAILED N = {n}: {failure(r, 300)}")
    return rows


# ------------------------------------------------------------------ B: live runs with recording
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


def live(label, sc, k, rtf, duration_s, tmp, keep, options=()):
    slug = re.sub(r"[^A-Za-z0-9]+", "_", label).strip("_")
    base = keep if keep else tmp
    run_dir, bag = base / f"run_{slug}", tmp / f"bag_{slug}"
    for d in (run_dir, bag):
        shutil.rmtree(d, ignore_errors=True)
    cmd = [WIND_EMULATOR, "run", sc, "--real-time-factor", f"{rtf:g}", "--duration", f"{duration_s:g}",
           "--record", bag, "--device-processes", k, "--run-dir", run_dir, *options]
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
    crash = crashed(run_dir)
    if crash and res["ok"]:
        res.update(ok=False, text=f"failed: a process crashed: {crash}")
    if res["ok"] and not RECORDED.search(out):
        res.update(ok=False, text="failed: steps missing in the bag: " + short(
            next((ln for ln in out.splitlines() if ln.startswith("warning")), "no recording report"), 200))
    shutil.rmtree(bag, ignore_errors=True)
    print(f"#   -> {short(str({x: y for x, y in res.items() if x != 'alerts'}), 400)}", flush=True)
    return res


def holds(r, h, n_steps):
    return bool(r.get("ok")) and r["rtf"] >= 0.99 and r["p99_ms"] < h * 1e3 and r["overruns"] < 0.01 * n_steps


def h_label(h):
    return f"1/{round(1.0 / h)}"


def table_b(quick, tmp, keep):
    paced_s, free_s = (2.0, 2.0) if quick else (60.0, 20.0)
    park100_s = 1.0 if quick else 30.0
    paced_runs = 1 if quick else 3
    paced_placements = PLACEMENTS[:1] if quick else PLACEMENTS        # quick: `run`'s default only
    park100 = write_park(100, tmp / "park100")
    generated = [f"{park100} (bench/large_park.py write_park(100, DIR))"]
    cases = [(f"example4_detailed paced, {where}, run {i}", EXAMPLE4, 1, H240, 1.0, paced_s, options)
             for i in range(1, paced_runs + 1) for where, options in paced_placements]
    cases += [(f"example4_detailed free, {where}", EXAMPLE4, 1, H240, 0.0, free_s, options)
              for where, options in PLACEMENTS]
    cases += [("park100 paced", park100, 1, H240, 1.0, park100_s, [])]
    if not quick:
        park1000 = write_park(1000, tmp / "park1000")
        park1000_h120 = scenario_copy(park1000, park1000.parent / "park1000_h120.yaml", name="park1000_h120",
                                      step_s=0.008333333333333333)
        generated += [f"{park1000} (write_park(1000, DIR))", f"{park1000_h120} (a copy of park1000.yaml with step_s: "
                                                             f"0.008333333333333333)"]
        cases += [(f"park1000 free h={h_label(h)} K={k}", sc, k, h, 0.0, 10.0, [])
                  for h, sc in ((H240, park1000), (H120, park1000_h120)) for k in (1, 2)]
    print(f"# generated scenarios: {'; '.join(generated)}", flush=True)
    print("\n## B. live runs with recording (`wind-emulator run ... --record`)\n", flush=True)
    rows = []
    for label, sc, k, h, rtf, dur, options in cases:
        rows.append((label, k, h, rtf, dur, live(label, sc, k, rtf, dur, tmp, keep, options)))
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
    free = {label: r for label, k, h, rtf, dur, r in rows if label.startswith("example4_detailed free") and r.get("ok")}
    composed, separate = (free.get(f"example4_detailed free, {where}") for where, _ in PLACEMENTS)
    if composed and separate:
        print(f"# example 4 free-running with recording: composed RTF {composed['rtf']:.3f}, separate processes "
              f"{separate['rtf']:.3f} ({composed['rtf'] / separate['rtf']:.2f}x); median step time "
              f"{composed['median_ms']:.3f} vs {separate['median_ms']:.3f} ms")
    for h in () if quick else (H240, H120):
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
    for label, *_, r in rows:
        if not r.get("ok"):
            print(f"# FAILED {label}: {failure(r, 300)}")
    if alerts:
        print(f"# {len(alerts)} error/warning line(s) in the run logs" + (" (first 40):" if len(alerts) > 40 else ":"))
        for a in alerts[:40]:
            print(f"#   {a}")
    else:
        print("# no error or warning lines in the run logs")
    return rows


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--quick", action="store_true", help="short runs, seconds in all (see the module docstring)")
    p.add_argument("--only", choices=("A", "B"), help="run one table")
    p.add_argument("--n", type=int, nargs="+", default=None,
                   help=f"table A's device counts (default {' '.join(map(str, BARE_N))}; --quick "
                        f"{' '.join(map(str, QUICK_BARE_N))})")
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
    rows = []
    with tempfile.TemporaryDirectory(prefix="live_lockstep_") as tmp:
        tmp = pathlib.Path(tmp)
        if a.only in (None, "A"):
            rows += table_a(a.n or (QUICK_BARE_N if a.quick else BARE_N), QUICK_BARE_STEPS if a.quick else BARE_STEPS)
        if a.only in (None, "B"):
            rows += table_b(a.quick, tmp, a.keep)
    status = exit_status(rows)
    print(f"\n# load average at end {load_average()}; took "
          f"{(datetime.datetime.now().astimezone() - started).total_seconds():.0f} s; "
          f"{'every row ran' if status == 0 else 'FAILED rows: exit status 1'}", flush=True)
    return status


if __name__ == "__main__":
    sys.exit(main())
