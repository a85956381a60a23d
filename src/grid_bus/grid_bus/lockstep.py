"""The lockstep step sequence of docs/architecture.md section 3, on the grid side.

One step k: solve the network at t_k from every source; if grid events fall on k, send stage 0
(the pre-switch solution; devices output but do not integrate), apply the events, solve again
and send stage 2 (the post-switch solution; devices integrate from it); otherwise send stage 0
with integrate = true. The devices' replies are their sources at t_(k+1); the grid then
advances its machines. How the exchange reaches the devices is the caller's: the offline
simulator calls the device half directly, the grid-bus node publishes /grid/_step and waits for
every device host's /<host>/_sources. Both run this same sequence, so a live run and an offline run agree to
round-off.
"""
import copy
from dataclasses import dataclass

import numpy as np

from grid_bus.events import PROTECTION, Event
from grid_bus.events.queue import EventQueue
from grid_bus.grid_half import EventError, GridHalf, Solution
from grid_bus.jit import jit
from grid_bus.network.capacitor_banks import BANK_CONTROLLER
from grid_bus.network.power_flow import SolveError
from grid_bus.stability import InductionCircuits, StabilityCriteria, StabilityMonitor

STAGE_SOLUTION, STAGE_PREDICTOR, STAGE_POST_EVENT = 0, 1, 2
#: where every device host announces its devices (DeviceGroup); its exchange is /<host>/_sources
DEVICE_HOSTS_TOPIC = "device_hosts"    #: relative: under the run's namespace
# The lockstep's own topics and service are hidden (a name part starting with "_", the ROS 2
# convention that keeps them out of `ros2 topic list` and `ros2 bag record -a`): they carry the
# exchange, not results.
STEP_TOPIC = "grid/_step"                        #: StepCommand, grid -> device hosts
SOURCES_TOPIC = "_sources"                       #: DeviceSources, /<host>/_sources, host -> grid
INITIALISE_SERVICE = "_initialise_devices"       #: InitialiseDevices, /<host>/_initialise_devices
RECORDER_READY_TOPIC = "recorder/_ready"         #: std_msgs/String, the recorder is subscribed
RECORDER_PROGRESS_TOPIC = "recorder/_progress"   #: RecorderProgress, what the recorder holds

#: allowed ranges of a run's settings, name -> (low, high, low excluded): the grid node's parameter
#: descriptors, `wind-emulator run`'s option checks and the scenario's step_s all use these
RUN_RANGES = {"step_s": (1e-5, 0.05, True), "duration_s": (0.0, 1e6, True),
              "real_time_factor": (0.0, 1000.0, False), "device_timeout_s": (0.01, 600.0, False),
              "startup_timeout_s": (1.0, 3600.0, False)}
#: defaults of a run's settings, stated once: the scenario's step, the grid node's parameters and
#: `wind-emulator run`'s options (h = 1/240 s: four steps per 60 Hz cycle, docs/architecture.md section 3)
RUN_DEFAULTS = {"step_s": 1.0 / 240.0, "real_time_factor": 1.0, "device_timeout_s": 1.0}


def name_list(names, most=10) -> str:
    """Names for a log line: all of them, or the first `most` and how many in all (a park may have 1,000)."""
    names = list(names)
    return ", ".join(names) if len(names) <= most else f"{', '.join(names[:most])} ... ({len(names)} in all)"


def counted(n: int, noun: tuple) -> str:
    """'1 reply', '3 replies': n and noun = (singular, plural) for a summary line."""
    return f"{n} {noun[0] if n == 1 else noun[1]}"


@dataclass
class Exchange:
    """What the grid sends at one exchange (the content of a StepCommand)."""
    step: int
    stage: int
    integrate: bool
    h: float
    solution: Solution


class LockstepRun:
    """One run of the lockstep, steps 0 .. n_steps of the grid half against the devices, with the
    run's events and its stop rules: the one loop of the offline simulator and the grid-bus node,
    which keep only transport, recording and pacing.

    grid : GridHalf, initialised; queue : the run's EventQueue (its grid events act here; take the
    device inputs off it first, queue.take_device_events: the device half applies them);
    exchange(Exchange) -> the devices' Norton currents after it (complex (n_dev,), system base);
    source_i : those currents at t_0; device_state() -> (slip, driving torque) of the devices at
    t_k ((n_dev,) each, the torque in pu on the device base; nan: a device out of the run);
    circuits : their InductionCircuits; criteria : the run's StabilityCriteria (grid_bus.stability);
    on_solution(Exchange) : each recorded exchange (stage 0, and 2 at an event step), after the
    devices replied; on_event(Event) : each event that acted, with its description;
    breakers_opening() -> the indices of the devices whose protection opens their breaker at the
    next step boundary, as the replies to a step's last exchange said (the run queues a
    trip_device of each there, requester "protection"; None: no device has a protection).

    `status` is "running" until the run ends "finished", "failed" (a network that cannot be
    solved, an event that cannot be applied, a state not finite) or "unstable" (a machine out of
    step or a device beyond pull-out, grid_bus.stability); `message` says why it ended and when;
    `events` holds every event that acted, then the end of a run that did not finish; `k` is the
step being run (the last one once ended), `exchanges` counts the exchanges sent.
    """

    def __init__(self, grid: GridHalf, queue: EventQueue, exchange, source_i, device_state,
                 circuits: InductionCircuits, criteria: StabilityCriteria | None = None, on_solution=None,
                 on_event=None, breakers_opening=None):
        self.grid, self.queue, self.exchange = grid, queue, exchange
        self.breakers_opening = breakers_opening
        self.source_i = source_i
        self.device_state = device_state
        self.monitor = StabilityMonitor(grid.device_names, circuits, grid.h, criteria)
        self.on_solution, self.on_event = on_solution, on_event
        self.n_steps = queue.n_steps
        self.k = 0                     # the step to run next (the last one run, once ended)
        self.status, self.message = "running", ""
        self.events = []
        self.exchanges = 0             # exchanges sent (one a step, two at a step with grid events)

    @property
    def running(self) -> bool:
        return self.status == "running"

    def warm(self):
        """Load the compiled kernels of the grid half's step and of the stop rules (numba loads a
        cached kernel at its first call, which step 0 of a live run paid otherwise) on copies of
        the grid and the monitor; the run is left as it was."""
        g, monitor = copy.deepcopy(self.grid), copy.deepcopy(self.monitor)
        sol = g.solve(self.source_i)
        g.machine_outputs(sol)
        g.branch_flows(sol.v_bus)
        monitor.check(g, sol, *self.device_state(), 0.0)
        g.banks.decide(0, g.h, sol.v_bus)
        g.advance(sol)

    def step(self):
        """Run step k: the exchange at t_k and, unless it is the last, the advance to t_(k+1); then
        the stop rules. Returns the step's last Exchange (also when a stop rule then ended the
        run), or None when the step itself failed (status "failed")."""
        k, g = self.k, self.grid
        t_s = k * g.h
        try:
            ex = self._exchanges(k, self.queue.pop(k), last=k == self.n_steps)
        except (SolveError, EventError) as err:
            self._end("failed", f"failed at t = {t_s:.4f} s: {err}")
            return None
        if self.breakers_opening is not None:
            self.queue_openings(self.breakers_opening())
        self.queue_switchings(g.banks.decide(k, g.h, ex.solution.v_bus))
        verdict = self.monitor.check(g, ex.solution, *self.device_state(), t_s)
        self._close_step(verdict, all_finite(g.x_m) and all_finite(self.source_i))
        return ex

    def took_steps(self, n: int, verdict=None, finite=True, switchings=(), openings=()):
        """n steps k .. k + n - 1 were run elsewhere (the offline simulator's compiled loop, the same
        kernels in the order of `step`), none of them the last nor one with events, their
        exchanges recorded; the last of them judged `verdict` (the monitor's message or None), left
        finite states or not, had its banks' controllers decide `switchings` [(bank, steps)] and its
        devices' protection open the breakers of `openings` (device indices) at the next step."""
        self.exchanges += n
        self.k += n - 1
        self.queue_openings(openings)
        self.queue_switchings(switchings)
        self._close_step(verdict, finite)

    def queue_openings(self, devices):
        """The breakers the devices' protection opens at step k + 1, as trip_device events there
        (requester "protection"; a device already out, or the last step: none)."""
        k, g = self.k, self.grid
        for j in devices if k < self.n_steps else ():
            if g.device_on[j]:
                self.queue.by_step[k + 1].append(Event.at(k + 1, g.h, "trip_device", g.device_names[j],
                                                          requester=PROTECTION))

    def queue_switchings(self, decisions):
        """The capacitor banks' controllers' decisions at step k [(bank, steps)], as switch_bank events
        at k + 1 (requester "bank_controller"; none after the last step)."""
        k = self.k
        for bank, steps in decisions if k < self.n_steps else ():
            self.queue.by_step[k + 1].append(Event.at(k + 1, self.grid.h, "switch_bank", bank, steps=steps,
                                                      requester=BANK_CONTROLLER))

    def next_event_step(self) -> int:
        """The first step from k on with grid events (n_steps when none is queued before it)."""
        return min((s for s, evs in self.queue.by_step.items() if evs and s >= self.k), default=self.n_steps)

    def _close_step(self, verdict, finite: bool):
        g, t_s = self.grid, self.k * self.grid.h
        if verdict is not None:
            self._end("unstable", verdict)
        elif not finite:
            self._end("failed", f"failed: a state is not finite after t = {t_s:.4f} s")
        elif self.k == self.n_steps:
            self.status = "finished"
            self.message = f"finished {self.n_steps} steps ({self.n_steps * g.h:g} s) {self.monitor.summary(g)}".rstrip()
            out = [name for name, on in zip(g.device_names, g.device_on) if not on]
            if out:
                self.message += f"; {counted(len(out), ('device', 'devices'))} out of the network: {name_list(out)}"
        else:
            self.k += 1

    def _end(self, status, message):
        self.status, self.message = status, message
        self.events.append(Event.at(self.k, self.grid.h, status, "", requester="lockstep", description=message))

    def _exchanges(self, k: int, grid_events, last: bool) -> Exchange:
        """The step sequence of the module docstring; the devices' sources after it in source_i."""
        g = self.grid
        sol = g.solve(self.source_i)
        stage = STAGE_SOLUTION
        if grid_events:
            grid_events = _by_hand_first(grid_events)
            self._send(Exchange(k, STAGE_SOLUTION, False, g.h, sol))
            for ev in grid_events:
                acted = ev.acted(g.apply(ev.kind, ev.target, ev.r_pu, ev.x_pu, ev.steps))
                self.events.append(acted)
                if self.on_event:
                    self.on_event(acted)
            sol = g.solve(self.source_i)
            stage = STAGE_POST_EVENT
        ex = Exchange(k, stage, not last, g.h, sol)
        self._send(ex)
        if not last:
            g.advance(sol)
        return ex

    def _send(self, ex: Exchange):
        self.exchanges += 1
        self.source_i = self.exchange(ex)
        if self.on_solution:
            self.on_solution(ex)


def _by_hand_first(events) -> list:
    """A step's events without the bank controllers' switchings of a bank switched by hand there too."""
    by_hand = {ev.target for ev in events if ev.kind == "switch_bank" and ev.requester != BANK_CONTROLLER}
    return [ev for ev in events if not (ev.kind == "switch_bank" and ev.requester == BANK_CONTROLLER
                                        and ev.target in by_hand)]


@jit
def all_finite(a):
    for value in a.flat:
        if not np.isfinite(value):
            return False
    return True
