# PROPOSED 1.68 MVA squirrel-cage induction generator (docs/model.md 9.4): pu on 1.68 MVA.
# Derived: X = 3.890, X' = 0.1779, T0' = 0.992 s; generator rotor H = 0.561 s (inside H2).
generator:
  rated_mva: 1.68
  rated_kv: 0.69
  pole_pairs: 2
  rs_pu: 0.0048
  xs_pu: 0.090
  xm_pu: 3.80
  rr_pu: 0.0104
  xr_pu: 0.090
  rotor_inertia_kgm2: 53.036   # WindPACT GenIner, high-speed shaft
