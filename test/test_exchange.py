"""grid_bus.exchange: what the grid takes from a host's reply over DDS. A reply is taken only for
the exchange awaited, and only when each array holds one float64 per device of that host: a reply
of another length (numpy would broadcast a one-value array over the host's whole block) is dropped
and logged once per host, and the host is still awaited. No processes: a fake node."""
import array
import types

import numpy as np

from grid_bus.exchange import DdsHosts, Host, Replies


class FakeNode:
    def __init__(self):
        self.warnings = []

    def create_subscription(self, *args):
        return None

    def get_logger(self):
        return types.SimpleNamespace(warning=self.warnings.append)


def reply(step, n, value):
    """A DeviceSources as rclpy hands it over: float64[] fields as array('d')."""
    raw = array.array("d", [value] * n)
    return types.SimpleNamespace(step=step, stage=0, i_re_pu=raw, i_im_pu=raw, slip=raw, driving_torque_pu=raw)


def test_a_reply_of_the_wrong_length_is_dropped_and_logged_once():
    group = types.SimpleNamespace(host="park", devices=["wt01", "wt02", "wt03"], buses=["1", "2", "3"],
                                  machine="m", pid=1, n_turbines=[1, 1, 1], rated_mva=[1.68] * 3)
    host = Host(group, offset=2)
    replies = Replies(np.zeros(5, dtype=complex))
    node = FakeNode()
    dds = DdsHosts(node, None, [host], replies, None, "_sources", None)
    dds.awaiting, dds.waiting = (7, 0), {"park"}
    for n in (1, 1, 4):                              # a stranger's one-value reply, again; one too long
        dds._on_sources(host, reply(7, n, 9.0))
    assert dds.waiting == {"park"} and np.all(replies.source_i == 0) and np.all(replies.slip == 0)
    assert len(node.warnings) == 1 and "hold 1, 1, 1, 1 values, the host has 3 devices" in node.warnings[0]
    assert dds.misshapen == {"park": 3}
    dds._on_sources(host, reply(6, 3, 5.0))          # a stale step: not taken
    assert dds.waiting == {"park"}
    dds._on_sources(host, reply(7, 3, 0.5))          # the host's own: its block, nothing else
    assert dds.waiting == set()
    assert list(replies.source_i) == [0, 0, 0.5 + 0.5j, 0.5 + 0.5j, 0.5 + 0.5j]
    assert list(replies.slip) == [0, 0, 0.5, 0.5, 0.5]
