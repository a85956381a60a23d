# Example 1 (paper Figs. 4-5, docs/model.md 10): one two-inertia turbine (50 % break point) at 15 m/s
# with its terminals on an infinite bus; bolted three-phase terminal fault on [1.0, 1.1) s
# (the paper's "brake pulse designed to mimic a 0.1 s three-phase short circuit"); 5 s.
scenario:
  name: example1_infinite_bus
  network: ../networks/infinite_bus.yaml
  duration_s: 5.0
  devices:
    - {name: wt01, bus: "1", model: two_inertia, turbine: ../turbines/windpact_break50.yaml,
       generator: ../generators/ig_1p68.yaml, wind_mps: 15.0}
  events:
    - {kind: apply_fault, target: "1", at_s: 1.0, duration_s: 0.1, r_pu: 0.0, x_pu: 0.0}
