"""Per-message cost of rclpy publishing and taking the lockstep messages, typed or as raw CDR bytes.

rclpy (Fast DDS, `rclpy.experimental.EventsExecutor`), on one machine; each figure is the median
over several repetitions (after a warm-up) of the wall time per message, in microseconds.

1. Publish: a loop that fills one message and publishes it, with no subscriber, and again with
   a raw subscriber in a peer process (this script in `--peer` mode, on the same ROS domain):
   * DeviceState: ~15 float64 fields set on one reused message, `publish(msg)`; or the bytes of
     the same message, serialized once, `publish(bytes)` (rclpy publishes bytes raw);
   * DeviceStates for N devices (15 float64[] fields): each array given as array('d')
     (`grid_bus.messages.f64`) or as a list, `publish(msg)`; or a numpy copy of the message's CDR
     prototype filled at the `wind_emulator.bag.cdr.RowEncoder` offsets, `publish(buf.tobytes())`.
     Every variant starts from numpy arrays, so the conversion is part of its cost;
   * StepCommand with N-long arrays (8 float64[] fields), typed with array('d').
2. Take: the peer publishes a burst of M messages (reliable, KEEP_LAST depth 1000, so none is
   dropped) and waits until all are acknowledged, while this process does not spin; then this
   process spins `spin_once` until its callback has counted all M. The drain time per message is
   what the executor thread pays to take one message and run its callback (the copy of the data
   into the reader's history by Fast DDS's own threads, the same for typed and raw, is not in
   it): DeviceStates typed, DeviceStates raw (`raw=True`, the callback gets bytes) plus
   `np.frombuffer` of two arrays at the RowEncoder offsets, StepCommand typed.

Prints a header, a markdown table (ratio = typed / raw: above 1 the raw bytes are cheaper) and a
one-sentence conclusion for N = 1000. The ROS domain is 200 + PID % 30 (away from the tests).
The peer is stopped (SIGINT, then SIGKILL) whatever happens.

--quick (seconds): N = 1 and 1000 only, take bursts of 100 messages of N = 1000, and fewer,
shorter repetitions (3 of 0.05 s, 2 bursts). Exit status 1 when a measurement failed (the peer
did not start, match or answer, a message did not arrive or decoded wrong, the peer exited
non-zero), else 0.

    .venv/bin/python bench/message_cost.py [--quick]
"""
import argparse
import datetime
import os
import platform
import select
import signal
import statistics
import subprocess
import sys
import time

import numpy as np
import rclpy
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.serialization import serialize_message
from rclpy.utilities import get_rmw_implementation_identifier

from grid_bus import qos
from grid_bus.messages import f64
from wind_emulator.bag.cdr import RowEncoder, length_function
from wind_emulator_interfaces.msg import DeviceState, DeviceStates, StepCommand

PUBLISH_SIZES, QUICK_PUBLISH_SIZES = (1, 21, 100, 1000), (1, 1000)
TAKE_BURSTS, QUICK_TAKE_BURSTS = {21: 1000, 1000: 200}, {1000: 100}     # N: messages per burst (M)
TAKE_QOS = QoSProfile(history=qos.LOCKSTEP.history, depth=1000, reliability=qos.LOCKSTEP.reliability,
                      durability=qos.LOCKSTEP.durability)
MATCH_TIMEOUT_S = 10.0
TYPES = {"state": DeviceState, "states": DeviceStates, "step": StepCommand}
TOPICS = {"state": ("/bench/state", qos.OUTPUT), "states": ("/bench/states", qos.OUTPUT),
          "step": ("/bench/step", qos.LOCKSTEP)}
STATE_FLOATS = [f for f, t in DeviceState.get_fields_and_field_types().items() if t == "double"]
STATES_ARRAYS = [f for f, t in DeviceStates.get_fields_and_field_types().items() if t == "sequence<double>"]
STEP_ARRAYS = [f for f, t in StepCommand.get_fields_and_field_types().items() if t == "sequence<double>"]


def type_name(cls):
    return f"wind_emulator_interfaces/msg/{cls.__name__}"


def columns(fields, n):
    """One numpy array per field, as a device host holds its outputs (the same in both processes)."""
    return {f: np.linspace(0.0, 1.0, n) + i for i, f in enumerate(fields)}


def device_state():
    return DeviceState(device="wt001", bus="1", n_turbines=1, model="two_inertia",
                       **{f: 0.1 * (i + 1) for i, f in enumerate(STATE_FLOATS)})


def device_states(n):
    msg = DeviceStates(devices=[f"wt{j + 1:04d}" for j in range(n)])
    msg.header.frame_id = "bench_host"
    for f, values in columns(STATES_ARRAYS, n).items():
        setattr(msg, f, f64(values))
    return msg


def step_command(n):
    msg = StepCommand(integrate=True, step_s=1.0 / 240.0)
    for f, values in columns(STEP_ARRAYS, n).items():
        setattr(msg, f, f64(values))
    return msg


def encoder(msg):
    """The RowEncoder of msg's exact CDR bytes (serialize_message's buffer cut to the message)."""
    name = type_name(type(msg))
    data = serialize_message(msg)
    return RowEncoder(name, data[:length_function(name)(data)])


def publish_cases(pubs, sizes):
    """[(case, N, typed publish of message k, raw publish of message k or None)] of part 1, for N in sizes."""
    pub = pubs["state"]
    state = device_state()
    state_values = [getattr(state, f) for f in STATE_FLOATS]
    state_bytes = encoder(state).prototype.tobytes()

    def state_typed(k):
        state.step = k
        for f, v in zip(STATE_FLOATS, state_values):
            setattr(state, f, v)
        pub.publish(state)

    cases = [("DeviceState, fields / bytes made once", 1, state_typed, lambda k: pub.publish(state_bytes))]
    for n in sizes:
        cases += states_cases(pubs["states"], n)
    for n in sizes:
        cases.append(("StepCommand, array('d')", n, step_case(pubs["step"], n), None))
    return cases


def states_cases(pub, n):
    msg = device_states(n)
    cols = columns(STATES_ARRAYS, n)
    enc = encoder(msg)
    step_at = enc.layout["step"][0]
    slots = [(cols[f], enc.layout[f][0], enc.layout[f][0] + 8 * n) for f in STATES_ARRAYS]

    def with_arrays(k):
        msg.step = k
        for f in STATES_ARRAYS:
            setattr(msg, f, f64(cols[f]))
        pub.publish(msg)

    def with_lists(k):
        msg.step = k
        for f in STATES_ARRAYS:
            setattr(msg, f, cols[f].tolist())
        pub.publish(msg)

    def with_bytes(k):
        buf = enc.prototype.copy()
        buf[step_at:step_at + 8].view("<u8")[0] = k
        for values, start, end in slots:
            buf[start:end].view("<f8")[:] = values
        pub.publish(buf.tobytes())

    return [("DeviceStates, array('d') / numpy-filled bytes", n, with_arrays, with_bytes),
            ("DeviceStates, list / numpy-filled bytes", n, with_lists, with_bytes)]


def step_case(pub, n):
    msg = step_command(n)
    cols = columns(STEP_ARRAYS, n)

    def typed(k):
        msg.step = k
        for f in STEP_ARRAYS:
            setattr(msg, f, f64(cols[f]))
        pub.publish(msg)

    return typed


def per_message_us(publish, warmup_s, reps, rep_s):
    """Median over `reps` runs of about `rep_s` each (after a `warmup_s` run) of the wall time
    per call of publish(k) [us]."""
    k = 0

    def run(seconds):
        nonlocal k
        count = 0
        t0 = time.perf_counter()
        while (elapsed := time.perf_counter() - t0) < seconds:
            for _ in range(10):
                publish(k)
                k += 1
            count += 10
        return elapsed / count

    run(warmup_s)
    return statistics.median(run(rep_s) for _ in range(reps)) * 1e6


def wait_matched(pub, executor=None):
    deadline = time.monotonic() + MATCH_TIMEOUT_S
    while pub.get_subscription_count() < 1:
        if time.monotonic() > deadline:
            return False
        if executor:
            executor.spin_once(timeout_sec=0.02)
        else:
            time.sleep(0.02)
    return True


def take_us(executor, peer, kind, n, m, raw, bursts):
    """Median drain time per message [us] of `bursts` bursts of m messages (after one more as warm-up)."""
    topic = f"/bench/take/{kind}_{n}_{'raw' if raw else 'typed'}"
    node = Node(f"message_cost_take_{kind}_{n}_{'raw' if raw else 'typed'}")
    count = 0
    last = []
    if raw:
        layout = encoder(device_states(n)).layout
        (p_at, _, _), (q_at, _, _) = layout["p_mw"], layout["q_mvar"]

        def callback(data):
            nonlocal count
            last[:] = [np.frombuffer(data, "<f8", n, p_at), np.frombuffer(data, "<f8", n, q_at)]
            count += 1
    else:
        def callback(msg):
            nonlocal count
            last[:] = [msg]
            count += 1

    node.create_subscription(TYPES[kind], topic, callback, TAKE_QOS, raw=raw)
    executor.add_node(node)
    times = []
    try:
        for _ in range(bursts + 1):
            count = 0
            reply = ask(peer, f"burst {kind} {n} {m} {topic}", 2 * MATCH_TIMEOUT_S + 5.0)
            if reply != f"sent {m} True":
                raise RuntimeError(f"the peer's burst of {m} {kind} N={n} on {topic}: {reply!r}")
            t0 = time.perf_counter()
            deadline = time.monotonic() + 10.0
            while count < m:
                if time.monotonic() > deadline:
                    raise RuntimeError(f"took {count} of {m} {kind} N={n} within 10 s")
                executor.spin_once(timeout_sec=0.1)
            times.append((time.perf_counter() - t0) / m)
    finally:
        executor.remove_node(node)
        node.destroy_node()
    expected = columns(STATES_ARRAYS, n)
    if raw and not (np.array_equal(last[0], expected["p_mw"]) and np.array_equal(last[1], expected["q_mvar"])):
        raise RuntimeError(f"raw {kind} N={n}: the decoded arrays are not the ones sent")
    if not raw and last[0].step != m - 1:
        raise RuntimeError(f"typed {kind} N={n}: the last message taken is step {last[0].step}, not {m - 1}")
    return statistics.median(times[1:]) * 1e6


def ask(peer, line, timeout_s):
    """Send one command line to the peer (None: none) and return its one-line reply."""
    if line:
        peer.stdin.write(line + "\n")
        peer.stdin.flush()
    if not select.select([peer.stdout], [], [], timeout_s)[0]:
        raise RuntimeError(f"the peer did not answer {line or 'at start'!r} within {timeout_s:g} s")
    return peer.stdout.readline().strip()


def start_peer():
    env = dict(os.environ)      # with this process's ROS_DOMAIN_ID
    env.pop("_ROS_WHEELS_BOOTSTRAP_COMPLETE", None)
    return subprocess.Popen([sys.executable, __file__, "--peer"], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                            text=True, env=env)


def stop_peer(peer):
    """SIGINT, a bounded wait, then SIGKILL; the peer's exit status."""
    if peer.poll() is None:
        peer.send_signal(signal.SIGINT)
        try:
            peer.wait(timeout=5)
        except subprocess.TimeoutExpired:
            peer.kill()
            peer.wait()
    return peer.returncode


def run_peer():
    """Raw subscriptions on the publish topics; on `burst KIND N M TOPIC` on stdin, publish M
    messages on TOPIC and reply `sent M ACKED` (one reply per command line)."""
    rclpy.init()
    node = Node("message_cost_peer")
    for kind, (topic, profile) in TOPICS.items():
        node.create_subscription(TYPES[kind], topic, lambda data: None, profile, raw=True)
    executor = EventsExecutor()
    executor.add_node(node)
    publishers = {}
    print("ready", flush=True)
    try:
        while rclpy.ok():
            executor.spin_once(timeout_sec=0.02)
            if select.select([sys.stdin], [], [], 0)[0]:
                line = sys.stdin.readline()
                if not line:
                    break       # the benchmark has gone
                _, kind, n, m, topic = line.split()
                if topic not in publishers:
                    publishers[topic] = node.create_publisher(TYPES[kind], topic, TAKE_QOS)
                pub = publishers[topic]
                if not wait_matched(pub, executor):
                    print("unmatched", flush=True)
                    continue
                msg = device_states(int(n)) if kind == "states" else step_command(int(n))
                for k in range(int(m)):
                    msg.step = k
                    pub.publish(msg)
                print(f"sent {m} {pub.wait_for_all_acked(Duration(seconds=MATCH_TIMEOUT_S))}", flush=True)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        rclpy.try_shutdown()
    return 0


def measure(quick):
    """The table's rows: (case, N, typed us, raw us or None, whether a take row)."""
    warmup_s, reps, rep_s, bursts = (0.02, 3, 0.05, 2) if quick else (0.2, 7, 0.2, 7)
    sizes, take_bursts = (QUICK_PUBLISH_SIZES, QUICK_TAKE_BURSTS) if quick else (PUBLISH_SIZES, TAKE_BURSTS)
    rows = []
    rclpy.init()
    node = Node("message_cost")
    pubs = {kind: node.create_publisher(TYPES[kind], topic, profile) for kind, (topic, profile) in TOPICS.items()}
    cases = publish_cases(pubs, sizes)
    peer = None
    try:
        for subscriber in ("no subscriber", "subscriber in a peer process"):
            if peer is None and subscriber != "no subscriber":
                peer = start_peer()
                if ask(peer, None, 30.0) != "ready":
                    raise RuntimeError("the peer did not start")
                if not all(wait_matched(pub) for pub in pubs.values()):
                    raise RuntimeError(f"the peer's subscriptions did not match within {MATCH_TIMEOUT_S:g} s")
            for case, n, typed, raw in cases:
                rows.append((f"publish {case}, {subscriber}", n, per_message_us(typed, warmup_s, reps, rep_s),
                             per_message_us(raw, warmup_s, reps, rep_s) if raw else None, False))
        executor = EventsExecutor()
        for kind, label in (("states", "DeviceStates typed / raw + 2 np.frombuffer"), ("step", "StepCommand typed")):
            for n, m in take_bursts.items():
                rows.append((f"take {label}, bursts of {m}", n, take_us(executor, peer, kind, n, m, False, bursts),
                             take_us(executor, peer, kind, n, m, True, bursts) if kind == "states" else None, True))
    finally:
        peer_status = stop_peer(peer) if peer is not None else 0
        node.destroy_node()
        rclpy.try_shutdown()
    if peer_status != 0:
        raise RuntimeError(f"the peer exited with status {peer_status}")
    return rows


def cell(us, take):
    if us is None:
        return "—"
    return f"{us:.2f} ({1e6 / us:,.0f} msg/s)" if take else f"{us:.2f}"


def conclusion(rows):
    def find(prefix):
        return next(r for r in rows if r[0].startswith(prefix) and r[1] == 1000)

    pub = find("publish DeviceStates, array('d') / numpy-filled bytes, subscriber")
    take = find("take DeviceStates")

    def compare(row):
        ratio = row[2] / row[3]
        return (f"{row[3]:.1f} us vs {row[2]:.1f} us typed, {ratio:.1f}x cheaper" if ratio >= 1 else
                f"{row[3]:.1f} us vs {row[2]:.1f} us typed, {1 / ratio:.1f}x dearer")

    return (f"Conclusion: for DeviceStates at N = 1000, publishing numpy-filled bytes to a subscriber costs "
            f"{compare(pub)} (array('d')), and taking raw bytes plus decoding costs {compare(take)}.")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--quick", action="store_true", help="N = 1 and 1000, fewer repetitions (seconds)")
    p.add_argument("--peer", action="store_true", help=argparse.SUPPRESS)
    a = p.parse_args(argv)
    if a.peer:
        return run_peer()      # on the domain inherited from the benchmark
    os.environ["ROS_DOMAIN_ID"] = str(200 + os.getpid() % 30)
    started = datetime.datetime.now().astimezone()
    print(f"# rclpy message cost, {started:%Y-%m-%d %H:%M:%S %Z}{' (--quick)' if a.quick else ''}")
    print(f"# machine: {platform.node()}, nproc {len(os.sched_getaffinity(0))} (cpu_count {os.cpu_count()}), "
          f"{platform.platform()}, Python {platform.python_version()}, {get_rmw_implementation_identifier()}, "
          f"ROS_DOMAIN_ID {os.environ['ROS_DOMAIN_ID']}; load average at start "
          f"{' '.join(f'{x:.2f}' for x in os.getloadavg())}", flush=True)
    try:
        rows = measure(a.quick)
    except RuntimeError as e:
        print(f"message_cost: failed: {e}", flush=True)
        return 1
    print("\n| case | N | typed us/msg | raw-bytes us/msg | ratio (typed / raw) |")
    print("|---|---:|---:|---:|---:|")
    for case, n, typed, raw, take in rows:
        ratio = f"{typed / raw:.2f}" if raw else "—"
        print(f"| {case} | {n} | {cell(typed, take)} | {cell(raw, take)} | {ratio} |")
    print(f"\n# load average at end {' '.join(f'{x:.2f}' for x in os.getloadavg())}; "
          f"took {(datetime.datetime.now().astimezone() - started).total_seconds():.0f} s")
    print(conclusion(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
