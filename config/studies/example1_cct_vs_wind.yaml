# Example 1's turbine (docs/model.md 10: one 1.68 MVA turbine, 50 % break point) behind a weak
# connection (X_e = 0.2 pu, config/scenarios/example1_weak_grid.yaml): the critical clearing time
# of its bolted terminal fault at 1 s against the wind, 8 to 15 m/s, for the two-inertia turbine
# and its one-inertia reduction (docs/studies.md).
#   wind-emulator sweep config/studies/example1_cct_vs_wind.yaml --out DIR
study:
  name: example1_cct_vs_wind
  description: CCT of a terminal fault of example 1's turbine on a weak connection against wind speed, two-inertia and one-inertia
  scenario: ../scenarios/example1_weak_grid.yaml
  grid:
    - {path: model, values: [two_inertia, one_inertia]}
    - {path: "devices[*].wind_mps", name: wind_mps, values: [8.0, 9.0, 10.0, 11.0, 12.0, 13.0, 14.0, 15.0]}
  compute: [outcome, cct, first_swing, min_voltage, settling, modes]
  signals: [wt01.generator_speed_pu]
  cct: {tolerance_s: 0.001, max_duration_s: 1.0}
  plots:
    - {x: wind_mps, y: cct_stable_s, by: model}
