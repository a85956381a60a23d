# The lockstep reply of one device host, topic /<host>/_sources: the Norton source current of
# every device it hosts after the exchange it answers (at t_(k+1) when the devices integrated,
# at t_k otherwise), in the order of its DeviceGroup. One message per host per exchange.
# pu on the case's system base S_sys (base_mva): i = n E'/(Rs + jX') x (S_dev / S_sys), with S_dev one
# turbine's rated MVA, n the device's turbine count, E', Rs, X' on S_dev. The Norton admittance
# n/(Rs + jX') x (S_dev / S_sys) is constant and given once by /<host>/initialise.

builtin_interfaces/Time stamp   # sim time t_k of the exchange answered [s]
uint64 step                     # step index k of the exchange answered
uint8 stage                     # stage of the exchange answered (StepCommand.stage)
float64[] i_re_pu               # Norton source current, real part [pu, system base], per device
float64[] i_im_pu               # imaginary part [pu]
float64[] slip                  # slip of each device's drive train at t_k, before it integrated: 1 - (H1 w1 + H2 w2) / (H1 + H2) (the grid's stability check)
float64[] driving_torque_pu     # wind torque less brake at t_k [pu, device base] (the grid's stability check)
uint8[] breaker_opening         # per device, 1: its protection opens its breaker at the next step boundary (the
                                #   grid trips it there); empty from a host whose devices have no protection
uint8[] run_tag                 # HMAC-SHA256 (first 16 bytes) of host, step, stage and the arrays' bytes with the run's key (grid_bus.run_key.sources_tag; empty: no key); a grid with a key takes only tagged replies
