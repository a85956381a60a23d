"""Network case data (`config/networks/*.yaml`): buses, branches, shunts, loads, machines.

All impedances, admittances and powers in pu on the case's own system base (`base_mva`, any
value in grid_bus.per_unit.BASE_MVA_RANGE; 100 MVA when not given) and each bus's base kV, at
the case's system frequency (`frequency_hz`, 50 or 60 Hz; 60 when not given): the bases of
grid_bus.per_unit, `NetworkCase.system` (pandapower-style units in every name). Loaded and cross-checked with the foundation loader;
every reference error names the file, the element and the id.
"""
import dataclasses
from dataclasses import dataclass
import pathlib

from grid_bus.network.capacitor_banks import CapacitorBank
from grid_bus.network.sync_machine import MachineData
from grid_bus.per_unit import BASE_MVA_RANGE, FREQUENCIES_HZ, NOMINAL_BASE_MVA, NOMINAL_FREQUENCY_HZ, SystemBase
from grid_bus.schema import ConfigError, from_dict, load_yaml, param, read_yaml, resolve_path

#: the system base of a case that does not give one [MVA] (every shipped case: 100 MVA); a case's
#: own base is `NetworkCase.base_mva` (`NetworkCase.system`), which is what the code uses
SYSTEM_MVA = NOMINAL_BASE_MVA
BUS_TYPES = ("infinite", "swing", "pv", "pq")


@dataclass(frozen=True)
class Bus:
    """A network bus. `infinite`: an ideal voltage source for power flow and dynamics;
    `swing`: power-flow slack held by a machine; `pv`, `pq`: power-flow bus types."""
    id: str = param("", "bus id")
    base_kv: float = param("kV", "base (rated) line-to-line voltage", (0.1, 1000.0))
    type: str = param("", "bus type", choices=BUS_TYPES, default="pq")
    name: str = param("", "descriptive name", default="")
    v_pu: float = param("pu", "voltage magnitude set point (infinite, swing, pv)", (0.5, 1.5), default=1.0)
    angle_deg: float = param("deg", "voltage angle of an infinite or swing bus", (-180.0, 180.0), default=0.0)
    p_gen_pu: float = param("pu", "generation set point of a pv bus, system base", (-100.0, 100.0), default=0.0)
    q_min_pu: float = param("pu", "reactive limit of a pv bus, system base", (-100.0, 100.0), default=-99.0)
    q_max_pu: float = param("pu", "reactive limit of a pv bus, system base", (-100.0, 100.0), default=99.0)


@dataclass(frozen=True)
class Branch:
    """A line (pi model) or transformer (series impedance, off-nominal complex ratio
    t = ratio exp(j shift) at the from end; shift > 0: the from-bus voltage leads, as MATPOWER's
    SHIFT and PSS/E's ANG1)."""
    id: str = param("", "branch id")
    from_bus: str = param("", "from-bus id")
    to_bus: str = param("", "to-bus id")
    r_pu: float = param("pu", "series resistance, system base", (0.0, 100.0))
    x_pu: float = param("pu", "series reactance, system base; negative: a series capacitor", (-1000.0, 1000.0))
    b_pu: float = param("pu", "total line charging susceptance, system base", (0.0, 100.0), default=0.0)
    ratio: float = param("-", "off-nominal turns ratio at the from end", (0.5, 1.5), default=1.0)
    shift_deg: float = param("deg", "phase shift of the ratio at the from end (> 0: from bus leads)",
                             (-180.0, 180.0), default=0.0)
    closed: bool = param("", "in service at t = 0", default=True)

    def validate(self):
        if self.r_pu == 0.0 and self.x_pu == 0.0:
            raise ConfigError(f"branch {self.id!r}: r_pu = x_pu = 0 is a short circuit; use a tiny x_pu or merge the buses")


@dataclass(frozen=True)
class Shunt:
    """A fixed shunt admittance (capacitor bank: b_pu > 0)."""
    id: str = param("", "shunt id")
    bus: str = param("", "bus id")
    g_pu: float = param("pu", "conductance, system base", (-100.0, 100.0), default=0.0)
    b_pu: float = param("pu", "susceptance, system base (> 0 capacitive)", (-100.0, 100.0), default=0.0)


@dataclass(frozen=True)
class Load:
    """A load P + jQ at the initial voltage, split into constant-current and constant-impedance
    shares (the rest constant power), converted at the initial point as PST does (`nc_load`)."""
    id: str = param("", "load id")
    bus: str = param("", "bus id")
    p_pu: float = param("pu", "active power at the initial voltage, system base", (-1000.0, 1000.0))
    q_pu: float = param("pu", "reactive power at the initial voltage, system base", (-1000.0, 1000.0))
    p_current_share: float = param("-", "share of P that is constant current", (0.0, 1.0), default=0.0)
    p_impedance_share: float = param("-", "share of P that is constant impedance", (0.0, 1.0), default=1.0)
    q_current_share: float = param("-", "share of Q that is constant current", (0.0, 1.0), default=0.0)
    q_impedance_share: float = param("-", "share of Q that is constant impedance", (0.0, 1.0), default=1.0)

    def validate(self):
        for axis in ("p", "q"):
            total = getattr(self, f"{axis}_current_share") + getattr(self, f"{axis}_impedance_share")
            if total > 1.0 + 1e-12:
                raise ConfigError(f"load {self.id!r}: {axis}_current_share + {axis}_impedance_share = {total:g} "
                                  "is more than 1")


@dataclass(frozen=True)
class NetworkCase:
    """A network case file (top-level key `network`)."""
    name: str = param("", "case name")
    buses: tuple[Bus, ...] = param(doc="buses")
    base_mva: float = param("MVA", "system base S_sys of every pu quantity of the case", BASE_MVA_RANGE,
                            default=NOMINAL_BASE_MVA)
    frequency_hz: float = param("Hz", "system frequency f_b; synchronous speed w_b = 2 pi f_b",
                                choices=FREQUENCIES_HZ, default=NOMINAL_FREQUENCY_HZ)
    branches: tuple[Branch, ...] = param(doc="branches", default=())
    shunts: tuple[Shunt, ...] = param(doc="fixed shunts", default=())
    loads: tuple[Load, ...] = param(doc="loads", default=())
    machines: tuple[MachineData, ...] = param(doc="synchronous machines", default=())
    capacitor_banks: tuple[CapacitorBank, ...] = param(doc="switched capacitor banks", default=())

    def validate(self):
        ids = [b.id for b in self.buses]
        _no_duplicates(ids, "buses")
        _no_duplicates([b.id for b in self.branches], "branches")
        _no_duplicates([s.id for s in self.shunts], "shunts")
        _no_duplicates([b.id for b in self.capacitor_banks], "capacitor_banks")
        known = set(ids)
        for br in self.branches:
            for end in ("from_bus", "to_bus"):
                if getattr(br, end) not in known:
                    raise ConfigError(f"branches: branch {br.id!r} {end} {getattr(br, end)!r} is not a bus of the case")
        for what, items in (("shunts", self.shunts), ("loads", self.loads), ("machines", self.machines),
                            ("capacitor_banks", self.capacitor_banks)):
            for it in items:
                if it.bus not in known:
                    label = getattr(it, "id", None) or getattr(it, "name")
                    raise ConfigError(f"{what}: {what[:-1]} {label!r} bus {it.bus!r} is not a bus of the case")
        for bank in self.capacitor_banks:
            if bank.controller is not None and bank.controller.bus and bank.controller.bus not in known:
                raise ConfigError(f"capacitor_banks: bank {bank.id!r} controller.bus {bank.controller.bus!r} is not a "
                                  "bus of the case")
        _no_duplicates([ld.id for ld in self.loads], "loads")
        _no_duplicates([m.name for m in self.machines], "machines")
        types = {b.id: b.type for b in self.buses}
        for m in self.machines:
            if types[m.bus] not in ("swing", "pv"):
                raise ConfigError(f"machines: machine {m.name!r} is at bus {m.bus!r} of type {types[m.bus]!r}; "
                                  "a machine's bus must be swing or pv")
        for island in islands(self, [br.closed for br in self.branches]):
            if not any(self.buses[k].type in ("infinite", "swing") for k in island):
                names = ", ".join(repr(self.buses[k].id) for k in sorted(island)[:6])
                raise ConfigError(f"buses: the island of buses {names}{' ...' if len(island) > 6 else ''} "
                                  "has no source (no infinite or swing bus)")

    def bus_index(self) -> dict:
        """Bus id -> row of the admittance matrix."""
        return {b.id: k for k, b in enumerate(self.buses)}

    @property
    def system(self) -> SystemBase:
        """The case's system frequency and MVA base (grid_bus.per_unit)."""
        return SystemBase(self.frequency_hz, self.base_mva)


def islands(case: NetworkCase, closed) -> list[set]:
    """Groups of bus indices connected through the branches that are closed."""
    idx = case.bus_index()
    parent = list(range(len(case.buses)))

    def root(k):
        while parent[k] != k:
            parent[k] = parent[parent[k]]
            k = parent[k]
        return k

    for br, on in zip(case.branches, closed):
        if on:
            parent[root(idx[br.from_bus])] = root(idx[br.to_bus])
    groups: dict[int, set] = {}
    for k in range(len(case.buses)):
        groups.setdefault(root(k), set()).add(k)
    return list(groups.values())


def voltage_sources(case: NetworkCase) -> str:
    """What holds the voltage in the dynamics, as text for a run's start line: the infinite buses
    and the synchronous machines ('none' when nothing does)."""
    parts = []
    inf = [b.id for b in case.buses if b.type == "infinite"]
    if inf:
        parts.append(f"infinite bus{'es' if len(inf) > 1 else ''} {', '.join(inf[:10])}")
    if case.machines:
        by_model = {}
        for m in case.machines:
            by_model.setdefault(m.model, []).append(m.name)
        parts += [f"{len(names)} {model} machine{'s' if len(names) > 1 else ''} ({', '.join(names[:6])}"
                  f"{' ...' if len(names) > 6 else ''})" for model, names in by_model.items()]
    return "; ".join(parts) or "none"


def missing_voltage_source(case: NetworkCase) -> str:
    """'' when every island of the case has a voltage source in the dynamics (an infinite bus or a
    synchronous machine); else what is missing and how to give it. A swing or PV bus without a
    machine holds its power-flow generation as a constant admittance in the dynamics (as PST
    does), which holds no voltage: a network of only those cannot survive a fault, and the run's
    verdict would be meaningless."""
    machine_buses = {m.bus for m in case.machines}
    for island in islands(case, [br.closed for br in case.branches]):
        buses = [case.buses[k] for k in sorted(island)]
        if any(b.type == "infinite" or b.id in machine_buses for b in buses):
            continue
        gens = [b.id for b in buses if b.type in ("swing", "pv")]
        where = "the network" if len(island) == len(case.buses) else \
            f"the island of buses {', '.join(b.id for b in buses[:6])}{' ...' if len(buses) > 6 else ''}"
        return (f"network {case.name!r}: {where} has no voltage source in the dynamics (no infinite bus, no "
                f"synchronous machine): its generators at bus(es) {', '.join(gens[:10])} have no dynamic model "
                "(MATPOWER files, and RAW files without their DYR, carry none). Give them one: import the case "
                "with its dynamic data (wind-emulator import CASE.raw --dyr CASE.dyr), or with a stated default "
                "(wind-emulator import CASE --machines classical: classical machines of typical data; --slack "
                "infinite: the swing bus an infinite bus), or add machines or an infinite bus to the network file "
                "(docs/import.md)")
    return ""


def _no_duplicates(ids, what):
    seen = set()
    for i in ids:
        if i in seen:
            raise ConfigError(f"{what}: duplicate id {i!r}")
        seen.add(i)


YAML_SUFFIXES = (".yaml", ".yml")


def load_case(path) -> NetworkCase:
    """Load and validate a network case file.

    A case may start from another: `base: other.yaml` (relative to the file) takes that case's
    system (frequency, MVA base), buses, branches, shunts, loads and machines and appends this
    file's own (ids stay unique; their pu values on the base case's MVA base).
    A PSS/E RAW or MATPOWER file (.raw, .m, .mat) is imported on the fly
    (grid_bus.network.importers; a warning lists what the import ignored).
    """
    path = pathlib.Path(path)
    suffix = path.suffix.lower()
    if suffix not in YAML_SUFFIXES:
        from grid_bus.network.importers import SUFFIXES, import_on_the_fly
        if suffix in SUFFIXES:
            return import_on_the_fly(path)
        raise ConfigError(f"{path}: unknown network file type {path.suffix or '(none)'!r}; allowed: "
                          f"{', '.join(YAML_SUFFIXES)} (network YAML), "
                          + ", ".join(f"{s} ({f})" for s, f in SUFFIXES.items()))
    raw = read_yaml(path)
    section = raw.get("network") if isinstance(raw, dict) else None
    if isinstance(section, dict) and "base" in section:
        base_path = resolve_path(str(section["base"]), path)
        base = load_case(base_path)
        own = load_yaml(_CaseExtension, path, section="network")
        merged = {f: getattr(base, f) + getattr(own, f)
                  for f in ("buses", "branches", "shunts", "loads", "machines", "capacitor_banks")}
        return from_dict(NetworkCase, {"name": own.name, "base_mva": base.base_mva, "frequency_hz": base.frequency_hz,
                                       **{k: [dataclasses.asdict(x) for x in v] for k, v in merged.items()}},
                         source=f"{path} (with base {base_path.name})", prefix="network")
    return load_yaml(NetworkCase, path, section="network")


@dataclass(frozen=True)
class _CaseExtension:
    """A case file that extends a base case (`base:`): the elements it adds, in pu on the base
    case's system base (frequency and base are the base case's)."""
    name: str = param("", "case name")
    base: str = param("", "base case file, relative to this file")
    buses: tuple[Bus, ...] = param(doc="added buses", default=())
    branches: tuple[Branch, ...] = param(doc="added branches", default=())
    shunts: tuple[Shunt, ...] = param(doc="added shunts", default=())
    loads: tuple[Load, ...] = param(doc="added loads", default=())
    machines: tuple[MachineData, ...] = param(doc="added machines", default=())
    capacitor_banks: tuple[CapacitorBank, ...] = param(doc="added switched capacitor banks", default=())
