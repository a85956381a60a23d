"""Error metrics between two runs of the same disturbance (a reference A, e.g. the detailed
park, and a candidate B, e.g. its equivalent), signal by signal (docs/architecture.md section 5).

Definitions (the numbers `wind-emulator compare` and docs/example4_equivalent.md print):

* Samples: the stage-0 records (the solution at each t_k, one per step) of both runs; B is
  linearly interpolated onto A's times where the steps differ.
* NRMSE over a window [T0, T1] (default [0, 10] s): the RMS of (B - A) over A's samples in the
  window divided by the range (max - min) of A over the same samples.
* Max error: max |B - A| over the same samples [signal unit].
* First-swing peak: the disturbance is the first event and every event within
  ``DISTURBANCE_S`` of it (fault and its clearing); the first swing is the interval from the
  last of those events to ``swing_s`` (default 0.5 s, one period of the ~2 Hz electromechanical
  swing) after it. The peak of a run is its largest deviation from its own pre-event value (the
  stage-0 record at the first event's time) in that interval; B's peak is its extreme of the
  same sign as A's. The error is (peak_B - peak_A) / |peak_A| of these deviations; the error of
  the peak values (pre-event value + deviation) is given too (`peak_value_error`). The fault-on
  interval is left out: there P and V are set algebraically by the fault (P(17->16) ~ 0), which
  says nothing about the swing.
* Modes: matrix pencil (analysis.matrix_pencil) of each run's stage-0 samples from one step
  after the last event to the end of the record (or a given window), mean removed; the
  oscillatory modes (>= 0.1 Hz) with at least 5 % of the largest amplitude, largest first.
"""
from dataclasses import dataclass

import numpy as np

from wind_emulator.analysis import matrix_pencil as mp

DISTURBANCE_S = 1.0        #: events this close after the first one belong to the disturbance [s]
DEFAULT_WINDOW_S = (0.0, 10.0)
DEFAULT_SWING_S = 0.5
MAX_FIT_SAMPLES = 600      #: fits decimate longer windows to about this many samples
TIME_TOL_S = 1e-9


@dataclass(frozen=True)
class Series:
    """Stage-0 samples of one signal of one run."""
    name: str
    unit: str
    t_s: np.ndarray
    values: np.ndarray


@dataclass(frozen=True)
class SignalComparison:
    name: str
    unit: str
    window_s: tuple
    nrmse: float              # [-] (fraction, not %)
    max_error: float          # [unit]
    range_a: float            # max - min of A in the window [unit]
    pre_a: float              # value at the first event (pre-event) [unit]
    pre_b: float
    peak_a: tuple             # (t [s], deviation [unit]) of A's first-swing peak, or (nan, nan)
    peak_b: tuple
    peak_error: float         # (peak_B - peak_A) / |peak_A| [-], deviations from the pre-event values
    modes_a: tuple            # matrix_pencil.Mode, dominant first
    modes_b: tuple
    modes_window_s: tuple

    @property
    def peak_value_error(self) -> float:
        """(y_B - y_A) / |y_A| at the two peaks, values rather than deviations [-]."""
        ya, yb = self.pre_a + self.peak_a[1], self.pre_b + self.peak_b[1]
        return (yb - ya) / abs(ya) if ya != 0 else float("nan")


def disturbance(event_times):
    """(first event, last event of the disturbance) [s], or None without events."""
    times = sorted(float(t) for t in event_times)
    if not times:
        return None
    cluster = [t for t in times if t <= times[0] + DISTURBANCE_S + TIME_TOL_S]
    return cluster[0], cluster[-1]


def aligned(a: Series, b: Series, window_s):
    """A's samples in the window and B at those times (linear interpolation): (t, ya, yb)."""
    t0, t1 = window_s
    keep = (a.t_s >= t0 - TIME_TOL_S) & (a.t_s <= t1 + TIME_TOL_S)
    t = a.t_s[keep]
    if t.size < 2:
        raise ValueError(f"{a.name}: fewer than 2 samples of the reference in [{t0:g}, {t1:g}] s")
    if t[0] < b.t_s[0] - TIME_TOL_S or t[-1] > b.t_s[-1] + TIME_TOL_S:
        raise ValueError(f"{b.name}: the compared run covers [{b.t_s[0]:g}, {b.t_s[-1]:g}] s, not the "
                         f"window [{t[0]:g}, {t[-1]:g}] s")
    same = b.t_s.size == a.t_s.size and np.allclose(b.t_s, a.t_s, atol=TIME_TOL_S, rtol=0)
    yb = b.values[keep] if same else np.interp(t, b.t_s, b.values)
    return t, a.values[keep], yb


def nrmse(ya, yb) -> float:
    """RMS(yb - ya) / (max(ya) - min(ya)) [-] (module docstring)."""
    span = float(np.max(ya) - np.min(ya))
    rms = float(np.sqrt(np.mean((np.asarray(yb) - np.asarray(ya)) ** 2)))
    return rms / span if span > 0 else (0.0 if rms == 0 else float("inf"))


def value_at(series: Series, t_s: float) -> float:
    """The last stage-0 sample at or before t_s."""
    i = int(np.searchsorted(series.t_s, t_s + TIME_TOL_S, side="right")) - 1
    return float(series.values[max(i, 0)])


def first_swing_peak(series: Series, t_pre_s, t_from_s, swing_s, sign=None):
    """(t, deviation) of the largest deviation from the value at t_pre_s in (t_from_s,
    t_from_s + swing_s]; with sign (+1 / -1) the extreme of that sign (module docstring)."""
    y0 = value_at(series, t_pre_s)
    keep = (series.t_s > t_from_s + TIME_TOL_S) & (series.t_s <= t_from_s + swing_s + TIME_TOL_S)
    if not np.any(keep):
        return float("nan"), float("nan")
    t, dev = series.t_s[keep], series.values[keep] - y0
    if sign is None:
        i = int(np.argmax(np.abs(dev)))
    else:
        i = int(np.argmax(dev) if sign > 0 else np.argmin(dev))
    return float(t[i]), float(dev[i])


def fit_modes(series: Series, t0_s, t1_s, max_samples=MAX_FIT_SAMPLES):
    """Dominant modes of the samples in [t0_s, t1_s] (module docstring): tuple of Mode."""
    keep = (series.t_s >= t0_s - TIME_TOL_S) & (series.t_s <= t1_s + TIME_TOL_S)
    t, y = series.t_s[keep], series.values[keep]
    if t.size < mp.MIN_SAMPLES:
        return ()
    step = max(int(np.ceil(t.size / max_samples)), 1)
    t, y = t[::step], y[::step]
    dt = float(np.median(np.diff(t)))
    result = mp.matrix_pencil(y, dt, t0_s=float(t[0]))
    return tuple(mp.dominant_modes(result, min_frequency_hz=0.1, min_amplitude_fraction=0.05))


def compare_series(a: Series, b: Series, event_times=(), window_s=DEFAULT_WINDOW_S,
                   swing_s=DEFAULT_SWING_S, modes_window_s=None) -> SignalComparison:
    """All metrics of the module docstring for one signal."""
    t_end = min(float(a.t_s[-1]), float(b.t_s[-1]))
    window = (max(window_s[0], float(a.t_s[0])), min(window_s[1], t_end))
    _, ya, yb = aligned(a, b, window)
    dist = disturbance(event_times)
    peak_a = peak_b = (float("nan"), float("nan"))
    peak_error = pre_a = pre_b = float("nan")
    if dist is not None:
        pre_a, pre_b = value_at(a, dist[0]), value_at(b, dist[0])
        first, last = dist
        peak_a = first_swing_peak(a, first, last, swing_s)
        if np.isfinite(peak_a[1]):
            peak_b = first_swing_peak(b, first, last, swing_s, sign=np.sign(peak_a[1]) or 1.0)
            peak_error = (peak_b[1] - peak_a[1]) / abs(peak_a[1]) if peak_a[1] != 0 else float("nan")
    if modes_window_s is None:
        h = float(np.median(np.diff(a.t_s)))
        start = (max(event_times) + h) if len(event_times) else float(a.t_s[0])
        modes_window_s = (start, t_end)
    modes_a = fit_modes(a, *modes_window_s)
    modes_b = fit_modes(b, *modes_window_s)
    return SignalComparison(a.name, a.unit, window, nrmse(ya, yb), float(np.max(np.abs(yb - ya))),
                            float(np.max(ya) - np.min(ya)), pre_a, pre_b, peak_a, peak_b, peak_error,
                            modes_a, modes_b,
                            tuple(modes_window_s))


def series_from_run(result, name: str) -> Series:
    """Stage-0 samples of a signal of an offline RunResult (names as analysis.signals:
    ``branch.<id>.p_from_mw``, ``branch.<id>.q_from_mvar``, ``bus.<id>.v_pu``, ``<device>.<field>``)."""
    s0 = result.stage == 0
    t = result.t_s[s0]
    parts = name.split(".")
    if parts[0] == "branch" and len(parts) == 3:
        j = result.branch_ids.index(parts[1])
        flows = {"p_from_mw": result.s_from[:, j].real, "q_from_mvar": result.s_from[:, j].imag,
                 "p_to_mw": result.s_to[:, j].real, "q_to_mvar": result.s_to[:, j].imag}
        values = flows[parts[2]] * result.base_mva          # system-base pu -> MW, Mvar
    elif parts[0] == "bus" and len(parts) == 3:
        v = result.v_bus[:, result.bus_ids.index(parts[1])]
        values = {"v_pu": np.abs(v), "angle_rad": np.angle(v)}[parts[2]]
    else:
        device, field = name.rsplit(".", 1)
        values = result.devices[field][:, result.device_names.index(device)]
    from wind_emulator.analysis.signals import unit_of
    return Series(name, unit_of(name), t, np.asarray(values, dtype=float)[s0])
