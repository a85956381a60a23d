"""A per-step output topic (`/grid/bus_voltages`, `/<host>/states`, `/clock`, ...): published
only while someone subscribes, and handed as CDR bytes to a sink in the same process.

Publishing is most of what a step costs once the exchange is a direct call: serializing a
message and writing it to DDS for nobody is the ROS 2 anti-pattern the subscription count is
there to avoid. A recorder in the same process (wind_emulator's composed placement) is such a
sink: it writes the bytes into the bag without a DDS sample (docs/architecture.md section 4).
The subscription count is looked up every LOOK_EVERY_S of wall time, so a subscriber that joins
gets the messages from then on, at most that late (a recorder apart subscribes before the run
steps: it misses nothing).
"""
import time

from rclpy.serialization import serialize_message

#: how often the subscription count is looked up again [s wall]
LOOK_EVERY_S = 0.1


class Output:
    """One output topic of `node`: create_publisher(msg_type, topic, qos_profile), with `sink`
    (set by attach_sink) receiving (resolved topic name, CDR bytes) of every message."""

    def __init__(self, node, msg_type, topic: str, qos_profile):
        self.pub = node.create_publisher(msg_type, topic, qos_profile)
        self.name, self.msg_type, self.qos_profile = self.pub.topic_name, msg_type, qos_profile
        self.sink = None
        self._subscribed, self._look_at = False, 0.0

    def attach_sink(self, sink) -> None:
        """sink(topic, raw): every message from now on, as CDR bytes."""
        self.sink = sink

    def subscribed(self) -> bool:
        now = time.monotonic()
        if now >= self._look_at:
            self._subscribed, self._look_at = self.pub.get_subscription_count() > 0, now + LOOK_EVERY_S
        return self._subscribed

    def wanted(self) -> bool:
        """Whether a message would go anywhere (a sink, a subscriber): else it need not be made."""
        return self.sink is not None or self.subscribed()

    def publish(self, msg) -> None:
        """msg: a message of msg_type, or its CDR bytes (wind_emulator.messages.Preserialized)."""
        if self.sink is not None:
            raw = msg if isinstance(msg, bytes) else serialize_message(msg)
            self.sink(self.name, raw)
            msg = raw                       # serialized once, for both
        if self.subscribed():
            self.pub.publish(msg)
