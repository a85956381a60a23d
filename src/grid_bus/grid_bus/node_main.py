"""The `main` every node executable shares: run_node_main(name, build, run, ...).

It owns what the executables (grid_bus, park, turbine, recorder, player) have in common:
rclpy.init with the signal handling the node needs, building the node(s), one EventsExecutor
with every node added, bad parameters as one line `NAME: error: ...` on stderr, Ctrl-C
(KeyboardInterrupt) and rclpy's shutdown (ExternalShutdownException) as a normal end, and, in
every case, the node's `finish`, then every node built destroyed, rclpy.try_shutdown() and
the signal handlers it installed restored. What each node does with its run is its own
`run` (and `finish`) hook. grid_bus never imports wind_emulator: this module is the grid's too.

Exit statuses of the node executables (one place; `wind-emulator run` reports the grid's and
the device processes' as its own, see its --help):

- 0: a normal end: the run finished, the playback ended, SIGINT/SIGTERM or rclpy's shutdown
  (a device process: the grid reported the run finished);
- 1: the run failed or was unstable (grid_bus; a device process when the grid said so or was
  silent too long), or the playback could not go on (player: PlayerError);
- 2 (BAD_PARAMETERS): bad parameters or input: ValueError (grid_bus.schema.ConfigError is
  one) or an error the node declares (the recorder's BagError) while building or running;
- 3: the run finished, but devices were declared lost (grid_bus; a device process);
- 4: recording failed (grid_bus; the recorder: a full disk);
- 130: the run was stopped by Ctrl-C (grid_bus; a device process when the grid said so).
"""
import gc
import signal
import sys

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.signals import SignalHandlerOptions

BAD_PARAMETERS = 2     #: exit status of bad parameters (ValueError, ConfigError, a node's declared errors)
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class Stop:
    """A request to end a node's run, set by SIGINT/SIGTERM (run_node_main's `stop`) or by
    the node itself; `reason` is the first one given (a later one changes nothing)."""

    def __init__(self):
        self.reason = None

    def request(self, reason: str) -> None:
        if self.reason is None:
            self.reason = reason

    def __bool__(self) -> bool:
        return self.reason is not None


def error_line(name: str, err: BaseException) -> str:
    """`NAME: error: MESSAGE`, without a leading `NAME: ` the message may already have."""
    return f"{name}: error: {str(err).removeprefix(name + ': ')}"


def run_node_main(name, build, run, *, args=None, errors=None, finish=None, stop=None,
                  signal_handler_options=SignalHandlerOptions.ALL) -> int:
    """rclpy.init, built = build(add), run(built, executor), then clean up; the exit status.

    build(add): makes the nodes, passing each to add(node) (which returns it) as soon as it
    exists, so that a build failing halfway still destroys those made; returns what run and
    finish get (the node, or the device host). Every node added is added to the executor.
    run(built, executor): the node's own run; returns the exit status.
    errors: {exception class: exit status} of the errors the node declares, besides
    ValueError (-> BAD_PARAMETERS); each ends the main with error_line on stderr.
    finish(built, status): called in any case once build has returned, before the nodes are
    destroyed; returns the exit status.
    stop: a Stop that SIGINT and SIGTERM request (with the signal's name) instead of
    raising KeyboardInterrupt or shutting rclpy down; the handlers are restored at the end.
    signal_handler_options: rclpy's, without `stop` (ALL: SIGINT/SIGTERM shut rclpy down;
    NO: Ctrl-C raises KeyboardInterrupt in run, which can then still say the run is over).
    """
    statuses = {**(errors or {}), ValueError: BAD_PARAMETERS}
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO if stop is not None else signal_handler_options)

    def on_signal(signum, _frame):
        stop.request(signal.Signals(signum).name)

    previous = {} if stop is None else {s: signal.signal(s, on_signal) for s in STOP_SIGNALS}
    nodes, code, built, executor, finishing = [], 0, None, None, False

    def add(node):
        nodes.append(node)
        return node

    try:
        built = build(add)
        finishing = finish is not None          # build returned: finish, whatever happens next
        executor = EventsExecutor()
        for node in nodes:
            executor.add_node(node)
        code = run(built, executor)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except tuple(statuses) as err:
        print(error_line(name, err), file=sys.stderr, flush=True)
        code = next(status for kind, status in statuses.items() if isinstance(err, kind))
    finally:
        try:
            if finishing:
                code = finish(built, code)
        finally:
            # the run is over: a SIGINT/SIGTERM now (`wind-emulator run` stopping a process that is
            # still tearing down) would raise KeyboardInterrupt inside rclpy's C++ teardown, which
            # aborts the process ("terminate called after throwing ... error_already_set", at the
            # end of every 100-device park process): ignore them until every node, service and
            # the executor are gone (seconds at most; whoever stops the process escalates to SIGKILL)
            during_teardown = {s: signal.signal(s, signal.SIG_IGN) for s in STOP_SIGNALS}
            try:
                for node in nodes:
                    node.destroy_node()
                rclpy.try_shutdown()
                nodes.clear()
                built = executor = None
                gc.unfreeze()                   # a device process froze its nodes (nodes/_spin.py)
                gc.collect()
            finally:
                for s, handler in {**during_teardown, **previous}.items():
                    if handler is not None:      # None: a handler set outside Python (rclpy's), gone with it
                        signal.signal(s, handler)
    return code
