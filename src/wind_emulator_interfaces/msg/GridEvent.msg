# Something that changed the run, topic /grid/events (reliable, transient local, depth 1000).

std_msgs/Header header          # stamp: sim time at which it took effect [s]; frame_id: empty
uint64 step                     # step index k of that time
string kind                     # apply_fault | clear_fault | trip_branch | close_branch | set_wind | brake_pulse | device_lost | unstable | ...
string target                   # bus id, branch id or device name
string description              # human-readable detail (impedance, duration, ...)
string requester                # who asked: "scenario" or the service caller's free text
uint32 sequence                 # its publisher's count of the events it published before (0, 1, ...): with the tag, a genuine event replayed by someone else is seen twice and recorded once
uint8[] run_tag                 # HMAC-SHA256 (first 16 bytes) of the control fields with the run's key, docs/security.md (empty: no key)
