# The paper's comparison as a study (docs/studies.md): the Fig. 7 system with example 4's park of
# 21 turbines (config/scenarios/example4_detailed.yaml), every turbine at the same wind; the
# critical clearing time of the bus-15 fault (cleared with line 15-16 opened) against that wind,
# for the detailed two-inertia park, the same park of one-inertia turbines, and its Section-V
# equivalent (one two-inertia machine, `wind-emulator equivalent`). Runs of 15 s, not the
# scenario's 10 s: near its CCT a case may run away slowly, and a run too short to tell
# ("undecided") counts as not survived.
#   wind-emulator sweep config/studies/fig7_cct_vs_wind.yaml --out DIR
study:
  name: fig7_cct_vs_wind
  description: CCT of the bus-15 fault against park wind speed, detailed two-inertia, one-inertia and equivalent
  scenario: ../scenarios/example4_detailed.yaml
  grid:
    - {path: model, values: [two_inertia, one_inertia, equivalent]}
    - {path: "devices[*].wind_mps", name: wind_mps, values: [8.0, 10.0, 12.0, 14.0, 15.0]}
    - {path: duration_s, values: [15.0]}
  compute: [outcome, cct, min_voltage]
  cct: {tolerance_s: 0.001, max_duration_s: 1.0}
  plots:
    - {x: wind_mps, y: cct_stable_s, by: model}
