# The paper's Fig. 7 test system (docs/model.md 10, PROPOSED reconstruction): the PST two-area base
# case plus a 69 kV double circuit to the wind park's 34.5 kV collector bus 17. The paper's
# "P 17->16" is the from-end flow of branch T17-16. Turbines attach at bus 17 through their own
# feeders (fig7_one_turbine.yaml, fig7_park21.yaml). 100 MVA base.
network:
  name: fig7
  base: two_area_book.yaml
  buses:
    - {id: "15", name: 69 kV substation, base_kv: 69.0}
    - {id: "16", name: 69 kV park end, base_kv: 69.0}
    - {id: "17", name: park collector, base_kv: 34.5}
  branches:
    - {id: "T3-15", from_bus: "3", to_bus: "15", r_pu: 0.0, x_pu: 0.080}          # 230/69 kV, 100 MVA, 8 %
    - {id: "L15-16_1", from_bus: "15", to_bus: "16", r_pu: 0.0504, x_pu: 0.2016, b_pu: 0.0032}  # 20 km, circuit 1
    - {id: "L15-16_2", from_bus: "15", to_bus: "16", r_pu: 0.0504, x_pu: 0.2016, b_pu: 0.0032}  # 20 km, circuit 2
    - {id: "T17-16", from_bus: "17", to_bus: "16", r_pu: 0.0, x_pu: 0.200}         # 69/34.5 kV park transformer, 40 MVA, 8 %
