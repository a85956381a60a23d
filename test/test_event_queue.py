"""The rules a fault or switching request must pass (grid_bus.events.queue), on the Fig. 7 case at
h = 1/240 s, without ROS: the step a request acts at, and the refusals, message by message."""
import math
import pathlib

import numpy as np
import pytest

from grid_bus.events.queue import EventQueue, Refused
from grid_bus.grid_half import GridHalf
from grid_bus.events import Event
from grid_bus.network.case import load_case

ROOT = pathlib.Path(__file__).resolve().parents[1]
H = 1.0 / 240.0
N_STEPS = 2400                      # a 10 s run


@pytest.fixture
def queue():
    case = load_case(ROOT / "config" / "networks" / "fig7.yaml")
    q = EventQueue(case, N_STEPS, H, [Event.at(240, H, "apply_fault", "17"), Event.at(240, H, "set_wind", "wt01"),
                                      Event.at(264, H, "clear_fault", "17")])
    q.grid = GridHalf(case, [], [], np.zeros(0, dtype=complex), H)
    return q


def test_a_request_acts_at_the_next_boundary_or_the_first_at_or_after_its_time(queue):
    assert queue.target_step(-1.0, now=100) == 101                      # "as soon as possible"
    assert queue.target_step(1.0, now=100) == 240                       # on a boundary (1 s = 240 h)
    assert queue.target_step(1.0 + H / 3, now=100) == 241               # between boundaries: the next one
    assert queue.target_step(1.0 - 1e-12, now=100) == 240               # round-off does not push it a step on
    with pytest.raises(Refused, match=r"at_time_s = 0.2 s is in the past \(next step boundary 0.420833 s\)"):
        queue.target_step(0.2, now=100)
    with pytest.raises(Refused, match=r"after the end of the run at 10 s; allowed \[0.420833, 10\] s"):
        queue.target_step(10.5, now=100)
    with pytest.raises(Refused, match=r"at_time_s = nan is not a number"):
        queue.target_step(math.nan, now=100)
    queue.grid = None
    with pytest.raises(Refused, match="the run has not started"):
        queue.target_step(-1.0, now=0)


def test_a_fault_with_a_duration_is_cleared_that_many_steps_later(queue):
    k, message = queue.apply_fault("15", 0.0, 0.01, 5 / 60, 2.0, now=100, requester="relay")
    assert k == 480 and message == "apply_fault 15 at t = 2 s, cleared at t = 2.08333 s"
    assert [(e.kind, e.target, e.r_pu, e.x_pu, e.requester) for e in queue.pop(480)] == [
        ("apply_fault", "15", 0.0, 0.01, "relay")]
    assert [(e.kind, e.target) for e in queue.pop(500)] == [("clear_fault", "15")]          # 5 cycles = 20 steps
    k, message = queue.apply_fault("16", 0.0, 0.0, 1e-4, -1.0, now=100, requester="relay")
    assert (k, queue.pop(102)[0].kind) == (101, "clear_fault")          # never shorter than one step


def test_faults_are_refused_where_one_is_in_force_or_queued(queue):
    with pytest.raises(Refused, match=r"bus '17' already has a fault at t = 1.0125 s"):
        queue.apply_fault("17", 0.0, 0.0, 0.0, 243 * H, now=100, requester="x")     # the scenario's, 240-264
    with pytest.raises(Refused, match=r"bus '17' has a fault event queued at t = 1 s; clear or wait for it first"):
        queue.apply_fault("17", 0.0, 0.0, 0.0, 0.5, now=100, requester="x")         # it would overlap it
    assert queue.apply_fault("17", 0.0, 0.0, 0.0, 1.5, now=100, requester="x")[0] == 360   # after its clearing
    queue.grid.apply("apply_fault", "15")                                            # a fault in force now
    with pytest.raises(Refused, match=r"bus '15' already has a fault at t = 0.420833 s"):
        queue.apply_fault("15", 0.0, 0.0, 0.0, -1.0, now=100, requester="x")
    assert queue.clear_fault("15", -1.0, now=100, requester="x") == (101, "clear_fault 15 at t = 0.420833 s")
    with pytest.raises(Refused, match=r"bus '16' has no fault applied at t = 0.420833 s"):
        queue.clear_fault("16", -1.0, now=100, requester="x")


def test_bad_values_are_refused_with_the_field_and_the_allowed_range(queue):
    for args, text in ((("99", 0.0, 0.0, 0.0), r"bus '99' is not a bus of network 'fig7'"),
                       (("15", math.inf, 0.0, 0.0), r"impedance r = inf, x = 0.0 pu is not finite"),
                       (("15", -0.1, 0.0, 0.0), r"r_pu = -0.1 must be >= 0"),
                       (("15", 0.0, 0.0, -1.0), r"duration_s = -1.0 must be >= 0 \(0 = until cleared\)")):
        with pytest.raises(Refused, match=text):
            queue.apply_fault(*args, -1.0, now=100, requester="x")
    with pytest.raises(Refused, match=r"branch 'L9' is not a branch of network 'fig7'"):
        queue.switch("trip_branch", "L9", -1.0, now=100, requester="x")


def test_a_branch_is_tripped_only_if_closed_and_closed_only_if_open(queue):
    assert queue.switch("trip_branch", "L15-16_1", 1.0, now=100, requester="x") == \
        (240, "trip_branch L15-16_1 at t = 1 s")
    with pytest.raises(Refused, match=r"branch 'L15-16_1' is already open at t = 1.5 s"):
        queue.switch("trip_branch", "L15-16_1", 1.5, now=100, requester="x")
    with pytest.raises(Refused, match=r"branch 'L15-16_2' is already closed at t = 1.5 s"):
        queue.switch("close_branch", "L15-16_2", 1.5, now=100, requester="x")
    assert queue.switch("close_branch", "L15-16_1", 1.5, now=100, requester="x")[0] == 360


def test_a_pending_trip_that_another_did_first_acts_as_no_change(queue):
    """A trip queued for t = 2 s, then one for t = 1 s (accepted: the branch is closed at 1 s): at
    2 s the branch is already open; the first trip says so and changes no topology."""
    assert queue.switch("trip_branch", "L15-16_1", 2.0, now=100, requester="x")[0] == 480
    assert queue.switch("trip_branch", "L15-16_1", 1.0, now=100, requester="y")[0] == 240
    g = queue.grid
    assert g.apply("trip_branch", "L15-16_1") == "branch L15-16_1 opened"
    changes = g.topology_changes
    assert g.apply("trip_branch", "L15-16_1") == "branch L15-16_1 already open: no change"
    assert g.topology_changes == changes and not g.closed[g.branch_index["L15-16_1"]]
    assert g.apply("close_branch", "L15-16_2") == "branch L15-16_2 already closed: no change"


def test_device_inputs_leave_the_queue_for_the_device_processes(queue):
    assert [(e.step, e.kind) for e in queue.take_device_events()] == [(240, "set_wind")]
    assert [e.kind for e in queue.pop(240)] == ["apply_fault"]
    assert queue.pop(240) == []
