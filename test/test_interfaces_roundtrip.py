"""Every wind_emulator_interfaces message and service round-trips between two processes over DDS.

The child (roundtrip_peer.py, same venv Python) publishes a populated sample of each message
type with reliable, transient-local QoS and serves each service type; this process subscribes,
calls, and compares the decoded fields with the samples (roundtrip_samples.py). Both use a
ROS_DOMAIN_ID derived from this process's pid, so parallel runs do not cross-talk. Waits are
bounded: discovery usually takes < 0.3 s, but about one start in six takes about 2.5 s.
"""
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor

import roundtrip_samples as samples

PEER = Path(__file__).resolve().parent / "roundtrip_peer.py"
DISCOVERY_TIMEOUT_S = 20.0  # >= 5 s; generous for a loaded VM
CALL_TIMEOUT_S = 10.0
CALL_ATTEMPTS = 3           # calls of one service within CALL_TIMEOUT_S (a lost response, below)


def spin_until(executor, done, timeout_s: float) -> bool:
    """spin_once until ``done()`` or the deadline; returns ``done()``."""
    deadline = time.monotonic() + timeout_s
    while not done() and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)
    return done()


@pytest.fixture
def ros_domain(monkeypatch):
    """A node in a context of its own, on a domain id derived from the pid, and the peer
    process on the same domain; the peer is ended by PID afterwards."""
    domain_id = 1 + os.getpid() % 101
    monkeypatch.setenv("ROS_DOMAIN_ID", str(domain_id))
    peer = subprocess.Popen([sys.executable, str(PEER), "--lifetime-s", "120"],
                            env=dict(os.environ), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain_id)
    node = rclpy.create_node("roundtrip_test", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    try:
        yield node, executor, peer
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)
        peer.terminate()
        try:
            peer.wait(timeout=5)
        except subprocess.TimeoutExpired:
            peer.kill()
            peer.wait()


def _peer_state(peer) -> str:
    """What the peer said, for a failure message (the peer is still running or not)."""
    if peer.poll() is None:
        return "peer still running"
    return f"peer exited with {peer.returncode}: {peer.stderr.read()[-2000:]}"


def test_every_message_type_round_trips(ros_domain):
    node, executor, peer = ros_domain
    received = {}
    for name in samples.MESSAGE_TYPES:
        cls = samples.interface_class(f"{samples.PACKAGE}/msg/{name}")
        node.create_subscription(cls, f"/roundtrip/{name}",
                                 lambda message, name=name: received.setdefault(name, message),
                                 samples.LATCHED_QOS)
    assert spin_until(executor, lambda: len(received) == len(samples.MESSAGE_TYPES),
                      DISCOVERY_TIMEOUT_S), (
        f"received only {sorted(received)} within {DISCOVERY_TIMEOUT_S} s; {_peer_state(peer)}")
    for name in samples.MESSAGE_TYPES:
        cls = samples.interface_class(f"{samples.PACKAGE}/msg/{name}")
        assert samples.plain(received[name], cls) == \
            samples.plain(samples.sample_message(name), cls), name


def test_every_service_type_round_trips(ros_domain):
    node, executor, peer = ros_domain
    for name in samples.SERVICE_TYPES:
        cls = samples.interface_class(f"{samples.PACKAGE}/srv/{name}")
        client = node.create_client(cls, f"/roundtrip/{name}")
        assert spin_until(executor, client.service_is_ready, DISCOVERY_TIMEOUT_S), (
            f"service /roundtrip/{name} not ready within {DISCOVERY_TIMEOUT_S} s; "
            f"{_peer_state(peer)}")
        # a response can be lost when the service answers before it has matched the client's response
        # reader (ros2/rmw_fastrtps#390 waits for that only so long; seen once under a full suite's load):
        # the request is made again, as the project's own clients do (grid_bus.host_registry.call_all)
        for _ in range(CALL_ATTEMPTS):
            future = client.call_async(samples.sample_request(name))
            if spin_until(executor, future.done, CALL_TIMEOUT_S / CALL_ATTEMPTS):
                break
        assert future.done(), f"no response from /roundtrip/{name} within {CALL_TIMEOUT_S} s ({CALL_ATTEMPTS} calls)"
        response = future.result()
        assert response.success, response.message
        assert samples.plain(response, cls.Response) == \
            samples.plain(samples.sample_response(name), cls.Response), name


@pytest.mark.parametrize("kind, names", [("msg", samples.MESSAGE_TYPES),
                                         ("srv", samples.SERVICE_TYPES)])
def test_samples_set_every_field(kind, names):
    """The round trip can only show a lost field if the sample differs from the default."""
    for name in names:
        cls = samples.interface_class(f"{samples.PACKAGE}/{kind}/{name}")
        if kind == "msg":
            parts = [(cls, samples.sample_message(name))]
        else:
            parts = [(cls.Request, samples.sample_request(name)),
                     (cls.Response, samples.sample_response(name))]
        for part, sample in parts:
            default, populated = samples.plain(part(), part), samples.plain(sample, part)
            assert [f for f in default if default[f] == populated[f]] == [], f"{name} {part}"
