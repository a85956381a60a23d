# Example 1's turbine (one two-inertia 1.68 MVA turbine, 50 % break point) at 15 m/s behind
# X_e = 0.2 pu (its own base) from an infinite bus; bolted three-phase terminal fault on
# [1.0, 1.1) s; 12 s, long enough for the slow runaways of a fault near its critical clearing
# time to show (docs/studies.md). With example 1's own connection (terminals on the infinite bus)
# a terminal fault of 3 s is still survived: no CCT to study there.
scenario:
  name: example1_weak_grid
  network: ../networks/infinite_bus_xe02.yaml
  duration_s: 12.0
  devices:
    - {name: wt01, bus: gen, model: two_inertia, turbine: ../turbines/windpact_break50.yaml,
       generator: ../generators/ig_1p68.yaml, wind_mps: 15.0}
  events:
    - {kind: apply_fault, target: gen, at_s: 1.0, duration_s: 0.1, r_pu: 0.0, x_pu: 0.0}
