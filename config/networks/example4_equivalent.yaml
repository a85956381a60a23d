# Network of the park equivalent example4_equivalent (docs/model.md 7.4): fig7_park21.yaml
# without the lumped turbines' terminal buses and feeders, with one bus and one branch per group:
#   F1700: 1700 -> 17, loss_preserving of the feeders of 21 devices, Z = 0.0320146 + j0.186669 pu (100 MVA)
# Written by: wind-emulator equivalent example4_detailed.yaml -o example4_equivalent.yaml
network:
  name: example4_equivalent
  base: fig7.yaml
  buses:
    - {id: "1700", base_kv: 0.69, name: "equivalent eq1 terminals"}
  branches:
    - {id: F1700, from_bus: "1700", to_bus: "17", r_pu: 0.032014559597524875, x_pu: 0.1866691262635505}
