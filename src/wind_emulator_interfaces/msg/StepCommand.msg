# One exchange of the lockstep (grid -> devices), topic /grid/_step. Its arrays hold one entry
# per device, host after host: each device host's devices, in its DeviceGroup order, from the
# step_offset the grid gave it when it committed (InitialiseDevices); no per-step names.
# Network quantities in pu on the case's system base S_sys (base_mva) and each bus's base kV; angles referred to
# the swing or infinite bus angle at t = 0.

builtin_interfaces/Time stamp   # sim time t_k = step * h
uint64 step                     # step index k
uint8 stage                     # 0 = solution at t_k, 1 = predictor for t_(k+1), 2 = just after an event at t_k
uint8 STAGE_SOLUTION = 0
uint8 STAGE_PREDICTOR = 1
uint8 STAGE_POST_EVENT = 2
bool integrate                  # true: devices integrate from this solution to t_(k+1); false: outputs only
float64 step_s                  # integration step h [s]
float64[] v_re_pu               # terminal voltage at each device's bus, real part [pu]
float64[] v_im_pu               # terminal voltage, imaginary part [pu]
float64[] vth_re_pu             # Thevenin voltage of the rest of the network at the device's bus [pu]
float64[] vth_im_pu             #   (empty if the coupling scheme does not use it)
float64[] zth_re_pu             # Thevenin impedance of the rest of the network at that bus [pu]
float64[] zth_im_pu
float64[] dvth_re_pu_per_s      # rate of change of the Thevenin voltage, for its linear
float64[] dvth_im_pu_per_s      #   extrapolation over the step [pu/s] (0 on the first step after an event)
uint32[] devices_out            # indices (into these arrays) of the devices out of the network, their breaker open
                                #   (tripped, lost): they carry no current, their terminals are at their own E'
uint8[] run_tag                 # HMAC-SHA256 (first 16 bytes) of the control fields with the run's key, docs/security.md (empty: no key)
