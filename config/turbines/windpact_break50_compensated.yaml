# The turbine of config/turbines/windpact_break50.yaml with no-load compensation: 400 kvar of
# capacitors at its generator terminals (docs/protection.md), just under the generator's
# magnetising reactive power at 1 pu, 1 / (X_s + X_m) = 0.257 pu of 1.68 MVA = 432 kvar
# (config/generators/ig_1p68.yaml), as no-load compensation is sized.
turbine:
  name: windpact_break50_compensated
  n_blades: 3
  blade_length_m: 31.7
  hub_radius_m: 1.75
  rated_speed_rpm: 18.2
  air_density_kg_m3: 1.225
  capacitor_kvar: 400.0
  cp_table:
    tip_speed_ratio: [3.0, 3.98, 4.25, 4.55, 4.90, 5.31, 5.80, 6.375, 7.08, 7.97, 9.10, 10.6, 12.75, 15.0]
    cp: [0.100, 0.174, 0.2064, 0.243, 0.280, 0.320, 0.360, 0.400, 0.430, 0.440, 0.420, 0.360, 0.250, 0.120]
  drive_train_physical:
    blade_csv: windpact_1p5mw_blade.csv
    break_fraction: 0.5
    hub_inertia_kgm2: 34600.0      # WindPACT HubIner
    gearbox_inertia_kgm2: 0.0      # not in WindPACT data
    blade_damping_nms_per_rad: 0.0 # paper: "assumed to be zero"
    stiffness_from_frequency:
      first_mode_hz: 4.0           # eq. (2); the paper's Prony result on the FE model
