# Example 4 (paper Figs. 9-10) with each turbine's grid protection (config/protection/
# type1_undervoltage.yaml) and no-load compensation (400 kvar, config/turbines/
# windpact_break50_compensated.yaml): the bus-15 fault of 5 cycles, 5 s. docs/protection_example4.md
# sweeps the fault's duration. Written by scripts/make_protection_doc.py.
scenario:
  name: example4_protection
  network: ../networks/fig7_park21.yaml
  duration_s: 5.0
  devices:
  - {name: wt01, bus: '1701', model: two_inertia, turbine: ../turbines/windpact_break50_compensated.yaml,
    generator: ../generators/ig_1p68.yaml, wind_mps: 14.0, protection: ../protection/type1_undervoltage.yaml}
  - {name: wt02, bus: '1702', model: two_inertia, turbine: ../turbines/windpact_break50_compensated.yaml,
    generator: ../generators/ig_1p68.yaml, wind_mps: 14.0, protection: ../protection/type1_undervoltage.yaml}
  - {name: wt03, bus: '1703', model: two_inertia, turbine: ../turbines/windpact_break50_compensated.yaml,
    generator: ../generators/ig_1p68.yaml, wind_mps: 14.0, protection: ../protection/type1_undervoltage.yaml}
  - {name: wt04, bus: '1704', model: two_inertia, turbine: ../turbines/windpact_break50_compensated.yaml,
    generator: ../generators/ig_1p68.yaml, wind_mps: 14.0, protection: ../protection/type1_undervoltage.yaml}
  - {name: wt05, bus: '1705', model: two_inertia, turbine: ../turbines/windpact_break50_compensated.yaml,
    generator: ../generators/ig_1p68.yaml, wind_mps: 14.0, protection: ../protection/type1_undervoltage.yaml}
  - {name: wt06, bus: '1706', model: two_inertia, turbine: ../turbines/windpact_break50_compensated.yaml,
    generator: ../generators/ig_1p68.yaml, wind_mps: 14.0, protection: ../protection/type1_undervoltage.yaml}
  - {name: wt07, bus: '1707', model: two_inertia, turbine: ../turbines/windpact_break50_compensated.yaml,
    generator: ../generators/ig_1p68.yaml, wind_mps: 14.0, protection: ../protection/type1_undervoltage.yaml}
  - {name: wt08, bus: '1708', model: two_inertia, turbine: ../turbines/windpact_break50_compensated.yaml,
    generator: ../generators/ig_1p68.yaml, wind_mps: 11.0, protection: ../protection/type1_undervoltage.yaml}
  - {name: wt09, bus: '1709', model: two_inertia, turbine: ../turbines/windpact_break50_compensated.yaml,
    generator: ../generators/ig_1p68.yaml, wind_mps: 11.0, protection: ../protection/type1_undervoltage.yaml}
  - {name: wt10, bus: '1710', model: two_inertia, turbine: ../turbines/windpact_break50_compensated.yaml,
    generator: ../generators/ig_1p68.yaml, wind_mps: 11.0, protection: ../protection/type1_undervoltage.yaml}
  - {name: wt11, bus: '1711', model: two_inertia, turbine: ../turbines/windpact_break50_compensated.yaml,
    generator: ../generators/ig_1p68.yaml, wind_mps: 11.0, protection: ../protection/type1_undervoltage.yaml}
  - {name: wt12, bus: '1712', model: two_inertia, turbine: ../turbines/windpact_break50_compensated.yaml,
    generator: ../generators/ig_1p68.yaml, wind_mps: 11.0, protection: ../protection/type1_undervoltage.yaml}
  - {name: wt13, bus: '1713', model: two_inertia, turbine: ../turbines/windpact_break50_compensated.yaml,
    generator: ../generators/ig_1p68.yaml, wind_mps: 11.0, protection: ../protection/type1_undervoltage.yaml}
  - {name: wt14, bus: '1714', model: two_inertia, turbine: ../turbines/windpact_break50_compensated.yaml,
    generator: ../generators/ig_1p68.yaml, wind_mps: 11.0, protection: ../protection/type1_undervoltage.yaml}
  - {name: wt15, bus: '1715', model: two_inertia, turbine: ../turbines/windpact_break50_compensated.yaml,
    generator: ../generators/ig_1p68.yaml, wind_mps: 8.0, protection: ../protection/type1_undervoltage.yaml}
  - {name: wt16, bus: '1716', model: two_inertia, turbine: ../turbines/windpact_break50_compensated.yaml,
    generator: ../generators/ig_1p68.yaml, wind_mps: 8.0, protection: ../protection/type1_undervoltage.yaml}
  - {name: wt17, bus: '1717', model: two_inertia, turbine: ../turbines/windpact_break50_compensated.yaml,
    generator: ../generators/ig_1p68.yaml, wind_mps: 8.0, protection: ../protection/type1_undervoltage.yaml}
  - {name: wt18, bus: '1718', model: two_inertia, turbine: ../turbines/windpact_break50_compensated.yaml,
    generator: ../generators/ig_1p68.yaml, wind_mps: 8.0, protection: ../protection/type1_undervoltage.yaml}
  - {name: wt19, bus: '1719', model: two_inertia, turbine: ../turbines/windpact_break50_compensated.yaml,
    generator: ../generators/ig_1p68.yaml, wind_mps: 8.0, protection: ../protection/type1_undervoltage.yaml}
  - {name: wt20, bus: '1720', model: two_inertia, turbine: ../turbines/windpact_break50_compensated.yaml,
    generator: ../generators/ig_1p68.yaml, wind_mps: 8.0, protection: ../protection/type1_undervoltage.yaml}
  - {name: wt21, bus: '1721', model: two_inertia, turbine: ../turbines/windpact_break50_compensated.yaml,
    generator: ../generators/ig_1p68.yaml, wind_mps: 8.0, protection: ../protection/type1_undervoltage.yaml}
  events:
  - {kind: apply_fault, target: '15', at_s: 1.0, r_pu: 0.0, x_pu: 0.0}
  - {kind: clear_fault, target: '15', at_cycles: 65}
  - {kind: trip_branch, target: L15-16_1, at_cycles: 65}
