"""The `wind-emulator` command line (docs/architecture.md section 5).

Each subcommand lives in its own module `wind_emulator.commands.<name>` (or MODULES[name]) with two
functions, `add_arguments(parser)` and `run(args) -> int`; this module only dispatches.
"""
import argparse
import importlib
import os
import signal
import sys

#: subcommand -> one-line help; the module wind_emulator.commands.<name> implements it.
COMMANDS = {
    "info": "summary of a bag directory (like ros2 bag info)",
    "reindex": "rebuild metadata.yaml of a bag from its MCAP file (like ros2 bag reindex)",
    "run": "live emulation over ROS 2: grid-bus node, device nodes, optional recorder",
    "params": "the ROS 2 parameter file of a live run (for ros2 launch), without starting it",
    "simulate": "offline run of a scenario to a bag (lockstep, or the DAE reference)",
    "eig": "small-signal modes of a scenario at its initial point",
    "cct": "critical clearing time of a scenario's fault, by bisection on the run's verdict (offline)",
    "sweep": "every case of a study (values varied, CCTs, peaks, modes) offline on Dask, one table and its plots",
    "analyze": "summary table, plots, modes and CSV export of a recorded run",
    "compare": "error metrics (NRMSE, max, first-swing peak, modes) and overlay plot of two runs",
    "equivalent": "the paper's wind-park equivalent (Section V) of a scenario, as a runnable scenario",
    "replay": "republish a bag's messages onto their topics with their recorded timing (like ros2 bag play)",
    "scenario": "the scenario a bag was made from (live: with the events injected during the run)",
    "import": "a PSS/E RAW or MATPOWER network as a network YAML file",
    "powerflow": "the power flow of a network (YAML, PSS/E RAW or MATPOWER), per bus",
}
#: a subcommand whose module is not named after it (`import` is a Python keyword)
MODULES = {"import": "import_case"}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="wind-emulator", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, help_text in COMMANDS.items():
        module = importlib.import_module(f"wind_emulator.commands.{MODULES.get(name, name)}")
        p = sub.add_parser(name, help=help_text, description=help_text)
        module.add_arguments(p)
        p.set_defaults(_run=module.run)
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args._run(args)
    except BrokenPipeError:
        # the reader of the output left (`wind-emulator powerflow ... | head`): no traceback, and
        # nothing more written to the closed pipe at exit; 141 = 128 + SIGPIPE, as a shell reports it
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 128 + signal.SIGPIPE


if __name__ == "__main__":
    sys.exit(main())
