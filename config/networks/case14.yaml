# Network case imported by `wind-emulator import case14.m --machines classical`; edit freely, it is a plain network file.
# imported case14.m (MATPOWER case14 as ANDES 2.0.0 ships it) (MATPOWER (.m)): system base 100 MVA, frequency not given in the file
#   taken: 14 buses, 5 generators, 17 lines, 3 transformers, 11 loads, 1 shunts, 5 machines
#   dynamics: voltage sources 5 classical machines (G1, G2, G3, G6, G8)
#   converted (9):
#     - no system frequency in the format: 60 Hz taken
#     - BASE_KV = 0 (not given) at 14 bus(es) (1, 2, 3, 4, 5, 6, 7, 8, ...): written as 1 kV, a placeholder
#     - 11 load(s) PD + jQD: constant power in the power flow, the Load defaults (constant impedance) in the dynamics unless --loads says otherwise; set the shares in the YAML
#     - generator Q limits of the pv bus(es) 2, 3, 6 taken net of the bus's load Q: the power flow applies them to the net injection
#     - bus row 1 (bus 1): generator bus 1 without a dynamic model: a classical machine (--machines classical) with H = 5 s and x'_d = 0.3 pu on 100 MVA (typical data, not the plant's)
#     - bus row 2 (bus 2): generator bus 2 without a dynamic model: a classical machine (--machines classical) with H = 5 s and x'_d = 0.3 pu on 100 MVA (typical data, not the plant's)
#     - bus row 3 (bus 3): generator bus 3 without a dynamic model: a classical machine (--machines classical) with H = 5 s and x'_d = 0.3 pu on 100 MVA (typical data, not the plant's)
#     - bus row 6 (bus 6): generator bus 6 without a dynamic model: a classical machine (--machines classical) with H = 5 s and x'_d = 0.3 pu on 100 MVA (typical data, not the plant's)
#     - bus row 8 (bus 8): generator bus 8 without a dynamic model: a classical machine (--machines classical) with H = 5 s and x'_d = 0.3 pu on 100 MVA (typical data, not the plant's)
#   ignored (2):
#     - mpc.gencost: not part of the network case
#     - ratings (RATE_A-C), angle limits, P limits: not part of the network case; MBASE: only the machine base of --machines classical
network:
  name: case14
  base_mva: 100.0
  frequency_hz: 60.0
  buses:
    - {id: "1", base_kv: 1.0, type: swing, name: "Bus 1     HV", v_pu: 1.06}
    - {id: "2", base_kv: 1.0, type: pv, name: "Bus 2     HV", v_pu: 1.045, p_gen_pu: 0.4, q_min_pu: -0.527, q_max_pu: 0.373}
    - {id: "3", base_kv: 1.0, type: pv, name: "Bus 3     HV", v_pu: 1.01, q_min_pu: -0.19, q_max_pu: 0.21}
    - {id: "4", base_kv: 1.0, name: "Bus 4     HV"}
    - {id: "5", base_kv: 1.0, name: "Bus 5     HV"}
    - {id: "6", base_kv: 1.0, type: pv, name: "Bus 6     LV", v_pu: 1.07, q_min_pu: -0.135, q_max_pu: 0.165}
    - {id: "7", base_kv: 1.0, name: "Bus 7     ZV"}
    - {id: "8", base_kv: 1.0, type: pv, name: "Bus 8     TV", v_pu: 1.09, q_min_pu: -0.06, q_max_pu: 0.24}
    - {id: "9", base_kv: 1.0, name: "Bus 9     LV"}
    - {id: "10", base_kv: 1.0, name: "Bus 10    LV"}
    - {id: "11", base_kv: 1.0, name: "Bus 11    LV"}
    - {id: "12", base_kv: 1.0, name: "Bus 12    LV"}
    - {id: "13", base_kv: 1.0, name: "Bus 13    LV"}
    - {id: "14", base_kv: 1.0, name: "Bus 14    LV"}
  branches:
    - {id: L1-2, from_bus: "1", to_bus: "2", r_pu: 0.01938, x_pu: 0.05917, b_pu: 0.0528}
    - {id: L1-5, from_bus: "1", to_bus: "5", r_pu: 0.05403, x_pu: 0.22304, b_pu: 0.0492}
    - {id: L2-3, from_bus: "2", to_bus: "3", r_pu: 0.04699, x_pu: 0.19797, b_pu: 0.0438}
    - {id: L2-4, from_bus: "2", to_bus: "4", r_pu: 0.05811, x_pu: 0.17632, b_pu: 0.034}
    - {id: L2-5, from_bus: "2", to_bus: "5", r_pu: 0.05695, x_pu: 0.17388, b_pu: 0.0346}
    - {id: L3-4, from_bus: "3", to_bus: "4", r_pu: 0.06701, x_pu: 0.17103, b_pu: 0.0128}
    - {id: L4-5, from_bus: "4", to_bus: "5", r_pu: 0.01335, x_pu: 0.04211}
    - {id: T4-7, from_bus: "4", to_bus: "7", r_pu: 0.0, x_pu: 0.20912, ratio: 0.978}
    - {id: T4-9, from_bus: "4", to_bus: "9", r_pu: 0.0, x_pu: 0.55618, ratio: 0.969}
    - {id: T5-6, from_bus: "5", to_bus: "6", r_pu: 0.0, x_pu: 0.25202, ratio: 0.932}
    - {id: L6-11, from_bus: "6", to_bus: "11", r_pu: 0.09498, x_pu: 0.1989}
    - {id: L6-12, from_bus: "6", to_bus: "12", r_pu: 0.12291, x_pu: 0.25581}
    - {id: L6-13, from_bus: "6", to_bus: "13", r_pu: 0.06615, x_pu: 0.13027}
    - {id: L7-8, from_bus: "7", to_bus: "8", r_pu: 0.0, x_pu: 0.17615}
    - {id: L7-9, from_bus: "7", to_bus: "9", r_pu: 0.0, x_pu: 0.11001}
    - {id: L9-10, from_bus: "9", to_bus: "10", r_pu: 0.03181, x_pu: 0.0845}
    - {id: L9-14, from_bus: "9", to_bus: "14", r_pu: 0.12711, x_pu: 0.27038}
    - {id: L10-11, from_bus: "10", to_bus: "11", r_pu: 0.08205, x_pu: 0.19207}
    - {id: L12-13, from_bus: "12", to_bus: "13", r_pu: 0.22092, x_pu: 0.19988}
    - {id: L13-14, from_bus: "13", to_bus: "14", r_pu: 0.17093, x_pu: 0.34802}
  shunts:
    - {id: SH9, bus: "9", b_pu: 0.19}
  loads:
    - {id: LD2, bus: "2", p_pu: 0.217, q_pu: 0.127}
    - {id: LD3, bus: "3", p_pu: 0.9420000000000001, q_pu: 0.19}
    - {id: LD4, bus: "4", p_pu: 0.478, q_pu: -0.039}
    - {id: LD5, bus: "5", p_pu: 0.076, q_pu: 0.016}
    - {id: LD6, bus: "6", p_pu: 0.11199999999999999, q_pu: 0.075}
    - {id: LD9, bus: "9", p_pu: 0.295, q_pu: 0.166}
    - {id: LD10, bus: "10", p_pu: 0.09, q_pu: 0.057999999999999996}
    - {id: LD11, bus: "11", p_pu: 0.035, q_pu: 0.018000000000000002}
    - {id: LD12, bus: "12", p_pu: 0.061, q_pu: 0.016}
    - {id: LD13, bus: "13", p_pu: 0.135, q_pu: 0.057999999999999996}
    - {id: LD14, bus: "14", p_pu: 0.149, q_pu: 0.05}
  machines:
    - {name: G1, bus: "1", mva: 100.0, xl_pu: 0.0, ra_pu: 0.0, xd_pu: 0.3, xd_tr_pu: 0.3, xd_st_pu: 0.3, td0_tr_s: 1.0, td0_st_s: 1.0, xq_pu: 0.3, xq_tr_pu: 0.3, xq_st_pu: 0.3, tq0_tr_s: 1.0, tq0_st_s: 1.0, h_s: 5.0}
    - {name: G2, bus: "2", mva: 100.0, xl_pu: 0.0, ra_pu: 0.0, xd_pu: 0.3, xd_tr_pu: 0.3, xd_st_pu: 0.3, td0_tr_s: 1.0, td0_st_s: 1.0, xq_pu: 0.3, xq_tr_pu: 0.3, xq_st_pu: 0.3, tq0_tr_s: 1.0, tq0_st_s: 1.0, h_s: 5.0}
    - {name: G3, bus: "3", mva: 100.0, xl_pu: 0.0, ra_pu: 0.0, xd_pu: 0.3, xd_tr_pu: 0.3, xd_st_pu: 0.3, td0_tr_s: 1.0, td0_st_s: 1.0, xq_pu: 0.3, xq_tr_pu: 0.3, xq_st_pu: 0.3, tq0_tr_s: 1.0, tq0_st_s: 1.0, h_s: 5.0}
    - {name: G6, bus: "6", mva: 100.0, xl_pu: 0.0, ra_pu: 0.0, xd_pu: 0.3, xd_tr_pu: 0.3, xd_st_pu: 0.3, td0_tr_s: 1.0, td0_st_s: 1.0, xq_pu: 0.3, xq_tr_pu: 0.3, xq_st_pu: 0.3, tq0_tr_s: 1.0, tq0_st_s: 1.0, h_s: 5.0}
    - {name: G8, bus: "8", mva: 100.0, xl_pu: 0.0, ra_pu: 0.0, xd_pu: 0.3, xd_tr_pu: 0.3, xd_st_pu: 0.3, td0_tr_s: 1.0, td0_st_s: 1.0, xq_pu: 0.3, xq_tr_pu: 0.3, xq_st_pu: 0.3, tq0_tr_s: 1.0, tq0_st_s: 1.0, h_s: 5.0}
