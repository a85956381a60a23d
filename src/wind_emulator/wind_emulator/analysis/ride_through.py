"""Ride-through verdicts: a grid code's voltage envelope against a run's voltage at each device's
point of connection (docs/protection.md, "Ride-through verdicts").

A grid code (`config/grid_codes/*.yaml`) gives the lowest voltage a plant must ride through
against the time since a fault's start, and optionally the highest: points (t, V), joined by
straight lines, a vertical step written as two points at one time (the earlier value holds at
that time, the later one after it: a fault cleared at exactly the code's time, whose last faulted
record is at that time, is inside); the envelope ends at its last point. A run is judged from its first applied
fault (t0) to t0 + that end, per device, on the voltage of its bus (the network side of its
breaker, which goes on after a trip):

- the voltage left the envelope at the first record below the low curve (or above the high
  one) by more than TOUCH_PU; touching it is inside;
- a device that tripped (a trip_device of it, or declared lost) at or after that moment was
  permitted to; one that tripped while the voltage had stayed inside is a violation; one that
  stayed connected rode through.
"""
from dataclasses import dataclass
import pathlib

import numpy as np

from grid_bus.schema import ConfigError, load_yaml, param
from wind_emulator.commands import shipped_config_dir


#: how far past the envelope a voltage must be to have left it [pu] (round-off of a record on it)
TOUCH_PU = 1e-9


class RideThroughError(ValueError):
    """A run that cannot be judged (no fault in it, no bus voltages recorded)."""


@dataclass(frozen=True)
class GridCode:
    """A grid code's voltage ride-through envelope (a `config/grid_codes/*.yaml` file, top-level key `grid_code`)."""
    name: str = param("", "grid code name")
    source: str = param("", "the document and figure the points come from")
    low_time_s: tuple[float, ...] = param("s", "times since the fault's start, non-decreasing from 0", (0.0, 1e4))
    low_v_pu: tuple[float, ...] = param("pu", "the lowest voltage to ride through at those times", (0.0, 2.0))
    high_time_s: tuple[float, ...] = param("s", "times of the highest voltage to ride through (optional)", (0.0, 1e4),
                                           default=())
    high_v_pu: tuple[float, ...] = param("pu", "the highest voltage to ride through at those times", (0.0, 2.0),
                                         default=())

    def validate(self):
        for side in ("low", "high"):
            t, v = getattr(self, f"{side}_time_s"), getattr(self, f"{side}_v_pu")
            if side == "high" and not t and not v:
                continue
            if len(t) != len(v) or len(t) < 2:
                raise ConfigError(f"{side}_time_s has {len(t)} entries and {side}_v_pu {len(v)}; they need the same "
                                  "length, at least 2")
            if t[0] != 0.0 or any(b < a for a, b in zip(t, t[1:])):
                raise ConfigError(f"{side}_time_s must start at 0 and not decrease (a step: the same time twice)")

    @property
    def end_s(self) -> float:
        """How long after the fault's start the envelope holds [s]."""
        return max(self.low_time_s[-1], self.high_time_s[-1] if self.high_time_s else 0.0)


def curve_at(times, values, t):
    """The envelope (times, values) at times t since the fault's start (array): straight lines
    between points; at a step (one time twice) the earlier value at that time, the later one
    after it; the last value after the last point."""
    times, values, t = np.asarray(times, float), np.asarray(values, float), np.asarray(t, float)
    i = np.clip(np.searchsorted(times, t, side="left") - 1, 0, times.size - 1)
    j = np.minimum(i + 1, times.size - 1)
    span = times[j] - times[i]
    frac = np.where(span > 0, (t - times[i]) / np.where(span > 0, span, 1.0), 0.0)
    return values[i] + np.clip(frac, 0.0, 1.0) * (values[j] - values[i])


def load_grid_code(code) -> GridCode:
    """A grid code by path, or by the name of a shipped one (config/grid_codes/<name>.yaml)."""
    path = pathlib.Path(code)
    if path.suffix not in (".yaml", ".yml"):
        shipped = (shipped_config_dir() or pathlib.Path(".")) / "grid_codes"
        path = shipped / f"{code}.yaml"
        if not path.is_file():
            names = ", ".join(sorted(p.stem for p in shipped.glob("*.yaml"))) or "none found"
            raise ConfigError(f"--ride-through {code!r}: not a grid code file, nor a shipped grid code ({names})")
    return load_yaml(GridCode, path, section="grid_code")


@dataclass(frozen=True)
class Verdict:
    """One device's ride-through: when the voltage at its bus left the envelope and when it
    tripped (None: never, within the envelope's time), the lowest voltage and when, the verdict."""
    device: str
    bus: str
    left_s: float | None
    tripped_s: float | None
    lowest_v_pu: float
    lowest_s: float
    verdict: str


def judge(code: GridCode, t_s, v_pu, t0_s: float, tripped_s: float | None, device="", bus="") -> Verdict:
    """The verdict of one device (module docstring): t_s, v_pu its bus voltage's records [s, pu]
    (all stages, by time), t0_s the fault's start, tripped_s when it tripped (None: it did not)."""
    t_s, v_pu = np.asarray(t_s, float), np.asarray(v_pu, float)
    inside = (t_s >= t0_s) & (t_s <= t0_s + code.end_s + 1e-9)
    t, v = t_s[inside], v_pu[inside]
    rel = t - t0_s
    out = v < curve_at(code.low_time_s, code.low_v_pu, rel) - TOUCH_PU
    if code.high_time_s:
        out |= v > curve_at(code.high_time_s, code.high_v_pu, rel) + TOUCH_PU
    left = float(t[np.argmax(out)]) if out.any() else None
    k = int(np.argmin(v)) if v.size else 0
    trip = tripped_s if tripped_s is not None and tripped_s <= t0_s + code.end_s + 1e-9 else None
    if trip is not None and trip < t0_s:
        text = f"out of the network before the fault (at {trip:.4f} s): not judged"
    elif trip is None:
        text = ("rode through" if left is None else "stayed connected (the voltage left the envelope, a trip was "
                "permitted)")
        if tripped_s is not None:
            text += f"; tripped at {tripped_s:.4f} s, after the envelope's end"
    elif left is not None and left <= trip + 1e-9:
        text = "tripped, permitted (the voltage had left the envelope)"
    else:
        text = "VIOLATION: tripped while the voltage was inside the envelope"
    return Verdict(device, bus, left, trip, float(v[k]) if v.size else float("nan"), float(t[k]) if v.size else
                   float("nan"), text)


def device_verdicts(code: GridCode, events, t_s, bus_v, device_buses: dict, source="the run") -> list:
    """Every device's Verdict: events the run's (grid_bus.events.Event; t0 its first apply_fault, a
    device's trip its first trip_device or device_lost), t_s the records' times [s], bus_v(bus) the
    |V| records of a bus [pu] (nan: none), device_buses {device: bus}."""
    faults = [e for e in events if e.kind == "apply_fault"]
    if not faults:
        raise RideThroughError(f"{source}: no fault was applied in this run: a ride-through verdict needs one")
    t0 = faults[0].t_s
    out = []
    for name, bus in device_buses.items():
        trips = [e.t_s for e in events if e.target == name and e.kind in ("trip_device", "device_lost")]
        v = np.asarray(bus_v(bus), dtype=float)
        keep = np.isfinite(v)
        out.append(judge(code, np.asarray(t_s)[keep], v[keep], t0, min(trips) if trips else None, name, bus))
    return out


def verdicts(code: GridCode, rec) -> list:
    """Every device's Verdict for a loaded run (analysis.signals.Recording), its bus voltage from
    /grid/bus_voltages."""
    if rec.buses is None:
        raise RideThroughError(f"{rec.bag_dir}: no /grid/bus_voltages in this bag: the voltage at the devices' buses "
                               "is not known")
    col = {b: i for i, b in enumerate(rec.buses.ids)}
    return device_verdicts(code, rec.events, rec.buses.t_s, lambda bus: rec.buses.columns["v_pu"][:, col[bus]],
                           {d.name: d.bus for d in rec.devices.values()}, str(rec.bag_dir))


def report(code: GridCode, rec) -> str:
    """The table `wind-emulator analyze DIR --ride-through CODE` prints."""
    rows = verdicts(code, rec)
    t0 = next(e for e in rec.events if e.kind == "apply_fault")
    fmt = lambda t: "-" if t is None else f"{t:.4f}"
    lines = [f"Ride-through against {code.name} ({code.source}): from the fault at bus {t0.target}, "
             f"t0 = {t0.t_s:.4f} s, for {code.end_s:g} s; the voltage at each device's bus",
             f"{'device':<10} {'bus':<8} {'lowest V [pu]':>14} {'at [s]':>9} {'left [s]':>9} {'tripped [s]':>11}  verdict"]
    for r in rows:
        lines.append(f"{r.device:<10} {r.bus:<8} {r.lowest_v_pu:>14.4f} {r.lowest_s:>9.4f} {fmt(r.left_s):>9} "
                     f"{fmt(r.tripped_s):>11}  {r.verdict}")
    bad = sum(r.verdict.startswith("VIOLATION") for r in rows)
    lines.append(f"{len(rows)} devices: {sum(r.tripped_s is not None for r in rows)} tripped, {bad} in violation")
    return "\n".join(lines)
