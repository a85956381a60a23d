# Grid protection of a fixed-speed (IEC 61400-27-1 Type 1) turbine: two definite-time
# under-voltage stages, an over-voltage stage, frequency, its rate of change and rotor
# over-speed; the breaker opens breaker_s after a trip signal (docs/protection.md).
protection:
  name: type1_undervoltage
  breaker_s: 0.05
  brake_pu: 0.0
  frequency_window_s: 0.1
  frequency_block_pu: 0.2
  relays:
    - {name: uv1, quantity: voltage_pu, trips: below, level: 0.8, delay_s: 0.5}
    - {name: uv2, quantity: voltage_pu, trips: below, level: 0.3, delay_s: 0.1}
    - {name: ov1, quantity: voltage_pu, trips: above, level: 1.1, delay_s: 0.5}
    - {name: uf1, quantity: frequency_hz, trips: below, level: 57.5, delay_s: 0.2}
    - {name: of1, quantity: frequency_hz, trips: above, level: 62.5, delay_s: 0.2}
    - {name: rocof1, quantity: rocof_hz_per_s, trips: above, level: 5.0, delay_s: 0.5}
    - {name: os1, quantity: speed_pu, trips: above, level: 1.1, delay_s: 0.1}
