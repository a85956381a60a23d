# Park equivalent of example4_detailed.yaml (paper Sec. V, eq. (7)-(8); docs/model.md 7),
# grouping by mechanical mode on an infinite bus (paper's w_n), tolerance 2 %; collector: loss_preserving. Written by
#   wind-emulator equivalent example4_detailed.yaml -o example4_equivalent.yaml
# Do not edit: regenerate with that command. Each group of turbines with the same mechanical
# natural frequency is one device: n_turbines = members' turbines, generator rating S_eq / n,
# every pu value on S_eq; drive train = eq. (7) sums; one wind v_eq with a constant Cp_eq giving
# the summed P_aero (eq. 8; a set_wind on the equivalent scales it as v^3); generator by
# weighted admittance averaging; feeders replaced by one branch per group.
#
# group 1 -> device eq1 at bus 1700: 21 devices, 21 turbines, S_eq = 35.28 MVA (21 x 1.68)
#   grouping frequency of the members 4.8757-4.9149 Hz (spread 0.80 %); of the equivalent 4.9005 Hz
#   turbine, eq. (7): J1, J2, K, D summed with N = 3, N_g = 197.802: H1 = 1.83563 s, H2 = 1.53217 s, K_pu = 2.79849, D_pu = 0 (on S_eq)
#   wind, eq. (8): P_aero = sum of the members' = 20.6752 MW; A_eq = 73817.9 m^2, Cp_eq = 0.347677 (held), v_eq = 10.9564 m/s
#   generator, docs/model.md 7.3 (admittances averaged, weights S_i / S_eq): R_s 0.0048, X_s 0.09, X_m 3.8, R_r 0.0104, X_r 0.09 pu on S_eq
#   collector: branch F1700 1700 -> 17, Z = 0.0320146 + j0.186669 pu (100 MVA), replacing 21 feeder branches
#   members: wt01, wt02, wt03, wt04, wt05, wt06, wt07, wt08, wt09, wt10, wt11, wt12, wt13,
#            wt14, wt15, wt16, wt17, wt18, wt19, wt20, wt21
scenario:
  name: example4_equivalent
  network: ../networks/example4_equivalent.yaml
  duration_s: 10.0
  step_s: 0.004166666666666667
  description: "Park equivalent of example4_detailed (1 device)"
  devices:
    - {name: eq1, bus: "1700", model: two_inertia, n_turbines: 21, wind_mps: 10.956423293439688,
       turbine: ../turbines/example4_equivalent_eq1.yaml,
       generator: ../generators/example4_equivalent_eq1.yaml}
  events:
    - {kind: apply_fault, target: "15", at_s: 1.0}
    - {kind: clear_fault, target: "15", at_cycles: 65.0}
    - {kind: trip_branch, target: L15-16_1, at_cycles: 65.0}
