"""The members' radial feeders (docs/model.md 7.4): the chain of branches from each device's terminal
bus to the bus where the feeders join, the collector bus, which the equivalent replaces by one branch."""
from dataclasses import dataclass

from wind_emulator.equivalent.errors import EquivalentError


@dataclass(frozen=True)
class Feeder:
    """A member's radial connection: branches from its terminal bus to the collector bus."""
    buses: tuple          # terminal bus first, then intermediate buses (all removed)
    branches: tuple       # branch ids, terminal side first
    collector: str        # bus where the feeders join (kept)
    z_transformer_pu: complex   # series sum of its branches between buses of different base kV
    z_line_pu: complex          # series sum of its branches between buses of equal base kV
    b_pu: float                 # total line charging [pu, system base]

    @property
    def z_pu(self) -> complex:
        return self.z_transformer_pu + self.z_line_pu



def find_feeders(scenario) -> list:
    """Each device's radial feeder (see Feeder): from its terminal bus, follow the only branch
    while the next bus is a plain pass-through bus (two branches, pq, no load, shunt, machine or
    device) and the branch after it does not make a second voltage step (a feeder is the
    turbine's step-up transformer and lines at its high voltage; a further transformer is the
    park's); the first bus that is not is the collector. A terminal bus with more than one
    branch is its own collector (no feeder)."""
    case = scenario.case
    buses = {b.id: b for b in case.buses}
    incident = {b.id: [] for b in case.buses}
    for br in case.branches:
        incident[br.from_bus].append(br)
        incident[br.to_bus].append(br)
    occupied = {ld.bus for ld in case.loads} | {s.bus for s in case.shunts} | {m.bus for m in case.machines} | \
        {b.bus for b in case.capacitor_banks} | {b.controller.bus for b in case.capacitor_banks
                                                  if b.controller is not None and b.controller.bus}
    device_buses = [d.bus for d in scenario.devices]
    out = []
    for spec in scenario.devices:
        bus = spec.bus
        if device_buses.count(bus) > 1 or len(incident[bus]) != 1:
            out.append(Feeder((), (), bus, 0j, 0j, 0.0))
            continue
        if bus in occupied or buses[bus].type != "pq":
            raise EquivalentError(f"device {spec.name}: its terminal bus {bus!r} also holds a load, shunt, "
                                  f"machine, capacitor bank (or its controller's bus) or is of type "
                                  f"{buses[bus].type!r}; it cannot be removed with the device")
        path_buses, path_branches, zt, zl, b = [bus], [], 0j, 0j, 0.0
        here, via = bus, None
        while True:
            nxt_branch = next(br for br in incident[here] if br is not via)
            if nxt_branch.ratio != 1.0 or nxt_branch.shift_deg != 0.0:
                raise EquivalentError(f"device {spec.name}: feeder branch {nxt_branch.id!r} has an "
                                      f"off-nominal ratio {nxt_branch.ratio:g} at {nxt_branch.shift_deg:g} deg; only "
                                      f"1 at 0 deg is supported in an equivalent collector")
            nxt = nxt_branch.to_bus if nxt_branch.from_bus == here else nxt_branch.from_bus
            z = complex(nxt_branch.r_pu, nxt_branch.x_pu)
            if buses[nxt].base_kv != buses[here].base_kv:
                zt += z
            else:
                zl += z
            b += nxt_branch.b_pu
            path_branches.append(nxt_branch.id)
            crossed = zt != 0 or buses[nxt].base_kv != buses[bus].base_kv
            passthrough = (len(incident[nxt]) == 2 and buses[nxt].type == "pq" and nxt not in occupied
                           and nxt not in device_buses)
            if passthrough and crossed:     # a second voltage step belongs to the park, not the feeder
                after = next(br for br in incident[nxt] if br is not nxt_branch)
                far = after.to_bus if after.from_bus == nxt else after.from_bus
                passthrough = buses[far].base_kv == buses[nxt].base_kv
            if not passthrough:
                out.append(Feeder(tuple(path_buses), tuple(path_branches), nxt, zt, zl, b))
                break
            path_buses.append(nxt)
            here, via = nxt, nxt_branch
    return out
