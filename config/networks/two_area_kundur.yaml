# Kundur's textbook two-area system, Example 12.6 of P. Kundur, "Power System Stability and
# Control", McGraw-Hill 1994 (docs/model.md 10): kept as its own case for the checks against the
# textbook, named as such. 100 MVA, 230 kV; lines r = 0.0001, x = 0.001, b = 0.00175 pu/km (25 km
# generator-side links, 10 km, 2 x 110 km double-circuit tie); step-up transformers j0.15 on
# 900 MVA (j0.0167 on 100 MVA); G1, G2, G4 PV at 700 MW, G3 the swing bus at 1.03 pu, -6.8 deg;
# loads 967 + j100 MVA (capacitor 200 Mvar) at Kundur bus 7 = PST 3 and 1767 + j100 MVA
# (capacitor 350 Mvar) at Kundur bus 9 = PST 13, constant impedance. Machines: textbook dynamic
# data (r_a 0.0025, H 6.5 / 6.175 s) WITHOUT the textbook's saturation (A_sat 0.015, B_sat 9.6,
# psi_T1 0.9, not modelled) and with constant field voltage and mechanical power (Table E12.3
# case). PST bus numbers (Kundur: 1, 2, 11, 12 = G1-G4; 10, 20 = 5, 6; 3 = 7; 101 = 8; 13 = 9;
# 120, 110 = 10, 11).
# Published power flow: G1 700 MW 185 Mvar 1.03 pu 20.2 deg; G2 700 MW 235 Mvar 1.01 pu 10.5 deg;
# G3 719 MW 176 Mvar 1.03 pu -6.8 deg; G4 700 MW 202 Mvar 1.01 pu -17.0 deg.
# Table E12.3 (constant field voltage): -0.111 +/- j3.430 (inter-area), -0.492 +/- j6.820 and
# -0.506 +/- j7.020 (local).
definitions: &kundur
  mva: 900.0
  xl_pu: 0.2
  ra_pu: 0.0025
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
network:
  name: two_area_kundur
  buses:
    - {id: "1", name: G1, base_kv: 20.0, type: pv, v_pu: 1.03, p_gen_pu: 7.00}
    - {id: "2", name: G2, base_kv: 20.0, type: pv, v_pu: 1.01, p_gen_pu: 7.00}
    - {id: "11", name: G3, base_kv: 20.0, type: swing, v_pu: 1.03, angle_deg: -6.8}
    - {id: "12", name: G4, base_kv: 20.0, type: pv, v_pu: 1.01, p_gen_pu: 7.00}
    - {id: "10", name: Kundur 5, base_kv: 230.0}
    - {id: "20", name: Kundur 6, base_kv: 230.0}
    - {id: "3", name: Kundur 7 (load 1), base_kv: 230.0}
    - {id: "101", name: Kundur 8, base_kv: 230.0}
    - {id: "13", name: Kundur 9 (load 2), base_kv: 230.0}
    - {id: "120", name: Kundur 10, base_kv: 230.0}
    - {id: "110", name: Kundur 11, base_kv: 230.0}
  branches:
    - {id: "T1", from_bus: "1", to_bus: "10", r_pu: 0.0, x_pu: 0.016667}
    - {id: "T2", from_bus: "2", to_bus: "20", r_pu: 0.0, x_pu: 0.016667}
    - {id: "T3", from_bus: "11", to_bus: "110", r_pu: 0.0, x_pu: 0.016667}
    - {id: "T4", from_bus: "12", to_bus: "120", r_pu: 0.0, x_pu: 0.016667}
    - {id: "L10-20", from_bus: "10", to_bus: "20", r_pu: 0.0025, x_pu: 0.025, b_pu: 0.04375}
    - {id: "L110-120", from_bus: "110", to_bus: "120", r_pu: 0.0025, x_pu: 0.025, b_pu: 0.04375}
    - {id: "L20-3", from_bus: "20", to_bus: "3", r_pu: 0.001, x_pu: 0.01, b_pu: 0.0175}
    - {id: "L120-13", from_bus: "120", to_bus: "13", r_pu: 0.001, x_pu: 0.01, b_pu: 0.0175}
    - {id: "L3-101a", from_bus: "3", to_bus: "101", r_pu: 0.011, x_pu: 0.11, b_pu: 0.1925}
    - {id: "L3-101b", from_bus: "3", to_bus: "101", r_pu: 0.011, x_pu: 0.11, b_pu: 0.1925}
    - {id: "L101-13a", from_bus: "101", to_bus: "13", r_pu: 0.011, x_pu: 0.11, b_pu: 0.1925}
    - {id: "L101-13b", from_bus: "101", to_bus: "13", r_pu: 0.011, x_pu: 0.11, b_pu: 0.1925}
  shunts:
    - {id: C7, bus: "3", b_pu: 2.00}
    - {id: C9, bus: "13", b_pu: 3.50}
  loads:
    - {id: L7, bus: "3", p_pu: 9.67, q_pu: 1.0}
    - {id: L9, bus: "13", p_pu: 17.67, q_pu: 1.0}
  machines:
    - {<<: *kundur, name: G1, bus: "1"}
    - {<<: *kundur, name: G2, bus: "2"}
    - {<<: *kundur, name: G3, bus: "11", h_s: 6.175}
    - {<<: *kundur, name: G4, bus: "12", h_s: 6.175}
