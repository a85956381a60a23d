"""PSS/E dynamics data (DYR) onto the network case: synchronous machines with their exciters and
governors, infinite buses, and the fixed-speed wind records handed on to the device side
(docs/import.md, "Dynamic data").

Record layouts (CONs in order after IBUS 'MODEL' ID) are the PSS/E 33-35 Model Library's; each
model below says what it maps to. The grid's machine is PST's `mac_sub` subtransient model with
a type-0 exciter and the `tg` governor (grid_bus.network.sync_machine); a DYR model is mapped
where that model represents it, with every parameter it cannot take named in the summary:

- GENROU -> MachineData one for one (x"q = x"d as in GENROU); r_a and the machine base from the
  RAW generator record (ZR, MBASE). GENSAL -> the same with x'_q = x_q (no q-axis transient
  circuit: the E'_d state decays alone, T'_q0 = 1 s is not used) and T"_q0. Saturation S(1.0),
  S(1.2): not modelled (listed). GENCLS with H = 0 (PSS/E's infinite bus) or H >= 9999 s at the
  swing bus: the bus becomes an infinite bus; with any other H: the classical machine
  (sync_machine.classical_machine) with x'_d = ZSORCE X of the RAW record (the source reactance
  PSS/E's GENCLS takes), r_a = ZSORCE R, H, D, on MBASE. Any other generator model: an error.
- SEXS -> the type-0 exciter exactly (T_R = 0, T_C = (TA/TB) TB, T_B = TB, K_A = K, T_A = TE,
  E_fd limits EMIN, EMAX, non-windup in both). EXST1 with KF = 0 -> T_R, T_C, T_B, K_A, T_A and
  the limits VRMIN, VRMAX held constant (listed: PSS/E scales them with V_T and lowers the upper
  one by KC I_fd; the input limits VIMAX, VIMIN are not modelled).
- IEEEG1 with T4 = 0, K1 + K3 = 1, K2 = K4 = K5 = K6 = K7 = K8 = 0 -> tg: 1/R = K, T_s = T3,
  T_c = T1, T_3 = T2, T_4 = K1 T5, T_5 = T5, T_max = PMAX ((1 + s K1 T5)/(1 + s T5) is K1 + K3/(1 +
  s T5)); the rate limits UO, UC and PMIN are not modelled (listed).
- Exciters, governors, stabilizers and compensators without such a counterpart: ignored with the
  line in the summary (the machine keeps a constant E_fd or P_m; the grid has no PSS).
- WT1G1 (generator) + WT12T1 (two-mass drive train) of a RAW generator: a WindRecord for the
  device side (wind_emulator.dyr_wind); WT12A1 (pseudo-governor): ignored, the aerodynamic power
  is held constant as in every run (docs/model.md 5). Any other renewable model: an error.
- VTGTPAT and FRQTPAT (PSS/E's generator voltage and frequency trip relays; the layout
  `MINS 'MODEL' BUS GENBUS ID CON...` that GridPACK and InterPSS read: BUS the bus watched, GENBUS
  and ID the generator tripped; VL, VU [pu] or FL, FU [Hz], the pickup time TP and breaker time TB
  [s]) of a WT1G1 generator: handed on with its WindRecord (its protection, docs/protection.md);
  they must watch the generator's own bus and share one breaker time. Of another generator:
  ignored (the grid's machines have no relays), listed.
- Any other model: an error naming the line.
"""
from dataclasses import dataclass, field

from grid_bus.network.importers.case_fields import CaseFields, Item
from grid_bus.network.importers.dyr_records import DyrRecord
from grid_bus.network.sync_machine import classical_machine
from grid_bus.per_unit import NOMINAL_FREQUENCY_HZ
from grid_bus.schema import ConfigError

#: CON names of the models this module maps, in file order (after IBUS 'MODEL' ID)
CONS = {
    "GENROU": ("T'do", "T''do", "T'qo", "T''qo", "H", "D", "Xd", "Xq", "X'd", "X'q", "X''d", "Xl", "S(1.0)", "S(1.2)"),
    "GENSAL": ("T'do", "T''do", "T''qo", "H", "D", "Xd", "Xq", "X'd", "X''d", "Xl", "S(1.0)", "S(1.2)"),
    "GENCLS": ("H", "D"),
    "SEXS": ("TA/TB", "TB", "K", "TE", "EMIN", "EMAX"),
    "EXST1": ("TR", "VIMAX", "VIMIN", "TC", "TB", "KA", "TA", "VRMAX", "VRMIN", "KC", "KF", "TF"),
    "IEEEG1": ("JBUS", "M", "K", "T1", "T2", "T3", "UO", "UC", "PMAX", "PMIN", "T4", "K1", "K2", "T5", "K3", "K4",
               "T6", "K5", "K6", "T7", "K7", "K8"),
    "WT1G1": ("T'o", "T''o", "X", "X'", "X''", "Xl", "E1", "SE(E1)", "E2", "SE(E2)"),
    "WT12T1": ("H", "DAMP", "HTFRAC", "FREQ1", "DSHAFT"),
}
#: relay records: the values after MINS 'MODEL' BUS, by name (GENBUS and ID name the generator)
RELAY_CONS = {"VTGTPAT": ("GENBUS", "ID", "VL", "VU", "TP", "TB"),
              "FRQTPAT": ("GENBUS", "ID", "FL", "FU", "TP", "TB")}
MACHINE_MODELS = ("GENROU", "GENSAL", "GENCLS")
#: GENCLS inertia at or above which PSS/E cases mean an infinite bus (as H = 0) [s]
INFINITE_H_S = 9999.0
#: models known to have no counterpart in the grid: ignored (the machine keeps constant E_fd or P_m)
IGNORED_KINDS = {
    "exciter": ("IEEET1", "IEEET2", "IEEET3", "IEEET4", "IEEET5", "IEEEX1", "IEEEX2", "IEEEX3", "IEEEX4", "ESDC1A",
                "ESDC2A", "ESAC1A", "ESAC2A", "ESAC3A", "ESAC4A", "ESAC5A", "ESAC6A", "ESAC8B", "ESST1A", "ESST2A",
                "ESST3A", "ESST4B", "ESST5B", "ESST6B", "ESST7B", "EXAC1", "EXAC1A", "EXAC2", "EXAC3", "EXAC4", "EXDC2",
                "EXPIC1", "EXST2", "EXST2A", "EXST3", "SCRX", "AC8B", "ST6B", "ST8C", "REXS", "URST5T", "BBSEX1",
                "CELIN", "EMAC1T", "ESURRY", "IVOEX", "EX2000", "EXELI", "EXBAS", "DC1C", "DC2C", "AC7C", "ST1C"),
    "governor": ("TGOV1", "TGOV2", "TGOV3", "TGOV4", "TGOV5", "TGOV1DU", "GAST", "GAST2A", "GASTWD", "GGOV1", "HYGOV",
                 "HYGOV2", "HYGOV4", "HYGOVM", "IEEEG2", "IEEEG3", "IEEEG4", "IEESGO", "WSIEG1", "DEGOV", "DEGOV1",
                 "PIDGOV", "WPIDHY", "WEHGOV", "WESGOV", "H6E", "H6B", "TURCZT", "CRCMGV", "SHAF25", "URGS3T", "WSHYGP",
                 "WSHYDD", "IVOGO", "BBGOV1", "TGOV1N", "GGOV1DU"),
    "stabilizer": ("IEEEST", "PSS1A", "PSS2A", "PSS2B", "PSS2C", "PSS3B", "PSS4B", "PSS5", "STAB1", "STAB2A",
                   "STAB3", "STAB4", "STBSVC", "ST2CUT", "PTIST1", "PTIST3", "IVOST", "OSTB2T", "OSTB5T", "STAB2"),
    "compensator": ("IEEEVC", "COMP", "COMPCC", "REMCMP"),
}
IGNORED_CONSEQUENCE = {"exciter": "its machine's field voltage E_fd is held constant",
                       "governor": "its machine's mechanical power P_m is held constant",
                       "stabilizer": "the grid's machines have no stabilizer (PSS)",
                       "compensator": "the exciter regulates the terminal voltage itself"}
#: renewable models that are not a fixed-speed (Type 1) wind generator: an error
UNREPRESENTABLE_RENEWABLES = ("WT2G1", "WT2E1", "WT3G1", "WT3G2", "WT3E1", "WT3T1", "WT3P1", "WT4G1", "WT4G2",
                              "WT4E1", "WT4E2", "REGCA1", "REGCB1", "REGCC1", "REECA1", "REECB1", "REECC1", "REECD1",
                              "REPCA1", "REPCB1", "REPCTA1", "WTDTA1", "WTARA1", "WTPTA1", "WTTQA1", "WTGTRQA",
                              "PVGU1", "PVEU1", "PVDG", "PVD1", "DERA")


@dataclass(frozen=True)
class RawGenerator:
    """What the RAW generator record gives a dynamic model: PG, QG [MW, Mvar], MBASE [MVA] (0:
    SBASE), ZSORCE R + jX [pu on MBASE], the step-up impedance in the record RT + jXT, the bus
    voltage of the (solved) case VM [pu], VA [deg] and base kV, and its line."""
    bus: str
    machine_id: str
    p_mw: float
    q_mvar: float
    mbase_mva: float
    zr_pu: float
    zx_pu: float
    rt_pu: float
    xt_pu: float
    in_service: bool
    vm_pu: float
    va_deg: float
    base_kv: float
    where: str


@dataclass(frozen=True)
class WindRecord:
    """One fixed-speed wind generator of a DYR file: its WT1G1 and WT12T1 CONs by name, where
    they were, and its RAW generator record; the system frequency [Hz] and base [MVA] of the case."""
    bus: str
    machine_id: str
    generator: dict
    drive_train: dict
    generator_where: str
    drive_train_where: str
    raw: RawGenerator
    frequency_hz: float
    base_mva: float
    relays: tuple = ()       # (model, CONs by name, where) of its VTGTPAT / FRQTPAT records

    @property
    def name(self) -> str:
        return wind_device_name(self.bus, self.machine_id)


def wind_device_name(bus: str, machine_id: str) -> str:
    """A wind device's name: wt<bus>_<id> (the id's characters that can be part of a ROS name)."""
    tail = "".join(c for c in machine_id if c.isalnum() or c == "_")
    return f"wt{bus}" + (f"_{tail}" if tail else "")


@dataclass
class DynamicData:
    """What the DYR file adds to a case: machines (Items of MachineData fields), the wind records."""
    machines: list = field(default_factory=list)
    wind: list = field(default_factory=list)


def wind_generators(records) -> dict:
    """(bus id, machine id) -> the WT1G1 record, for the generators that are wind devices."""
    out = {}
    for r in records:
        if r.model == "WT1G1":
            key = (str(r.bus), r.machine_id)
            if key in out:
                raise ConfigError(f"line {r.line}: a second WT1G1 for bus {r.bus} {r.machine_id!r} "
                                  f"(the first at line {out[key].line}); give one")
            out[key] = r
    return out


def _cons(r: DyrRecord) -> dict:
    """The CONs of a record by name (CONS), checked: as many as the model has, numbers."""
    names = CONS[r.model]
    if len(r.values) != len(names):
        raise ConfigError(f"line {r.line}: {r.label}: {len(r.values)} values; {r.model} has {len(names)} "
                          f"({', '.join(names)})")
    bad = [(n, v) for n, v in zip(names, r.values) if not isinstance(v, (int, float))]
    if bad:
        raise ConfigError(f"line {r.line}: {r.label}: {bad[0][0]} = {bad[0][1]!r} should be a number")
    return {n: float(v) for n, v in zip(names, r.values)}


def apply_dyr(records, dyr_name: str, generators: dict, case: CaseFields, summary) -> DynamicData:
    """Map the DYR records onto `case` (machines added, buses made infinite) and collect the wind
    records; generators: (bus id, machine id) -> RawGenerator. Errors name the DYR line
    (ConfigError without the file name; the caller prefixes it)."""
    where = lambda r: f"{dyr_name} line {r.line} ({r.label})"
    models, exciters, governors, drive_trains, relays = _classify(records, generators, summary, where)
    machines = {key: r for key, r in models.items() if r.model != "WT1G1"}
    wind = {key: r for key, r in models.items() if r.model == "WT1G1"}
    out = DynamicData(_machines(machines, exciters, governors, generators, case, summary, where, dyr_name),
                      _wind(wind, drive_trains, relays, generators, case, summary, where, dyr_name))
    for key, found in relays.items():
        why = ("its generator is out of service" if not generators[key].in_service else
               "its generator is a machine: the grid's machines have no relays" if key in models else
               "its generator has no dynamic model in the file")
        for r, _ in found:
            summary.ignored.append(f"{where(r)}: generator {key[1]!r} at bus {key[0]}: {why}")
    buses = {item.fields["id"] for item in case.buses}
    for key, g in generators.items():
        if g.in_service and key not in models and key[0] in buses:
            summary.converted.append(f"{g.where}: generator {g.machine_id!r} at bus {g.bus} has no dynamic model in "
                                     f"{dyr_name}: its bus holds it as a constant admittance in the dynamics (as PST "
                                     "does)")
    return out


def _classify(records, generators, summary, where):
    """(generator models, exciters, governors, drive trains), each (bus id, machine id) -> record;
    the records of out-of-service generators and those without a counterpart listed, the
    unsupported ones an error."""
    models, exciters, governors, drive_trains, relays = {}, {}, {}, {}, {}
    for r in records:
        if r.model in RELAY_CONS:
            c = _relay_cons(r)
            key = (str(c["GENBUS"]), c["ID"])
            if key not in generators:
                raise ConfigError(f"line {r.line}: {r.label}: the RAW file has no generator {c['ID']!r} at bus "
                                  f"{c['GENBUS']}; a relay trips a generator")
            if r.machine_id != key[0]:
                raise ConfigError(f"line {r.line}: {r.label}: the relay watches bus {r.machine_id}, its generator "
                                  f"{c['ID']!r} is at bus {key[0]}; the project's relays measure at the device's "
                                  "terminals (docs/protection.md)")
            relays.setdefault(key, []).append((r, c))
            continue
        key = (str(r.bus), r.machine_id)
        if r.model in CONS:
            _cons(r)                              # the number of values and their type, before anything else
        if r.model in MACHINE_MODELS + ("WT1G1", "WT12T1") and key not in generators:
            raise ConfigError(f"line {r.line}: {r.label}: the RAW file has no generator {r.machine_id!r} at bus "
                              f"{r.bus}; a dynamic model needs its generator record")
        if r.model in CONS and key in generators and not generators[key].in_service:
            summary.ignored.append(f"{where(r)}: its generator is out of service")
        elif r.model == "WT12T1":
            _once(drive_trains, key, r, "drive train")
        elif r.model in MACHINE_MODELS + ("WT1G1",):
            if key in models:
                first = models[key]
                raise ConfigError(f"line {r.line}: {r.label}: bus {r.bus} {r.machine_id!r} already has the generator "
                                  f"model {first.model} (line {first.line}); a generator has one")
            models[key] = r
        elif r.model in ("SEXS", "EXST1"):
            _once(exciters, key, r, "exciter")
        elif r.model == "IEEEG1":
            _once(governors, key, r, "governor")
        elif r.model == "WT12A1":
            summary.ignored.append(f"{where(r)}: the pseudo-governor is not modelled: the device's aerodynamic "
                                   "power is held constant (docs/model.md 5)")
        else:
            kind = next((k for k, names in IGNORED_KINDS.items() if r.model in names), None)
            if kind is not None:
                summary.ignored.append(f"{where(r)}: {r.model} ({kind}) has no counterpart in the grid's models: "
                                       f"ignored, {IGNORED_CONSEQUENCE[kind]}")
            elif r.model in UNREPRESENTABLE_RENEWABLES:
                raise ConfigError(f"line {r.line}: {r.label}: only fixed-speed (Type 1) wind generators can be "
                                  "represented (WT1G1 + WT12T1); remove the record, or replace the plant by a "
                                  "generator with GENROU data or by a negative load")
            else:
                raise ConfigError(f"line {r.line}: {r.label}: model {r.model} is not supported (generators: GENROU, "
                                  "GENSAL, GENCLS; exciters: SEXS, EXST1; governor: IEEEG1; "
                                  "wind: WT1G1 + WT12T1, WT12A1 ignored; relays of a wind generator: VTGTPAT, "
                                  "FRQTPAT); remove the record or use one of those")
    return models, exciters, governors, drive_trains, relays


def _relay_cons(r: DyrRecord) -> dict:
    """A relay record's values by name (RELAY_CONS), checked: GENBUS a whole number, ID text, the rest numbers."""
    names = RELAY_CONS[r.model]
    if len(r.values) != len(names):
        raise ConfigError(f"line {r.line}: {r.label}: {len(r.values)} values; {r.model} has {len(names)} "
                          f"({', '.join(names)})")
    c = dict(zip(names, r.values))
    if not isinstance(c["GENBUS"], int):
        raise ConfigError(f"line {r.line}: {r.label}: GENBUS = {c['GENBUS']!r} should be a whole number (a bus)")
    c["ID"] = str(c["ID"]).strip()
    bad = [(n, c[n]) for n in names[2:] if not isinstance(c[n], (int, float))]
    if bad:
        raise ConfigError(f"line {r.line}: {r.label}: {bad[0][0]} = {bad[0][1]!r} should be a number")
    return {n: (float(v) if n not in ("GENBUS", "ID") else v) for n, v in c.items()}


def _machines(machines, exciters, governors, generators, case, summary, where, dyr_name) -> list:
    """Items of MachineData fields (with their exciter and governor), and the infinite buses."""
    bus_items = {item.fields["id"]: item for item in case.buses}
    items = []
    for key, r in machines.items():
        bus = bus_items.get(key[0])
        if bus is None:
            summary.ignored.append(f"{where(r)}: its bus is not in the case (isolated)")
            continue
        c = _cons(r)
        if r.model == "GENCLS" and (c["H"] == 0.0 or c["H"] >= INFINITE_H_S):
            _infinite_bus(r, c, bus, where(r), summary)
            continue
        if r.model == "GENCLS":
            fields = _classical(r, c, generators[key], case, where(r), summary)
        else:
            fields = _machine(r, c, generators[key], case, where(r), summary)
        if key in exciters:
            fields["exciter"] = _exciter(exciters.pop(key), dyr_name, summary)
        if key in governors:
            fields["governor"] = _governor(governors.pop(key), dyr_name, summary)
        items.append(Item(f"line {r.line} ({r.label})", {k: v for k, v in fields.items() if v is not None}))
        summary.took("machines")
    for table, what in ((exciters, "exciter"), (governors, "governor")):
        for key, r in table.items():
            raise ConfigError(f"line {r.line}: {r.label}: the {what} has no machine model (GENROU, GENSAL) for bus "
                              f"{key[0]} {key[1]!r} in the file")
    first_at = {}
    for item in items:
        bus = item.fields["bus"]
        if bus in first_at:
            raise ConfigError(f"{item.where}: a second machine at bus {bus} ({first_at[bus].where}); the grid gives "
                              "each machine its bus's generation, so give one machine per bus (merge them)")
        first_at[bus] = item
    return items


def _wind(generator_records, drive_trains, relays, generators, case, summary, where, dyr_name) -> list:
    """WindRecords of the WT1G1 + WT12T1 pairs, with their relays (taken off `relays`)."""
    out = []
    for key, r in generator_records.items():
        if key not in drive_trains:
            raise ConfigError(f"line {r.line}: {r.label}: the generator has no drive train: add its WT12T1 record")
        t = drive_trains.pop(key)
        own = relays.pop(key, [])
        f_b = case.frequency_hz or NOMINAL_FREQUENCY_HZ
        for rr, c in own:
            lo, hi = ("VL", "VU") if rr.model == "VTGTPAT" else ("FL", "FU")
            if not c[lo] < c[hi]:
                raise ConfigError(f"line {rr.line}: {rr.label}: {lo} = {c[lo]:g} must be below {hi} = {c[hi]:g}")
            if rr.model == "FRQTPAT" and (0.0 < c["FL"] < 0.5 * f_b or 0.0 < c["FU"] < 0.5 * f_b):
                raise ConfigError(f"line {rr.line}: {rr.label}: FL = {c['FL']:g}, FU = {c['FU']:g} look like pu; "
                                  f"FRQTPAT's levels are in Hz (the case is a {f_b:g} Hz system)")
        for rr, c in own[1:]:
            if c["TB"] != own[0][1]["TB"]:
                raise ConfigError(f"line {rr.line}: {rr.label}: breaker time TB = {c['TB']:g} s; the other relay of "
                                  f"wind device {wind_device_name(*key)} has "
                                  f"{own[0][1]['TB']:g} s (one breaker per device: give them one TB)")
        rec = WindRecord(key[0], key[1], _cons(r), _cons(t), where(r), where(t), generators[key],
                         case.frequency_hz or NOMINAL_FREQUENCY_HZ, case.base_mva,
                         tuple((rr.model, c, where(rr)) for rr, c in own))
        for rr, c in own:
            summary.converted.append(f"{where(rr)}: the protection of wind device {rec.name}: "
                                     + relay_text(rr.model, c))
        out.append(rec)
        summary.took("wind generators")
    for t in drive_trains.values():
        raise ConfigError(f"line {t.line}: {t.label}: a drive train without its generator: add the WT1G1 record")
    return out


def _once(table, key, r, what):
    if key in table:
        raise ConfigError(f"line {r.line}: {r.label}: bus {key[0]} {key[1]!r} already has the {what} "
                          f"{table[key].model} (line {table[key].line}); give one")
    table[key] = r


def _infinite_bus(r, c, bus: Item, where, summary):
    """GENCLS with H = 0 or H >= INFINITE_H_S at the swing bus: the bus becomes an infinite bus."""
    if bus.fields["type"] != "swing":
        raise ConfigError(f"line {r.line}: {r.label}: an infinite source (GENCLS, H = {c['H']:g} s) at a "
                          f"{bus.fields['type']} bus; make bus {r.bus} the swing bus (IDE = 3)")
    bus.fields["type"] = "infinite"
    summary.converted.append(f"{where}: GENCLS with H = {c['H']:g} s: bus {r.bus} is an infinite bus at "
                             f"{bus.fields['v_pu']:g} pu, {bus.fields.get('angle_deg', 0.0):g} deg")
    summary.took("infinite buses")


def _machine_base(gen: RawGenerator, case, summary) -> float:
    """MBASE, or the system base when the record gives none (PSS/E's rule, listed)."""
    if gen.mbase_mva > 0.0:
        return gen.mbase_mva
    summary.converted.append(f"{gen.where}: MBASE = {gen.mbase_mva:g}: the machine base is the system base "
                             f"{case.base_mva:g} MVA (PSS/E's rule)")
    return case.base_mva


def _no_step_up(r, gen: RawGenerator):
    if gen.rt_pu or gen.xt_pu:
        raise ConfigError(f"line {r.line} ({r.label}): its generator record ({gen.where}) gives a step-up "
                          f"transformer (RT = {gen.rt_pu:g}, XT = {gen.xt_pu:g}); give it as a transformer branch "
                          "and set RT = XT = 0")


def _classical(r, c, gen: RawGenerator, case, where, summary) -> dict:
    """MachineData fields of a GENCLS record with 0 < H < INFINITE_H_S (module docstring)."""
    _no_step_up(r, gen)
    if gen.zx_pu <= 0.0:
        raise ConfigError(f"line {r.line}: {r.label}: the classical model takes x'_d from ZSORCE X of its generator "
                          f"record ({gen.where}), which is {gen.zx_pu:g}; give ZSORCE X > 0 (pu on MBASE)")
    mva = _machine_base(gen, case, summary)
    summary.converted.append(f"{where}: GENCLS: a classical machine, E' behind x'_d = ZSORCE X = {gen.zx_pu:g} pu "
                             f"on {mva:g} MVA, H = {c['H']:g} s, D = {c['D']:g}")
    return classical_machine(f"G{gen.bus}-{gen.machine_id}", gen.bus, mva, c["H"], gen.zx_pu, gen.zr_pu, c["D"])


def _machine(r, c, gen: RawGenerator, case, where, summary) -> dict:
    """MachineData fields of a GENROU or GENSAL record (module docstring)."""
    _no_step_up(r, gen)
    mva = _machine_base(gen, case, summary)
    sat = [f"{n} = {c[n]:g}" for n in ("S(1.0)", "S(1.2)") if c[n]]
    if sat:
        summary.ignored.append(f"{where}: saturation {', '.join(sat)}: the grid's machine has no saturation "
                               "(docs/import.md)")
    xdpp = c["X''d"]
    if gen.zx_pu and abs(gen.zx_pu - xdpp) > 1e-9:
        summary.converted.append(f"{where}: ZSORCE X = {gen.zx_pu:g} pu ({gen.where}) is not X''d = {xdpp:g} pu; "
                                 "X''d is used (the machine's Norton admittance is 1/(r_a + j X''d))")
    f = {"name": f"G{gen.bus}-{gen.machine_id}", "bus": gen.bus, "mva": mva, "xl_pu": c["Xl"], "ra_pu": gen.zr_pu,
         "xd_pu": c["Xd"], "xd_tr_pu": c["X'd"], "xd_st_pu": c["X''d"], "td0_tr_s": c["T'do"], "td0_st_s": c["T''do"],
         "xq_pu": c["Xq"], "xq_st_pu": c["X''d"], "h_s": c["H"], "d_pu": c["D"]}
    if r.model == "GENROU":
        f.update(xq_tr_pu=c["X'q"], tq0_tr_s=c["T'qo"], tq0_st_s=c["T''qo"])
    else:                                                   # GENSAL: no q-axis transient circuit
        f.update(xq_tr_pu=c["Xq"], tq0_tr_s=1.0, tq0_st_s=c["T''qo"])
        summary.converted.append(f"{where}: salient pole: x'_q = x_q = {c['Xq']:g} pu (no q-axis transient circuit; "
                                 "T'_q0 = 1 s is then not used)")
    return f


def _exciter(r: DyrRecord, dyr_name, summary):
    """ExciterData fields of a SEXS or EXST1 record, or None (ignored, listed) when it has no counterpart."""
    c, where = _cons(r), f"{dyr_name} line {r.line} ({r.label})"
    if r.model == "SEXS":
        if c["TE"] <= 0.0:
            return _no_counterpart(summary, where, "TE = 0 (the type-0 exciter needs T_A > 0)", "exciter")
        summary.took("exciters")
        return {"ka": c["K"], "ta_s": c["TE"], "efd_max_pu": c["EMAX"], "efd_min_pu": c["EMIN"], "tr_s": 0.0,
                "tb_s": c["TB"], "tc_s": c["TA/TB"] * c["TB"]}
    if c["KF"] != 0.0:
        return _no_counterpart(summary, where, f"the rate feedback KF = {c['KF']:g}", "exciter")
    if c["TA"] <= 0.0:
        return _no_counterpart(summary, where, "TA = 0 (the type-0 exciter needs T_A > 0)", "exciter")
    notes = [f"E_fd limits held at VRMIN = {c['VRMIN']:g}, VRMAX = {c['VRMAX']:g} pu (PSS/E scales them with V_T)",
             f"input limits VIMIN = {c['VIMIN']:g}, VIMAX = {c['VIMAX']:g} not modelled"]
    if c["KC"]:
        notes.append(f"KC = {c['KC']:g} (the field-current term of the upper limit) not modelled")
    summary.converted.append(f"{where}: " + "; ".join(notes))
    summary.took("exciters")
    return {"ka": c["KA"], "ta_s": c["TA"], "efd_max_pu": c["VRMAX"], "efd_min_pu": c["VRMIN"], "tr_s": c["TR"],
            "tb_s": c["TB"], "tc_s": c["TC"]}


def _governor(r: DyrRecord, dyr_name, summary):
    """GovernorData fields of an IEEEG1 record (module docstring), or None (ignored, listed)."""
    c, where = _cons(r), f"{dyr_name} line {r.line} ({r.label})"
    lp = [n for n in ("K2", "K4", "K5", "K6", "K7", "K8") if c[n]]
    if lp:
        return _no_counterpart(summary, where, f"{', '.join(f'{n} = {c[n]:g}' for n in lp)} (the tg governor has one "
                                               "turbine stage after the reheater and one shaft)", "governor")
    if c["T4"]:
        return _no_counterpart(summary, where, f"the steam-chest lag T4 = {c['T4']:g} s", "governor")
    if abs(c["K1"] + c["K3"] - 1.0) > 1e-6:
        return _no_counterpart(summary, where, f"K1 + K3 = {c['K1'] + c['K3']:g} (the power fractions must add to 1)",
                               "governor")
    if c["T3"] <= 0.0 or c["PMAX"] <= 0.0:
        return _no_counterpart(summary, where, "T3 = 0 or PMAX <= 0 (tg needs a servo T_s > 0 and T_max > 0)",
                               "governor")
    if c["T1"] == 0.0 and c["T2"] != 0.0:
        return _no_counterpart(summary, where, f"a pure lead T2 = {c['T2']:g} s with T1 = 0", "governor")
    if c["K3"] and c["T5"] <= 0.0:
        return _no_counterpart(summary, where, "K3 > 0 with T5 = 0", "governor")
    t5 = c["T5"] if c["T5"] > 0.0 else 1.0
    tc, t3 = (c["T1"], c["T2"]) if c["T1"] > 0.0 else (1.0, 1.0)        # T1 = T2 = 0: (1 + s)/(1 + s) = 1
    notes = [f"rate limits UO = {c['UO']:g}, UC = {c['UC']:g} pu/s not modelled",
             "the limit [0, PMAX] acts on the power order before the servo (tg)"]
    if c["PMIN"]:
        notes.append(f"PMIN = {c['PMIN']:g} taken as 0")
    summary.converted.append(f"{where}: " + "; ".join(notes))
    summary.took("governors")
    return {"r_inv_pu": c["K"], "tmax_pu": c["PMAX"], "ts_s": c["T3"], "tc_s": tc, "t3_s": t3,
            "t4_s": c["K1"] * t5, "t5_s": t5}


def _no_counterpart(summary, where, what, kind):
    summary.ignored.append(f"{where}: {what} has no counterpart in the grid's {kind}: ignored, "
                           f"{IGNORED_CONSEQUENCE[kind]}")
    return None


def relay_text(model: str, c: dict) -> str:
    """What a relay record sets, as text (the summary and the protection file's header)."""
    lo, hi, unit = ("VL", "VU", "pu") if model == "VTGTPAT" else ("FL", "FU", "Hz")
    what = "voltage" if model == "VTGTPAT" else "frequency"
    return (f"{what} below {c[lo]:g} or above {c[hi]:g} {unit} for TP = {c['TP']:g} s, then its breaker in "
            f"TB = {c['TB']:g} s")
