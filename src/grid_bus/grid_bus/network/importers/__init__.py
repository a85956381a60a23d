"""Networks from PSS/E RAW (v32, v33) and MATPOWER (.m, .mat) files as network cases, with a
RAW file's PSS/E dynamics data (.dyr) when given (docs/import.md).

`import_network(path, dyr=...)` reads the file with the format's module (psse_raw, matpower: the
records into YAML-style fields on the case's own system base, which the case keeps; psse_dyr with
dyr_records: the machines, exciters and governors of the DYR file, and its fixed-speed wind
records) and checks and builds the NetworkCase (case_fields); it returns the case with the
summary of what was taken, converted and ignored (summary) and the wind records (which the
device side, wind_emulator.dyr_wind, turns into turbine and generator data). yaml_writer and
machines_yaml write the case as a network YAML file. The RAW and MATPOWER parsers come from
ANDES (pinned in scripts/requirements.lock), imported only here, so the rest of the emulator
never pays for it. No ROS.
"""
from dataclasses import dataclass
import pathlib
import warnings

from grid_bus.network.case import NetworkCase
from grid_bus.network.importers.dynamics import add_default_dynamics, convert_loads, dynamics_line
from grid_bus.network.importers.summary import ImportSummary
from grid_bus.schema import ConfigError

#: file suffix -> format, for every file `import_network` reads
SUFFIXES = {".raw": "PSS/E RAW", ".m": "MATPOWER", ".mat": "MATPOWER"}


@dataclass(frozen=True)
class ImportResult:
    """An imported case (pu on its own system base), the summary of the import, and the
    fixed-speed wind generators of its DYR file (psse_dyr.WindRecord; none without one)."""
    case: NetworkCase
    summary: ImportSummary
    wind: tuple = ()


def import_network(path, name: str | None = None, dyr=None, machines: str = "none", slack: str = "swing",
                   loads=None) -> ImportResult:
    """Import a RAW or MATPOWER file as a network case named `name` (default: the file's stem),
    with the machines of the PSS/E dynamics data file `dyr` (a RAW file's only), and the dynamic
    models of the generators without one by choice (importers.dynamics): machines "none" or
    "classical", slack "swing" or "infinite", loads None (the format's rule) or the load
    conversion (PI, PZ, QI, QZ).

    Raises ConfigError naming the file, the record (line or row) and what is allowed."""
    from grid_bus.network.importers.case_fields import to_network_case
    path = pathlib.Path(path)
    suffix = path.suffix.lower()
    if suffix not in SUFFIXES:
        raise ConfigError(f"{path}: unknown network file type {path.suffix or '(none)'!r}; allowed: "
                          + ", ".join(f"{s} ({f})" for s, f in SUFFIXES.items()))
    if not path.is_file():
        raise ConfigError(f"{path}: no such file")
    wind = []
    if dyr is not None:
        dyr = pathlib.Path(dyr)
        if suffix != ".raw":
            raise ConfigError(f"{dyr}: PSS/E dynamics data go with a PSS/E RAW file, not with {path.name}")
        if not dyr.is_file():
            raise ConfigError(f"{dyr}: no such file")
    if suffix == ".raw":
        from grid_bus.network.importers.psse_raw import read_psse_raw
        fields, summary, wind = read_psse_raw(path, name or path.stem, dyr)
    else:
        from grid_bus.network.importers.matpower import read_matpower
        fields, summary = read_matpower(path, name or path.stem)
    if summary.frequency_hz is None:
        summary.converted.insert(0, "no system frequency in the format: 60 Hz taken")
    try:
        add_default_dynamics(fields, machines, slack, summary)
        if loads is not None:
            convert_loads(fields, loads, summary, constant_power_in_file=suffix != ".raw")
    except ConfigError as err:
        raise ConfigError(f"{path}: {err}") from None
    case = to_network_case(fields, str(path))
    summary.dynamics = dynamics_line(case)
    return ImportResult(case, summary, tuple(wind))


class ImportNotice(UserWarning):
    """An import on the fly (a scenario naming a RAW or MATPOWER file) ignored or changed records."""


def import_on_the_fly(path) -> NetworkCase:
    """The case of a RAW or MATPOWER file named where a network YAML file may be (load_case); a
    warning (ImportNotice) carries the summary when anything was converted or ignored."""
    result = import_network(path)
    if result.summary.ignored or result.summary.converted:
        warnings.warn("\n".join(result.summary.lines()), ImportNotice, stacklevel=3)
    return result.case
