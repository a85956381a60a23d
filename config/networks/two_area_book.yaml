# The PST two-area system (Kundur Example 12.6 as PST codes it) in the version of the book
# "Power System Oscillations" (Rogers, Elliott, Trudnowski, Wilches-Bernal, Osipov, Chow, 2nd ed.,
# Springer 2025), data/chapter3/cases/d2asbeg.m: four 900 MVA subtransient machines (no
# saturation) with type-0 exciters and tg governors, no PSS (docs/model.md section 10, PROPOSED base
# case of the paper's Fig. 7 system). 100 MVA base. Bus 101 is a PV bus with no machine
# (P = 0, Q in [0, 2] pu): its solved Q becomes a constant-impedance capacitor for the dynamics.
# Loads: P 50 % constant current + 50 % constant impedance, Q constant impedance.
# Published power flow (docs/model.md 10): G1 7.0721 + j1.5166, G2 7.00 + j1.5001, G3 7.16 + j1.5363,
# G4 7.00 + j1.4978 pu; Q(101) 0.9859; |V| 3: 0.9862, 13: 0.9866, 4: 0.9799, 14: 0.9774;
# generator bus angles 18.5, 8.653, -6.632, -16.690 deg.
definitions: &machine
  mva: 900.0
  xl_pu: 0.2
  ra_pu: 0.0
  xd_pu: 1.8
  xd_tr_pu: 0.30
  xd_st_pu: 0.25
  td0_tr_s: 8.0
  td0_st_s: 0.03
  xq_pu: 1.7
  xq_tr_pu: 0.55
  xq_st_pu: 0.25
  tq0_tr_s: 0.4
  tq0_st_s: 0.05
  h_s: 6.5
  d_pu: 0.0
  exciter: {tr_s: 0.01, ka: 200.0, ta_s: 0.05, efd_max_pu: 5.0, efd_min_pu: -5.0}
  governor: {r_inv_pu: 25.0, tmax_pu: 1.0, ts_s: 0.1, tc_s: 0.5, t3_s: 0.0, t4_s: 1.25, t5_s: 5.0}
network:
  name: two_area_book
  buses:
    - {id: "1", name: G1, base_kv: 20.0, type: swing, v_pu: 1.03, angle_deg: 18.5}
    - {id: "2", name: G2, base_kv: 20.0, type: pv, v_pu: 1.01, p_gen_pu: 7.00}
    - {id: "3", name: area 1 load side, base_kv: 230.0}
    - {id: "4", name: area 1 load, base_kv: 230.0}
    - {id: "10", name: G1 high side, base_kv: 230.0}
    - {id: "11", name: G3, base_kv: 20.0, type: pv, v_pu: 1.03, p_gen_pu: 7.16}
    - {id: "12", name: G4, base_kv: 20.0, type: pv, v_pu: 1.01, p_gen_pu: 7.00}
    - {id: "13", name: area 2 load side, base_kv: 230.0}
    - {id: "14", name: area 2 load, base_kv: 230.0}
    - {id: "20", name: G2 high side, base_kv: 230.0}
    - {id: "101", name: tie midpoint (voltage support), base_kv: 230.0, type: pv, v_pu: 1.00, p_gen_pu: 0.0, q_min_pu: 0.0, q_max_pu: 2.0}
    - {id: "110", name: G3 high side, base_kv: 230.0}
    - {id: "120", name: G4 high side, base_kv: 230.0}
  branches:
    - {id: "T1", from_bus: "1", to_bus: "10", r_pu: 0.0, x_pu: 0.0167}
    - {id: "T2", from_bus: "2", to_bus: "20", r_pu: 0.0, x_pu: 0.0167}
    - {id: "T3", from_bus: "11", to_bus: "110", r_pu: 0.0, x_pu: 0.0167}
    - {id: "T4", from_bus: "12", to_bus: "120", r_pu: 0.0, x_pu: 0.0167}
    - {id: "L10-20", from_bus: "10", to_bus: "20", r_pu: 0.0025, x_pu: 0.025, b_pu: 0.0437}
    - {id: "L110-120", from_bus: "110", to_bus: "120", r_pu: 0.0025, x_pu: 0.025, b_pu: 0.0437}
    - {id: "L20-3", from_bus: "20", to_bus: "3", r_pu: 0.001, x_pu: 0.01, b_pu: 0.0175}
    - {id: "L120-13", from_bus: "120", to_bus: "13", r_pu: 0.001, x_pu: 0.01, b_pu: 0.0175}
    - {id: "L3-101a", from_bus: "3", to_bus: "101", r_pu: 0.011, x_pu: 0.11, b_pu: 0.1925}
    - {id: "L3-101b", from_bus: "3", to_bus: "101", r_pu: 0.011, x_pu: 0.11, b_pu: 0.1925}
    - {id: "L101-13a", from_bus: "101", to_bus: "13", r_pu: 0.011, x_pu: 0.11, b_pu: 0.1925}
    - {id: "L101-13b", from_bus: "101", to_bus: "13", r_pu: 0.011, x_pu: 0.11, b_pu: 0.1925}
    - {id: "T3-4", from_bus: "3", to_bus: "4", r_pu: 0.0, x_pu: 0.005, ratio: 1.0}
    - {id: "T13-14", from_bus: "13", to_bus: "14", r_pu: 0.0, x_pu: 0.005, ratio: 1.0}
  shunts:
    - {id: C3, bus: "3", b_pu: 3.00}
    - {id: C13, bus: "13", b_pu: 5.00}
  loads:
    - {id: LD4, bus: "4", p_pu: 9.76, q_pu: 1.0, p_current_share: 0.5, p_impedance_share: 0.5, q_impedance_share: 1.0}
    - {id: LD14, bus: "14", p_pu: 17.65, q_pu: 1.0, p_current_share: 0.5, p_impedance_share: 0.5, q_impedance_share: 1.0}
  machines:
    - {<<: *machine, name: G1, bus: "1"}
    - {<<: *machine, name: G2, bus: "2"}
    - {<<: *machine, name: G3, bus: "11"}
    - {<<: *machine, name: G4, bus: "12"}
