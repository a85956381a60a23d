"""QoS of every emulator topic, chosen once (docs/architecture.md section 4) and used by nodes and bags.

* Lockstep topics (`/grid/_step` and each device host's `/<host>/_sources`): RELIABLE, KEEP_LAST,
  depth 8, so no exchange is dropped (one sources topic per process: a reader never holds more
  than a step or two of one writer's replies); VOLATILE, since a late joiner must not act on an old step.
* Outputs (`/<host>/states`, `/<device>/state`, `/grid/bus_voltages`, `/grid/branch_flows`, `/grid/machines`):
  RELIABLE so recorders get every step, writer depth OUTPUT_DEPTH (500); VOLATILE. Reliable alone
  is not enough: a reader that stalls for longer than the writer's history lasts loses the
  oldest samples (a 60 s park7 bag lost 14 steps that way at depth 100). So a recorded run has
  back-pressure: the recorder reports on `/recorder/_progress` (RecorderProgress, RELIABLE, depth
  10) the last step it wrote per topic, and the grid holds step k until every recorded topic has
  reached k - RECORD_WINDOW_STEPS (240: one second at h = 1/240 s), well inside the history.
* `/device_hosts` (each device process's DeviceGroup, one message per process): RELIABLE +
  TRANSIENT_LOCAL, reader depth 1000, so the grid and a recorder get every host's, whenever they join.
* `info` and `/grid/events`: RELIABLE + TRANSIENT_LOCAL, so a node that joins late (a
  recorder, a dashboard) still gets what the device is and every event so far (depth 1000).
* `/grid/status`: RELIABLE, TRANSIENT_LOCAL, depth 1 (the latest status).
* Services (the grid's fault and switching services, each device's): RELIABLE, KEEP_LAST depth
  1000 for requests and responses, so that a burst of requests is neither dropped unread nor
  answered into a response history that overwrites answers not yet delivered (rclpy's default
  depth 10 lost requests and replies of a burst of 200). A client sending bursts needs a deep
  response queue too (`create_client(..., qos_profile=grid_bus.qos.SERVICES)`).
* `/clock`: as rclpy's own clock subscription expects: BEST_EFFORT would be lossy; we publish
  RELIABLE, VOLATILE, which matches both reliable and best-effort subscribers; writer depth 1000
  (a few ms of a recorder's stall at hundreds of steps a second overflowed depth 10: 5 of 2,401
  /clock messages of a 1,000-turbine run were lost that way).
"""
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy


def _profile(depth, durability=DurabilityPolicy.VOLATILE):
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE, durability=durability)


LOCKSTEP = _profile(8)
#: writer depth of the output topics [messages]: a recorded run holds the lockstep while its recorder is
#: more than RECORD_WINDOW_STEPS behind (about one message per step and topic, a few more at events), so a
#: recorder's stall never overflows it
OUTPUT_DEPTH = 500
RECORD_WINDOW_STEPS = 240
PROGRESS = _profile(10)
OUTPUT = _profile(OUTPUT_DEPTH)
LATCHED_EVENTS = _profile(1000, DurabilityPolicy.TRANSIENT_LOCAL)
LATCHED_HOSTS = _profile(1000, DurabilityPolicy.TRANSIENT_LOCAL)
LATCHED_INFO = _profile(1, DurabilityPolicy.TRANSIENT_LOCAL)
STATUS = _profile(1, DurabilityPolicy.TRANSIENT_LOCAL)
CLOCK = _profile(1000)
SERVICES = _profile(1000)
