"""Live lockstep benchmark: what one exchange costs, and whether the live emulator holds real
time with recording, on this machine, in one run of this script; ends with the targets of
docs/live.md ("Targets") met or not, each beside the offline example-4 speed of the same run.

A. Bare exchange cost per step (bench/bare_exchange.py: the emulator's protocol, no physics):
   one `bare_exchange.py park --n N --hosts 1` process answering every /grid/_step with one
   DeviceSources (numpy-filled CDR bytes) and `bare_exchange.py grid --n N --steps 2400
   --real-time-factor 0` publishing StepCommands with N-long arrays, free-running. Cost per step
   [us] = 1e6 / steps per second (steps per second = real-time factor / h, from the grid's
   summary line), for N = 1, 21, 100, 1000 (--n), and its ratio to N = 1: the exchange is per
   process, so the target is a flat cost (ratio within 2x).

B. Live runs with recording: `wind-emulator run SCENARIO --real-time-factor X --duration S
   --record BAG --device-processes K --run-dir D [--separate-processes]`, each row from `run`'s
   output (the grid's summary line: real-time factor, overruns, step time median, p99, p99.9, max;
   the start-up line: from `run` to the first step; the recording report):
   - config/scenarios/example4_detailed.yaml (21 two-inertia turbines) paced at real-time factor
     1 for 60 s: five runs composed (`run`'s default: the park and the recorder in the grid's
     process), one with --separate-processes (every process apart, the exchange over DDS), and
     two composed beside CPU-bound processes (`python3 -c "while True: pass"`, one, then two,
     started before the run and killed after it); free-running (real-time factor 0) 20 s
     composed and apart;
   - 100 two-inertia turbines (bench/large_park.py write_park(100)) paced 30 s at h = 1/240 s,
     three runs, and free-running 10 s;
   - 1,000 turbines (write_park(1000)) paced 10 s, then `load_recording` of its bag timed in a
     fresh process (wind_emulator.analysis.signals.load_recording, the call alone), and
     free-running 10 s at h = 1/240 s with K = 1 and K = 2 device processes and at h = 1/120 s
     (a copy with `step_s: 0.008333333333333333`) with K = 1;
   - `scripts/main_job.sh` (the README's main job: example 4 detailed and equivalent, live,
     free-running, recorded into bags/, compared): the real-time factor of both live runs.
   Each row also gives the run's wall time (start-up included) and the bag's size.
   "Holds real time" (docs/architecture.md section 3): real-time factor >= 0.99, p99 step time < h,
   overruns < 1 % of the steps; target 1 asks more of example 4 (p99.9 < h, overruns < 0.2 %). A
   free-running run has no budget, hence no overruns: there it says whether the run could be paced
   at real time with its p99 inside h.

--quick (seconds, not minutes): table A for N = 1 and 100, 1200 steps each; table B with example
4 paced 2 s composed (one run, and one beside one CPU-bound process), free-running 2 s in both
placements, 100 turbines paced 1 s; no 1,000-turbine row and no main job; the targets table
then judges these short runs (not the targets' sizes). --only A|B runs one table. Every command
is printed before it runs; every child of a live run is killed by its params file
(wind_emulator.live.kill_by_argument) when the run ends, the bare processes and CPU-bound ones by
PID. ROS_DOMAIN_ID 120-219 (away from the test sessions' 1-100). Bags go into a temporary
directory and are deleted after each run (--keep DIR: keep run logs there); errors and warnings
in the run logs are listed at the end.

Exit status 1 when a row failed (a run or bare process that failed, crashed or exited non-zero,
a summary line that could not be parsed, a bag that lacks steps: `run`'s recording report), else
0; never because a figure is slow or a target is missed.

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
from run_all import offline_speed  # noqa: E402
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
#: `run`'s start-up line: from `run` to the first step
STARTED = re.compile(r"progress: started: .*; start-up ([0-9.]+) s")
#: a CPU-bound neighbour (python3 -c HOG)
HOG = "while True: pass"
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


def start_hogs(n):
    """n CPU-bound processes (a busy loop each), started now; their Popen objects."""
    cmd = [sys.executable, "-c", HOG]
    for _ in range(n):
        show(cmd, background=True)
    return [subprocess.Popen(cmd) for _ in range(n)]


def stop_hogs(hogs):
    for h in hogs:
        h.kill()
        h.wait()


def time_load_recording(bag):
    """Wall seconds of wind_emulator.analysis.signals.load_recording(bag) in a fresh process (the
    call alone, imports apart), or None when it failed (then printed)."""
    code = ("import sys, time; from wind_emulator.analysis.signals import load_recording; "
            "t = time.perf_counter(); load_recording(sys.argv[1]); print(f'load_recording {time.perf_counter() - t:.3f} s')")
    cmd = [PYTHON, "-c", code, bag]
    show(cmd)
    rc, out = bounded(cmd, timeout_s=300)
    m = re.search(r"load_recording ([0-9.]+) s", out)
    if rc != 0 or not m:
        print(f"# FAILED load_recording: {short(out.strip(), 400)}")
        return None
    return float(m.group(1))


def live(case, tmp, keep):
    """One `wind-emulator run` of a case (Case) with its CPU-bound neighbours; parse()'s figures
    and wall_s, bag_mb, startup_s, alerts, and load_s when the case asks for it."""
    slug = re.sub(r"[^A-Za-z0-9]+", "_", case.label).strip("_")
    base = keep if keep else tmp
    run_dir, bag = base / f"run_{slug}", tmp / f"bag_{slug}"
    for d in (run_dir, bag):
        shutil.rmtree(d, ignore_errors=True)
    cmd = [WIND_EMULATOR, "run", case.scenario, "--real-time-factor", f"{case.rtf:g}", "--duration",
           f"{case.duration_s:g}", "--record", bag, "--device-processes", case.k, "--run-dir", run_dir, *case.options]
    hogs = start_hogs(case.hogs)
    show(cmd)
    t0 = time.monotonic()
    try:
        code, out = bounded(cmd, timeout_s=300 + 20 * case.duration_s)
    finally:
        kill_by_argument(str(run_dir / "params.yaml"))
        stop_hogs(hogs)
    res = parse(code, out)
    res["wall_s"] = time.monotonic() - t0
    res["bag_mb"] = dir_mb(bag)
    started = STARTED.search(out)
    res["startup_s"] = float(started.group(1)) if started else None
    res["alerts"] = log_alerts(run_dir, case.label) if run_dir.exists() else [f"{case.label}: no run directory"]
    crash = crashed(run_dir)
    if crash and res["ok"]:
        res.update(ok=False, text=f"failed: a process crashed: {crash}")
    if res["ok"] and not RECORDED.search(out):
        res.update(ok=False, text="failed: steps missing in the bag: " + short(
            next((ln for ln in out.splitlines() if ln.startswith("warning")), "no recording report"), 200))
    if case.load and res["ok"]:
        res["load_s"] = time_load_recording(bag)
        if res["load_s"] is None:
            res.update(ok=False, text="failed: load_recording of its bag failed")
    shutil.rmtree(bag, ignore_errors=True)
    print(f"#   -> {short(str({x: y for x, y in res.items() if x != 'alerts'}), 400)}", flush=True)
    return res


def main_job():
    """`scripts/main_job.sh`: its two live runs' real-time factors (dict like parse()'s: ok, text,
    rtfs, wall_s)."""
    cmd = [ROOT / "scripts" / "main_job.sh"]
    show(cmd)
    t0 = time.monotonic()
    code, out = bounded(cmd, timeout_s=900)
    rtfs = [float(x) for x in re.findall(r"finished .*?; real-time factor ([0-9.]+),", out)]
    recorded = RECORDED.findall(out)
    res = dict(ok=code == 0 and len(rtfs) == 2 and len(recorded) == 2, rtfs=rtfs, wall_s=time.monotonic() - t0,
               alerts=[], text=f"exit {code}, {len(rtfs)} run(s) finished, {len(recorded)} recording report(s): "
                               + short(out.strip().splitlines()[-1] if out.strip() else "", 200))
    print(f"#   -> {short(str({x: y for x, y in res.items() if x != 'alerts'}), 400)}", flush=True)
    return res


def holds(r, h, n_steps, p999=False, overrun_share=0.01):
    """Whether a run held real time: RTF >= 0.99, p99 (with p999: p99.9) step time < h, overruns
    below overrun_share of the steps."""
    if not r.get("ok"):
        return False
    tail = r["p999_ms"] if p999 else r["p99_ms"]
    return r["rtf"] >= 0.99 and tail < h * 1e3 and r["overruns"] < overrun_share * n_steps


def h_label(h):
    return f"1/{round(1.0 / h)}"


class Case:
    """One live run of table B: label, scenario, K device processes, h [s], real-time factor,
    duration [s], `run` options, CPU-bound neighbours, whether to time load_recording of its bag."""

    def __init__(self, label, scenario, k, h, rtf, duration_s, options=(), hogs=0, load=False):
        self.label, self.scenario, self.k, self.h, self.rtf, self.duration_s = label, scenario, k, h, rtf, duration_s
        self.options, self.hogs, self.load = list(options), hogs, load
        self.n_steps = round(duration_s / h)


def cases_b(quick, tmp):
    """Table B's cases and the generated scenarios' description."""
    e4_paced, e4_free, p100_paced, p100_free = (2.0, 2.0, 1.0, 1.0) if quick else (60.0, 20.0, 30.0, 10.0)
    park100 = write_park(100, tmp / "park100")
    generated = [f"{park100} (bench/large_park.py write_park(100, DIR))"]
    sep = ["--separate-processes"]
    cases = [Case(f"example4_detailed paced, composed, run {i}", EXAMPLE4, 1, H240, 1.0, e4_paced)
             for i in range(1, (1 if quick else 5) + 1)]
    if not quick:
        cases += [Case("example4_detailed paced, separate processes", EXAMPLE4, 1, H240, 1.0, e4_paced, sep)]
    cases += [Case(f"example4_detailed paced, composed, beside {n} CPU-bound", EXAMPLE4, 1, H240, 1.0, e4_paced,
                   hogs=n) for n in ((1,) if quick else (1, 2))]
    cases += [Case(f"example4_detailed free, {where}", EXAMPLE4, 1, H240, 0.0, e4_free, options)
              for where, options in PLACEMENTS]
    cases += [Case(f"park100 paced, run {i}", park100, 1, H240, 1.0, p100_paced) for i in range(1, (1 if quick else 3) + 1)]
    if not quick:
        cases += [Case("park100 free", park100, 1, H240, 0.0, p100_free)]
        park1000 = write_park(1000, tmp / "park1000")
        park1000_h120 = scenario_copy(park1000, park1000.parent / "park1000_h120.yaml", name="park1000_h120",
                                      step_s=0.008333333333333333)
        generated += [f"{park1000} (write_park(1000, DIR))", f"{park1000_h120} (a copy of park1000.yaml with step_s: "
                                                             f"0.008333333333333333)"]
        cases += [Case("park1000 paced", park1000, 1, H240, 1.0, 10.0, load=True)]
        cases += [Case(f"park1000 free h={h_label(h)} K={k}", sc, k, h, 0.0, 10.0)
                  for h, sc, k in ((H240, park1000, 1), (H240, park1000, 2), (H120, park1000_h120, 1))]
    return cases, generated


def table_b(quick, tmp, keep):
    cases, generated = cases_b(quick, tmp)
    print(f"# generated scenarios: {'; '.join(generated)}", flush=True)
    print("\n## B. live runs with recording (`wind-emulator run ... --record`)\n", flush=True)
    rows = [(c, live(c, tmp, keep)) for c in cases]
    job = None if quick else main_job()
    print("\n| case | K | h [s] | mode | RTF | p99 ms | p99.9 ms | max ms | overruns | holds real time | start-up s | "
          "wall s | bag MB |")
    print("|---|---:|---|---|---:|---:|---:|---:|---:|---|---:|---:|---:|")
    for c, r in rows:
        mode = f"paced RTF {c.rtf:g}, {c.duration_s:g} s" if c.rtf > 0 else f"free-running, {c.duration_s:g} s"
        if not r.get("ok") and not r.get("rtf"):
            print(f"| {c.label} | {c.k} | {h_label(c.h)} | {mode} | {failure(r, 100)} | | | | | no | | "
                  f"{r['wall_s']:.0f} | {r['bag_mb']:.1f} |")
            continue
        flag = "yes" if holds(r, c.h, c.n_steps) else "no" + ("" if r.get("ok") else " (run failed)")
        startup = f"{r['startup_s']:.1f}" if r.get("startup_s") is not None else "?"
        print(f"| {c.label} | {c.k} | {h_label(c.h)} | {mode} | {r['rtf']:.3f} | {r['p99_ms']:.2f} | "
              f"{r['p999_ms']:.2f} | {r['max_ms']:.1f} | {r['overruns']} ({100 * r['overruns'] / c.n_steps:.2f} %) | "
              f"{flag} | {startup} | {r['wall_s']:.0f} | {r['bag_mb']:.1f} |")
    if job is not None:
        print(f"| scripts/main_job.sh (example 4 detailed, then equivalent, free-running, recorded) | | 1/240 | "
              f"free-running, 10 s each | {' / '.join(f'{x:.1f}' for x in job['rtfs']) or failure(job, 100)} | | | | | "
              f"| | {job['wall_s']:.0f} | |")
    print()
    load = [r["load_s"] for c, r in rows if r.get("load_s") is not None]
    if load:
        print(f"# load_recording of the paced 1,000-turbine bag (10 s, in a fresh process, the call alone): "
              f"{load[0]:.2f} s")
    print("# holds real time = RTF >= 0.99, p99 < h, overruns < 1 % of the steps; free-running runs have no "
          "overruns by construction; start-up = from `run` to the first step (its start-up line); wall s = the "
          "whole `wind-emulator run` (start-up and shut-down included)")
    alerts = [a for _, r in rows for a in r["alerts"]]
    for c, r in rows + ([(Case("scripts/main_job.sh", "", 1, H240, 0.0, 10.0), job)] if job else []):
        if not r.get("ok"):
            print(f"# FAILED {c.label}: {failure(r, 300)}")
    if alerts:
        print(f"# {len(alerts)} error/warning line(s) in the run logs" + (" (first 40):" if len(alerts) > 40 else ":"))
        for a in alerts[:40]:
            print(f"#   {a}")
    else:
        print("# no error or warning lines in the run logs")
    return [(c.label, r) for c, r in rows] + ([("scripts/main_job.sh", job)] if job else [])


def targets(rows, quick, offline):
    """The table of the targets (docs/live.md "Targets"): each one's figures from table B's rows
    (label -> result), met or not; offline: example 4's offline speed in this run ('' if unknown)."""
    r = dict(rows)
    pick = lambda prefix: [(label, x) for label, x in rows if label.startswith(prefix)]
    yes = lambda ok: "yes" if ok else "no"
    lines = []
    n4 = round((2.0 if quick else 60.0) / H240)           # steps of a paced example-4 run
    paced = pick("example4_detailed paced, composed, run")
    strict = [holds(x, H240, n4, p999=True, overrun_share=0.002) for _, x in paced]
    free = r.get("example4_detailed free, composed", {})
    free_rtf = free.get("rtf") if free.get("ok") else None
    lines.append(("1. example 4 paced, recorded: every run holds with p99.9 < h and overruns < 0.2 %; "
                  "free-running >= 10x",
                  f"{sum(strict)} of {len(strict)} hold (p99.9 " + " / ".join(f"{x.get('p999_ms', float('nan')):.2f}"
                                                                          for _, x in paced) + " ms); free "
                  + (f"{free_rtf:.1f}x" if free_rtf else "failed"),
                  yes(strict and all(strict) and len(strict) == (1 if quick else 5) and (free_rtf or 0) >= 10)))
    p100 = pick("park100 paced")
    n100 = round((1.0 if quick else 30.0) / H240)
    ok100 = [holds(x, H240, n100) for _, x in p100]
    f100 = r.get("park100 free", {})
    lines.append(("2. 100 turbines paced: 3 of 3 hold; free-running >= 5x",
                  f"{sum(ok100)} of {len(ok100)} hold; free " + (f"{f100['rtf']:.1f}x" if f100.get("ok") else
                                                                "not run" if quick else "failed"),
                  yes(all(ok100) and len(ok100) == 3 and f100.get("ok") and f100["rtf"] >= 5) if not quick else "(quick)"))
    big = r.get("park1000 paced")
    if big is not None:
        st, ld = big.get("startup_s"), big.get("load_s")
        lines.append(("3. 1,000 turbines paced: holds; start-up <= 20 s; load_recording of its bag <= 3 s",
                      f"holds: {yes(holds(big, H240, 2400))} (p99 {big.get('p99_ms', float('nan')):.2f} ms, overruns "
                      f"{big.get('overruns', '?')}); start-up {st if st is None else f'{st:.1f}'} s; load_recording "
                      f"{ld if ld is None else f'{ld:.2f}'} s",
                      yes(holds(big, H240, 2400) and st is not None and st <= 20 and ld is not None and ld <= 3)))
    hog1, hog2 = (r.get(f"example4_detailed paced, composed, beside {n} CPU-bound") for n in (1, 2))
    describe = lambda x: (f"RTF {x['rtf']:.3f}, {x['overruns']} over h, p99.9 {x['p999_ms']:.2f} ms"
                          if x and x.get("rtf") else "failed")
    lines.append(("4. example 4 paced, recorded, beside one CPU-bound process: holds (two: reported)",
                  f"one: {describe(hog1)}; two: {describe(hog2) if hog2 else 'not run'}",
                  yes(bool(hog1) and holds(hog1, H240, n4))))
    job = r.get("scripts/main_job.sh")
    if job is not None:
        lines.append(("5. scripts/main_job.sh: real-time factor >= 10 for both live runs",
                      " / ".join(f"{x:.1f}" for x in job["rtfs"]) or failure(job, 100),
                      yes(job.get("ok") and len(job["rtfs"]) == 2 and min(job["rtfs"]) >= 10)))
    print(f"\n## Targets (docs/live.md){' -- quick runs, not the targets sizes' if quick else ''}; offline example 4 "
          f"in this run: {offline or 'not measured'}x real time\n")
    print("| target | measured | met |\n|---|---|---|")
    for what, measured, met in lines:
        print(f"| {what} | {measured} | {met} |")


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
            offline = offline_speed(env())
            b = table_b(a.quick, tmp, a.keep)
            targets(b, a.quick, offline)
            rows += b
    status = exit_status(rows)
    print(f"\n# load average at end {load_average()}; took "
          f"{(datetime.datetime.now().astimezone() - started).total_seconds():.0f} s; "
          f"{'every row ran' if status == 0 else 'FAILED rows: exit status 1'}", flush=True)
    return status


if __name__ == "__main__":
    sys.exit(main())
