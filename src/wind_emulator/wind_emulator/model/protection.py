"""Turbine protection: the relays of a fixed-speed turbine's grid protection and its breaker
(docs/protection.md). No ROS; the device half runs it, offline and live alike.

A relay watches one quantity of its device, sampled at each step's integrating exchange (the
solution the devices integrate from, at t_k; at an event step the post-switch one):

- ``voltage_pu``: |V| at the terminals [pu];
- ``frequency_hz``: the terminal bus frequency, f = f_b + (phi_k - phi_(k-N)) / (2 pi N h) [Hz],
  the moving average over the window T_fMA = N h (IEC 61400-27-1's moving-average frequency
  measurement) of the backward differences of the voltage angle phi [rad], unwrapped by summing
  angle(V_k conj(V_(k-1))) (angles in the network frame, which turns at f_b);
- ``rocof_hz_per_s``: |f_k - f_(k-N)| / (N h) [Hz/s], the rate of change of that frequency over
  the same window;
- ``speed_pu``: the generator-side speed w2 [pu of synchronous].

Below ``frequency_block_pu`` the angle's increments are not summed and the frequency relays
reset (a voltage near zero has no angle); they measure again once their window holds no blocked
sample (N steps for the frequency, 2N for its rate). Before t = 0 the network is at its initial
steady state (phi constant), so the measurement holds from the first step.

Timing (every relay): it picks up at the first sample beyond its level and trips at the first
sample k with (k - k_pickup) h >= T, T its definite time (``delay_s``) or, for a curve, the
time at the present value interpolated linearly in its points and held beyond their ends (the
IEC 61400-27-1 protection model's form: time against value); it resets at a sample back within
its level. A trip signal at step k opens the breaker at step k + max(1, round(breaker_s / h))
(the grid has solved step k already); a signal cannot be recalled, so a fault cleared between
the signal and the opening still trips. The device then stays out: no reclosing.
"""
from dataclasses import dataclass
import math

import numpy as np

from grid_bus.events import PROTECTION, RELAY_TRIP, Event, steps_of
from grid_bus.jit import jit
from grid_bus.schema import ConfigError, load_yaml, param

QUANTITIES = ("voltage_pu", "frequency_hz", "rocof_hz_per_s", "speed_pu")
VOLTAGE, FREQUENCY, ROCOF, SPEED = range(len(QUANTITIES))
UNITS = ("pu", "Hz", "Hz/s", "pu")
WORDS = ("voltage", "frequency", "rate of change of frequency", "speed")
NEVER = np.iinfo(np.int64).max // 4     # a brake held from the opening to the end of any run [steps]


@dataclass(frozen=True)
class RelaySettings:
    """One relay: a quantity, a direction and a pickup level, and a definite time or a time curve."""
    name: str = param("", "relay name (in its trip event), e.g. uv1")
    quantity: str = param("", "what it measures (docs/protection.md)", choices=QUANTITIES)
    trips: str = param("", "trips when the quantity is below or above the level", choices=("below", "above"))
    level: float = param("", "pickup level, in the quantity's unit (pu, Hz, Hz/s)", (0.0, 1000.0))
    delay_s: float | None = param("s", "definite time from pickup to the trip signal", (0.0, 1e4), default=None)
    curve_values: tuple[float, ...] = param("", "time curve: values of the quantity, increasing (IEC 61400-27-1 "
                                                "lookup table form)", (0.0, 1000.0), default=())
    curve_delays_s: tuple[float, ...] = param("s", "time curve: the time to the trip signal at each value",
                                              (0.0, 1e4), default=())

    def validate(self):
        curve = bool(self.curve_values or self.curve_delays_s)
        if curve == (self.delay_s is not None):
            raise ConfigError(f"relay {self.name!r}: give either delay_s or curve_values with curve_delays_s")
        if curve:
            if len(self.curve_values) != len(self.curve_delays_s) or len(self.curve_values) < 2:
                raise ConfigError(f"relay {self.name!r}: curve_values has {len(self.curve_values)} entries and "
                                  f"curve_delays_s {len(self.curve_delays_s)}; they need the same length, at least 2")
            if any(b <= a for a, b in zip(self.curve_values, self.curve_values[1:])):
                raise ConfigError(f"relay {self.name!r}: curve_values must be strictly increasing")
        if self.quantity == "rocof_hz_per_s" and self.trips != "above":
            raise ConfigError(f"relay {self.name!r}: a rocof_hz_per_s relay trips above its level (|df/dt|)")

    def describe(self) -> str:
        """'voltage below 0.8 pu for 0.5 s', or '... by its curve', for the trip event."""
        q = QUANTITIES.index(self.quantity)
        when = f"for {self.delay_s:g} s" if self.delay_s is not None else "by its time curve"
        return f"{WORDS[q]} {self.trips} {self.level:g} {UNITS[q]} {when}"


@dataclass(frozen=True)
class ProtectionData:
    """A turbine's grid protection (a `config/protection/*.yaml` file, top-level key `protection`)."""
    name: str = param("", "protection settings name")
    breaker_s: float = param("s", "breaker operating time, trip signal to opening", (0.0, 10.0), default=0.05)
    brake_pu: float = param("pu", "braking torque on the rotor from the opening on (mechanical brake); 0: the "
                                  "rotor runs on under the aerodynamic torque alone", (0.0, 10.0), default=0.0)
    frequency_window_s: float = param("s", "moving-average window T_fMA of the frequency measurement", (0.0, 10.0),
                                      open_low=True, default=0.1)
    frequency_block_pu: float = param("pu", "terminal voltage below which the frequency is not measured",
                                      (0.0, 1.0), default=0.2)
    relays: tuple[RelaySettings, ...] = param(doc="the relays", default=())

    def validate(self):
        names = [r.name for r in self.relays]
        dup = next((n for n in names if names.count(n) > 1), None)
        if dup is not None:
            raise ConfigError(f"relays: duplicate relay name {dup!r}")


def load_protection(path) -> ProtectionData:
    """Load and validate a protection file (top-level key `protection`)."""
    return load_yaml(ProtectionData, path, section="protection")


@jit
def _curve_time(value, x, t):
    """The time of a curve (x increasing, t) at value: linear between points, held beyond the ends."""
    if value <= x[0]:
        return t[0]
    for i in range(1, x.size):
        if value <= x[i]:
            return t[i - 1] + (t[i] - t[i - 1]) * (value - x[i - 1]) / (x[i] - x[i - 1])
    return t[x.size - 1]


@jit
def sample(k, h, v, w2, on, settings, state):
    """The relays at step k (module docstring): v terminal voltages (complex (n,)), w2 generator
    speeds (n,) at t_k, on (n,) the devices in the network; the state arrays advanced in place.
    Returns how many breakers it scheduled to open (state's open_at; a device already tripping, or
    already out of the network (tripped by a scenario, lost), is not looked at)."""
    (dev, quantity, above, level, delay, c_start, c_len, c_x, c_t, window, block, breaker, f_b, measures) = settings
    since, open_at, signal_at, tripped_by, value_at, phi, v_prev, last_block, meas = state
    n, ring = v.size, phi.shape[1]
    for j in range(n):
        if not measures[j]:
            continue
        mag = abs(v[j])
        d_phi = 0.0
        if mag >= block[j] and abs(v_prev[j]) >= block[j]:
            d_phi = math.atan2((v[j] * np.conj(v_prev[j])).imag, (v[j] * np.conj(v_prev[j])).real)
        if mag < block[j]:
            last_block[j] = k
        v_prev[j] = v[j]
        n_w = window[j]
        now = phi[j, (k - 1) % ring] + d_phi
        phi[j, k % ring] = now
        back, back2 = phi[j, (k - n_w) % ring], phi[j, (k - 2 * n_w) % ring]
        meas[0, j] = f_b[j] + (now - back) / (2.0 * math.pi * n_w * h)
        meas[1, j] = abs(now - 2.0 * back + back2) / (2.0 * math.pi * n_w * n_w * h * h)
    scheduled = 0
    for r in range(dev.size):
        j = dev[r]
        if open_at[j] >= 0 or not on[j]:
            continue
        q = quantity[r]
        if q == VOLTAGE:
            x = abs(v[j])
        elif q == SPEED:
            x = w2[j]
        else:
            x = meas[q - 1, j]
        ok = True
        if q == FREQUENCY or q == ROCOF:         # their window (N, 2N increments) holds no blocked sample
            ok = k - last_block[j] > q * window[j]
        if not ok or (x <= level[r] if above[r] else x >= level[r]):
            since[r] = -1
            continue
        if since[r] < 0:
            since[r] = k
        t_trip = delay[r] if c_len[r] == 0 else _curve_time(x, c_x[c_start[r]:c_start[r] + c_len[r]],
                                                            c_t[c_start[r]:c_start[r] + c_len[r]])
        if (k - since[r]) * h >= t_trip - 1e-9:
            open_at[j] = k + max(1, breaker[j])
            signal_at[j] = k
            tripped_by[j] = r
            value_at[j] = x
            scheduled += 1
    return scheduled


class DeviceProtection:
    """The relays of a set of devices (the device half's), their state, and what they tripped.

    data: ProtectionData or None per device (None: no relays); names: the devices' names; f_b:
    their system frequency [Hz]. The kernel's arrays are built at the first step, when h is known.
    """

    def __init__(self, data, names, f_b):
        self.data, self.names = list(data), list(names)
        self.f_b = np.asarray(f_b, dtype=float)
        self.relays = [(j, r) for j, d in enumerate(self.data) if d is not None for r in d.relays]
        self.h = None
        self.reported = np.zeros(len(self.names), dtype=bool)

    @classmethod
    def of(cls, data, names, f_b):
        """DeviceProtection, or None when no device has a relay (then it costs nothing)."""
        return cls(data, names, f_b) if any(d is not None and d.relays for d in data) else None

    def _build(self, h: float):
        n = len(self.names)
        rel = self.relays
        c_x = [v for _, r in rel for v in r.curve_values]
        c_t = [t for _, r in rel for t in r.curve_delays_s]
        c_len = np.array([len(r.curve_values) for _, r in rel], dtype=np.int64)
        window = np.array([max(1, steps_of(d.frequency_window_s, h)) if d else 1 for d in self.data], dtype=np.int64)
        measures = np.zeros(n, dtype=np.bool_)
        for j, r in rel:
            measures[j] |= r.quantity in ("frequency_hz", "rocof_hz_per_s")
        self.settings = (
            np.array([j for j, _ in rel], dtype=np.int64),
            np.array([QUANTITIES.index(r.quantity) for _, r in rel], dtype=np.int64),
            np.array([r.trips == "above" for _, r in rel], dtype=np.bool_),
            np.array([r.level for _, r in rel], dtype=float),
            np.array([r.delay_s if r.delay_s is not None else 0.0 for _, r in rel], dtype=float),
            np.concatenate([[0], np.cumsum(c_len)[:-1]]).astype(np.int64), c_len,
            np.array(c_x, dtype=float), np.array(c_t, dtype=float), window,
            np.array([d.frequency_block_pu if d else 0.0 for d in self.data], dtype=float),
            np.array([steps_of(d.breaker_s, h) if d else 1 for d in self.data], dtype=np.int64),
            self.f_b, measures)
        self.state = (np.full(len(rel), -1, dtype=np.int64), np.full(n, -1, dtype=np.int64),
                      np.full(n, -1, dtype=np.int64), np.full(n, -1, dtype=np.int64), np.zeros(n), np.zeros((n, 2 * int(window.max(initial=1)) + 1)),
                      np.full(n, np.nan, dtype=complex), np.full(n, -(1 << 40), dtype=np.int64), np.zeros((2, n)))
        self.h = h

    def kernel(self, h: float):
        """(settings, state) for `sample` at step h [s] (built at the first call)."""
        if self.h is None:
            self._build(h)
        elif self.h != h:
            raise ValueError(f"protection: the step changed from {self.h} to {h} s within a run")
        return self.settings, self.state

    @property
    def open_at(self) -> np.ndarray:
        """The step each device's breaker opens at (-1: none scheduled) (n,)."""
        return self.state[1] if self.h is not None else np.full(len(self.names), -1, dtype=np.int64)

    def opening_at(self, k: int) -> np.ndarray:
        """The devices whose breakers open at step k."""
        return np.flatnonzero(self.open_at == k)

    def new_trips(self) -> list:
        """[(device index, trip event)] of the trip signals not taken before (each once)."""
        if self.h is None:
            return []
        _, open_at, signal_at, tripped_by, value_at, *_ = self.state
        out = []
        for j in np.flatnonzero((open_at >= 0) & ~self.reported):
            self.reported[j] = True
            relay = self.relays[tripped_by[j]][1]
            k, q = int(signal_at[j]), QUANTITIES.index(relay.quantity)
            text = (f"relay {relay.name} of {self.names[j]} ({relay.describe()}) tripped at t = {k * self.h:.6g} s "
                    f"with {WORDS[q]} = {value_at[j]:.6g} {UNITS[q]}; its breaker opens at t = "
                    f"{open_at[j] * self.h:.6g} s")
            out.append((j, Event.at(k, self.h, RELAY_TRIP, self.names[j], requester=PROTECTION, description=text)))
        return out
