"""PSS/E RAW (v32, v33) records into the fields of a network case.

Field lists and meanings: PSS/E 33 Program Operation Manual, chapter 5 (Power Flow Raw Data File
Contents). Every quantity leaves here in pu on the case's own base SBASE [MVA] (MW/SBASE,
Mvar/SBASE), which the network case keeps.

- bus (I, NAME, BASKV, IDE, AREA, ZONE, OWNER, VM, VA, ...): IDE 3 swing, 2 generator (pv),
  1 load (pq), 4 isolated (left out with everything at it).
- load (I, ID, STATUS, AREA, ZONE, PL, QL, IP, IQ, YP, YQ, ...): at the bus's VM = V0,
  P0 = PL + IP V0 + YP V0^2, Q0 = QL + IQ V0 - YQ V0^2 (YQ < 0 inductive), with the shares
  IP V0 / P0 constant current and YP V0^2 / P0 constant impedance (Load's convention: the load
  at the initial voltage, split). The power flow holds P0, Q0.
- fixed shunt (I, ID, STATUS, GL, BL): g = GL/SBASE, b = BL/SBASE (MW, Mvar at 1 pu).
- generator (I, ID, PG, QG, QT, QB, VS, IREG, ...): case_fields.generator_buses; a remote
  regulated bus (IREG) is replaced by the generator's own bus (converted).
- branch (I, J, CKT, R, X, B, RATEA-C, GI, BI, GJ, BJ, ST, ...): pu on SBASE; line shunts
  GI + jBI, GJ + jBJ become fixed shunts at I and J (converted; they stay when the line trips).
- transformer, two windings (4 lines): impedance by CZ (1: system base; 2: on SBASE1-2 and the
  winding base kV NOMV1, or the bus's when 0; 3: load loss [W] and |Z|), ratio by CW
  (1: WINDV in pu of the bus base kV; 2: kV; 3: pu of NOMV), t = w1 / w2, shift ANG1; the
  conversion of MATPOWER's psse_convert_xfmr. Magnetizing admittance MAG1 + jMAG2 (CM = 1) becomes
  a fixed shunt at bus I (converted). Tap and angle controls (COD1) are held at the data's values.
- switched shunt (I, MODSW, ADJM, STAT, VSWHI, VSWLO, SWREM, RMPCT, RMIDNT, BINIT, ...): a
  fixed shunt at BINIT (converted: the control is not modelled).
- area interchange, zone, owner, inter-area transfer, multi-section line grouping: named in
  the summary as ignored (they do not change the network's equations).
- every other block (dc lines, FACTS, GNE, induction machines, three-winding transformers, an
  impedance correction table in use) is an error naming its line: the case cannot be
  represented without it.
- with a DYR file (psse_dyr): the generators' MBASE, ZSORCE and the buses' solved VM, VA go to
  their dynamic models (`generator_table`); a generator with a WT1G1 record is a wind device,
  not part of its bus's generation.
"""
import math

import pathlib

from grid_bus.network.importers.case_fields import BusRecord, CaseFields, GeneratorRecord, Item, generator_buses
from grid_bus.network.importers.raw_records import read_raw
from grid_bus.network.importers.summary import ImportSummary
from grid_bus.schema import ConfigError

BUS_KINDS = {1: "pq", 2: "pv", 3: "swing", 4: "isolated"}
IGNORED_BLOCKS = {"area interchange": "area interchange control is not modelled",
                  "zone": "zones do not change the network", "owner": "owners do not change the network",
                  "inter-area transfer": "area interchange control is not modelled",
                  "multi-section line grouping": "its sections are imported as the branches they are"}
UNSUPPORTED_BLOCKS = {"two-terminal dc line": "dc lines", "vsc dc line": "dc lines",
                      "multi-terminal dc line": "dc lines", "facts device": "FACTS devices",
                      "gne device": "GNE devices", "induction machine": "induction machines"}


def read_psse_raw(path, name: str, dyr=None) -> tuple[CaseFields, ImportSummary, list]:
    """The case fields (pu on SBASE), the summary and the wind records (psse_dyr.WindRecord) of a
    RAW file and, when given, its DYR file (machines added to the case fields); ConfigError
    naming the file and the line."""
    from grid_bus.network.importers import psse_dyr
    from grid_bus.network.importers.dyr_records import read_dyr
    path = pathlib.Path(path)
    raw = read_raw(path)
    summary = ImportSummary(str(path), f"PSS/E RAW v{raw.version}", raw.sbase_mva, raw.frequency_hz,
                            dyr_source=None if dyr is None else str(dyr))
    case = CaseFields(name, raw.sbase_mva, raw.frequency_hz, "line 1 (BASFRQ)", "line 1 (SBASE)")
    records, devices = None, {}
    if dyr is not None:
        dyr = pathlib.Path(dyr)
        records = read_dyr(dyr)
        try:
            wind = psse_dyr.wind_generators(records)
        except ConfigError as err:
            raise ConfigError(f"{dyr}: {err}") from None
        devices = {key: f"the WT1G1 record of {dyr.name} line {r.line}" for key, r in wind.items()}
    try:
        _convert(raw, case, summary, devices)
    except ConfigError as err:
        raise ConfigError(f"{path}: {err}") from None
    if records is None:
        return case, summary, []
    try:
        dynamic = psse_dyr.apply_dyr(records, dyr.name, generator_table(raw, path.name), case, summary)
    except ConfigError as err:
        raise ConfigError(f"{dyr}: {err}") from None
    for item in dynamic.machines:
        item.source = str(dyr)
    case.machines = dynamic.machines
    return case, summary, dynamic.wind


def generator_table(raw, raw_name: str) -> dict:
    """(bus id, machine id) -> psse_dyr.RawGenerator: what each generator record gives its dynamic
    model (PG, QG, MBASE (0: SBASE), ZSORCE, RT + jXT, STAT) with its bus's VM, VA and base kV."""
    from grid_bus.network.importers.psse_dyr import RawGenerator
    buses = {b.id: b for b in (_bus(r) for r in raw.blocks["bus"])}
    out = {}
    for r in raw.blocks["generator"]:
        bus, gid = _bus_id(r.value(0, 0)), str(r.value(0, 1, "1")).strip()
        b = buses.get(bus)
        if b is None:
            raise ConfigError(f"{raw_name} line {r.line}: generator {gid!r} is at bus {bus}, which is not in the bus data")
        out[(bus, gid)] = RawGenerator(
            bus, gid, float(r.value(0, 2, 0.0)), float(r.value(0, 3, 0.0)), float(r.value(0, 8, raw.sbase_mva)),
            float(r.value(0, 9, 0.0)), float(r.value(0, 10, 1.0)), float(r.value(0, 11, 0.0)),
            float(r.value(0, 12, 0.0)), r.value(0, 14, 1) != 0, b.vm_pu, b.va_deg, b.base_kv,
            f"{raw_name} line {r.line}")
    return out


def _convert(raw, case: CaseFields, summary: ImportSummary, devices: dict):
    for block, what in UNSUPPORTED_BLOCKS.items():
        if raw.blocks[block]:
            rec = raw.blocks[block][0]
            raise ConfigError(f"line {rec.line}: {block} data ({len(raw.blocks[block])} line(s)): {what} cannot be "
                              "represented in the network case; remove the block's records (or replace them by "
                              "an equivalent load or generator) and import again")
    for block, why in IGNORED_BLOCKS.items():
        summary.ignored += [f"line {r.line}: {block} {_label(r)}: {why}" for r in raw.blocks[block]]
    buses = _Buses([_bus(r) for r in raw.blocks["bus"]], summary)
    load_q = _loads(raw, case, summary, buses)
    _fixed_shunts(raw, case, summary, buses)
    generator_buses(buses.records, _generators(raw, summary, devices), load_q, case, summary)
    summary.took("buses", len(case.buses))
    for r in raw.blocks["branch"]:
        _line(r, case, summary, buses)
    for r in raw.blocks["transformer"]:
        _transformer(r, case, summary, buses, raw.sbase_mva)
    _switched_shunts(raw, case, summary, buses)


class _Buses:
    """The bus records by id, and the check that a record's buses exist and are not isolated."""

    def __init__(self, records, summary):
        self.records, self.summary = records, summary
        self.by_id = {b.id: b for b in records}

    def live(self, rec, what: str, *ids) -> bool:
        """True when every bus of the record is in service; else the record is listed as ignored."""
        for i in ids:
            if i not in self.by_id:
                raise ConfigError(f"line {rec.line}: {what} names bus {i}, which is not in the bus data")
        dead = [i for i in ids if self.by_id[i].kind == "isolated"]
        if dead:
            self.summary.ignored.append(f"line {rec.line}: {what} is at isolated bus {', '.join(dead)}")
        return not dead


def _in_service(rec, col: int, what: str, summary) -> bool:
    if rec.value(0, col, 1) == 0:
        summary.ignored.append(f"line {rec.line}: {what} is out of service")
        return False
    return True


def _loads(raw, case, summary, buses) -> dict:
    """Load items; returns each bus's load Q at its initial voltage [Mvar]."""
    load_q = {}
    for r in raw.blocks["load"]:
        bus, lid = _bus_id(r.value(0, 0)), str(r.value(0, 1, "1"))
        what = f"load {lid!r} at bus {bus}"
        if buses.live(r, what, bus) and _in_service(r, 2, what, summary):
            f = _load(r, buses.by_id[bus].vm_pu, raw.sbase_mva)
            f.update(id=f"LD{bus}-{lid}", bus=bus)
            load_q[bus] = load_q.get(bus, 0.0) + f["q_pu"] * raw.sbase_mva
            case.loads.append(Item(f"line {r.line} ({what})", f))
            summary.took("loads")
    return load_q


def _fixed_shunts(raw, case, summary, buses):
    s = raw.sbase_mva
    for r in raw.blocks["fixed shunt"]:
        bus, sid = _bus_id(r.value(0, 0)), str(r.value(0, 1, "1"))
        what = f"fixed shunt {sid!r} at bus {bus}"
        if buses.live(r, what, bus) and _in_service(r, 2, what, summary):
            case.shunts.append(Item(f"line {r.line} ({what})", {"id": f"SH{bus}-{sid}", "bus": bus,
                                                                  "g_pu": r.value(0, 3, 0.0) / s,
                                                                  "b_pu": r.value(0, 4, 0.0) / s}))
            summary.took("fixed shunts")


def _generators(raw, summary, devices: dict) -> list:
    """GeneratorRecords; devices: (bus id, machine id) -> where the wind record of a generator
    that is a wind device is."""
    gens = []
    for r in raw.blocks["generator"]:
        bus, gid = _bus_id(r.value(0, 0)), str(r.value(0, 1, "1")).strip()
        ireg, on = _bus_id(r.value(0, 7, 0)), r.value(0, 14, 1) != 0
        if ireg not in ("0", bus) and on:
            summary.converted.append(f"line {r.line}: generator {gid!r} at bus {bus} regulates bus {ireg} (IREG); "
                                     "imported regulating its own bus at VS")
        gens.append(GeneratorRecord(bus, f"{gid!r} at bus {bus}", r.value(0, 2, 0.0), r.value(0, 4, 9999.0),
                                    r.value(0, 5, -9999.0), r.value(0, 6, 1.0), on, f"line {r.line}",
                                    devices.get((bus, gid), ""), float(r.value(0, 8, raw.sbase_mva))))
    return gens


def _switched_shunts(raw, case, summary, buses):
    for r in raw.blocks["switched shunt"]:
        bus = _bus_id(r.value(0, 0))
        what = f"switched shunt at bus {bus}"
        if buses.live(r, what, bus) and _in_service(r, 3, what, summary):
            binit = r.value(0, 9, 0.0)
            case.shunts.append(Item(f"line {r.line} ({what})", {"id": f"SW{bus}", "bus": bus,
                                                                  "b_pu": binit / raw.sbase_mva}))
            summary.converted.append(f"line {r.line}: {what} held fixed at BINIT = {binit:g} Mvar "
                                     "(its control is not modelled)")
            summary.took("switched shunts")


def _label(rec) -> str:
    """A record's number and its first name, e.g. `1 'AREA1'`."""
    first, *rest = rec.rows[0]
    name = next((v for v in rest if isinstance(v, str) and v), None)
    return f"{first}" + (f" {name!r}" if name else "")


def _bus_id(value) -> str:
    """A bus number as the case's bus id (a metered-end minus sign dropped)."""
    if isinstance(value, float) and value.is_integer():
        value = int(value)
    if not isinstance(value, int):
        raise ConfigError(f"bus number {value!r} should be a whole number (extended bus names are not supported)")
    return str(abs(value))


def _bus(r) -> BusRecord:
    ide = r.value(0, 3, 1)
    if ide not in BUS_KINDS:
        raise ConfigError(f"line {r.line}: bus {r.value(0, 0)} type IDE = {ide!r} is not one of 1, 2, 3, 4")
    return BusRecord(_bus_id(r.value(0, 0)), str(r.value(0, 1, "")), float(r.value(0, 2, 0.0)), BUS_KINDS[ide],
                     float(r.value(0, 7, 1.0)), float(r.value(0, 8, 0.0)), f"line {r.line} (bus {r.value(0, 0)})")


def _load(r, v0: float, s: float) -> dict:
    """Load fields at the bus's initial voltage v0 [pu] (module docstring)."""
    pl, ql, ip, iq, yp, yq = (float(r.value(0, k, 0.0)) for k in range(5, 11))
    yq = 0.0 - yq                   # Q of the admittance part is -YQ V0^2 (YQ < 0: inductive); no -0.0
    f = {}
    for axis, const, cur, imp in (("p", pl, ip * v0, yp * v0**2), ("q", ql, iq * v0, yq * v0**2)):
        total = const + cur + imp
        f[f"{axis}_pu"] = total / s
        if total != 0.0:
            f[f"{axis}_current_share"], f[f"{axis}_impedance_share"] = cur / total, imp / total
        elif cur or imp:
            raise ConfigError(f"line {r.line}: load at bus {r.value(0, 0)}: its {axis.upper()} parts cancel at "
                              f"V0 = {v0:g} pu, so they cannot be given as shares of {axis.upper()}0 = 0")
        else:
            f[f"{axis}_current_share"], f[f"{axis}_impedance_share"] = 0.0, 0.0
    return f


def _end_shunts(r, tag, ends, case, summary):
    """Shunt admittances of a branch or transformer record [pu, system base] as fixed shunts at its
    buses: ends = [(bus, g, b, id suffix, field names)]."""
    for bus, g, b, suffix, names in ends:
        if g or b:
            case.shunts.append(Item(f"line {r.line} ({tag})", {"id": f"{tag}-{suffix}", "bus": bus,
                                                               "g_pu": float(g), "b_pu": float(b)}))
            summary.converted.append(f"line {r.line}: {names} of {tag} imported as the fixed shunt {tag}-{suffix} at "
                                     f"bus {bus} (it stays when the branch opens)")


def _line(r, case, summary, buses):
    i, j, ckt = _bus_id(r.value(0, 0)), _bus_id(r.value(0, 1)), str(r.value(0, 2, "1"))
    tag = f"L{i}-{j}-{ckt}"
    if not buses.live(r, f"branch {i}-{j} {ckt!r}", i, j):
        return
    closed = r.value(0, 13, 1) != 0
    case.branches.append(Item(f"line {r.line} (branch {i}-{j} {ckt!r})", {
        "id": tag, "from_bus": i, "to_bus": j, "r_pu": float(r.value(0, 3, 0.0)), "x_pu": float(r.value(0, 4)),
        "b_pu": float(r.value(0, 5, 0.0)), "closed": closed}))
    summary.took("lines")
    if closed:
        _end_shunts(r, tag, [(i, r.value(0, 9, 0.0), r.value(0, 10, 0.0), "i", "GI, BI"),
                             (j, r.value(0, 11, 0.0), r.value(0, 12, 0.0), "j", "GJ, BJ")], case, summary)


def _transformer(r, case, summary, buses, s):
    if len(r.rows) == 5:
        raise ConfigError(f"line {r.line}: three-winding transformer {r.value(0, 0)}-{r.value(0, 1)}-{r.value(0, 2)}: "
                          "not supported; model it as three two-winding transformers to a star bus")
    i, j, ckt = _bus_id(r.value(0, 0)), _bus_id(r.value(0, 1)), str(r.value(0, 3, "1"))
    what = f"transformer {i}-{j} {ckt!r}"
    tag = f"T{i}-{j}-{ckt}"
    if not buses.live(r, what, i, j):
        return
    cw, cz, cm = (r.value(0, k, 1) for k in (4, 5, 6))
    kv_i, kv_j = buses.by_id[i].base_kv, buses.by_id[j].base_kv
    for code, value, allowed in (("CW", cw, (1, 2, 3)), ("CZ", cz, (1, 2, 3)), ("CM", cm, (1,))):
        if value not in allowed:
            raise ConfigError(f"line {r.line}: {what}: {code} = {value!r} is not supported (allowed: "
                              f"{', '.join(map(str, allowed))}){'; give MAG1, MAG2 in pu (CM = 1)' if code == 'CM' else ''}")
    tab = r.value(2, 13, 0)
    if tab:
        raise ConfigError(f"line {r.line + 2}: {what}: impedance correction table TAB1 = {tab} is not applied by the "
                          "importer; fold the correction into R1-2, X1-2 for the tap in use and set TAB1 = 0")
    nomv1, nomv2 = r.value(2, 1, 0.0) or kv_i, r.value(3, 1, 0.0) or kv_j
    sbase12 = r.value(1, 2, s)
    rr, xx = float(r.value(1, 0, 0.0)), float(r.value(1, 1))
    if cz == 3:                                        # load loss [W], |Z| on the winding base
        rr = rr * 1e-6 / sbase12
        xx = math.sqrt(max(xx**2 - rr**2, 0.0))
    if cz in (2, 3):                                   # winding base (SBASE1-2, NOMV1) -> system base
        k = (nomv1**2 / sbase12) / (kv_i**2 / s)
        rr, xx = rr * k, xx * k
        summary.converted.append(f"line {r.line}: {what}: R1-2, X1-2 from the winding base ({sbase12:g} MVA, "
                                 f"{nomv1:g} kV) to the system base")
    w1_default = kv_i if cw == 2 else 1.0
    w1, w2 = float(r.value(2, 0, w1_default)), float(r.value(3, 0, kv_j if cw == 2 else 1.0))
    if cw == 2:
        w1, w2 = w1 / kv_i, w2 / kv_j
    elif cw == 3:
        w1, w2 = w1 * nomv1 / kv_i, w2 * nomv2 / kv_j
    if not (w1 > 0 and w2 > 0):
        raise ConfigError(f"line {r.line + 2}: {what}: winding ratios WINDV1 = {r.value(2, 0, w1_default)}, "
                          f"WINDV2 = {r.value(3, 0, 1.0)} (CW = {cw}) should be > 0")
    closed = r.value(0, 11, 1) != 0
    cod = r.value(2, 6, 0)
    case.branches.append(Item(f"line {r.line} ({what})", {
        "id": tag, "from_bus": i, "to_bus": j, "r_pu": rr, "x_pu": xx, "ratio": w1 / w2,
        "shift_deg": float(r.value(2, 2, 0.0)), "closed": closed}))
    summary.took("transformers")
    if cod:
        summary.converted.append(f"line {r.line + 2}: {what}: control COD1 = {cod} not modelled; ratio and angle "
                                 "held at the data's values")
    if closed:
        _end_shunts(r, tag, [(i, r.value(0, 7, 0.0), r.value(0, 8, 0.0), "mag", "MAG1, MAG2")], case, summary)
