# Example 1/2 (docs/model.md 10): the generator terminals directly on a 1.0 pu, 60 Hz infinite bus.
network:
  name: infinite_bus
  buses:
    - {id: "1", name: infinite bus and generator terminals, base_kv: 0.69, type: infinite, v_pu: 1.0}
