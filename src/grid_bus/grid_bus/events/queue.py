"""The grid's queue of events for the coming steps: the scenario's, and those the grid-bus node's
services are asked for while the run steps (docs/live.md), with the rules a request must pass.

A request acts at a step boundary: `at_time_s` < 0 means the next one (step now + 1), else the
first boundary at or after it, which must lie in [now + 1, n_steps]. A fault is applied only to
a bus that has none in force once the events queued up to that step have acted, and not before
another fault event queued for that bus; a fault with a duration is also cleared
max(1, steps_of(duration, h)) steps later; a fault is cleared only where one is in force; a branch is
tripped only if closed and closed only if open, then. The first rule a request breaks is raised
as `Refused`, whose text says which and why. No ROS: the node's service handlers only translate.
"""
from collections import defaultdict
import math

from grid_bus.events import DEVICE_EVENT_KINDS, Event, first_step_at_or_after, steps_of


class Refused(ValueError):
    """A request the queue does not take; the text says why (without the event kind)."""


class EventQueue:
    """Events by step. case: the network case; n_steps, h: the run's last step and step [s]; events:
    the scenario's Events. `grid` is the run's GridHalf once it has started (until then requests
    are refused)."""

    def __init__(self, case, n_steps: int, h: float, events=()):
        self.case, self.grid = case, None
        self.bus_ids = [b.id for b in case.buses]
        self.n_steps, self.h = n_steps, h
        self.by_step = defaultdict(list)
        for ev in events:
            self.by_step[ev.step].append(ev)

    def pop(self, k: int) -> list:
        """The events of step k, in the order they act, taken off the queue."""
        return self.by_step.pop(k, [])

    def take_device_events(self) -> list:
        """The device inputs of the queue (set_wind, brake_pulse), in step order, taken off it: the
        device processes apply those themselves."""
        taken = []
        for k in sorted(self.by_step):
            taken += [e for e in self.by_step[k] if e.kind in DEVICE_EVENT_KINDS]
            self.by_step[k] = [e for e in self.by_step[k] if e.kind not in DEVICE_EVENT_KINDS]
        return taken

    def target_step(self, at_time_s: float, now: int) -> int:
        """The step a request made during step `now` acts at (module docstring)."""
        if not math.isfinite(at_time_s):
            raise Refused(f"at_time_s = {at_time_s} is not a number")
        if self.grid is None:
            raise Refused("the run has not started")
        k_next = now + 1
        if at_time_s < 0:
            return k_next
        k = first_step_at_or_after(at_time_s, self.h)
        if k < k_next:
            raise Refused(f"at_time_s = {at_time_s:g} s is in the past (next step boundary {k_next * self.h:.6g} s)")
        if k > self.n_steps:
            raise Refused(f"at_time_s = {at_time_s:g} s is after the end of the run at {self.n_steps * self.h:.6g} s; "
                          f"allowed [{k_next * self.h:.6g}, {self.n_steps * self.h:.6g}] s")
        return k

    def _queued_until(self, k: int) -> list:
        return [ev for kk in sorted(self.by_step) if kk <= k for ev in self.by_step[kk]]

    def faulted_after(self, k: int) -> set:
        """Bus ids with a fault in force once the events queued up to step k have acted."""
        faulted = {self.bus_ids[i] for i in self.grid.faults}
        for ev in self._queued_until(k):
            if ev.kind == "apply_fault":
                faulted.add(ev.target)
            elif ev.kind == "clear_fault":
                faulted.discard(ev.target)
        return faulted

    def closed_after(self, k: int, branch: str) -> bool:
        """Whether `branch` is in service once the events queued up to step k have acted."""
        closed = bool(self.grid.closed[self.grid.branch_index[branch]])
        for ev in self._queued_until(k):
            if ev.target == branch and ev.kind in ("trip_branch", "close_branch"):
                closed = ev.kind == "close_branch"
        return closed

    def _add(self, ev: Event) -> str:
        self.by_step[ev.step].append(ev)
        return f"{ev.kind} {ev.target} at t = {ev.step * self.h:.6g} s"

    def apply_fault(self, bus, r_pu, x_pu, duration_s, at_time_s, now, requester) -> tuple[int, str]:
        """Queue a fault (and its clearing, for duration_s > 0); (step, message)."""
        if bus not in self.bus_ids:
            raise Refused(f"bus {bus!r} is not a bus of network {self.case.name!r}")
        if not (math.isfinite(r_pu) and math.isfinite(x_pu)):
            raise Refused(f"impedance r = {r_pu}, x = {x_pu} pu is not finite")
        if r_pu < 0:
            raise Refused(f"r_pu = {r_pu} must be >= 0")
        if not (math.isfinite(duration_s) and duration_s >= 0):
            raise Refused(f"duration_s = {duration_s} must be >= 0 (0 = until cleared)")
        k = self.target_step(at_time_s, now)
        if bus in self.faulted_after(k):
            raise Refused(f"bus {bus!r} already has a fault at t = {k * self.h:.6g} s")
        later = [kk for kk, evs in self.by_step.items() if kk > k for e in evs
                 if e.target == bus and e.kind in ("apply_fault", "clear_fault")]
        if later:
            raise Refused(f"bus {bus!r} has a fault event queued at t = {min(later) * self.h:.6g} s; clear or wait "
                          "for it first")
        message = self._add(Event.at(k, self.h, "apply_fault", bus, r_pu=r_pu, x_pu=x_pu, requester=requester))
        if duration_s > 0:
            kc = k + max(1, steps_of(duration_s, self.h))
            self.by_step[kc].append(Event.at(kc, self.h, "clear_fault", bus, requester=requester))
            message += f", cleared at t = {kc * self.h:.6g} s"
        return k, message

    def clear_fault(self, bus, at_time_s, now, requester) -> tuple[int, str]:
        k = self.target_step(at_time_s, now)
        if bus not in self.bus_ids:
            raise Refused(f"bus {bus!r} is not a bus of network {self.case.name!r}")
        if bus not in self.faulted_after(k):
            raise Refused(f"bus {bus!r} has no fault applied at t = {k * self.h:.6g} s")
        return k, self._add(Event.at(k, self.h, "clear_fault", bus, requester=requester))

    def switch(self, kind, branch, at_time_s, now, requester) -> tuple[int, str]:
        """trip_branch or close_branch."""
        k = self.target_step(at_time_s, now)
        if branch not in self.grid.branch_index:
            raise Refused(f"branch {branch!r} is not a branch of network {self.case.name!r}")
        if self.closed_after(k, branch) == (kind == "close_branch"):
            raise Refused(f"branch {branch!r} is already {'closed' if kind == 'close_branch' else 'open'} at "
                          f"t = {k * self.h:.6g} s")
        return k, self._add(Event.at(k, self.h, kind, branch, requester=requester))

    def switch_bank(self, bank, steps, at_time_s, now, requester) -> tuple[int, str]:
        """A capacitor bank to `steps` steps in."""
        k = self.target_step(at_time_s, now)
        banks = self.grid.banks
        if bank not in banks.index:
            raise Refused(f"bank {bank!r} is not a capacitor bank of network {self.case.name!r} "
                          f"(banks: {', '.join(banks.ids) or 'none'})")
        top = int(banks.steps_max[banks.index[bank]])
        if not 0 <= steps <= top:
            raise Refused(f"steps = {steps} is outside [0, {top}] (bank {bank!r} has {top} steps)")
        return k, self._add(Event.at(k, self.h, "switch_bank", bank, steps=int(steps), requester=requester))
