"""Critical clearing time: the longest duration of a scenario's fault that the run survives, by
bisection on the run's verdict (grid_bus.stability, docs/model.md 14), offline.

The fault is the scenario's K-th `apply_fault` event (1-based). What clears it moves with its
duration: its own `duration_s`, or else the `clear_fault` of its bus after it and every event at
that same instant (the line opening that clears it, as in the Fig. 7 scenarios). Event times are
steps of the run, so the clearing times are met by a step that resolves the tolerance: the
scenario's step h divided by m = ceil(h / tolerance), every candidate duration a whole number of
those steps (the bounds are then at most one such step, <= tolerance, apart). A run whose verdict
is "undecided" (too short to tell, docs/model.md 14.3) is not counted as survived.
"""
from dataclasses import dataclass, field, replace
import math
import time

from grid_bus.schema import ConfigError
from wind_emulator.simulator import simulate

DEFAULT_TOLERANCE_S = 1e-3


@dataclass
class CriticalClearing:
    """The result of one bisection: the bounds [s] (None: not found below the search's limit, or
    not even the shortest fault survived), the verdict of the unstable bound, and what it took."""
    model: str
    event: int
    bus: str
    fault_at_s: float
    step_s: float
    stable_s: float | None
    unstable_s: float | None
    cause: str
    runs: int = 0
    wall_s: float = 0.0
    verdicts: list = field(default_factory=list)    # (duration [s], status, message) of every run

    def as_dict(self) -> dict:
        return dict(model=self.model, event=self.event, bus=self.bus, fault_at_s=self.fault_at_s,
                    step_s=self.step_s, stable_s=self.stable_s, unstable_s=self.unstable_s, cause=self.cause,
                    runs=self.runs, wall_s=round(self.wall_s, 3))


def fault_event(data, event: int):
    """(index in data.events of the event-th apply_fault, indices of the events that clear it);
    the latter empty when the fault clears by its own duration."""
    faults = [i for i, e in enumerate(data.events) if e.kind == "apply_fault"]
    if not faults:
        raise ConfigError(f"scenario {data.name!r} has no apply_fault event to clear")
    if not 1 <= event <= len(faults):
        raise ConfigError(f"--event {event}: the scenario has {len(faults)} apply_fault event(s); allowed 1 to "
                          f"{len(faults)}")
    i = faults[event - 1]
    fault = data.events[i]
    if fault.duration is not None:
        return i, []
    later = [j for j, e in enumerate(data.events) if e.kind == "clear_fault" and e.target == fault.target
             and e.time_s > fault.time_s]
    if not later:
        raise ConfigError(f"apply_fault at bus {fault.target!r} (events[{i}]) is never cleared: give it a duration_s or "
                          "a clear_fault event")
    t_clear = min(data.events[j].time_s for j in later)
    return i, [j for j, e in enumerate(data.events) if j != i and abs(e.time_s - t_clear) < 1e-9]


def with_fault_duration(scenario, event: int, duration_s: float):
    """The scenario with its event-th fault cleared after duration_s (fault_event: what moves)."""
    data = scenario.data
    i, clearing = fault_event(data, event)
    fault = data.events[i]
    events = list(data.events)
    if not clearing:
        events[i] = replace(fault, duration_s=duration_s, duration_cycles=None)
    else:
        t = fault.time_s + duration_s
        for j in clearing:
            events[j] = replace(events[j], at_s=t, at_cycles=None)
    return replace(scenario, data=replace(data, events=tuple(events)))


def with_model(scenario, model: str):
    """The scenario with every device on `model` (two_inertia, one_inertia)."""
    return replace(scenario, devices=tuple(replace(d, model=model) for d in scenario.devices),
                   data=replace(scenario.data, devices=tuple(replace(d, model=model) for d in scenario.data.devices)))


def resolving_step(h: float, tolerance_s: float) -> float:
    """The scenario's step h divided by the smallest whole m with h / m <= tolerance_s."""
    if not (tolerance_s > 0 and math.isfinite(tolerance_s)):
        raise ConfigError(f"--tolerance {tolerance_s}: must be a finite number > 0 [s]")
    return h / max(math.ceil(h / tolerance_s - 1e-9), 1)


def critical_clearing(scenario, event: int = 1, tolerance_s: float = DEFAULT_TOLERANCE_S, max_duration_s=None,
                      model: str = "", report=None) -> CriticalClearing:
    """Bisect the event-th fault's duration between one step and max_duration_s (default: half the
    time from the fault to the end of the run) on the verdict; report(text) is told every run."""
    t_start = time.perf_counter()
    i, _ = fault_event(scenario.data, event)
    fault = scenario.data.events[i]
    h = resolving_step(scenario.h, tolerance_s)
    left = scenario.data.duration_s - fault.time_s
    limit = 0.5 * left if max_duration_s is None else max_duration_s
    if not 0 < limit < left:
        raise ConfigError(f"--max-duration {limit:g} s: must be > 0 and end before the run does ({left:g} s after "
                          "the fault)")
    out = CriticalClearing(model or "as given", event, fault.target, fault.time_s, h, None, None, "")

    def survives(n):
        d = round(n * h, 12)
        r = simulate(with_fault_duration(scenario, event, d), h=h)
        if r.status == "failed":
            raise RuntimeError(f"the run with a fault of {d:.6g} s failed: {r.message}")
        # a run whose devices their protection tripped did not ride the fault through (docs/protection.md)
        ok = r.status == "finished" and "(undecided:" not in r.message and bool(r.device_on[-1].all())
        out.runs += 1
        out.verdicts.append((d, r.status, r.message))
        if report:
            report(f"  {out.model}: fault {d:.6f} s -> {'survived' if ok else r.message}")
        return ok, r.message

    lo, hi = 1, int(math.floor(limit / h + 1e-9))
    ok_hi, why_hi = survives(hi)
    at = lambda n: round(n * h, 12)
    if ok_hi:
        out.stable_s, out.cause = at(hi), f"survived the longest fault searched ({at(hi):g} s): no CCT below it"
    else:
        ok_lo, why_lo = survives(lo)
        if not ok_lo:
            out.unstable_s, out.cause = at(lo), why_lo
        else:
            while hi - lo > 1:
                mid = (lo + hi) // 2
                ok, why = survives(mid)
                if ok:
                    lo = mid
                else:
                    hi, why_hi = mid, why
            out.stable_s, out.unstable_s, out.cause = at(lo), at(hi), why_hi
    out.wall_s = time.perf_counter() - t_start
    return out
