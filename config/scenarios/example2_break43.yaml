# Example 2 (paper Fig. 6, docs/model.md 10-12): as example 1 (infinite bus, 15 m/s, bolted terminal
# fault on [1.0, 1.1) s, 5 s) with the blade break point at 43 % of the blade length.
scenario:
  name: example2_break43
  network: ../networks/infinite_bus.yaml
  duration_s: 5.0
  devices:
    - {name: wt01, bus: "1", model: two_inertia, turbine: ../turbines/windpact_break43.yaml,
       generator: ../generators/ig_1p68.yaml, wind_mps: 15.0}
  events:
    - {kind: apply_fault, target: "1", at_s: 1.0, duration_s: 0.1, r_pu: 0.0, x_pu: 0.0}
