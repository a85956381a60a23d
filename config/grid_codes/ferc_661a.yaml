# US, FERC Order No. 661-A (Interconnection for Wind Energy, 18 CFR Part 35, December 12, 2005),
# Appendix G to the LGIA, low-voltage ride-through: a wind plant stays in service through a
# three-phase fault with normal clearing, up to 9 cycles (0.15 s) at a voltage as low as 0 V at
# the point of interconnection, and through the recovery above the curve of the Appendix's
# Figure 1 (0.15 pu to 0.625 s, then a straight line to 0.9 pu at 3 s). Below it the plant may
# trip. Points as drawn in that figure; check against the tariff in force.
grid_code:
  name: ferc_661a
  source: "FERC Order No. 661-A (2005), Appendix G, low voltage ride-through, Figure 1"
  low_time_s: [0.0, 0.15, 0.15, 0.625, 3.0]
  low_v_pu: [0.0, 0.0, 0.15, 0.15, 0.9]
