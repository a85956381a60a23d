"""One run spread over several hosts (`wind-emulator run --role grid|devices`), tested on hosts
made of network namespaces (scripts/netns_hosts.py): each has its own address and hostname, the
router between them forwards UDP (the runs use `--transport udp`: no shared memory), and discovery
is unicast (`--peers`). Grid and recorder run on host 1, device processes on the others.

1. example 1 and park7 (two device hosts): the bag equals the offline run to 1e-9, every step
   recorded, and the lockstep went over the network (bytes counted on the hosts' interfaces);
2. every process of one device host killed mid-run: its devices are declared lost within the
   device timeout, the run finishes (status 3), and the bag's events and last status say so; a
   device host never started is named by its devices, and the hosts that came end too;
3. Ctrl-C on the grid host ends the device hosts too (status 130, the grid's message);
4. a device host whose grid never comes ends after its bound, saying so; bad options are refused.
Needs root (ip netns); skipped otherwise.
"""
import os
import pathlib
import re
import shutil
import signal
import subprocess
import sys
import time

import pytest

from conftest import assert_no_crash_in_logs, derived_scenario, run_bounded
from test_live import (EXAMPLE1, H, PARK7, RUN_TIMEOUT_S, WIND_EMULATOR, assert_bags_agree, events, live_env,
                       simulate)

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))
import netns_hosts  # noqa: E402

pytestmark = pytest.mark.skipif(os.geteuid() != 0 or shutil.which("ip") is None or shutil.which("unshare") is None,
                                reason="network namespaces need root, iproute2 and unshare")

DOMAIN = 3 + os.getpid() % 90               # each host claims it in a lock directory of its own
DEVICE_TIMEOUT_S = 1.0


class Hosts:
    """A Testbed and the `wind-emulator run` of each host, with the options every host shares."""

    def __init__(self, tmp_path, n_hosts, device_processes):
        self.dir = tmp_path
        self.bed = netns_hosts.Testbed(n_hosts, prefix=f"we{os.getpid() % 10000}").up()
        self.key = tmp_path / "run.key"
        self.common = ["--domain-id", DOMAIN, "--run-key-file", self.key, "--transport", "udp",
                       "--device-processes", device_processes, "--device-timeout", DEVICE_TIMEOUT_S,
                       "--peers", ",".join(netns_hosts.address(i) for i in range(1, n_hosts + 1))]
        self.runs = {}

    def start(self, i, scenario, *options):
        """Host i's run (its output in <tmp>/h<i>.out, its logs in <tmp>/h<i>)."""
        argv = [WIND_EMULATOR, "run", scenario, *options, "--run-dir", self.dir / f"h{i}", *self.common]
        env = {"WIND_EMULATOR_LOCK_DIR": self.dir / f"locks-h{i}"}       # /tmp of a host of its own
        out = open(self.dir / f"h{i}.out", "w")
        self.runs[i] = (subprocess.Popen(self.bed.command(i, argv, env), stdout=out, stderr=subprocess.STDOUT,
                                         env=live_env(), start_new_session=True), out)
        if "grid" in options:                 # it writes the key file the other hosts read (a copy, elsewhere)
            deadline = time.monotonic() + 60
            while not self.key.exists():
                assert time.monotonic() < deadline and self.runs[i][0].poll() is None, self.output(i)
                time.sleep(0.05)
        return self.runs[i][0]

    def output(self, i):
        return (self.dir / f"h{i}.out").read_text()

    def wait(self, i, timeout_s=RUN_TIMEOUT_S):
        return self.runs[i][0].wait(timeout=timeout_s)

    def wait_for_stepping(self, timeout_s=120.0):
        """Until the grid (host 1) logs that it steps."""
        log, grid = self.dir / "h1" / "grid_bus.log", self.runs[1][0]
        deadline = time.monotonic() + timeout_s
        while not (log.exists() and "stepping" in log.read_text(errors="replace")):
            assert time.monotonic() < deadline and grid.poll() is None, self.output(1)
            time.sleep(0.1)

    def received_bytes(self, i):
        text = subprocess.run(["ip", "-n", self.bed.host(i), "-s", "link", "show", "eth0"], capture_output=True,
                              text=True, check=True).stdout.splitlines()
        return int(text[text.index(next(ln for ln in text if ln.strip().startswith("RX:"))) + 1].split()[0])

    def kill_host(self, i):
        """SIGKILL every process of host i (all processes in its namespace)."""
        pids = subprocess.run(["ip", "netns", "pids", self.bed.host(i)], capture_output=True, text=True).stdout.split()
        for pid in pids:
            try:
                os.kill(int(pid), signal.SIGKILL)
            except ProcessLookupError:
                pass
        return len(pids)

    def close(self):
        for proc, out in self.runs.values():
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
            out.close()
        for i in range(1, self.bed.n + 1):
            self.kill_host(i)
        self.bed.down()
        for i in range(1, self.bed.n + 1):
            assert_no_crash_in_logs(self.dir / f"h{i}")


@pytest.fixture
def hosts(request, tmp_path):
    made = []

    def make(n_hosts, device_processes):
        made.append(Hosts(tmp_path, n_hosts, device_processes))
        return made[-1]
    yield make
    for h in made:
        h.close()


@pytest.mark.parametrize("case, duration_s, parts", [("example1", 5.0, 1), ("park7", 5.0, 2)])
def test_spread_run_equals_offline(hosts, tmp_path, case, duration_s, parts):
    base = EXAMPLE1 if case == "example1" else PARK7
    scenario = derived_scenario(base, tmp_path / base.name, duration_s=duration_s)
    net = hosts(1 + parts, parts)
    net.start(1, scenario, "--role", "grid", "--record", tmp_path / "bag")
    for p in range(1, parts + 1):
        net.start(1 + p, scenario, "--role", "devices", "--parts", p)
    codes = [net.wait(i) for i in range(1, parts + 2)]
    outputs = "\n".join(net.output(i) for i in range(1, parts + 2))
    n_steps = round(duration_s / H)
    assert codes == [0] * (parts + 1), outputs
    assert f"finished {n_steps} steps" in net.output(1) and "transport udp" in net.output(1), outputs
    assert f"recorded: {n_steps + 1} of {n_steps + 1} steps" in net.output(1), outputs
    for p in range(1, parts + 1):
        assert f"the grid ended the run (finished): finished {n_steps} steps" in net.output(1 + p), outputs
        # the lockstep went over the network: every step command reached the device host (one
        # exchange a step without events, each /grid/_step 8 float64 arrays over all the run's
        # devices); over shared memory the interface would carry only discovery
        n_dev = 1 if case == "example1" else 7
        received = net.received_bytes(1 + p)
        print(f"host {1 + p} received {received} bytes")
        assert received > n_steps * 8 * 8 * n_dev, received
    assert_bags_agree(tmp_path / "bag", simulate(scenario, tmp_path / "offline"))


def test_killed_device_host_is_declared_lost_and_the_run_finishes(hosts, tmp_path):
    from wind_emulator.bag.reader import BagReader
    duration_s = 6.0
    scenario = derived_scenario(PARK7, tmp_path / "park7.yaml", duration_s=duration_s, events=[])
    net = hosts(3, 2)
    net.start(1, scenario, "--role", "grid", "--record", tmp_path / "bag")
    net.start(2, scenario, "--role", "devices", "--parts", "1")
    net.start(3, scenario, "--role", "devices", "--parts", "2")
    net.wait_for_stepping()
    time.sleep(2.0)                                          # mid-run
    t_kill = time.time()
    assert net.kill_host(3) >= 2                             # its `run` and its park process
    code = net.wait(1)
    out, log = net.output(1), (tmp_path / "h1" / "grid_bus.log").read_text()
    n_steps = round(duration_s / H)
    assert code == 3, out + log                              # finished, devices lost (run --help)
    assert f"finished {n_steps} steps" in out, out
    # another host: the grid cannot look at the process, so it waits out the device timeout
    assert re.search(r"devices lost at t = [\d.]+ s: wt05, wt06, wt07 \(no reply within 1 s: its node /park_2 ", out), out
    warn = re.search(r"\[WARN\] \[(\d+\.\d+)\] \[grid_bus\]: device wt05 did not answer step (\d+)", log)
    assert warn, log
    # declared after the 1 s timeout of listening, plus at most 1 s the grid itself was paused
    assert DEVICE_TIMEOUT_S <= float(warn.group(1)) - t_kill <= DEVICE_TIMEOUT_S + 1.0, float(warn.group(1)) - t_kill
    k_lost = int(warn.group(2))
    assert {(e[1], e[2]) for e in events(tmp_path / "bag") if e[1] == "device_lost"} == \
        {("device_lost", d) for d in ("wt05", "wt06", "wt07")}
    assert all(e[0] == k_lost for e in events(tmp_path / "bag") if e[1] == "device_lost")
    last = [m.message for m in BagReader(tmp_path / "bag").messages(["/grid/status"])][-1]
    assert last.state == "finished" and sorted(last.devices_lost) == ["wt05", "wt06", "wt07"]
    assert net.wait(2) == 3 and "the grid ended the run (finished)" in net.output(2), net.output(2)


def test_over_a_lossy_link_every_host_ends_on_the_grids_final_status(hosts, tmp_path):
    """10 % of the packets between the hosts dropped (both ways): the lockstep recovers its samples
    by re-sending (0.1 s), and the device host still ends on the grid's final status, which the
    grid sends again until it is acknowledged, instead of running out its grid timeout (twice the
    start-up bound) when that one sample was lost."""
    scenario = derived_scenario(EXAMPLE1, tmp_path / "example1.yaml", duration_s=1.0)
    net = hosts(2, 1)
    net.bed.impair(0.0, 0.10, log=open(tmp_path / "link.log", "w"))
    net.start(1, scenario, "--role", "grid")
    net.start(2, scenario, "--role", "devices")
    assert net.wait(1) == 0, net.output(1)
    t_grid_end = time.monotonic()
    assert net.wait(2, 60) == 0, net.output(2)
    assert time.monotonic() - t_grid_end < 10.0
    assert "the grid ended the run (finished): finished 240 steps" in net.output(2), net.output(2)
    net.bed.unimpair()
    assert "dropped" in (tmp_path / "link.log").read_text()


def test_a_device_host_never_started_is_named_and_every_host_ends(hosts, tmp_path):
    scenario = derived_scenario(PARK7, tmp_path / "park7.yaml", duration_s=2.0, events=[])
    net = hosts(3, 2)
    net.start(1, scenario, "--role", "grid", "--startup-timeout", "5")
    net.start(2, scenario, "--role", "devices", "--parts", "1")          # part 2 (wt05-wt07) never comes
    assert net.wait(1, 60) == 1, net.output(1)
    assert "timed out after 5 s waiting for a device host (on /device_hosts) for device(s) wt05, wt06, wt07" in \
        net.output(1), net.output(1)
    assert net.wait(2, 30) == 1 and "the grid ended the run (failed): failed: timed out" in net.output(2), net.output(2)


def test_ctrl_c_on_the_grid_host_ends_the_device_hosts(hosts, tmp_path):
    scenario = derived_scenario(EXAMPLE1, tmp_path / "example1.yaml", duration_s=120.0, events=[])
    net = hosts(2, 1)
    grid = net.start(1, scenario, "--role", "grid")
    devices = net.start(2, scenario, "--role", "devices")
    net.wait_for_stepping()
    time.sleep(1.0)
    os.kill(grid.pid, signal.SIGINT)
    t_stop = time.monotonic()
    assert net.wait(1, 30) == 130, net.output(1)
    assert net.wait(2, 30) == 130, net.output(2)
    assert time.monotonic() - t_stop < 15
    assert re.search(r"the grid ended the run \(stopped\): stopped by Ctrl-C \(SIGINT\) at t = [\d.]+ s",
                     net.output(2)), net.output(2)
    assert devices.returncode == 130


def test_device_host_without_a_grid_ends_after_its_bound(tmp_path):
    key = tmp_path / "key"
    key.write_text("ab" * 32 + "\n")
    t0 = time.monotonic()
    res = run_bounded([str(WIND_EMULATOR), "run", str(EXAMPLE1), "--role", "devices", "--domain-id", str(DOMAIN),
                       "--run-key-file", str(key), "--startup-timeout", "2", "--run-dir", str(tmp_path / "run")],
                      timeout_s=60, env=live_env(WIND_EMULATOR_LOCK_DIR=str(tmp_path / "locks")))
    assert res.returncode == 1, res.stdout + res.stderr
    assert "park: nothing from the run's grid for 4 s since this process started (grid_timeout_s)" in res.stdout, \
        res.stdout
    assert 4.0 <= time.monotonic() - t0 < 30


@pytest.mark.parametrize("options, message", [
    (["--role", "devices"], "--role devices needs --domain-id N (or ROS_DOMAIN_ID)"),
    (["--role", "devices", "--domain-id", "7"], "--role devices needs --run-key-file FILE"),
    (["--role", "devices", "--domain-id", "7", "--run-key-file", "KEY", "--record", "BAG"],
     "--record goes with --role grid"),
    (["--role", "devices", "--domain-id", "7", "--run-key-file", "KEY", "--device-processes", "1", "--parts", "2"],
     "--parts 2 is outside [1, 1]"),
    (["--role", "grid", "--domain-id", "7", "--run-key-file", "KEY", "--parts", "1"], "--parts goes with --role devices"),
    (["--parts", "1"], "--parts needs --role grid or --role devices"),
    (["--role", "devices", "--domain-id", "7", "--run-key-file", "MISSING"], "run key file"),
    (["--role", "devices", "--domain-id", "7", "--run-key-file", "BADKEY"], "must be hexadecimal"),
])
def test_bad_placement_options_are_refused(tmp_path, options, message):
    (tmp_path / "KEY").write_text("cd" * 32)
    (tmp_path / "BADKEY").write_text("not a key")
    argv = [str(tmp_path / o) if o in ("KEY", "MISSING", "BADKEY", "BAG") else str(o) for o in options]
    env = {k: v for k, v in live_env().items() if k != "ROS_DOMAIN_ID"}
    res = run_bounded([str(WIND_EMULATOR), "run", str(EXAMPLE1), *argv], timeout_s=60, env=env)
    assert res.returncode == 2 and message in res.stderr, res.stdout + res.stderr


def test_a_spread_run_warns_of_ip_reassembly_settings_that_drop_large_samples(tmp_path):
    from wind_emulator.live import fragment_warning
    ipv4 = tmp_path / "net" / "ipv4"
    ipv4.mkdir(parents=True)
    (ipv4 / "ipfrag_time").write_text("30\n")                       # Linux's defaults
    (ipv4 / "ipfrag_high_thresh").write_text("4194304\n")
    text = fragment_warning(tmp_path)
    assert "net.ipv4.ipfrag_time = 30" in text and "net.ipv4.ipfrag_high_thresh = 4194304" in text, text
    assert "sysctl -w net.ipv4.ipfrag_time=3 net.ipv4.ipfrag_high_thresh=134217728" in text
    (ipv4 / "ipfrag_time").write_text("3\n")
    (ipv4 / "ipfrag_high_thresh").write_text("268435456\n")         # more than asked for is fine
    assert fragment_warning(tmp_path) == ""


def test_a_device_host_with_another_run_key_is_named_as_such(hosts, tmp_path):
    """The devices host started with a valid key that is not the grid's: the grid ignores its
    announcement (not tagged with the run's key) and its start-up ends naming that host and why
    (the host used to be declared lost with a misleading cause, while only its own log named the
    key)."""
    scenario = derived_scenario(EXAMPLE1, tmp_path / "example1.yaml", duration_s=2.0)
    net = hosts(2, 1)
    net.start(1, scenario, "--role", "grid", "--startup-timeout", "5")
    other = tmp_path / "other.key"
    other.write_text("cd" * 32 + "\n")
    common = [other if c == net.key else c for c in net.common]
    argv = [WIND_EMULATOR, "run", scenario, "--role", "devices", "--parts", "1", "--startup-timeout", "5",
            "--run-dir", tmp_path / "h2", *common]
    with open(tmp_path / "h2.out", "w") as out:
        devices = subprocess.Popen(net.bed.command(2, argv, {"WIND_EMULATOR_LOCK_DIR": tmp_path / "locks-h2"}),
                                   stdout=out, stderr=subprocess.STDOUT, env=live_env(), start_new_session=True)
        try:
            code = net.wait(1, 120)
        finally:
            os.killpg(devices.pid, signal.SIGKILL)
            devices.wait()
    assert code != 0, net.output(1)
    assert re.search(r"a device host \(on /device_hosts\) for device\(s\) wt01 \(ignored the announcements of park: not "
                     r"tagged with this run's key; a process started with another run key, or without one\)",
                     net.output(1)), net.output(1)
