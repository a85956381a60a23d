# Example 3 (docs/model.md 10): one turbine at bus 18 (0.69 kV) on the Fig. 7 system through its
# 1.75 MVA, 1 % + j6 % pad-mount transformer (0.5714 + j3.4286 pu on 100 MVA) to bus 17.
network:
  name: fig7_one_turbine
  base: fig7.yaml
  buses:
    - {id: "18", name: turbine terminals, base_kv: 0.69}
  branches:
    - {id: "T18-17", from_bus: "18", to_bus: "17", r_pu: 0.5714, x_pu: 3.4286}
