"""Multi-host benchmark: what running the devices on another host costs the live lockstep, with
and without network delay and loss, in one run of this script (needs root: network namespaces).

Hosts are network namespaces (scripts/netns_hosts.py): the grid and the recorder on host 1
(`wind-emulator run SCENARIO --role grid --record BAG`), the devices on host 2 (`--role devices`),
both with `--transport udp --peers 10.231.1.2,10.231.2.2` and a shared run key file; the router
between them forwards in the kernel, or, for delay and loss, through the user-space link (this
kernel has no netem). Every run is paced at real time (real-time factor 1), h = 1/240 s, with
recording, and every row comes from the grid's summary line and `run`'s recording report.

Cases: config/scenarios/example4_detailed.yaml (21 two-inertia turbines) and 100 turbines
(bench/large_park.py write_park(100)), each:
  local            every process on this host, each apart (`--separate-processes`: the exchange
                   over DDS, shared memory, as in every spread run; `run`'s default on one host
                   steps the first park in the grid's process, with no DDS to compare with);
  local udp        the same with `--transport udp` (the transport alone);
  2 hosts          devices on host 2, the kernel router;
  2 hosts, link    through the user-space link with no delay and no loss (its own cost);
  1 ms             the link with 1 ms one-way delay each way (2 ms round trip);
  1 ms, 1 %        1 ms and 1 % of the packets dropped each way;
  1 ms, 1 %, Fast DDS defaults   the same without the project's Fast DDS profile (heartbeat 3 s);
  1 ms, 1 %, kernel IP reassembly defaults   without the hosts' IP reassembly settings
                   (docs/deploy.md: net.ipv4.ipfrag_time=3, ipfrag_high_thresh=128 MiB).
And 1,000 turbines (write_park(1000)) in one device process (`--device-processes 1`), local and
2 hosts only: what one device host carries (here the hosts share this machine's two cores with
the grid and the recorder, so it is a lower bound for a host of its own).
Network cost = median step time minus the local run's, as a fraction of h. Holds real time
(as bench/live_lockstep.py): RTF >= 0.99, p99 < h, overruns < 1 % of the steps. "No data lost":
every output topic of the bag holds every step (the recording report of `run`).

--quick (seconds): example 4 only, the conditions local and 1 ms, 1 % (2 hosts through the
user-space link), 2 s runs.
Exit status 1 when a row failed (the grid's or the devices' `run` exited non-zero, a summary
line that could not be parsed, a bag that lacks steps, a process that crashed), else 0; 2
without root. The two rows without the project's settings (Fast DDS defaults, kernel IP
reassembly defaults) are shown but not counted: losing the devices there is what they show.

    sudo .venv/bin/python bench/multi_host.py [--quick] [--duration S] [--cases example4 park100]
"""
import argparse
import datetime
import os
import pathlib
import platform
import re
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))
sys.path.insert(0, str(ROOT / "scripts"))
from large_park import write_park  # noqa: E402
from live_lockstep import (DOMAIN, EXAMPLE4, H240, RECORDED, WIND_EMULATOR, bounded, crashed, env,  # noqa: E402
                           exit_status, holds, load_average, parse, short, show)
import netns_hosts  # noqa: E402
from wind_emulator.live import kill_by_argument  # noqa: E402

#: options of a case on every host: 1,000 turbines in one device process, as a local run on this
#: 2-core machine has by default (a spread run's default is one per 250 devices, whatever the cores)
EXTRA = {"park1000": ["--device-processes", "1"]}
#: a Fast DDS profiles file without profiles: the library's defaults (heartbeat every 3 s)
NO_PROFILE = '<?xml version="1.0"?>\n<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"><profiles/></dds>\n'
#: (label, where, delay ms, loss, Fast DDS defaults, kernel defaults)
CONDITIONS = [("local", "local", None, None, False, False), ("local udp", "local udp", None, None, False, False),
              ("2 hosts", "hosts", None, None, False, False), ("2 hosts, link", "hosts", 0.0, 0.0, False, False),
              ("1 ms", "hosts", 1.0, 0.0, False, False), ("1 ms, 1 %", "hosts", 1.0, 0.01, False, False),
              ("1 ms, 1 %, Fast DDS defaults", "hosts", 1.0, 0.01, True, False),
              ("1 ms, 1 %, kernel IP reassembly defaults", "hosts", 1.0, 0.01, False, True)]
QUICK_CASES, QUICK_CONDITIONS = ["example4"], ("local", "1 ms, 1 %")


def wait_all(procs, timeout_s):
    deadline = time.monotonic() + timeout_s
    for p in procs:
        try:
            p.wait(timeout=max(deadline - time.monotonic(), 1.0))
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


def run_local(sc, duration_s, tmp, transport, extra):
    bag, run_dir = tmp / "bag", tmp / "run"
    cmd = [WIND_EMULATOR, "run", sc, "--separate-processes", "--real-time-factor", "1", "--duration",
           f"{duration_s:g}", "--record", bag, "--run-dir", run_dir, "--transport", transport, *extra]
    show(cmd)
    try:
        code, out = bounded(cmd, timeout_s=300 + 5 * duration_s)
    finally:
        kill_by_argument(str(run_dir / "params.yaml"))
    return code, out


def run_hosts(sc, duration_s, tmp, bed, defaults, extra):
    """Grid + recorder on host 1, devices on host 2; returns (grid's status, grid's output, devices' status,
    devices' output)."""
    key = tmp / "run.key"
    common = ["--domain-id", DOMAIN, "--run-key-file", key, "--transport", "udp",
              "--peers", f"{netns_hosts.address(1)},{netns_hosts.address(2)}", *extra]
    host_env = {}
    if defaults:
        (tmp / "no_profile.xml").write_text(NO_PROFILE)
        host_env["FASTRTPS_DEFAULT_PROFILES_FILE"] = tmp / "no_profile.xml"
    outs = [tmp / "grid.out", tmp / "devices.out"]
    grid_cmd = [WIND_EMULATOR, "run", sc, "--role", "grid", "--real-time-factor", "1", "--duration",
                f"{duration_s:g}", "--record", tmp / "bag", "--run-dir", tmp / "h1", *common]
    dev_cmd = [WIND_EMULATOR, "run", sc, "--role", "devices", "--run-dir", tmp / "h2", *common]
    show(["ip", "netns", "exec", bed.host(1), *grid_cmd], background=True)
    grid = subprocess.Popen(bed.command(1, grid_cmd, dict(host_env, WIND_EMULATOR_LOCK_DIR=tmp / "locks1")),
                            stdout=open(outs[0], "w"), stderr=subprocess.STDOUT, env=env())
    deadline = time.monotonic() + 60
    while not key.exists() and grid.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    show(["ip", "netns", "exec", bed.host(2), *dev_cmd])
    devices = subprocess.Popen(bed.command(2, dev_cmd, dict(host_env, WIND_EMULATOR_LOCK_DIR=tmp / "locks2")),
                               stdout=open(outs[1], "w"), stderr=subprocess.STDOUT, env=env())
    wait_all([grid, devices], 300 + 5 * duration_s)
    for host in ("h1", "h2"):
        kill_by_argument(str(tmp / host / "params.yaml"))
    return grid.returncode, outs[0].read_text(), devices.returncode, outs[1].read_text()


def measure(label, sc, duration_s, where, delay_ms, loss, defaults, kernel_defaults, work, extra):
    tmp = work / re.sub(r"[^A-Za-z0-9]+", "_", label)
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    link = ""
    if where.startswith("local"):
        code, out = run_local(sc, duration_s, tmp, "udp" if where == "local udp" else "default", extra)
        dev_code, dev_out = 0, ""
    else:
        bed = netns_hosts.Testbed(2, prefix=f"wb{os.getpid() % 10000}", tune_fragments=not kernel_defaults).up()
        try:
            if delay_ms is not None:
                log = open(tmp / "link.out", "w")
                bed.impair(delay_ms, loss, log=log)
            code, out, dev_code, dev_out = run_hosts(sc, duration_s, tmp, bed, defaults, extra)
        finally:
            bed.down()
        if (tmp / "link.out").exists():
            link = (tmp / "link.out").read_text().strip()
    r = parse(code, out)
    r["exit"] = code
    m = RECORDED.search(out)
    r["recorded"] = f"{m.group(1)} of {m.group(2)}" if m else "incomplete: " + short(
        next((ln for ln in out.splitlines() if "holds" in ln or "warning" in ln), "no report"), 100)
    r["link"] = link
    r["devices_end"] = short(dev_out.strip().splitlines()[-1], 120) if dev_out.strip() else ""
    crash = next(filter(None, (crashed(d) for d in (tmp / "run", tmp / "h1", tmp / "h2"))), "")
    if r["ok"] and dev_code != 0:
        r.update(ok=False, text=f"failed: the devices' run exited with status {dev_code}: {r['devices_end']}")
    elif r["ok"] and crash:
        r.update(ok=False, text=f"failed: a process crashed: {crash}")
    elif r["ok"] and not m:
        r.update(ok=False, text="failed: steps missing in the bag")
    print(f"#   -> {short(str(r), 500)}", flush=True)
    return r


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--quick", action="store_true", help="example 4, two conditions, 2 s runs (see above)")
    p.add_argument("--duration", type=float, default=None, help="simulated seconds of each run")
    p.add_argument("--cases", nargs="+", choices=("example4", "park100", "park1000"),
                   help="default: all three (--quick: example4)")
    a = p.parse_args(argv)
    cases = a.cases or (QUICK_CASES if a.quick else ["example4", "park100", "park1000"])
    if os.geteuid() != 0:
        print("bench/multi_host.py needs root (ip netns)", file=sys.stderr)
        return 2
    duration_s = a.duration or (2.0 if a.quick else 30.0)
    n_steps = round(duration_s / H240)
    started = datetime.datetime.now().astimezone()
    print(f"# multi-host benchmark, {started:%Y-%m-%d %H:%M:%S %Z}; {duration_s:g} s paced runs at h = 1/240 s")
    print(f"# machine: {platform.node()}, nproc {len(os.sched_getaffinity(0))}, {platform.platform()}, Python "
          f"{platform.python_version()}; ROS_DOMAIN_ID {DOMAIN}; load average at start {load_average()}", flush=True)
    rows = []
    with tempfile.TemporaryDirectory(prefix="multi_host_") as work:
        work = pathlib.Path(work)
        scenarios = {"example4": EXAMPLE4, "park100": write_park(100, work / "park100"),
                     "park1000": write_park(1000, work / "park1000")}
        for case in cases:
            for label, where, delay_ms, loss, defaults, kernel_defaults in CONDITIONS:
                if case == "park1000" and label not in ("local", "2 hosts"):
                    continue
                if a.quick and label not in QUICK_CONDITIONS:
                    continue
                print(f"\n## {case}: {label}", flush=True)
                rows.append((case, label, measure(f"{case} {label}", scenarios[case], duration_s, where, delay_ms,
                                                  loss, defaults, kernel_defaults, work, EXTRA.get(case, []))))
    h_ms = H240 * 1e3
    print("\n| case | network | RTF | median ms | p99 ms | max ms | overruns | holds real time | network cost "
          "(median - local) | steps recorded |")
    print("|---|---|---:|---:|---:|---:|---:|---|---:|---|")
    for case in cases:
        local = next(r for c, label, r in rows if c == case and label == "local")
        for c, label, r in rows:
            if c != case:
                continue
            if "rtf" not in r:
                print(f"| {case} | {label} | {short(r['text'], 80)} | | | | | no | | {r['recorded']} |")
                continue
            cost = r["median_ms"] - local.get("median_ms", float("nan"))
            print(f"| {case} | {label} | {r['rtf']:.3f} | {r['median_ms']:.3f} | {r['p99_ms']:.2f} | {r['max_ms']:.1f} "
                  f"| {r['overruns']} ({100 * r['overruns'] / n_steps:.1f} %) | "
                  f"{'yes' if holds(r, H240, n_steps) else 'no'} | {cost:+.3f} ms ({cost / h_ms:+.0%} of h) "
                  f"| {r['recorded']} |")
    print(f"\n# h = {h_ms:.3f} ms; holds real time = RTF >= 0.99, p99 < h, overruns < 1 % of the steps")
    for c, label, r in rows:
        if r["link"]:
            print(f"# {c} {label}: {r['link']}")
        if r.get("text"):
            print(f"# {c} {label}: {short(r['text'], 300)}")
    # the rows without the project's settings show what goes wrong without them: a run that loses its
    # devices there is the expected result, not a failure of the bench
    demonstrations = {label for label, _, _, _, defaults, kernel_defaults in CONDITIONS if defaults or kernel_defaults}
    status = exit_status([row for row in rows if row[1] not in demonstrations])
    print(f"# load average at end {load_average()}; took "
          f"{(datetime.datetime.now().astimezone() - started).total_seconds():.0f} s; "
          f"{'every row ran' if status == 0 else 'FAILED rows: exit status 1'}", flush=True)
    return status


if __name__ == "__main__":
    sys.exit(main())
