# Example 4 (paper Figs. 9-10, docs/model.md 10): the 126th-order detailed park: 21 two-inertia
# turbines (50 % break point) at buses 1701-1721 of the Fig. 7 system: 1-7 at 14 m/s on 1 km
# feeders, 8-14 at 11 m/s on 2 km, 15-21 at 8 m/s on 3 km; the bus-15 fault of example 3; 10 s.
# Written by scripts/make_park_cases.py.
scenario:
  name: example4_detailed
  network: ../networks/fig7_park21.yaml
  duration_s: 10.0
  devices:
    - {name: wt01, bus: "1701", model: two_inertia, turbine: ../turbines/windpact_break50.yaml,
       generator: ../generators/ig_1p68.yaml, wind_mps: 14.0}
    - {name: wt02, bus: "1702", model: two_inertia, turbine: ../turbines/windpact_break50.yaml,
       generator: ../generators/ig_1p68.yaml, wind_mps: 14.0}
    - {name: wt03, bus: "1703", model: two_inertia, turbine: ../turbines/windpact_break50.yaml,
       generator: ../generators/ig_1p68.yaml, wind_mps: 14.0}
    - {name: wt04, bus: "1704", model: two_inertia, turbine: ../turbines/windpact_break50.yaml,
       generator: ../generators/ig_1p68.yaml, wind_mps: 14.0}
    - {name: wt05, bus: "1705", model: two_inertia, turbine: ../turbines/windpact_break50.yaml,
       generator: ../generators/ig_1p68.yaml, wind_mps: 14.0}
    - {name: wt06, bus: "1706", model: two_inertia, turbine: ../turbines/windpact_break50.yaml,
       generator: ../generators/ig_1p68.yaml, wind_mps: 14.0}
    - {name: wt07, bus: "1707", model: two_inertia, turbine: ../turbines/windpact_break50.yaml,
       generator: ../generators/ig_1p68.yaml, wind_mps: 14.0}
    - {name: wt08, bus: "1708", model: two_inertia, turbine: ../turbines/windpact_break50.yaml,
       generator: ../generators/ig_1p68.yaml, wind_mps: 11.0}
    - {name: wt09, bus: "1709", model: two_inertia, turbine: ../turbines/windpact_break50.yaml,
       generator: ../generators/ig_1p68.yaml, wind_mps: 11.0}
    - {name: wt10, bus: "1710", model: two_inertia, turbine: ../turbines/windpact_break50.yaml,
       generator: ../generators/ig_1p68.yaml, wind_mps: 11.0}
    - {name: wt11, bus: "1711", model: two_inertia, turbine: ../turbines/windpact_break50.yaml,
       generator: ../generators/ig_1p68.yaml, wind_mps: 11.0}
    - {name: wt12, bus: "1712", model: two_inertia, turbine: ../turbines/windpact_break50.yaml,
       generator: ../generators/ig_1p68.yaml, wind_mps: 11.0}
    - {name: wt13, bus: "1713", model: two_inertia, turbine: ../turbines/windpact_break50.yaml,
       generator: ../generators/ig_1p68.yaml, wind_mps: 11.0}
    - {name: wt14, bus: "1714", model: two_inertia, turbine: ../turbines/windpact_break50.yaml,
       generator: ../generators/ig_1p68.yaml, wind_mps: 11.0}
    - {name: wt15, bus: "1715", model: two_inertia, turbine: ../turbines/windpact_break50.yaml,
       generator: ../generators/ig_1p68.yaml, wind_mps: 8.0}
    - {name: wt16, bus: "1716", model: two_inertia, turbine: ../turbines/windpact_break50.yaml,
       generator: ../generators/ig_1p68.yaml, wind_mps: 8.0}
    - {name: wt17, bus: "1717", model: two_inertia, turbine: ../turbines/windpact_break50.yaml,
       generator: ../generators/ig_1p68.yaml, wind_mps: 8.0}
    - {name: wt18, bus: "1718", model: two_inertia, turbine: ../turbines/windpact_break50.yaml,
       generator: ../generators/ig_1p68.yaml, wind_mps: 8.0}
    - {name: wt19, bus: "1719", model: two_inertia, turbine: ../turbines/windpact_break50.yaml,
       generator: ../generators/ig_1p68.yaml, wind_mps: 8.0}
    - {name: wt20, bus: "1720", model: two_inertia, turbine: ../turbines/windpact_break50.yaml,
       generator: ../generators/ig_1p68.yaml, wind_mps: 8.0}
    - {name: wt21, bus: "1721", model: two_inertia, turbine: ../turbines/windpact_break50.yaml,
       generator: ../generators/ig_1p68.yaml, wind_mps: 8.0}
  events:
    - {kind: apply_fault, target: "15", at_s: 1.0, r_pu: 0.0, x_pu: 0.0}
    - {kind: clear_fault, target: "15", at_cycles: 65}
    - {kind: trip_branch, target: L15-16_1, at_cycles: 65}
