"""The shared half of every import: a case being built as YAML-style fields, the generator rules
that make a bus swing or pv, and the checked conversion into a NetworkCase.

A format module (psse_raw, matpower; psse_dyr for the machines of a DYR file) turns its records
into `Item`s: the fields of one Bus, Branch, Shunt, Load or MachineData exactly as a network YAML
file writes them, pu on the case's *own* system base (which the case keeps: network cases take
any base, grid_bus.per_unit), with where the record was (for error messages).
`to_network_case` checks the base, the frequency and every element against the declarations of
grid_bus.network.case (the same ranges and messages as a YAML file) and builds the case.
"""
from dataclasses import dataclass, field, make_dataclass

from grid_bus.network.case import Branch, Bus, Load, NetworkCase, Shunt
from grid_bus.network.sync_machine import MachineData
from grid_bus.per_unit import NOMINAL_FREQUENCY_HZ
from grid_bus.schema import ConfigError, from_dict, param

#: a generator reactive limit at or beyond this is "no limit" (PSS/E's default QT/QB) [Mvar]
NO_LIMIT_MVAR = 9999.0
ELEMENTS = (("buses", Bus, "bus"), ("branches", Branch, "branch"), ("shunts", Shunt, "shunt"), ("loads", Load, "load"),
            ("machines", MachineData, "machine"))


@dataclass
class Item:
    """One element's YAML fields (pu on the case's own base) and the record it came from."""
    where: str      # e.g. "line 57 (transformer 4-7 '1')" or "branch row 8 (4-7)"
    fields: dict
    source: str = ""  # the file the record is in, when not the case's file (a DYR file)


@dataclass
class CaseFields:
    """A case being imported; base_mva is the base its pu fields are on [MVA] (the case's own,
    kept); *_where: the record that gave the base and the frequency (for messages)."""
    name: str
    base_mva: float
    frequency_hz: float | None
    frequency_where: str = ""
    base_where: str = ""
    buses: list = field(default_factory=list)
    branches: list = field(default_factory=list)
    shunts: list = field(default_factory=list)
    loads: list = field(default_factory=list)
    machines: list = field(default_factory=list)
    generator_mva: dict = field(default_factory=dict)   # bus id -> MBASE sum of its generators [MVA] (0: not given)


@dataclass
class BusRecord:
    """A bus as the file gives it; kind: 'swing', 'pv', 'pq' or 'isolated'."""
    id: str
    name: str
    base_kv: float
    kind: str
    vm_pu: float
    va_deg: float
    where: str


@dataclass
class GeneratorRecord:
    """A generator as the file gives it [MW, Mvar, pu]; device: the wind device it is (a DYR
    WT1G1 record, where that record is), '' for a generator of the network."""
    bus: str
    label: str
    p_mw: float
    q_max_mvar: float
    q_min_mvar: float
    v_set_pu: float
    in_service: bool
    where: str
    device: str = ""
    mbase_mva: float = 0.0   # machine base (0: not given)


def generator_buses(buses, generators, load_q_mvar, case: CaseFields, summary) -> None:
    """Bus items from the bus records and the generators at them (MATPOWER's and PSS/E's rule).

    The bus type comes from the bus record; in-service generators at a swing bus give its |V| set
    point (the bus angle is the record's), at a pv bus its |V| set point, P = sum of PG and Q limits
    = sum of the limits. A pv bus without an in-service generator becomes pq. A generator that is
    a wind device (`device`: a DYR WT1G1 record) is not part of its bus's generation: the device
    delivers its own P and Q (a pv bus with only such generators becomes pq). The power flow
    applies Q limits to the bus's net injection (generation - load, power_flow.newton_raphson), so
    the limits are taken net of the bus's load Q (load_q_mvar: bus id -> Mvar at its initial
    voltage). A limit of NO_LIMIT_MVAR or more is left at the case default (no limit).
    Isolated buses are left out (summary.ignored), with the generators at them.
    """
    at, device_buses = {}, set()
    for g in generators:
        if not g.in_service:
            summary.ignored.append(f"{g.where}: generator {g.label} is out of service")
            continue
        if g.device:
            summary.converted.append(f"{g.where}: generator {g.label} is the wind generator of {g.device}: not part "
                                     "of the bus's generation (the device delivers its own P and Q)")
            device_buses.add(g.bus)
            continue
        at.setdefault(g.bus, []).append(g)
        case.generator_mva[g.bus] = case.generator_mva.get(g.bus, 0.0) + max(g.mbase_mva, 0.0)
    s = case.base_mva
    net_of_load, unlimited = [], []
    for b in buses:
        gens = at.pop(b.id, [])
        if b.kind == "isolated":
            summary.ignored.append(f"{b.where}: bus {b.id} is isolated (type 4), left out with everything at it")
            summary.ignored += [f"{g.where}: generator {g.label} is at isolated bus {b.id}" for g in gens]
            continue
        f = {"id": b.id, "name": b.name, "base_kv": b.base_kv, "type": b.kind}
        if b.kind in ("swing", "pv"):
            sets = sorted({g.v_set_pu for g in gens})
            if len(sets) > 1:
                raise ConfigError(f"generators at bus {b.id} ({', '.join(g.where for g in gens)}) hold "
                                  f"different voltage set points {', '.join(f'{v:g}' for v in sets)} pu; "
                                  "give them one set point")
            f["v_pu"] = sets[0] if sets else b.vm_pu
        if b.kind == "swing":
            f["angle_deg"] = b.va_deg
            if not gens:
                summary.converted.append(f"{b.where}: swing bus {b.id} has no generator in service: "
                                         f"held at its own |V| = {b.vm_pu:g} pu")
        elif b.kind == "pv" and not gens:
            f["type"] = "pq"
            del f["v_pu"]
            why = "only wind-device generators" if b.id in device_buses else "a generator in service"
            summary.converted.append(f"{b.where}: bus {b.id} is a generator bus without {why}: imported as pq")
        elif b.kind == "pv":
            f["p_gen_pu"] = sum(g.p_mw for g in gens) / s
            q_load = load_q_mvar.get(b.id, 0.0)
            for key, total in (("q_max_pu", sum(g.q_max_mvar for g in gens)), ("q_min_pu", sum(g.q_min_mvar for g in gens))):
                if abs(total) < NO_LIMIT_MVAR:
                    f[key] = (total - q_load) / s
                elif b.id not in unlimited:
                    unlimited.append(b.id)
            if q_load and ("q_max_pu" in f or "q_min_pu" in f):
                net_of_load.append(b.id)
        elif gens:
            raise ConfigError(f"{gens[0].where}: generator {gens[0].label} is in service at a load (pq) bus; "
                              "make the bus a generator bus (type 2) or take the generator out of service")
        summary.took("generators", len(gens))
        case.buses.append(Item(b.where, f))
    if net_of_load:
        summary.converted.append(f"generator Q limits of the pv bus(es) {', '.join(net_of_load)} taken net of the "
                                 "bus's load Q: the power flow applies them to the net injection")
    if unlimited:
        summary.converted.append(f"generator Q limits of {NO_LIMIT_MVAR:g} Mvar or more at the pv bus(es) "
                                 f"{', '.join(unlimited)} taken as no limit (the case default)")
    for bus, gens in at.items():
        raise ConfigError(f"{gens[0].where}: generator {gens[0].label} is at bus {bus}, "
                          "which is not a bus of the case")


def to_network_case(case: CaseFields, source: str) -> NetworkCase:
    """The checked NetworkCase of `case`, on the case's own system base.

    Each element is checked with its record's place in the message, e.g.
    `case.raw line 57 (transformer 4-7 '1'): branch.ratio = 2 is outside [0.5, 1.5]`; the base and
    the frequency against what NetworkCase.base_mva and frequency_hz allow, naming their record.
    """
    freq = NOMINAL_FREQUENCY_HZ if case.frequency_hz is None else case.frequency_hz
    for name, value, where in (("frequency_hz", freq, case.frequency_where), ("base_mva", case.base_mva, case.base_where)):
        from_dict(_SYSTEM_FIELDS, {name: value}, source=f"{source}: {where}" if where else source, prefix="network")
    for kind, cls, label in ELEMENTS:
        for item in getattr(case, kind):
            from_dict(cls, item.fields, source=f"{item.source or source} {item.where}", prefix=label)
    data = {"name": case.name, "base_mva": case.base_mva, "frequency_hz": freq}
    data.update({kind: [item.fields for item in getattr(case, kind)] for kind, _, _ in ELEMENTS})
    return from_dict(NetworkCase, data, source=source, prefix="network")



def _declared_like(name: str):
    """A field declared as NetworkCase's field `name` (unit, meaning, allowed values, default)."""
    f = NetworkCase.__dataclass_fields__[name]
    m = f.metadata
    return param(m["unit"], m["doc"], m["range"], open_low=m["open_low"], open_high=m["open_high"],
                 choices=m["choices"], default=f.default)


#: the system frequency and base of NetworkCase alone, to check them with the record that gave them
_SYSTEM_FIELDS = make_dataclass("SystemFields", [(n, float, _declared_like(n)) for n in ("frequency_hz", "base_mva")],
                                frozen=True)
