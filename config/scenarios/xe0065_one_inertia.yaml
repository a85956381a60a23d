# One turbine (one_inertia) at 12 m/s behind X_e = 0.065 pu (its own base) from an infinite bus: the
# Fig. 7 network seen from one turbine (docs/model.md 12); bolted fault at the generator terminals for
# 5 cycles at t = 1 s, so the network solution depends on E'.
scenario:
  name: xe0065_one_inertia
  network: ../networks/infinite_bus_xe0065.yaml
  duration_s: 5.0
  devices:
    - {name: wt01, bus: gen, model: one_inertia, turbine: ../turbines/windpact_break50.yaml,
       generator: ../generators/ig_1p68.yaml, wind_mps: 12.0}
  events:
    - {kind: apply_fault, target: gen, at_s: 1.0, duration_cycles: 5, r_pu: 0.0, x_pu: 0.0}
