"""The lockstep run (grid_bus.lockstep.LockstepRun), the one loop of the offline simulator and the
live grid node, against devices faked by an exchange function: the step sequence at an event
step, the events that acted, and how a run ends. Milliseconds, no processes.
"""
from pathlib import Path

import numpy as np
import pytest

from grid_bus.events import Event
from grid_bus.events.queue import EventQueue
from grid_bus.grid_half import GridHalf
from grid_bus.lockstep import STAGE_POST_EVENT, STAGE_SOLUTION, LockstepRun
from grid_bus.network.case import load_case
from grid_bus.stability import InductionCircuits

ROOT = Path(__file__).resolve().parents[1]
H = 1.0 / 240.0
N_STEPS = 12
Y_DEVICE = 0.5 - 2.0j          # a device's Norton admittance [pu, system base]
I_DEVICE = 1.0 - 1.5j          # and its Norton current, held
#: the device's steady-state circuit (config/generators/ig_1p68.yaml) on a 1.68 MVA base
CIRCUIT = InductionCircuits.of(0.0048, 0.090, 3.80, 0.0104, 0.090, 0.0168)


def make_run(case_file, events=(), current=lambda ex: np.array([I_DEVICE]), slip=lambda k: 0.0, n_steps=N_STEPS,
             torque=1.0):
    case = load_case(ROOT / "config" / "networks" / case_file)
    bus = case.buses[0].id
    grid = GridHalf(case, ["dev"], [bus], np.array([Y_DEVICE]), H)
    grid.initialise(lambda v: np.zeros(1, dtype=complex))
    queue = EventQueue(case, n_steps, H, [Event.at(k, H, kind, bus if kind.endswith("fault") else target)
                                          for k, kind, target in events])
    queue.grid = grid
    sent = []

    def exchange(ex):
        sent.append((ex.step, ex.stage, ex.integrate))
        return current(ex)

    run = LockstepRun(grid, queue, exchange, np.array([I_DEVICE]),
                      lambda: (np.array([slip(run.k)]), np.array([torque])), CIRCUIT)
    return run, sent


def run_to_end(run):
    while run.running:
        run.step()
    return run


def test_a_step_with_a_fault_is_two_exchanges_around_the_switch_and_the_events_are_kept_described():
    run, sent = make_run("fig7.yaml", [(3, "apply_fault", ""), (5, "clear_fault", "")])
    run_to_end(run)
    assert (run.status, run.k) == ("finished", N_STEPS)
    assert run.message.startswith(f"finished {N_STEPS} steps ({N_STEPS * H:g} s) (stable: "), run.message
    assert run.exchanges == N_STEPS + 1 + 2 == len(sent)
    assert [s for s in sent if s[0] == 3] == [(3, STAGE_SOLUTION, False), (3, STAGE_POST_EVENT, True)]
    assert sent[-1] == (N_STEPS, STAGE_SOLUTION, False)                     # the last step does not integrate
    bus = run.grid.bus_ids[0]
    assert [(e.step, e.t_s, e.kind, e.description) for e in run.events] == [
        (3, 3 * H, "apply_fault", f"three-phase fault at bus {bus} (bolted)"),
        (5, 5 * H, "clear_fault", f"fault at bus {bus} cleared")]


def test_a_source_that_is_not_finite_fails_the_run_at_its_step():
    run, _ = make_run("infinite_bus.yaml", current=lambda ex: np.array([np.nan if ex.step == 4 else I_DEVICE]))
    run_to_end(run)
    assert (run.status, run.k) == ("failed", 4)
    assert run.message == f"failed: a state is not finite after t = {4 * H:.4f} s"
    assert (run.events[-1].kind, run.events[-1].step, run.events[-1].description) == ("failed", 4, run.message)


def test_an_event_that_cannot_act_fails_the_run_and_the_step_returns_nothing():
    run, _ = make_run("infinite_bus.yaml", [(2, "clear_fault", "")])      # no fault to clear
    run.step(), run.step()
    assert run.step() is None and (run.status, run.k) == ("failed", 2)
    assert run.message.startswith(f"failed at t = {2 * H:.4f} s: clear_fault") and "no fault" in run.message


# The device sits at the infinite bus (Thevenin source 1 pu behind 0): pull-out slip -0.0584
# (test_core_physics); its steady-state torque at s = -0.2 there is 1.47 pu (eq. 14.1:
# |V_TH| = 3.8 / |0.0048 + j3.89| = 0.97686, R_r/s = -0.052, Z_TH = 0.00458 + j0.08792:
# 0.95426 x 0.052 / ((0.00458 - 0.052)^2 + 0.17792^2) = 1.4662 pu)
@pytest.mark.parametrize("slip, torque, status", [
    (lambda k: -0.2, 2.0, "finished"),              # beyond its unstable equilibrium, but not moving away
    (lambda k: -0.2 - 1e-5 * k, 2.0, "unstable"),   # beyond it and moving away
    (lambda k: -0.2 - 1e-5 * k, 1.4, "finished")])  # beyond pull-out, moving away, but the steady state holds 1.47 pu
def test_a_device_running_away_beyond_its_unstable_equilibrium_ends_the_run_unstable_after_half_a_second(slip, torque,
                                                                                                        status):
    run, _ = make_run("infinite_bus.yaml", slip=slip, n_steps=240, torque=torque)   # 1 s; the rule holds 0.5 s = 120 steps
    run_to_end(run)
    assert run.status == status, run.message
    if status == "unstable":
        assert run.k == 120 and run.message.startswith(f"unstable: dev ran away at t = {120 * H:.4f} s")
    else:
        assert "(undecided: dev still beyond its pull-out slip at the end" in run.message, run.message


def test_warm_leaves_the_run_as_it_was():
    """LockstepRun.warm (the live grid loads its step kernels before step 0) works on copies: a run
    warmed first steps through the same solutions, bit for bit, as one that was not."""
    events = [(3, "apply_fault", ""), (5, "clear_fault", "")]
    plain, _ = make_run("fig7.yaml", events)
    warmed, _ = make_run("fig7.yaml", events)
    x_before = warmed.grid.x_m.copy()
    warmed.warm()
    assert np.array_equal(warmed.grid.x_m, x_before) and warmed.k == 0 and warmed.exchanges == 0
    for run in (plain, warmed):
        run.v = []
        while run.running:
            run.v.append(run.step().solution.v_bus.copy())
    assert (warmed.status, warmed.k) == (plain.status, plain.k) == ("finished", N_STEPS)
    assert all(np.array_equal(a, b) for a, b in zip(plain.v, warmed.v)) and len(plain.v) == len(warmed.v)
    assert np.array_equal(plain.grid.x_m, warmed.grid.x_m)
