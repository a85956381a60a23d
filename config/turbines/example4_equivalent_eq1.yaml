# Equivalent turbine of group 1 of example4_detailed (paper Sec. V.A; docs/model.md 7.1-7.2):
# 21 devices, 21 turbines (wt01, wt02, wt03, wt04, wt05, ... wt21 (21 devices)).
# Eq. (7), reflected through N_g = 197.802: J1 = 303.781 kg m^2 (sum per blade tip), J2 = 760.681 kg m^2,
# K = 87297.2 N m/rad_e, D = 0 N m s/rad_e; below in pu on S_eq = 35.28 MVA (= the device base).
# Eq. (8): constant Cp_eq = 0.347677 and the mean swept area per turbine, so that at v_eq = 10.9564 m/s
# the device delivers the members' summed P_aero = 20.6752 MW. Radius and blade length only set the area.
# Written by: wind-emulator equivalent example4_detailed.yaml -o example4_equivalent.yaml
turbine:
  name: example4_equivalent_eq1
  n_blades: 3
  blade_length_m: 31.699999999999996
  hub_radius_m: 1.75
  rated_speed_rpm: 18.2
  air_density_kg_m3: 1.2249999999999999
  cp_table:
    tip_speed_ratio: [0.0, 30.0]
    cp: [0.3476769217873219, 0.3476769217873219]
  drive_train_pu:
    h1_s: 1.8356302633599715
    h2_s: 1.5321676860975817
    k_pu: 2.798492040021661
    d_pu: 0.0
