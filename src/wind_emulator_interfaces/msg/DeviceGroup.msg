# The devices one device process (a "host": the park process, or one turbine process) steps,
# in the fixed order of that host's array messages (/<host>/_sources, /<host>/states) and of its
# /<host>/initialise service. Topic /device_hosts (reliable, transient local): every host
# publishes one message at start-up; a late joiner (the grid, a recorder) gets every host's.

string host                     # the host node's name: its topics and service are under /<host>/
string[] devices                # device names (each also its own node /<device>), in array order
string[] buses                  # bus id of each device's terminal
string[] models                 # two_inertia | one_inertia, per device
uint32[] n_turbines             # turbines each device stands for
float64[] rated_mva             # rated apparent power of one turbine's generator, per device [MVA]
string machine                  # hostname of the machine the host's process runs on ('' in offline bags)
int32 pid                       # its process id there (0 in offline bags): the grid names why a silent host is silent
uint8[] run_tag                 # HMAC-SHA256 (first 16 bytes) of every field above with the run's key (grid_bus.run_key.group_tag; empty: no key); a grid with a key lays out only tagged hosts
