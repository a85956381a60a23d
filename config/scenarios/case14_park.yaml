# MATPOWER case14 (as ANDES ships it), imported with classical machines of typical data
# (config/networks/case14.yaml: wind-emulator import case14.m --machines classical; docs/import.md,
# "From a power-flow case to a dynamic study"), a 21-turbine park equivalent at bus 14 and a
# 5-cycle bolted fault at bus 5. Without dynamic data for its generators the network had no
# voltage source in the dynamics and sat at 0.25 pu after the fault; such a network is refused.
scenario:
  name: case14_park
  network: ../networks/case14.yaml
  duration_s: 5.0
  devices:
    - {name: park, bus: "14", turbine: ../turbines/windpact_break50.yaml,
       generator: ../generators/ig_1p68.yaml, wind_mps: 14.0, n_turbines: 21}
  events:
    - {kind: apply_fault, target: "5", at_s: 1.0, duration_cycles: 5}
