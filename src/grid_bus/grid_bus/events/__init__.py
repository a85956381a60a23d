"""Events of a run, declared once (docs/architecture.md section 3): the kinds, the one typed
`Event` (a scenario's, a service request's, and the record of one that acted), and the rules by
which a time becomes a step. No ROS.

    grid_bus.events.text    how an applied event is described, and read back
    grid_bus.events.queue   the grid's queue of coming events and the rules a request must pass

Where an event goes: the scenario's events (wind_emulator.scenario.timed_events) and the
requests the grid-bus node's services take go into an EventQueue; the lockstep run
(grid_bus.lockstep.LockstepRun) applies the grid kinds at their step boundaries, the device half
the device inputs; each event that acted is kept (offline: RunResult.events) or published on
/grid/events with its description, and read back from a bag as the same type
(wind_emulator.bag.provenance, wind_emulator.analysis.signals).
"""
from dataclasses import dataclass, replace
import math

#: what the grid half applies at a step boundary (each makes the step two exchanges: before and after the switch)
GRID_EVENT_KINDS = ("apply_fault", "clear_fault", "trip_branch", "close_branch", "trip_device", "switch_bank")
#: the device inputs (the device half applies them)
DEVICE_EVENT_KINDS = ("set_wind", "brake_pulse")
#: every kind a scenario may give
SCENARIO_EVENT_KINDS = GRID_EVENT_KINDS[:4] + DEVICE_EVENT_KINDS + GRID_EVENT_KINDS[4:]
#: scenario events whose target is a device: its inputs, and tripping it out of the network
DEVICE_TARGET_KINDS = DEVICE_EVENT_KINDS + ("trip_device",)
#: the requester of the trip_device a device's protection asks for (its breaker opens), and the kind
#: of the report of the relay that tripped (which relay, the value it measured)
PROTECTION, RELAY_TRIP = "protection", "relay_trip"


@dataclass(frozen=True)
class Event:
    """One event at step boundary `step` (time t_s = step h [s]): a kind above, or one a run only
    records: "device_lost" (the live grid declared a device lost) and "unstable" or "failed" (the
    end of a run that did not finish, its message as description).

    The values that belong to its kind: apply_fault r_pu + j x_pu (system base; 0 = bolted);
    set_wind wind_mps [m/s] over ramp_steps; brake_pulse torque_pu [pu of rated torque] over
    duration_steps; switch_bank the bank's `steps` in after it; the others have none. `description` is how the event was described once it
    acted ('' before; grid_bus.events.text); `requester` who asked for it.
    """
    step: int
    t_s: float
    kind: str
    target: str
    r_pu: float = 0.0
    x_pu: float = 0.0
    wind_mps: float = 0.0
    ramp_steps: int = 0
    torque_pu: float = 0.0
    duration_steps: int = 0
    steps: int = 0
    requester: str = "scenario"
    description: str = ""

    @classmethod
    def at(cls, step: int, h: float, kind: str, target: str, **values) -> "Event":
        """The event of `kind` on `target` at step `step` of a run with step h [s]."""
        return cls(step, step * h, kind, target, **values)

    @classmethod
    def of_message(cls, message) -> "Event":
        """The event a decoded /grid/events message (GridEvent) records: step, time (its header
        stamp; the bare stamp of bags made before the Header), kind, target, requester and
        description (the values are in the description: grid_bus.events.text.parse)."""
        return cls(int(message.step), message_time_s(message), message.kind, message.target,
                   requester=message.requester, description=message.description)

    def acted(self, description: str) -> "Event":
        """This event as recorded once it acted, with its description."""
        return replace(self, description=description)


def message_time_s(message) -> float:
    """Sim time of a decoded output message [s]: its header.stamp (the bare stamp of bags made before
    the output messages had a Header)."""
    stamp = getattr(message, "header", message).stamp
    return stamp.sec + stamp.nanosec * 1e-9


def steps_of(duration_s: float, h: float) -> int:
    """A duration as whole steps of h, as every part of a run rounds it: round(duration / h)."""
    return int(round(duration_s / h))


def first_step_at_or_after(t_s: float, h: float) -> int:
    """The first step boundary at or after t_s (a request's `at_time_s`; 1e-9 of a step of slack
    so that a time written as k h is step k)."""
    return math.ceil(t_s / h - 1e-9)
