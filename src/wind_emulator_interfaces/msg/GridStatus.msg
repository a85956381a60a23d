# Health of the run, topic /grid/status, about once per wall second and at the end.

std_msgs/Header header          # stamp: sim time t_k [s]; frame_id: empty
uint64 step                     # step index k
string state                    # starting | running | finished | unstable | failed
float64 real_time_factor        # achieved sim seconds per wall second since the start
uint64 overruns                 # steps whose step time exceeded h / real_time_factor
float64 latency_median_ms       # step time median [ms] (docs/architecture.md section 3)
float64 latency_p99_ms          # step time 99th percentile [ms]
float64 latency_max_ms          # step time maximum [ms]
string[] devices_lost           # devices declared lost and tripped
string message                  # detail (why unstable or failed)
uint8[] run_tag                 # HMAC-SHA256 (first 16 bytes) of the control fields with the run's key, docs/security.md (empty: no key)
