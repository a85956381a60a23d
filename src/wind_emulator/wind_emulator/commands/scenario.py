"""`wind-emulator scenario DIR [--out FILE.yaml]`: the scenario a bag was made from.

A bag says how it was made (docs/architecture.md section 6; wind_emulator.bag.provenance): an offline
bag stores its scenario file; a live bag also the events injected while it ran (service calls,
devices lost), appended to the scenario's own by the recorder at the end of the run (or rebuilt
from the bag's /grid/events if the recorder was killed). Without --out the scenario text is
printed. With --out it is written as a runnable scenario file: the network case and the device
data come from the bag's resolved parameters (written to FILE_data/ next to it) and are checked
against them, so that `wind-emulator simulate FILE.yaml` reruns the bag:

    wind-emulator scenario bags/run1 --out /tmp/run1.yaml
    wind-emulator simulate /tmp/run1.yaml --out /tmp/run1_offline
"""
import sys
from pathlib import Path

from wind_emulator.bag.errors import BagError

PROG = "wind-emulator scenario"


def add_arguments(parser) -> None:
    parser.add_argument("bag_dir", metavar="DIR", type=Path, help="bag directory")
    parser.add_argument("--out", "-o", metavar="FILE.yaml", type=Path,
                        help="write a runnable scenario file (and its data files in "
                             "FILE_data/) instead of printing the stored scenario")


def run(args) -> int:
    from wind_emulator.bag import provenance
    try:
        if args.out is None:
            found = provenance.bag_scenario(args.bag_dir)
            print(f"# scenario of bag {args.bag_dir}, from {found.source}"
                  + (f"; the run {found.state}" if found.state else "")
                  + f"; {len(found.injected)} injected event(s) appended")
            print(found.scenario_yaml, end="" if found.scenario_yaml.endswith("\n") else "\n")
            return 0
        if args.out.suffix not in (".yaml", ".yml"):
            print(f"{PROG}: error: --out {args.out} should be a .yaml file", file=sys.stderr)
            return 2
        path, found = provenance.write_runnable_scenario(args.bag_dir, args.out)
    except BagError as err:
        print(f"{PROG}: error: {err}", file=sys.stderr)
        return 1
    except OSError as err:
        print(f"{PROG}: error: {err.filename or ''}: {err.strerror or err}", file=sys.stderr)
        return 1
    method = found.run_record.get("method", "")
    hint = " --reference" if method.startswith("DAE") else ""
    print(f"Wrote {path} (data files in {path.parent / (path.stem + '_data')}) from "
          f"{found.source}" + (f"; the run {found.state}" if found.state else "")
          + f"; {len(found.injected)} injected event(s) appended")
    for event in found.injected:
        print(f"  {event['kind']} {event['target']} at {event['at_s']:.6g} s "
              f"(requester {event.get('requester', '')!r})")
    print(f"Rerun it offline: wind-emulator simulate {path}{hint} --out DIR")
    return 0
