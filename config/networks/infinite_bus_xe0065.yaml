# One turbine behind a pure reactance X_e = 0.065 pu on its 1.68 MVA base (= 3.869 pu on 100 MVA)
# from a 1.0 pu infinite bus: the Fig. 7 network seen from one turbine (docs/model.md 10 and 12).
network:
  name: infinite_bus_xe0065
  buses:
    - {id: "inf", name: infinite bus, base_kv: 0.69, type: infinite, v_pu: 1.0}
    - {id: "gen", name: generator terminals, base_kv: 0.69, type: pq}
  branches:
    - {id: "xe", from_bus: "inf", to_bus: "gen", r_pu: 0.0, x_pu: 3.869047619047619}
