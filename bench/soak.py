"""Soak: a long live park run at real time, recorded, with a fault from a ROS 2 client every 30 s.

Runs `wind-emulator run SCENARIO --real-time-factor 1 --duration S --record BAG` (in `run`'s
default placement: the grid and the park in one process, and the recorder) and, in this
process, an rclpy client on the run's domain that calls /grid/apply_fault (bolted, 5 cycles) at
bus 17, the park's bus, at the next step boundary every --interval seconds of sim time.

SCENARIO is config/scenarios/park7_fig7.yaml without its own events, on a copy of its network
whose four machines have the damping torque coefficient D = --machine-damping (default 5 pu;
the data files have D = 0). The Fig. 7 system is the two-area system without PSS, whose
inter-area mode is unstable at the park7 operating point (`wind-emulator eig`: 0.641 Hz,
zeta = -0.010, growing as e^(0.040 t)): with D = 0 every fault's swing grows until G4 leaves
synchronism (measured: 135 s into a run with faults every 30 s, live and offline alike, 134.98
and 134.93 s), so no 10-minute run of it can stay in step. D = 3 gives zeta = +0.019, D = 5
+0.039. The soak tests the emulator (loss, memory), not that network. Every --sample seconds it reads the
resident set size (VmRSS, /proc) of each process of the run, named by its executable (emulator:
the grid and the park; grid_bus and park when apart; recorder). At the end it prints:
- the grid's summary line (real-time factor, overruns, step time) and `run`'s exit status;
- faults asked / answered with success / found on /grid/events in the bag;
- the steps each output topic of the bag holds of the run's (bag/coverage.py): "no loss" means
  every step 0 ... N on every topic;
- RSS of each process at the first sample after stepping started and at the last one, and the
  growth [MiB] (a leak shows as growth that keeps climbing; the table lists every sample).
Not part of CI (10 minutes by default). --quick (seconds): a 6 s run, a fault every 2 s, an RSS
sample every 2 s. Exit status 1 when the run exited non-zero, its summary could not be parsed
(bench/live_lockstep.py parse), a fault asked was not answered with success or is not in the bag,
or the bag lacks a step; else 0. The command is printed before it runs; the run's children are
killed by its params file (wind_emulator.live.kill_by_argument) when it ends.

    .venv/bin/python bench/soak.py [--quick] [--minutes 10] [--interval 30] [--sample 30] [--machine-damping 5]
                                   [--keep DIR]
"""
import argparse
import os
import pathlib
import re
import shutil
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from large_park import scenario_copy  # noqa: E402
from live_lockstep import WIND_EMULATOR, parse  # noqa: E402
from wind_emulator.live import kill_by_argument, processes_with_argument  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
PARK7 = ROOT / "config" / "scenarios" / "park7_fig7.yaml"
H = 1.0 / 240.0
DOMAIN = 140 + os.getpid() % 60       # away from the test sessions' 1-100 and the free domains run picks
FAULT_BUS = "17"
#: the executables of a run's processes, each the name of its RSS column
ROLES = ("emulator", "grid_bus", "park", "recorder")


def damped_network(work: pathlib.Path, damping: float) -> pathlib.Path:
    """Copies of fig7_park7.yaml and the two files it builds on, the machines' d_pu set to damping."""
    nets = ROOT / "config" / "networks"
    out = work / "networks"
    out.mkdir()
    for name in ("fig7_park7.yaml", "fig7.yaml"):
        (out / name).write_text((nets / name).read_text())
    book = (nets / "two_area_book.yaml").read_text()
    book, n = re.subn(r"(?m)^  d_pu: 0\.0$", f"  d_pu: {damping!r}", book)
    assert n == 1, "two_area_book.yaml: expected one 'd_pu: 0.0' in its machine definition"
    (out / "two_area_book.yaml").write_text(book)
    return out / "fig7_park7.yaml"


def rss_mib(pid: int) -> float:
    try:
        for line in pathlib.Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return float("nan")


def run_processes(params_file: str) -> dict:
    """role (ROLES) -> pid of each process of the run."""
    roles = {}
    for pid, argv in processes_with_argument(params_file):
        for role in ROLES:
            if any(a.endswith(f"/{role}") for a in argv[:2]):
                roles[role] = pid
    return roles


class FaultClient:
    def __init__(self):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from grid_bus import qos
        from wind_emulator_interfaces.msg import BusVoltages
        from wind_emulator_interfaces.srv import ApplyFault
        self.rclpy, self.ApplyFault = rclpy, ApplyFault
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=DOMAIN)
        self.node = rclpy.create_node("soak_client", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.t_sim = None
        self.node.create_subscription(BusVoltages, "/grid/bus_voltages", self._on_bus, qos.OUTPUT)
        self.client = self.node.create_client(ApplyFault, "/grid/apply_fault", qos_profile=qos.SERVICES)
        self.pending, self.answers = [], []

    def _on_bus(self, m):
        self.t_sim = m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec

    def spin(self, timeout_s):
        self.executor.spin_once(timeout_sec=timeout_s)
        for f in [f for f in self.pending if f.done()]:
            self.answers.append(f.result())
            self.pending.remove(f)

    def fault(self, bus):
        req = self.ApplyFault.Request(bus=bus, r_pu=0.0, x_pu=0.0, duration_s=5.0 / 60.0, at_time_s=-1.0,
                                      requester="soak")
        self.pending.append(self.client.call_async(req))

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()
        self.rclpy.try_shutdown(context=self.context)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="6 s, a fault and a sample every 2 s (seconds)")
    ap.add_argument("--minutes", type=float, default=None, help="length of the run (default 10)")
    ap.add_argument("--interval", type=float, default=None, help="sim seconds between faults (default 30; --quick 2)")
    ap.add_argument("--sample", type=float, default=None,
                    help="wall seconds between RSS samples (default 30; --quick 2)")
    ap.add_argument("--machine-damping", type=float, default=5.0, help="machines' D [pu] (see above)")
    ap.add_argument("--keep", type=pathlib.Path, default=None, help="keep the bag and logs here")
    args = ap.parse_args(argv)
    duration = 60.0 * args.minutes if args.minutes else (6.0 if args.quick else 600.0)
    interval = args.interval or (2.0 if args.quick else 30.0)
    sample_s = args.sample or (2.0 if args.quick else 30.0)
    from wind_emulator.bag.coverage import step_coverage
    from wind_emulator.bag.reader import BagReader
    work = pathlib.Path(tempfile.mkdtemp(prefix="soak-"))
    bag, run_dir = work / "bag", work / "run"
    scenario = scenario_copy(PARK7, work / "park7_soak.yaml", network=str(damped_network(work, args.machine_damping)),
                             events=[], name="park7_soak")
    cmd = [str(WIND_EMULATOR), "run", str(scenario), "--real-time-factor", "1", "--duration", f"{duration:g}",
           "--record", str(bag), "--run-dir", str(run_dir), "--domain-id", str(DOMAIN)]
    print("$ " + " ".join(cmd) + " &", flush=True)
    env = dict(os.environ)
    env.pop("_ROS_WHEELS_BOOTSTRAP_COMPLETE", None)
    out = open(work / "run.out", "w")
    proc = subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT, env=env, start_new_session=True)
    client = FaultClient()
    samples = []                     # (wall s since start, sim s, {role: RSS MiB})
    asked = 0
    try:
        t0 = time.monotonic()
        next_sample = 0.0
        while proc.poll() is None:
            client.spin(0.05)
            if client.t_sim is None or not client.client.service_is_ready():
                continue
            if client.t_sim >= (asked + 1) * interval and client.t_sim < duration - 1.0:
                client.fault(FAULT_BUS)
                asked += 1
            now = time.monotonic() - t0
            if now >= next_sample:
                samples.append((now, client.t_sim, {r: rss_mib(p) for r, p in run_processes(str(run_dir / "params.yaml")).items()}))
                print(f"  wall {now:6.0f} s  sim {client.t_sim:6.1f} s  RSS [MiB] " +
                      "  ".join(f"{r} {v:.1f}" for r, v in sorted(samples[-1][2].items())), flush=True)
                next_sample = now + sample_s
        end = time.monotonic() + 5.0
        while client.pending and time.monotonic() < end:
            client.spin(0.05)
    finally:
        client.close()
        if proc.poll() is None:
            proc.kill()
        proc.wait()
        kill_by_argument(str(run_dir / "params.yaml"))
        out.close()
    text = (work / "run.out").read_text()
    print(text.strip())
    print(f"run exit status {proc.returncode}")
    applied = [m for m in BagReader(bag).messages(["/grid/events"]) if m.message.requester == "soak"]
    faults_in_bag = sum(m.message.kind == "apply_fault" for m in applied)
    succeeded = sum(a.success for a in client.answers)
    print(f"faults asked {asked}, answered {len(client.answers)} (success {succeeded}), "
          f"apply_fault events from the client in the bag {faults_in_bag}")
    coverage = step_coverage(bag)
    lossy = {t: c.describe() for t, c in coverage.items() if c.missing.size}
    n = round(duration / H) + 1
    last_step = max((c.last_step for c in coverage.values()), default=-1)
    if lossy:
        print(f"steps: LOSS: {lossy}")
    else:
        print(f"steps: no loss: every step 0 ... {last_step} on each of {len(coverage)} topics"
              + ("" if last_step == n - 1 else f" (the run ended at step {last_step} of {n - 1})"))
    first = next((s for s in samples if s[1] and s[1] > 1.0), samples[0] if samples else None)
    if first and samples:
        last = samples[-1]
        for role in sorted(first[2]):
            a, b = first[2][role], last[2].get(role, float("nan"))
            print(f"RSS {role}: {a:.1f} MiB at sim {first[1]:.0f} s -> {b:.1f} MiB at sim {last[1]:.0f} s "
                  f"(growth {b - a:+.1f} MiB)")
    r = parse(proc.returncode, text)
    if "rtf" in r:
        print(f"real-time factor {r['rtf']:g}, overruns {r['overruns']} of {n} steps "
              f"({100 * r['overruns'] / n:.2f} %), step time median {r['median_ms']:.3f} ms, p99 {r['p99_ms']:.3f} ms, max {r['max_ms']:.3f} ms")
    if args.keep:
        shutil.copytree(work, args.keep, dirs_exist_ok=True)
    shutil.rmtree(work, ignore_errors=True)
    failed = []
    if not r["ok"]:
        failed.append(f"the run: {r['text']}")
    if lossy or last_step != n - 1:
        failed.append("steps missing in the bag")
    if succeeded != asked:
        failed.append(f"{asked - succeeded} of {asked} faults not answered with success")
    if faults_in_bag != asked:
        failed.append(f"{asked - faults_in_bag} of {asked} faults not in the bag")
    for why in failed:
        print(f"FAILED: {why}")
    return int(bool(failed))


if __name__ == "__main__":
    sys.exit(main())
