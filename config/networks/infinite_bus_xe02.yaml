# One turbine behind a pure reactance X_e = 0.2 pu on its 1.68 MVA base (= 11.905 pu on 100 MVA)
# from a 1.0 pu infinite bus: a weak connection (short-circuit ratio 5 at the terminals), on which
# a terminal fault has a critical clearing time (docs/studies.md).
network:
  name: infinite_bus_xe02
  buses:
    - {id: "inf", name: infinite bus, base_kv: 0.69, type: infinite, v_pu: 1.0}
    - {id: "gen", name: generator terminals, base_kv: 0.69, type: pq}
  branches:
    - {id: "xe", from_bus: "inf", to_bus: "gen", r_pu: 0.0, x_pu: 11.904761904761905}
