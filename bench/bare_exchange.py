"""The bare lockstep exchange of the live emulator, with no physics: the baseline of
bench/live_lockstep.py, on the emulator's protocol (one StepCommand out, one DeviceSources
reply per device process back; docs/live.md).

Two modes, run as separate OS processes on one ROS domain, and a form that runs both:

    bare_exchange.py park --n N [--hosts K] [--host I]
        device host I of K (1-based; default 1 of 1): the host node `park` (K = 1) or `park_I`,
        stepping block I of the N devices as `wind-emulator run --device-processes K` splits
        them (wind_emulator.live.device_hosts). It answers every /grid/_step with ONE
        DeviceSources on /<host>/_sources (grid_bus.lockstep.SOURCES_TOPIC), published as CDR
        bytes filled with numpy (wind_emulator.messages.Preserialized, as nodes/device_host.py),
        its i_re/i_im arrays a copy of its slice of the step's v_re/v_im, its slip and
        driving_torque_pu arrays zeros; a re-sent step is answered again.
        Start K of these (I = 1 .. K), one per process: `run` starts one OS process per host,
        each with its own interpreter lock and executor, so K hosts in one process would
        measure a different thing (their callbacks serialised on one thread).
    bare_exchange.py grid --n N [--hosts K] --steps S [--real-time-factor X] [--step-s H]
        publishes S + 1 StepCommands on /grid/_step (grid_bus.lockstep.STEP_TOPIC) with N-long
        float64 arrays (array('d') via grid_bus.messages.f64, no names, as grid_bus/exchange.py's
        DdsHosts) and waits for the K hosts' replies on /<host>/_sources (typed subscriptions,
        the currents, slips and driving torques taken with np.frombuffer, as DdsHosts); paced
        like the grid node (X = 0: as fast as possible).
    bare_exchange.py [--quick]
        (no mode) both modes as bench/live_lockstep.py table A starts them (one park process, one
        grid) and its table (live_lockstep.table_a): N = 1, 21, 100, 1000 devices, 2400 steps
        each; --quick: N = 1 and 100, 1200 steps each (seconds in all). Exit status 1 when a run
        failed (a process that failed or exited non-zero, a summary line that could not be
        parsed), else 0.

Discovery: the grid waits (bounded by --startup-s) until /grid/_step has K subscribers and every
/<host>/_sources a publisher, then re-sends step 0 every 0.5 s until all K hosts answer it. Same
QoS as the emulator (grid_bus.qos.LOCKSTEP). No device nodes, state, bus-voltage or clock
topics. The grid prints one line in the grid node's summary format:

    bare: finished S steps; real-time factor X, overruns O, step latency median A ms, p99 B ms, max C ms

Step latency is the wall time from publishing a step to its last reply (docs/architecture.md section 3); a step
overruns when its latency exceeds h / X.
"""
import argparse
import math
import pathlib
import sys
import time

import numpy as np
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.node import Node

from grid_bus import qos
from grid_bus.lockstep import SOURCES_TOPIC, STEP_TOPIC
from grid_bus.messages import f64, stamp
from wind_emulator.live import device_hosts
from wind_emulator.messages import Preserialized, device_sources
from wind_emulator_interfaces.msg import DeviceSources, StepCommand

RESEND_S = 0.5


def device_names(n):
    return [f"wt{j + 1:04d}" for j in range(n)]


def host_blocks(n, k):
    """host name -> (offset, count) in /grid/_step's arrays, as `run --device-processes k` lays them out."""
    out, offset = {}, 0
    for host, members in device_hosts(device_names(n), k).items():
        out[host] = (offset, len(members))
        offset += len(members)
    return out


def run_park(n, k, index):
    blocks = host_blocks(n, k)
    if not 1 <= index <= len(blocks):
        print(f"bare park: --host {index} is outside [1, {len(blocks)}]", file=sys.stderr)
        return 2
    name = list(blocks)[index - 1]
    a, m = blocks[name]
    b = a + m
    rclpy.init()
    node = Node(name)
    pub = node.create_publisher(DeviceSources, f"/{name}/{SOURCES_TOPIC}", qos.LOCKSTEP)
    reply = Preserialized(device_sources(m, tagged=False))     # no run key: a bench of the transport alone
    i_re, i_im = reply.field("i_re_pu"), reply.field("i_im_pu")
    f_step, f_stage = reply.field("step"), reply.field("stage")
    last = [None]

    def on_step(msg):
        if last[0] is not None and last[0][:2] == (msg.step, msg.stage):
            pub.publish(last[0][2])                      # a re-sent exchange: answer it again
            return
        reply.set_stamp(int(round(msg.step * msg.step_s * 1e9)))
        f_step[0], f_stage[0] = msg.step, msg.stage
        i_re[:] = np.frombuffer(msg.v_re_pu, dtype=np.float64)[a:b]
        i_im[:] = np.frombuffer(msg.v_im_pu, dtype=np.float64)[a:b]
        data = reply.bytes()
        pub.publish(data)
        last[0] = (msg.step, msg.stage, data)

    node.create_subscription(StepCommand, "/" + STEP_TOPIC, on_step, qos.LOCKSTEP)
    executor = EventsExecutor()
    executor.add_node(node)
    print(f"bare host {name}: {m} of {n} devices ready", flush=True)
    try:
        while rclpy.ok():
            executor.spin_once(timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        rclpy.try_shutdown()
    return 0


def run_grid(n, k_hosts, steps, rtf, h, startup_s, timeout_s):
    blocks = host_blocks(n, k_hosts)
    hosts = list(blocks)
    rclpy.init()
    node = Node("bare_grid")
    pub = node.create_publisher(StepCommand, "/" + STEP_TOPIC, qos.LOCKSTEP)
    source_i, slip, torque = np.zeros(n, dtype=complex), np.zeros(n), np.zeros(n)
    awaiting, waiting = [None], set()

    def on_sources(host, msg):
        if (msg.step, msg.stage) == awaiting[0] and host in waiting:
            a, m = blocks[host]
            f = lambda raw: np.frombuffer(raw, dtype=np.float64)
            source_i[a:a + m] = f(msg.i_re_pu) + 1j * f(msg.i_im_pu)
            slip[a:a + m], torque[a:a + m] = f(msg.slip), f(msg.driving_torque_pu)
            waiting.discard(host)

    for host in hosts:
        node.create_subscription(DeviceSources, f"/{host}/{SOURCES_TOPIC}",
                                 lambda m, host=host: on_sources(host, m), qos.LOCKSTEP)
    executor = EventsExecutor()
    executor.add_node(node)
    deadline = time.monotonic() + startup_s
    while pub.get_subscription_count() < len(hosts) or any(node.count_publishers(f"/{x}/{SOURCES_TOPIC}") < 1 for x in hosts):
        if time.monotonic() > deadline:
            print(f"bare: failed: {pub.get_subscription_count()} of {len(hosts)} hosts matched /grid/_step within "
                  f"{startup_s:g} s", flush=True)
            return 1
        executor.spin_once(timeout_sec=0.05)
    v = np.ones(n, dtype=complex) * np.exp(0.1j)
    zeros = np.zeros(n)
    latencies, overruns = [], 0
    budget = h / rtf if rtf > 0 else math.inf
    t_start = time.monotonic()
    for k in range(steps + 1):
        msg = StepCommand(stamp=stamp(k * h), step=k, stage=0, integrate=k < steps, step_s=h,
                          v_re_pu=f64(v.real), v_im_pu=f64(v.imag), vth_re_pu=f64(v.real), vth_im_pu=f64(v.imag),
                          zth_re_pu=f64(zeros), zth_im_pu=f64(zeros), dvth_re_pu_per_s=f64(zeros),
                          dvth_im_pu_per_s=f64(zeros))
        awaiting[0] = (k, 0)
        waiting.update(hosts)
        t0 = last = time.monotonic()
        pub.publish(msg)
        while waiting:
            now = time.monotonic()
            if now - t0 > timeout_s + (startup_s if k == 0 else 0.0):
                print(f"bare: failed: step {k} not answered by {', '.join(sorted(waiting))}", flush=True)
                return 1
            if k == 0 and now - last > RESEND_S:
                pub.publish(msg)                       # discovery can be slow: re-send the first step
                last = now
            executor.spin_once(timeout_sec=0.02)
        lat = time.monotonic() - t0
        latencies.append(lat)
        if lat > budget:
            overruns += 1
        if rtf > 0:
            step_deadline = t_start + (k + 1) * budget
            while (left := step_deadline - time.monotonic()) > 0:
                executor.spin_once(timeout_sec=left)
        else:
            executor.spin_once(timeout_sec=0.0)
    wall = time.monotonic() - t_start
    lat = np.array(latencies) * 1e3
    print(f"bare: finished {steps} steps; real-time factor {steps * h / wall:.4g}, overruns {overruns}, "
          f"step latency median {np.median(lat):.3f} ms, p99 {np.percentile(lat, 99):.3f} ms, "
          f"max {lat.max():.3f} ms", flush=True)
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


def table(quick):
    """Both modes as live_lockstep.py table A runs them (quick: at its quick sizes); the exit status."""
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
    import live_lockstep as ll
    print(f"# bare exchange{' --quick' if quick else ''}, {time.strftime('%Y-%m-%d %H:%M:%S %Z')}; ROS_DOMAIN_ID "
          f"{ll.DOMAIN}; load average {ll.load_average()}", flush=True)
    rows = ll.table_a(ll.QUICK_BARE_N, ll.QUICK_BARE_STEPS) if quick else ll.table_a(ll.BARE_N, ll.BARE_STEPS)
    return ll.exit_status(rows)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("mode", choices=("grid", "park"), nargs="?",
                   help="one side of the exchange (none: both, and the table)")
    p.add_argument("--quick", action="store_true", help="with no mode: N = 1 and 100, 1200 steps (see above)")
    p.add_argument("--n", type=int, help="number of devices (all hosts together; grid and park modes)")
    p.add_argument("--hosts", type=int, default=1, help="K device hosts (processes), default 1")
    p.add_argument("--host", type=int, default=1, help="which host this park process is, 1 .. K (park mode)")
    p.add_argument("--steps", type=int, default=2400, help="steps (grid mode)")
    p.add_argument("--real-time-factor", type=float, default=0.0, help="0 = as fast as possible (grid mode)")
    p.add_argument("--step-s", type=float, default=1.0 / 240.0, help="step h [s]")
    p.add_argument("--startup-s", type=float, default=30.0, help="bound of the discovery wait [s]")
    p.add_argument("--timeout-s", type=float, default=5.0, help="bound of a step's wait for its replies [s]")
    a = p.parse_args(argv)
    if a.mode is None:
        return table(a.quick)
    if a.quick:
        p.error("--quick goes without a mode (both modes, and the table)")
    if a.n is None:
        p.error(f"{a.mode} needs --n N")
    if not 1 <= a.hosts <= a.n:
        p.error(f"--hosts {a.hosts} is outside [1, --n {a.n}]")
    if a.mode == "park":
        return run_park(a.n, a.hosts, a.host)
    return run_grid(a.n, a.hosts, a.steps, a.real_time_factor, a.step_s, a.startup_s, a.timeout_s)


if __name__ == "__main__":
    sys.exit(main())
