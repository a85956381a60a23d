"""`wind-emulator import CASE -o config/networks/NAME.yaml [--dyr CASE.dyr] [--scenario FILE.yaml]`:
a PSS/E RAW (v32, v33) or MATPOWER (.m, .mat) network written as a network YAML file
(grid_bus.network.importers; docs/import.md), headed by what was taken, converted and ignored,
which is also printed. With a RAW file's PSS/E dynamics data (`--dyr`): the machines, exciters
and governors go into the network file; the fixed-speed wind generators (WT1G1 + WT12T1) become
turbine and generator files next to it and the devices of a scenario (`--scenario`, by default
NAME_scenario.yaml next to the network; wind_emulator.dyr_wind, wind_emulator.import_files).
Registered as the command `import` (a Python keyword, hence this module's name).
"""
import argparse
import pathlib
import sys

PROG = "wind-emulator import"


def add_arguments(p):
    p.add_argument("case", type=pathlib.Path, help="network file: PSS/E RAW (.raw) or MATPOWER (.m, .mat)")
    p.add_argument("-o", "--output", type=pathlib.Path, required=True, metavar="NAME.yaml",
                   help="network YAML file to write (e.g. config/networks/NAME.yaml)")
    p.add_argument("--name", help="case name in the YAML (default: the file name without its suffix)")
    p.add_argument("--dyr", type=pathlib.Path, metavar="CASE.dyr",
                   help="PSS/E dynamics data of the RAW file: machines (GENROU, GENSAL), exciters (SEXS, EXST1), "
                        "governors (IEEEG1), fixed-speed wind generators (WT1G1 + WT12T1)")
    p.add_argument("--machines", choices=("none", "classical"), default="none",
                   help="dynamic model of every generator the file (and the DYR file) gives none: none (a constant "
                        "admittance, which holds no voltage: a network of only those is refused by simulate and "
                        "run), or classical (E' behind x'_d = 0.3 pu on its MBASE, H = 5 s: typical data, stated "
                        "in the summary)")
    p.add_argument("--slack", choices=("swing", "infinite"), default="swing",
                   help="a swing bus without a machine: swing (a constant admittance in the dynamics) or infinite "
                        "(an infinite bus at its power-flow voltage)")
    p.add_argument("--loads", type=_load_conversion, metavar="PI,PZ,QI,QZ",
                   help="fractions of each load's constant-power part made constant current (PI, QI) and constant "
                        "impedance (PZ, QZ) in the dynamics, as PSS/E's CONL (default: MATPOWER 0,1,0,1, RAW "
                        "0,0,0,0: the file's constant-power part kept)")
    p.add_argument("--scenario", type=pathlib.Path, metavar="FILE.yaml",
                   help="also write a scenario running the network with the DYR file's wind generators (written "
                        "anyway, as NAME_scenario.yaml next to the network, when the DYR file has any)")


def _load_conversion(text: str) -> tuple:
    """Four numbers PI,PZ,QI,QZ (their ranges are importers.dynamics.convert_loads's to check)."""
    try:
        values = tuple(float(x) for x in text.split(","))
    except ValueError:
        values = ()
    if len(values) != 4:
        raise argparse.ArgumentTypeError(f"{text!r}: give four fractions PI,PZ,QI,QZ in [0, 1] with PI + PZ <= 1 "
                                         "and QI + QZ <= 1, e.g. 0,1,0,1 (all constant impedance)")
    return values


def _yaml(path: pathlib.Path) -> bool:
    return path.suffix.lower() in (".yaml", ".yml")


def run(args) -> int:
    from grid_bus.network.case import load_case
    from grid_bus.network.importers import import_network
    from grid_bus.network.importers.yaml_writer import case_yaml
    from grid_bus.schema import ConfigError
    from grid_bus.yaml_text import write_files
    from wind_emulator.dyr_wind import wind_device
    from wind_emulator.import_files import render_files
    for flag, path, what in (("-o", args.output, "network"), ("--scenario", args.scenario, "scenario")):
        if path is not None and not _yaml(path):
            print(f"{PROG}: error: {flag} {path}: the output is a {what} YAML file; give it the suffix .yaml",
                  file=sys.stderr)
            return 2
    try:
        result = import_network(args.case, name=args.name, dyr=args.dyr, machines=args.machines, slack=args.slack,
                                loads=args.loads)
        stem = args.output.stem
        devices = [wind_device(rec, stem) for rec in result.wind]
    except ConfigError as err:
        print(f"{PROG}: error: {err}", file=sys.stderr)
        return 2
    command = (f"wind-emulator import {args.case.name}" + (f" --dyr {args.dyr.name}" if args.dyr else "")
               + (f" --machines {args.machines}" if args.machines != "none" else "")
               + (f" --slack {args.slack}" if args.slack != "swing" else "")
               + (f" --loads {','.join(f'{v:g}' for v in args.loads)}" if args.loads else ""))
    files = {args.output: case_yaml(result, command=command)}
    scenario = args.scenario or (args.output.parent / f"{stem}_scenario.yaml" if devices else None)
    if scenario is not None:
        source = args.case.name + (f" + {args.dyr.name}" if args.dyr else "")
        files.update(render_files(devices, args.output, scenario, source, command))
    try:
        write_files(files)
    except OSError as err:
        print(f"{PROG}: error: cannot write {err.filename} ({err.strerror})", file=sys.stderr)
        return 2
    back = load_case(args.output)
    if back != result.case:
        print(f"{PROG}: error: {args.output} does not read back to the imported case", file=sys.stderr)
        return 1
    print("\n".join(result.summary.lines()))
    for d in devices:
        print(f"  wind device {d.spec.name} at bus {d.spec.bus} ({d.spec.model}, {d.spec.n_turbines} turbine(s)):")
        print("\n".join(f"    - {note}" for note in d.notes))
    if scenario is not None:
        from wind_emulator.scenario import load_scenario
        try:
            load_scenario(scenario)
        except ConfigError as err:
            print(f"{PROG}: error: the written scenario {scenario} does not load: {err}", file=sys.stderr)
            return 1
    for path in files:
        print(f"wrote {path}")
    return 0
