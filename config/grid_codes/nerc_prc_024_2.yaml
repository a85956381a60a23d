# North America, NERC PRC-024-2 (Generator Frequency and Voltage Protective Relay Settings),
# Attachment 2, the voltage ride-through "no trip zone" at the point of interconnection, drawn
# against the time since the fault's start: a generator's voltage protection may not trip while
# the voltage stays above 0 pu for the first 0.15 s, 0.45 pu to 0.3 s, 0.65 pu to 2 s and 0.75 pu
# to 3 s (0.9 pu and up is continuous operation, not part of the curve), nor below 1.2 pu for
# 0.2 s, 1.175 pu to 0.5 s, 1.15 pu to 1 s and 1.1 pu after.
grid_code:
  name: nerc_prc_024_2
  source: "NERC PRC-024-2, Attachment 2 (voltage ride-through time duration curve)"
  low_time_s: [0.0, 0.15, 0.15, 0.3, 0.3, 2.0, 2.0, 3.0]
  low_v_pu: [0.0, 0.0, 0.45, 0.45, 0.65, 0.65, 0.75, 0.75]
  high_time_s: [0.0, 0.2, 0.2, 0.5, 0.5, 1.0, 1.0, 3.0]
  high_v_pu: [1.2, 1.2, 1.175, 1.175, 1.15, 1.15, 1.1, 1.1]
