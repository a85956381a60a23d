"""What a study computes for one case (docs/studies.md, "Columns"): one offline run of its
scenario, and from it one row of the results table. Plain functions of picklable inputs, so that
a Dask worker runs them as the serial loop does.

- outcome: `status` (finished, unstable, failed) and `cause` (the run's verdict, docs/model.md 14);
- cct: the critical clearing time of the case's fault (wind_emulator.studies.cct): `cct_stable_s`,
  `cct_unstable_s`, `cct_cause`, `cct_runs`;
- first_swing: per signal S, `first_swing.S`, the largest deviation from its pre-fault value in
  the first swing after clearing (wind_emulator.analysis.comparison.first_swing_peak: 0.5 s after
  the disturbance's last event), in the signal's unit;
- min_voltage: `min_voltage_pu` and `min_voltage_bus`, the lowest bus voltage magnitude after the
  disturbance's last event (the fault-on interval left out);
- settling: per signal, `settling_s.S`, the time from the disturbance's last event to the last
  sample farther from the run's final value than `settling_band` times the largest such distance;
  NaN when that last sample is within the run's final second (not settled within the run);
- modes: per signal, `mode_hz.S` and `mode_damping_pct.S` of the dominant oscillatory mode of
  the samples after the disturbance (matrix pencil, comparison.fit_modes), NaN when none.
"""
import math
import time

import numpy as np

from grid_bus.messages import FINAL_STATES
from wind_emulator.analysis.comparison import (DEFAULT_SWING_S, disturbance, first_swing_peak, fit_modes,
                                               series_from_run)
from wind_emulator.simulator import simulate
from wind_emulator.studies.cct import critical_clearing

NAN = float("nan")
#: a signal still outside its band this close to the run's end has not settled [s]
SETTLED_BEFORE_END_S = 1.0


def case_row(scenario, compute: tuple, signals: tuple, cct: dict, settling_band: float) -> dict:
    """The columns of one case (module docstring) from an offline run of `scenario`; cct: the
    CctSettings fields (event, tolerance_s, max_duration_s)."""
    t0 = time.perf_counter()
    r = simulate(scenario)
    row = {"status": r.status, "cause": r.message}
    times = sorted({e.step * r.h for e in r.events if e.kind not in FINAL_STATES})   # the run's end is no event
    dist = disturbance(times)
    after = dist[1] if dist is not None else float(r.t_s[0])
    if "min_voltage" in compute:
        keep = (r.stage == 0) & (r.t_s > after + 1e-9)
        v = np.abs(r.v_bus[keep])
        if v.size:
            i = np.unravel_index(int(np.argmin(v)), v.shape)
            row["min_voltage_pu"], row["min_voltage_bus"] = float(v[i]), str(r.bus_ids[i[1]])
        else:
            row["min_voltage_pu"], row["min_voltage_bus"] = NAN, ""
    for name in signals:
        s = series_from_run(r, name)
        if "first_swing" in compute:
            row[f"first_swing.{name}"] = first_swing_peak(s, dist[0], dist[1], DEFAULT_SWING_S)[1] if dist else NAN
        if "settling" in compute:
            row[f"settling_s.{name}"] = settling_time(s.t_s, s.values, after, settling_band)
        if "modes" in compute:
            modes = fit_modes(s, after + r.h, float(s.t_s[-1]))
            row[f"mode_hz.{name}"] = modes[0].frequency_hz if modes else NAN
            row[f"mode_damping_pct.{name}"] = 100.0 * modes[0].damping_ratio if modes else NAN
    if "cct" in compute:
        c = critical_clearing(scenario, cct["event"], cct["tolerance_s"], cct["max_duration_s"])
        row.update(cct_stable_s=NAN if c.stable_s is None else c.stable_s,
                   cct_unstable_s=NAN if c.unstable_s is None else c.unstable_s, cct_cause=c.cause, cct_runs=c.runs)
    row["wall_s"] = time.perf_counter() - t0
    return row


def settling_time(t, y, t_from: float, band: float) -> float:
    """Seconds from t_from to the last sample after it farther from y's final value than band x
    the largest such distance (NaN: not settled before SETTLED_BEFORE_END_S of the end)."""
    keep = t > t_from + 1e-9
    t, dev = t[keep], np.abs(y[keep] - y[-1])
    if t.size == 0 or not np.all(np.isfinite(dev)):
        return NAN
    peak = float(dev.max())
    if peak == 0.0:
        return 0.0
    out = np.nonzero(dev > band * peak)[0]
    last = float(t[out[-1]])
    if last > float(t[-1]) - SETTLED_BEFORE_END_S:
        return NAN
    return last - t_from if math.isfinite(last) else NAN
