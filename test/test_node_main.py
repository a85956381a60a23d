"""grid_bus.node_main.run_node_main, the `main` of every node executable, with fake nodes and a
fake rclpy and executor (no ROS, no processes): exit statuses, the error line, the hooks, and
the clean-up that happens however the main ends."""
import os
import signal
import time

import pytest
from rclpy.executors import ExternalShutdownException
from rclpy.signals import SignalHandlerOptions

from grid_bus import node_main
from grid_bus.node_main import BAD_PARAMETERS, Stop, run_node_main


class FakeNode:
    def __init__(self, name, log):
        self.name, self.log = name, log

    def destroy_node(self):
        self.log.append(f"destroy {self.name}")


class FakeExecutor:
    def __init__(self, log):
        self.log = log

    def add_node(self, node):
        self.log.append(f"add {node.name}")


class FakeRclpy:
    def __init__(self, log):
        self.log = log

    def init(self, args=None, signal_handler_options=SignalHandlerOptions.ALL):
        self.log.append(f"init {signal_handler_options.name}")

    def try_shutdown(self):
        self.log.append("shutdown")


class BagLikeError(RuntimeError):
    """An error a node declares (as the recorder's BagError)."""


@pytest.fixture
def log(monkeypatch):
    """What the fake rclpy, executor and nodes were asked to do, in order."""
    calls = []
    monkeypatch.setattr(node_main, "rclpy", FakeRclpy(calls))
    monkeypatch.setattr(node_main, "EventsExecutor", lambda: FakeExecutor(calls))
    return calls


def two_nodes_then(error, log):
    """A build that makes two nodes, then raises `error` (None: returns the second node)."""
    def build(add):
        add(FakeNode("a", log))
        b = add(FakeNode("b", log))
        if error is not None:
            raise error
        return b
    return build


def test_a_run_adds_every_node_and_ends_with_its_status(log):
    code = run_node_main("demo", two_nodes_then(None, log), lambda node, executor: log.append(f"run {node.name}") or 3)
    assert code == 3
    assert log == ["init ALL", "add a", "add b", "run b", "destroy a", "destroy b", "shutdown"]


def test_bad_parameters_are_one_line_and_status_2_and_destroy_the_nodes_built(log, capsys):
    build = two_nodes_then(ValueError("demo: parameter 'x' is empty"), log)
    code = run_node_main("demo", build, lambda *_: pytest.fail("run after a failed build"),
                         finish=lambda *_: pytest.fail("finish after a failed build"))
    assert code == BAD_PARAMETERS == 2
    assert capsys.readouterr().err == "demo: error: parameter 'x' is empty\n"      # no doubled NAME
    assert log == ["init ALL", "destroy a", "destroy b", "shutdown"]


def test_a_declared_error_ends_with_its_status_and_the_error_line(log, capsys):
    def run(node, executor):
        raise BagLikeError("disk full")
    assert run_node_main("demo", two_nodes_then(None, log), run, errors={BagLikeError: 1}) == 1
    assert capsys.readouterr().err == "demo: error: disk full\n"
    assert log[-3:] == ["destroy a", "destroy b", "shutdown"]


@pytest.mark.parametrize("end", [KeyboardInterrupt, ExternalShutdownException])
def test_ctrl_c_and_rclpy_shutdown_are_a_normal_end_that_still_finishes(log, end):
    def run(node, executor):
        raise end()
    finished = []
    code = run_node_main("demo", two_nodes_then(None, log), run,
                         finish=lambda node, code: finished.append((node.name, code)) or 130)
    assert finished == [("b", 0)] and code == 130                # finish sees the status and sets it
    assert log[-3:] == ["destroy a", "destroy b", "shutdown"]


def test_an_unexpected_error_propagates_after_the_clean_up(log):
    def run(node, executor):
        raise RuntimeError("a bug")
    with pytest.raises(RuntimeError, match="a bug"):
        run_node_main("demo", two_nodes_then(None, log), run)
    assert log[-3:] == ["destroy a", "destroy b", "shutdown"]


def test_a_stop_takes_sigint_and_sigterm_and_restores_their_handlers(log):
    before = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    stop = Stop()

    def run(node, executor):
        os.kill(os.getpid(), signal.SIGTERM)
        os.kill(os.getpid(), signal.SIGINT)                  # a second signal changes nothing
        return 0 if stop.reason == "SIGTERM" else 1

    assert run_node_main("demo", two_nodes_then(None, log), run, stop=stop,
                         signal_handler_options=SignalHandlerOptions.ALL) == 0
    assert log[0] == "init NO"                               # rclpy's handlers off
    assert {s: signal.getsignal(s) for s in before} == before


def test_without_a_stop_ctrl_c_is_a_keyboard_interrupt_the_run_can_catch(log):
    def run(node, executor):                                 # as the grid's: say the run is over
        try:
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(1.0)
        except KeyboardInterrupt:
            return 130
        return 1
    assert run_node_main("demo", two_nodes_then(None, log), run, signal_handler_options=SignalHandlerOptions.NO) == 130
    assert log[0] == "init NO"


def test_a_stop_keeps_its_first_reason():
    stop = Stop()
    assert not stop and stop.reason is None
    stop.request("SIGINT")
    stop.request("the end of the run")
    assert stop and stop.reason == "SIGINT"
