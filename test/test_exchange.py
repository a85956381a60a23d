"""grid_bus.exchange: what the grid takes from a host's reply over DDS. A reply is taken only for
the exchange awaited, and only when each array holds one float64 per device of that host: a reply
of another length (numpy would broadcast a one-value array over the host's whole block) is dropped
and logged once per host, and the host is still awaited; with a run key, so is a reply not tagged
with it (a stranger's, or one with a genuine tag copied onto other values). No processes: a fake
node. The breaker openings a protected host reports are taken with the rest, and covered by the
tag."""
import array
import types

import numpy as np

from grid_bus import run_key
from grid_bus.exchange import DdsHosts, Host, Replies


class FakeNode:
    def __init__(self):
        self.warnings = []

    def create_subscription(self, *args):
        return None

    def get_logger(self):
        return types.SimpleNamespace(warning=self.warnings.append)


def reply(step, n, value, key=None, host="park", opening=()):
    """A DeviceSources as rclpy hands it over: float64[] fields as array('d'), uint8[] as a list;
    tagged with `key` as a device host tags it (grid_bus.run_key.sources_tag); opening: the
    breaker_opening flags of a protected host (empty: none)."""
    raw = array.array("d", [value] * n)
    flags = list(opening)
    tag = run_key.sources_tag(key, host, step, 0, (raw, raw, raw, raw) + ((bytes(flags),) if flags else ()))
    return types.SimpleNamespace(step=step, stage=0, i_re_pu=raw, i_im_pu=raw, slip=raw, driving_torque_pu=raw,
                                 breaker_opening=flags, run_tag=list(tag))


GROUP = types.SimpleNamespace(host="park", devices=["wt01", "wt02", "wt03"], buses=["1", "2", "3"], models=["a"] * 3,
                              machine="m", pid=1, n_turbines=[1, 1, 1], rated_mva=[1.68] * 3)


def test_a_reply_of_the_wrong_length_is_dropped_and_logged_once():
    host = Host(GROUP, offset=2)
    replies = Replies(np.zeros(5, dtype=complex))
    node = FakeNode()
    dds = DdsHosts(node, None, [host], replies, None, "_sources", None)
    dds.awaiting, dds.waiting = (7, 0), {"park"}
    for n in (1, 1, 4):                              # a stranger's one-value reply, again; one too long
        dds._on_sources(host, reply(7, n, 9.0))
    assert dds.waiting == {"park"} and np.all(replies.source_i == 0) and np.all(replies.slip == 0)
    assert len(node.warnings) == 1 and "hold 1, 1, 1, 1 and 0 (breaker_opening: 0 or one per device) values, the " \
        "host has 3 devices" in node.warnings[0]
    assert dds.misshapen == {"park": 3}
    dds._on_sources(host, reply(6, 3, 5.0))          # a stale step: not taken
    assert dds.waiting == {"park"}
    dds._on_sources(host, reply(7, 3, 0.5))          # the host's own: its block, nothing else
    assert dds.waiting == set()
    assert list(replies.source_i) == [0, 0, 0.5 + 0.5j, 0.5 + 0.5j, 0.5 + 0.5j]
    assert list(replies.slip) == [0, 0, 0.5, 0.5, 0.5]


def test_with_a_run_key_only_the_host_s_tagged_reply_is_taken():
    """A stranger's reply of the right step and shape, untagged; one tagged with another key; one
    carrying the genuine tag of other values (copied off the wire): each dropped and counted, one
    warning; then the host's own."""
    key = bytes(range(32))
    host = Host(GROUP, offset=0)
    replies = Replies(np.zeros(3, dtype=complex))
    node = FakeNode()
    dds = DdsHosts(node, None, [host], replies, key, "_sources", None)
    dds.awaiting, dds.waiting = (7, 0), {"park"}
    genuine = reply(7, 3, 0.5, key)
    copied = reply(7, 3, 0.0)
    copied.run_tag = genuine.run_tag
    for forged in (reply(7, 3, 0.0), reply(7, 3, 0.0, bytes(32)), copied, reply(7, 3, 0.5, key, host="park_2")):
        dds._on_sources(host, forged)
    assert dds.waiting == {"park"} and np.all(replies.source_i == 0) and dds.forged == {"park": 4}
    assert len(node.warnings) == 1 and "not tagged with this run's key" in node.warnings[0]
    dds._on_sources(host, genuine)
    assert dds.waiting == set() and list(replies.slip) == [0.5, 0.5, 0.5]


def test_a_protected_host_s_breaker_openings_are_taken_with_its_reply_and_covered_by_its_tag():
    key = bytes(range(32))
    host = Host(GROUP, offset=2)
    replies = Replies(np.zeros(5, dtype=complex))
    node = FakeNode()
    dds = DdsHosts(node, None, [host], replies, key, "_sources", None)
    dds.awaiting, dds.waiting = (7, 0), {"park"}
    dds._on_sources(host, reply(7, 3, 0.5, key, opening=[0, 1, 0, 1]))       # four flags for three devices
    assert dds.misshapen == {"park": 1}
    altered = reply(7, 3, 0.5, key, opening=[0, 0, 0])
    altered.breaker_opening = [1, 0, 0]                                       # a flag set after tagging
    dds._on_sources(host, altered)
    assert dds.forged == {"park": 1} and dds.waiting == {"park"}
    dds._on_sources(host, reply(7, 3, 0.5, key, opening=[0, 1, 0]))
    assert dds.waiting == set() and list(replies.breakers_opening()) == [3]   # the host's second device
    replies.take(host, np.zeros(3), np.zeros(3), np.zeros(3))                 # the next reply: none opening
    assert list(replies.breakers_opening()) == []
