"""`wind-emulator run SCENARIO.yaml [--record DIR] [--real-time-factor X] [--duration S]
[--device-processes K | --process-per-device] [--role grid|devices ...]`: a live emulation over
ROS 2 (docs/architecture.md section 5), on this host or spread over several (docs/deploy.md)."""
import math
import os
import pathlib
import re
import shutil
import sys
import tempfile

from grid_bus.lockstep import RUN_DEFAULTS, RUN_RANGES
from grid_bus.recorder_hold import ON_RECORD_FAILURE
from wind_emulator.bag.writer import RESERVE_BYTES
from wind_emulator.commands import load_checked_scenario
from wind_emulator.domain import DISCOVERY_RANGES, requested_domain
from wind_emulator.live import ROLES, TRANSPORTS, default_device_processes

#: exit status of `run` -> meaning (printed by --help)
EXIT_STATUS = {0: "the run finished", 1: "the run failed or went unstable (the grid's message says why), or the grid "
                                         "process was killed (with --role devices: the grid went silent)",
               2: "bad arguments or scenario", 3: "the run finished, but devices were declared lost",
               4: "recording failed (recorder gone or stalled, disk full): the run stopped, or went on unrecorded "
                  "with --on-record-failure continue; the bag holds what was written before",
               130: "stopped by Ctrl-C (SIGINT)", 129: "stopped by SIGHUP", 143: "stopped by SIGTERM"}
#: free space a recording needs at its start: the bag writer's reserve and room for its first chunk
MIN_FREE_BYTES = RESERVE_BYTES + (1 << 20)
#: a namespace `run --namespace` accepts (ROS 2 name rules, without the leading /)
NAMESPACE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*(/[A-Za-z_][A-Za-z0-9_]*)*")
#: (option, attribute, low, high): ranges of the grid node's parameters
RANGES = tuple((option, attribute, *RUN_RANGES[setting][:2]) for option, attribute, setting in (
    ("--real-time-factor", "real_time_factor", "real_time_factor"), ("--device-timeout", "device_timeout", "device_timeout_s"),
    ("--duration", "duration", "duration_s"), ("--startup-timeout", "startup_timeout", "startup_timeout_s")))


def add_run_shape_arguments(p):
    """The options that shape a run's parameter file (shared by `run` and `params`)."""
    p.add_argument("--record", type=pathlib.Path, metavar="DIR", help="record the run into this bag directory")
    p.add_argument("--real-time-factor", type=float, default=RUN_DEFAULTS["real_time_factor"], metavar="X",
                   help="sim seconds per wall second, in [0, 1000]; 0 = as fast as possible (default 1)")
    p.add_argument("--duration", type=float, default=None, metavar="S",
                   help="simulated time [s], in (0, 1e6] (default: the scenario's)")
    p.add_argument("--device-processes", type=int, default=None, metavar="K",
                   help="spread the devices over K park processes (default: one per 250 devices, at most one "
                        "per core after the grid's: 1 on a 2-core machine)")
    p.add_argument("--process-per-device", action="store_true", help="one OS process per device (default: park processes)")
    p.add_argument("--separate-processes", action="store_true",
                   help="the grid and every park in processes of their own, exchanging each step over DDS (default "
                        "on one host: the grid steps the first park in its own process, by a direct call; the "
                        "nodes, topics and services are the same)")
    p.add_argument("--device-timeout", type=float, default=RUN_DEFAULTS["device_timeout_s"], metavar="S",
                   help="wall time in [0.01, 600] s after which a silent device process is declared lost (default 1 s: "
                        "28x the longest silence measured under 4 CPU hogs and a disk writer on a 2-core VM, 36 ms, "
                        "bench/stall_sizes.py; a pause of the grid process itself, e.g. a VM stall, does not count, "
                        "and a process that has ended is declared lost at once)")
    p.add_argument("--live-parameters", action="store_true",
                   help="let any participant on the domain change the grid's real_time_factor and device_timeout_s "
                        "while the run steps (ros2 param set /grid_bus ...); default: read-only once the run "
                        "steps, since DDS authenticates nobody (docs/security.md)")
    p.add_argument("--on-record-failure", choices=ON_RECORD_FAILURE, default=ON_RECORD_FAILURE[0],
                   help="when recording fails (the recorder ends or writes nothing for 10 s, the disk is full): stop "
                        "the run (default) or go on without recording; the exit status is 4 either way")


def add_arguments(p):
    p.add_argument("scenario", type=pathlib.Path, help="scenario YAML file")
    add_run_shape_arguments(p)
    p.add_argument("--domain-id", type=int, default=None, metavar="N",
                   help="ROS domain of the run, in [0, 232] (default: ROS_DOMAIN_ID if set, else the lowest domain "
                        "no other run on this host holds); a domain another run holds is refused")
    p.add_argument("--namespace", default="", metavar="NS",
                   help="run every node under /NS (topics /NS/grid/..., services, parameters), so that several "
                        "emulations share one ROS domain; a name of letters, digits and _, tokens separated by / "
                        "(default: the root namespace)")
    p.add_argument("--discovery-range", choices=sorted(DISCOVERY_RANGES), default=None,
                   help="where DDS looks for peers (ROS_AUTOMATIC_DISCOVERY_RANGE; default: the variable if set, "
                        "else localhost, this host only; see docs/security.md)")
    spread = p.add_argument_group("a run spread over hosts (docs/deploy.md)")
    spread.add_argument("--role", choices=ROLES, default="all",
                        help="what this host starts: every process (all, the default); the grid, and the recorder "
                             "with --record (grid); or device processes (devices). Every host is given the same "
                             "scenario, --device-processes, --domain-id and --run-key-file")
    spread.add_argument("--parts", default=None, metavar="LIST",
                        help="with --role devices: which of the K device processes this host starts, as 1-based "
                             "numbers (e.g. 1,2; default: all of them)")
    spread.add_argument("--run-key-file", type=pathlib.Path, default=None, metavar="FILE",
                        help="the key that the run's processes on every host share (required with --role): --role "
                             "grid creates the file (mode 0600) if it does not exist; copy it to the other hosts")
    spread.add_argument("--peers", default=None, metavar="ADDR[,ADDR]",
                        help="addresses of the run's other hosts, for unicast discovery (ROS_STATIC_PEERS); with "
                             "them the default discovery range is localhost, without them subnet (multicast)")
    spread.add_argument("--transport", choices=sorted(TRANSPORTS), default="default",
                        help="Fast DDS transports: default (shared memory on this host, UDP to others) or udp "
                             "(UDPv4 only, FASTDDS_BUILTIN_TRANSPORTS=UDPv4)")
    spread.add_argument("--dds-profile", type=pathlib.Path, default=None, metavar="FILE",
                        help="Fast DDS XML profile for the run's processes (FASTRTPS_DEFAULT_PROFILES_FILE; default "
                             "with --role: the package's dds/fastdds_lockstep.xml, which repairs samples lost on the "
                             "network within milliseconds; a FASTRTPS_DEFAULT_PROFILES_FILE already set wins)")
    spread.add_argument("--startup-timeout", type=float, default=None, metavar="S",
                        help="how long, in [1, 3600] s, the grid waits for each start-up step (device processes "
                             "announced, initialised, the recorder ready; default 30 s + 0.1 s per device, 120 s + "
                             "0.1 s per device with --role); a device process ends after twice that without a word "
                             "from the grid")
    p.add_argument("--run-dir", type=pathlib.Path, default=None, help="where params and logs go (default: a temporary directory)")
    p.epilog = "exit status (with --role devices: the status of the run the grid reports): " + "; ".join(f"{code} {text}" for code, text in sorted(EXIT_STATUS.items()))


def check_arguments(args, sc) -> str:
    """The first bad argument, as a message naming it and its allowed range ('' if none)."""
    error = check_run_shape(args, sc)
    if error:
        return error
    if args.namespace and not NAMESPACE.fullmatch(args.namespace.strip("/")):
        return (f"--namespace {args.namespace!r} is not a ROS namespace: tokens of letters, digits and _ (not "
                f"starting with a digit), separated by /")
    try:
        requested_domain(args.domain_id)
    except ValueError as err:
        return str(err).replace("ROS domain", "--domain-id", 1)
    return check_placement(args, len(sc.data.devices))


def check_run_shape(args, sc) -> str:
    """The first bad option of add_run_shape_arguments ('' if none)."""
    for option, attribute, lo, hi in RANGES:
        value = getattr(args, attribute, None)
        if value is None:
            continue
        low_ok = value > lo if option == "--duration" else value >= lo
        if not (math.isfinite(value) and low_ok and value <= hi):
            bracket = "(" if option == "--duration" else "["
            return f"{option} {value} is outside {bracket}{lo:g}, {hi:g}]"
    n = len(sc.data.devices)
    if args.device_processes is not None and not 1 <= args.device_processes <= max(1, n):
        return f"--device-processes {args.device_processes} is outside [1, {max(1, n)}] (the scenario has {n} devices)"
    if args.duration is not None:
        late = [ev for ev in sc.data.events if ev.time_s > args.duration + 1e-9]
        if late:
            return (f"--duration {args.duration:g} s ends the run before the scenario's event {late[0].kind} "
                    f"{late[0].target!r} at {late[0].time_s:g} s (and {len(late) - 1} more); allowed from "
                    f"{max(ev.time_s for ev in sc.data.events):g} s")
    if args.record is not None:
        return record_dir_error(args.record)
    return ""


def record_dir_error(record: pathlib.Path) -> str:
    """Why `--record DIR` cannot take a bag ('' if it can): a file, a directory not empty or not
    writable, no writable directory to create it in, or less room than a recording needs."""
    where = next(d for d in [record.resolve(), *record.resolve().parents] if d.exists())
    if where == record.resolve():
        if not record.is_dir():
            return f"--record {record} exists and is not a directory; give a new directory for the bag"
        if any(record.iterdir()):
            return f"--record {record} exists and is not empty; a bag is never overwritten"
        if not os.access(record, os.W_OK | os.X_OK):
            return f"--record {record}: the directory is not writable (a read-only file system, or its mode)"
    elif not where.is_dir() or not os.access(where, os.W_OK | os.X_OK):
        return f"--record {record}: cannot create it ({where} is not a writable directory)"
    free = shutil.disk_usage(where).free
    if free < MIN_FREE_BYTES:
        return (f"--record {record}: {free / 2**20:.1f} MiB free on its file system; a recording needs at least "
                f"{MIN_FREE_BYTES / 2**20:.0f} MiB (the bag writer's reserve, {RESERVE_BYTES / 2**20:.0f} MiB, and "
                "a first chunk)")
    return ""


#: an IPv4/IPv6 address or a host name, as --peers takes them
PEER = re.compile(r"^(?:[0-9A-Fa-f:.]+|[A-Za-z0-9](?:[A-Za-z0-9-]{0,61}[A-Za-z0-9])?(?:\.[A-Za-z0-9](?:[A-Za-z0-9-]{0,61}"
                  r"[A-Za-z0-9])?)*)$")


def peer_list(text) -> tuple:
    """The addresses of --peers, blanks around them and empty entries left out."""
    return tuple(p.strip() for p in (text or "").split(",") if p.strip())


def check_placement(args, n_devices) -> str:
    """The first bad option of a run spread over hosts ('' if none)."""
    if args.dds_profile is not None and not args.dds_profile.is_file():
        return f"--dds-profile {args.dds_profile}: no such file"
    bad_peer = next((p for p in peer_list(args.peers) if not PEER.match(p)), None) if args.peers is not None else None
    if args.peers is not None and (not peer_list(args.peers) or bad_peer is not None):
        return (f"--peers {args.peers!r}: {'no address' if bad_peer is None else f'{bad_peer!r} is not'} an IP "
                "address or host name (give a comma-separated list, e.g. 10.0.0.2,10.0.0.3)")
    if args.role == "all":
        for option in ("parts", "run_key_file"):
            if getattr(args, option) is not None:
                return f"--{option.replace('_', '-')} needs --role grid or --role devices (this host runs every process)"
        return ""
    if args.domain_id is None and requested_domain(None) is None:
        return (f"--role {args.role} needs --domain-id N (or ROS_DOMAIN_ID): every host of the run must use the "
                f"same domain, in [0, 232]")
    if args.run_key_file is None:
        return f"--role {args.role} needs --run-key-file FILE: every host of the run must share its key"
    if args.role == "devices" and args.record is not None:
        return "--record goes with --role grid (the recorder runs beside the grid), not --role devices"
    if args.parts is not None:
        if args.role != "devices":
            return "--parts goes with --role devices"
        k = n_devices if args.process_per_device else \
            args.device_processes or default_device_processes(n_devices, spread=True)
        try:
            parts = part_numbers(args)
        except ValueError:
            return f"--parts {args.parts!r} is not a list of numbers in [1, {k}] (e.g. 1,2)"
        bad = [x for x in parts if not 1 <= x <= k]
        if bad:
            return f"--parts {bad[0]} is outside [1, {k}] (the run's device processes: --device-processes {k})"
    return ""


def part_numbers(args) -> tuple:
    """The device processes `--parts` names (empty: all); ValueError when it is not numbers."""
    return tuple(int(x) for x in args.parts.split(",")) if args.parts else ()


def placement_of(args, n_devices):
    """The Placement the options describe (after check_arguments); raises ValueError for a bad key file."""
    from grid_bus.run_key import key_file
    from wind_emulator.live import Placement
    profile = str(args.dds_profile.resolve()) if args.dds_profile else None
    peers = peer_list(args.peers)
    if args.role == "all":
        return Placement(peers=peers, transport=args.transport, startup_timeout_s=args.startup_timeout,
                         dds_profile=profile, composed=not args.separate_processes)
    key = key_file(args.run_key_file, create=args.role == "grid")
    return Placement(args.role, part_numbers(args), key,
                     peers, args.transport, args.startup_timeout, profile)


def run(args) -> int:
    from wind_emulator.live import run_live
    sc = load_checked_scenario(args, "run", check_arguments)
    if sc is None:
        return 2
    from wind_emulator.domain import DomainInUse
    try:
        placement = placement_of(args, len(sc.data.devices))
    except ValueError as err:
        print(f"wind-emulator run: --run-key-file: {err}", file=sys.stderr)
        return 2
    run_dir = args.run_dir or pathlib.Path(tempfile.mkdtemp(prefix=f"wind-emulator-{sc.data.name}-"))
    try:
        code, line = run_live(sc, run_dir, args.record, args.real_time_factor, args.duration,
                              args.process_per_device, args.device_timeout, device_processes=args.device_processes,
                              domain_id=args.domain_id, discovery_range=args.discovery_range,
                              on_record_failure=args.on_record_failure, placement=placement,
                              namespace=args.namespace.strip("/"), live_parameters=args.live_parameters)
    except DomainInUse as err:
        print(f"wind-emulator run: {err}; pass --domain-id N (or unset ROS_DOMAIN_ID to let run choose a free one)",
              file=sys.stderr)
        return 2
    print(line)
    if args.record:
        print(f"bag: {args.record}")
        print(recording_report(args.record))
    return code


def recording_report(bag_dir) -> str:
    """One line per output topic that lacks steps, or one line saying every step is there."""
    from wind_emulator.bag.coverage import step_coverage
    from wind_emulator.bag.errors import BagError
    try:
        coverage = step_coverage(bag_dir)
    except (BagError, OSError) as err:
        return f"warning: the bag cannot be read back: {err}"
    lossy = [f"warning: {c.topic} holds {c.describe()}" for c in coverage.values() if c.missing.size]
    if lossy:
        return "\n".join(lossy)
    last = max((c.last_step for c in coverage.values()), default=-1)
    if last < 0:
        return "warning: the bag holds no step (the run never stepped, or nothing was recorded)"
    return f"recorded: {last + 1} of {last + 1} steps (0 ... {last}) on every output topic ({len(coverage)} topics)"
