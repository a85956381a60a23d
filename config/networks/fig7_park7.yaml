# 7 turbines at buses 1701-1707 (0.69 kV) on the Fig. 7 system (docs/model.md 10), each through
# its pad-mount transformer (0.5714 + j3.4286 pu) in series with a 34.5 kV line of l km
# (0.0168 l + j0.0336 l pu on 100 MVA): turbines 1-7 l = 1 km, 8-14 l = 2 km, 15-21 l = 3 km.
# One branch per turbine (feeder + pad-mount, no line charging). Written by scripts/make_park_cases.py.
network:
  name: fig7_park7
  base: fig7.yaml
  buses:
    - {id: "1701", name: turbine 01 terminals, base_kv: 0.69}
    - {id: "1702", name: turbine 02 terminals, base_kv: 0.69}
    - {id: "1703", name: turbine 03 terminals, base_kv: 0.69}
    - {id: "1704", name: turbine 04 terminals, base_kv: 0.69}
    - {id: "1705", name: turbine 05 terminals, base_kv: 0.69}
    - {id: "1706", name: turbine 06 terminals, base_kv: 0.69}
    - {id: "1707", name: turbine 07 terminals, base_kv: 0.69}
  branches:
    - {id: "F1701", from_bus: "1701", to_bus: "17", r_pu: 0.5882, x_pu: 3.4622}   # 1 km
    - {id: "F1702", from_bus: "1702", to_bus: "17", r_pu: 0.5882, x_pu: 3.4622}   # 1 km
    - {id: "F1703", from_bus: "1703", to_bus: "17", r_pu: 0.5882, x_pu: 3.4622}   # 1 km
    - {id: "F1704", from_bus: "1704", to_bus: "17", r_pu: 0.5882, x_pu: 3.4622}   # 1 km
    - {id: "F1705", from_bus: "1705", to_bus: "17", r_pu: 0.5882, x_pu: 3.4622}   # 1 km
    - {id: "F1706", from_bus: "1706", to_bus: "17", r_pu: 0.5882, x_pu: 3.4622}   # 1 km
    - {id: "F1707", from_bus: "1707", to_bus: "17", r_pu: 0.5882, x_pu: 3.4622}   # 1 km
