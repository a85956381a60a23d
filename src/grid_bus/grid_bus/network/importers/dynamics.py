"""What an imported network does in the dynamics, by the user's choice (docs/import.md, "From a
power-flow case to a dynamic study").

A MATPOWER case, or a RAW file without its DYR file, has no dynamic data: its generators hold
their power-flow generation as constant admittances in the dynamics (PST's rule), which hold no
voltage, and a scenario on such a network is refused (grid_bus.network.case.missing_voltage_source).
A generator gets a dynamic model only by choice, stated in the import summary:

- ``machines="classical"``: every generator bus without a machine gets a classical machine
  (E' behind x'_d, sync_machine.classical_machine) with CLASSICAL_H_S and CLASSICAL_XD_TR_PU on
  its generators' MBASE (the system base where the file gives none); the rule is typical-data,
  not the plant's: a study that depends on it needs the plant's own data.
- ``slack="infinite"``: every swing bus without a machine becomes an infinite bus at its
  power-flow voltage (the rest of the system behind it taken as infinitely strong).
- ``load_conversion=(PI, PZ, QI, QZ)``: the fractions of every load's constant-power part (P,
  then Q) made constant current and constant impedance in the dynamics, as PSS/E's CONL does;
  the rest stays constant power. Without it each format keeps its rule: MATPOWER loads (constant
  power in the file) become constant impedance, as (0, 1, 0, 1) would; RAW loads keep
  their constant-power part, as (0, 0, 0, 0) would.
"""
from grid_bus.network.case import NetworkCase, missing_voltage_source, voltage_sources
from grid_bus.network.importers.case_fields import CaseFields, Item
from grid_bus.network.sync_machine import classical_machine
from grid_bus.schema import ConfigError

MACHINE_CHOICES = ("none", "classical")
SLACK_CHOICES = ("swing", "infinite")
#: classical default: an inertia in the middle of the 2.5-10 s of thermal and hydro units
#: (Kundur, Power System Stability and Control, 1994, table 3.2) [s]
CLASSICAL_H_S = 5.0
#: and a transient reactance in the 0.15-0.5 pu of round-rotor and salient-pole machines (ibid., table 4.2)
CLASSICAL_XD_TR_PU = 0.3


def add_default_dynamics(case: CaseFields, machines: str, slack: str, summary) -> None:
    """Infinite buses and classical machines by the module's rules, each stated in the summary."""
    if machines not in MACHINE_CHOICES:
        raise ConfigError(f"machines = {machines!r}; allowed: {', '.join(MACHINE_CHOICES)}")
    if slack not in SLACK_CHOICES:
        raise ConfigError(f"slack = {slack!r}; allowed: {', '.join(SLACK_CHOICES)}")
    with_machine = {m.fields["bus"] for m in case.machines}
    for bus in (case.buses if slack == "infinite" else ()):
        f = bus.fields
        if f["type"] == "swing" and f["id"] not in with_machine:
            f["type"] = "infinite"
            summary.converted.append(f"{bus.where}: swing bus {f['id']} without a machine: an infinite bus at "
                                     f"{f.get('v_pu', 1.0):g} pu, {f.get('angle_deg', 0.0):g} deg in the dynamics "
                                     "(--slack infinite)")
            summary.took("infinite buses")
    if machines != "classical":
        return
    for bus in case.buses:
        f = bus.fields
        if f["type"] not in ("swing", "pv") or f["id"] in with_machine:
            continue
        mva = case.generator_mva.get(f["id"], 0.0) or case.base_mva
        case.machines.append(Item(bus.where, classical_machine(f"G{f['id']}", f["id"], mva, CLASSICAL_H_S,
                                                               CLASSICAL_XD_TR_PU)))
        summary.converted.append(f"{bus.where}: generator bus {f['id']} without a dynamic model: a classical machine "
                                 f"(--machines classical) with H = {CLASSICAL_H_S:g} s and x'_d = "
                                 f"{CLASSICAL_XD_TR_PU:g} pu on {mva:g} MVA (typical data, not the plant's)")
        summary.took("machines")


def convert_loads(case: CaseFields, shares, summary, constant_power_in_file: bool) -> None:
    """Make the constant-power part of every load partly constant current and constant impedance:
    shares = (PI, PZ, QI, QZ), each in [0, 1] with PI + PZ <= 1 and QI + QZ <= 1 (module
    docstring); constant_power_in_file: the items carry no shares (MATPOWER: all constant power)."""
    pi, pz, qi, qz = (float(x) for x in shares)
    for name, value in zip(("PI", "PZ", "QI", "QZ"), (pi, pz, qi, qz)):
        if not 0.0 <= value <= 1.0:
            raise ConfigError(f"load conversion {name} = {value:g} is outside [0, 1]")
    if pi + pz > 1.0 + 1e-12 or qi + qz > 1.0 + 1e-12:
        raise ConfigError(f"load conversion PI + PZ = {pi + pz:g} and QI + QZ = {qi + qz:g} must each be at most 1")
    for item in case.loads:
        f = item.fields
        for axis, cur, imp in (("p", pi, pz), ("q", qi, qz)):
            c0 = 0.0 if constant_power_in_file else f.get(f"{axis}_current_share", 0.0)
            z0 = 0.0 if constant_power_in_file else f.get(f"{axis}_impedance_share", 0.0)
            power = 1.0 - c0 - z0
            f[f"{axis}_current_share"], f[f"{axis}_impedance_share"] = c0 + cur * power, z0 + imp * power
    if case.loads:
        summary.converted.append(f"{len(case.loads)} load(s): of the constant-power part, P {100 * pi:g} % constant "
                                 f"current and {100 * pz:g} % constant impedance, Q {100 * qi:g} % and {100 * qz:g} % "
                                 "in the dynamics, the rest constant power (--loads PI,PZ,QI,QZ)")


def dynamics_line(case: NetworkCase) -> str:
    """The summary's line on the dynamics: the voltage sources, or that there is none and how to give one."""
    missing = missing_voltage_source(case)
    if missing:
        return ("  dynamics: no voltage source (a scenario on this network is refused): give the DYR file (--dyr), "
                "or a stated default (--machines classical, --slack infinite)")
    return f"  dynamics: voltage sources {voltage_sources(case)}"
