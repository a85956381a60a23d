"""`wind-emulator run SCENARIO.yaml [--record DIR] [--real-time-factor X] [--duration S]
[--device-processes K | --process-per-device]`: a live emulation over ROS 2 (architecture section 5)."""
import pathlib
import sys
import tempfile

from wind_emulator.commands import load_scenario_or_report


def add_arguments(p):
    p.add_argument("scenario", type=pathlib.Path, help="scenario YAML file")
    p.add_argument("--record", type=pathlib.Path, metavar="DIR", help="record the run into this bag directory")
    p.add_argument("--real-time-factor", type=float, default=1.0, metavar="X",
                   help="sim seconds per wall second; 0 = as fast as possible (default 1)")
    p.add_argument("--duration", type=float, default=None, metavar="S", help="simulated time [s] (default: the scenario's)")
    p.add_argument("--device-processes", type=int, default=None, metavar="K",
                   help="spread the devices over K park processes (default: one per 250 devices, at most one "
                        "per core after the grid's: 1 on a 2-core machine)")
    p.add_argument("--process-per-device", action="store_true", help="one OS process per device (default: park processes)")
    p.add_argument("--device-timeout", type=float, default=1.0, metavar="S",
                   help="wall time after which a silent device is declared lost (default 1 s)")
    p.add_argument("--run-dir", type=pathlib.Path, default=None, help="where params and logs go (default: a temporary directory)")


def run(args) -> int:
    from wind_emulator.live import run_live
    sc = load_scenario_or_report(args.scenario, "run")
    if sc is None:
        return 2
    if args.real_time_factor < 0 or (args.duration is not None and args.duration <= 0):
        print("wind-emulator run: --real-time-factor must be >= 0 and --duration > 0", file=sys.stderr)
        return 2
    if args.device_processes is not None and not 1 <= args.device_processes <= max(1, len(sc.data.devices)):
        print(f"wind-emulator run: --device-processes {args.device_processes} is outside [1, {max(1, len(sc.data.devices))}] "
              f"(the scenario has {len(sc.data.devices)} devices)", file=sys.stderr)
        return 2
    if args.record is not None and args.record.exists() and any(args.record.iterdir()):
        print(f"wind-emulator run: --record {args.record} exists and is not empty; a bag is never overwritten",
              file=sys.stderr)
        return 2
    run_dir = args.run_dir or pathlib.Path(tempfile.mkdtemp(prefix=f"wind-emulator-{sc.data.name}-"))
    code, line = run_live(sc, run_dir, args.record, args.real_time_factor, args.duration,
                          args.process_per_device, args.device_timeout, device_processes=args.device_processes)
    print(line)
    if args.record:
        print(f"bag: {args.record}")
    return code
