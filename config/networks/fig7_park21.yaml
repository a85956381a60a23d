# 21 turbines at buses 1701-1721 (0.69 kV) on the Fig. 7 system (docs/model.md 10), each through
# its pad-mount transformer (0.5714 + j3.4286 pu) in series with a 34.5 kV line of l km
# (0.0168 l + j0.0336 l pu on 100 MVA): turbines 1-7 l = 1 km, 8-14 l = 2 km, 15-21 l = 3 km.
# One branch per turbine (feeder + pad-mount, no line charging). Written by scripts/make_park_cases.py.
network:
  name: fig7_park21
  base: fig7.yaml
  buses:
    - {id: "1701", name: turbine 01 terminals, base_kv: 0.69}
    - {id: "1702", name: turbine 02 terminals, base_kv: 0.69}
    - {id: "1703", name: turbine 03 terminals, base_kv: 0.69}
    - {id: "1704", name: turbine 04 terminals, base_kv: 0.69}
    - {id: "1705", name: turbine 05 terminals, base_kv: 0.69}
    - {id: "1706", name: turbine 06 terminals, base_kv: 0.69}
    - {id: "1707", name: turbine 07 terminals, base_kv: 0.69}
    - {id: "1708", name: turbine 08 terminals, base_kv: 0.69}
    - {id: "1709", name: turbine 09 terminals, base_kv: 0.69}
    - {id: "1710", name: turbine 10 terminals, base_kv: 0.69}
    - {id: "1711", name: turbine 11 terminals, base_kv: 0.69}
    - {id: "1712", name: turbine 12 terminals, base_kv: 0.69}
    - {id: "1713", name: turbine 13 terminals, base_kv: 0.69}
    - {id: "1714", name: turbine 14 terminals, base_kv: 0.69}
    - {id: "1715", name: turbine 15 terminals, base_kv: 0.69}
    - {id: "1716", name: turbine 16 terminals, base_kv: 0.69}
    - {id: "1717", name: turbine 17 terminals, base_kv: 0.69}
    - {id: "1718", name: turbine 18 terminals, base_kv: 0.69}
    - {id: "1719", name: turbine 19 terminals, base_kv: 0.69}
    - {id: "1720", name: turbine 20 terminals, base_kv: 0.69}
    - {id: "1721", name: turbine 21 terminals, base_kv: 0.69}
  branches:
    - {id: "F1701", from_bus: "1701", to_bus: "17", r_pu: 0.5882, x_pu: 3.4622}   # 1 km
    - {id: "F1702", from_bus: "1702", to_bus: "17", r_pu: 0.5882, x_pu: 3.4622}   # 1 km
    - {id: "F1703", from_bus: "1703", to_bus: "17", r_pu: 0.5882, x_pu: 3.4622}   # 1 km
    - {id: "F1704", from_bus: "1704", to_bus: "17", r_pu: 0.5882, x_pu: 3.4622}   # 1 km
    - {id: "F1705", from_bus: "1705", to_bus: "17", r_pu: 0.5882, x_pu: 3.4622}   # 1 km
    - {id: "F1706", from_bus: "1706", to_bus: "17", r_pu: 0.5882, x_pu: 3.4622}   # 1 km
    - {id: "F1707", from_bus: "1707", to_bus: "17", r_pu: 0.5882, x_pu: 3.4622}   # 1 km
    - {id: "F1708", from_bus: "1708", to_bus: "17", r_pu: 0.6050, x_pu: 3.4958}   # 2 km
    - {id: "F1709", from_bus: "1709", to_bus: "17", r_pu: 0.6050, x_pu: 3.4958}   # 2 km
    - {id: "F1710", from_bus: "1710", to_bus: "17", r_pu: 0.6050, x_pu: 3.4958}   # 2 km
    - {id: "F1711", from_bus: "1711", to_bus: "17", r_pu: 0.6050, x_pu: 3.4958}   # 2 km
    - {id: "F1712", from_bus: "1712", to_bus: "17", r_pu: 0.6050, x_pu: 3.4958}   # 2 km
    - {id: "F1713", from_bus: "1713", to_bus: "17", r_pu: 0.6050, x_pu: 3.4958}   # 2 km
    - {id: "F1714", from_bus: "1714", to_bus: "17", r_pu: 0.6050, x_pu: 3.4958}   # 2 km
    - {id: "F1715", from_bus: "1715", to_bus: "17", r_pu: 0.6218, x_pu: 3.5294}   # 3 km
    - {id: "F1716", from_bus: "1716", to_bus: "17", r_pu: 0.6218, x_pu: 3.5294}   # 3 km
    - {id: "F1717", from_bus: "1717", to_bus: "17", r_pu: 0.6218, x_pu: 3.5294}   # 3 km
    - {id: "F1718", from_bus: "1718", to_bus: "17", r_pu: 0.6218, x_pu: 3.5294}   # 3 km
    - {id: "F1719", from_bus: "1719", to_bus: "17", r_pu: 0.6218, x_pu: 3.5294}   # 3 km
    - {id: "F1720", from_bus: "1720", to_bus: "17", r_pu: 0.6218, x_pu: 3.5294}   # 3 km
    - {id: "F1721", from_bus: "1721", to_bus: "17", r_pu: 0.6218, x_pu: 3.5294}   # 3 km
