# CALIBRATED data (config/turbines/windpact_break50_calibrated.yaml: inertias x 0.7), otherwise
# example 3 (paper Fig. 8, docs/model.md 10): one one_inertia turbine (50 % break point) at 12 m/s at bus 18
# of the Fig. 7 system; three-phase fault at bus 15 on circuit 1 of 15-16 at t = 1.0 s, cleared
# after 5 cycles (t = 1 + 1/12 s) by opening that circuit at both ends; 10 s.
scenario:
  name: example3_one_inertia_calibrated
  network: ../networks/fig7_one_turbine.yaml
  duration_s: 10.0
  devices:
    - {name: wt01, bus: "18", model: one_inertia, turbine: ../turbines/windpact_break50_calibrated.yaml,
       generator: ../generators/ig_1p68.yaml, wind_mps: 12.0}
  events:
    - {kind: apply_fault, target: "15", at_s: 1.0, r_pu: 0.0, x_pu: 0.0}
    - {kind: clear_fault, target: "15", at_cycles: 65}
    - {kind: trip_branch, target: L15-16_1, at_cycles: 65}
