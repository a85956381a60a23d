# CALIBRATED variant of windpact_break50.yaml (docs/model.md 12, "calibration option"): every inertia
# scaled by 0.7 (H1 + H2 = 2.36 s instead of 3.37 s), stiffness unchanged, so that the modes move
# toward the paper's 4.5 / 2.0 Hz (two-inertia) and 2.4 Hz (one-inertia) of example 3. Not the
# default data: the paper's Appendix values are lost and this scaling has no physical source; it
# exists to show how far the default WindPACT-based data are from the paper and why.
# H1 = 0.7 x 1.8356 s, H2 = 0.7 x 1.5322 s, K_pu = 2.7985 pu/rad_e (eq. 2 at 4 Hz with the default
# inertias), D = 0; per unit on the 1.68 MVA generator.
turbine:
  name: windpact_break50_calibrated
  n_blades: 3
  blade_length_m: 31.7
  hub_radius_m: 1.75
  rated_speed_rpm: 18.2
  air_density_kg_m3: 1.225
  cp_table:
    tip_speed_ratio: [3.0, 3.98, 4.25, 4.55, 4.90, 5.31, 5.80, 6.375, 7.08, 7.97, 9.10, 10.6, 12.75, 15.0]
    cp: [0.100, 0.174, 0.2064, 0.243, 0.280, 0.320, 0.360, 0.400, 0.430, 0.440, 0.420, 0.360, 0.250, 0.120]
  drive_train_pu:
    h1_s: 1.28494
    h2_s: 1.07252
    k_pu: 2.79849
    d_pu: 0.0
