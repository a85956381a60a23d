# Equivalent induction generator of group 1 of example4_detailed (paper Sec. V.B; docs/model.md 7.3):
# weighted admittance averaging of the stator, magnetising and rotor (s = 1) branches of 21 devices,
# weights = rated MVA / S_eq, S_eq = 35.28 MVA. pu on the device base n_turbines x rated_mva = S_eq;
# rated_mva is the mean rating; the rotor inertia (mean) is informational, it is inside H2.
# Written by: wind-emulator equivalent example4_detailed.yaml -o example4_equivalent.yaml
generator:
  rated_mva: 1.6800000000000002
  rated_kv: 0.69
  pole_pairs: 2
  rs_pu: 0.004800000000000001
  xs_pu: 0.09000000000000002
  xm_pu: 3.8000000000000003
  rr_pu: 0.0104
  xr_pu: 0.09
  rotor_inertia_kgm2: 53.036000000000016
