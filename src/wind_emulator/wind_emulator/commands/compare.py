"""`wind-emulator compare DIR_A DIR_B [--signals ...] [--plot FILE.png]`: error metrics and
overlay plots of two recorded runs of the same disturbance (docs/architecture.md section 5), A the
reference (e.g. the detailed park), B the candidate (e.g. its equivalent).

For each signal: NRMSE (RMS of B - A over the window, default the whole run both cover, divided by the range
max - min of A over the same window), max |B - A|, the first-swing peak of each run and its
relative error, and the dominant fitted modes (matrix pencil) side by side; definitions in
wind_emulator.analysis.comparison. Default signals: P(17->16) (``branch.T17-16.p_from_mw``)
and |V17| (``bus.17.v_pu``) where both runs have them, and the generator and blade-tip speeds
of every device that both runs have. Events are taken from A.
"""
import sys
from pathlib import Path

import numpy as np

from wind_emulator.analysis import comparison as cmp
from wind_emulator.analysis.signals import (SignalError, load_recording, select_signal, signal_label, signal_labels,
                                            signal_names)
from wind_emulator.bag.errors import BagError

PROG = "wind-emulator compare"
DEFAULT_GRID_SIGNALS = ("branch.T17-16.p_from_mw", "bus.17.v_pu")
DEVICE_SPEEDS = ("generator_speed_pu", "blade_tip_speed_pu")
PLOT_DPI = 120
MAX_MODES = 4
#: --window's default: [0, inf) clipped to the times both runs cover (compare_series)
WHOLE_RUN = (0.0, float("inf"))


def add_arguments(p):
    p.add_argument("bag_a", metavar="DIR_A", type=Path, help="reference run (bag directory)")
    p.add_argument("bag_b", metavar="DIR_B", type=Path, help="compared run (bag directory)")
    p.add_argument("--signals", nargs="+", metavar="NAME",
                   help="signals to compare (default: P(17->16), |V17| and the speeds of common devices); "
                        "NAME_A=NAME_B compares differently named signals, e.g. wt01.generator_speed_pu="
                        "eq1.generator_speed_pu (a turbine of the detailed park against the equivalent)")
    p.add_argument("--window", nargs=2, type=float, default=WHOLE_RUN, metavar=("T0", "T1"),
                   help="NRMSE and max-error window [s] (default: the whole run both cover)")
    p.add_argument("--swing", type=float, default=cmp.DEFAULT_SWING_S, metavar="S",
                   help=f"length of the first swing after the disturbance [s] (default {cmp.DEFAULT_SWING_S:g})")
    p.add_argument("--modes-window", nargs=2, type=float, metavar=("T0", "T1"),
                   help="window of the mode fits [s] (default: one step after the last event to the end)")
    p.add_argument("--labels", nargs=2, metavar=("A", "B"), help="names of the runs in the table and plot")
    p.add_argument("--plot", metavar="FILE.png", type=Path, help="write an overlay figure")


def label_of(name: str, unit: str = "", rec=None) -> str:
    """Axis/table label: the signal's short label in recording `rec` (|V17|, P(17->16); else its
    name) and unit; a pair 'wt01.x_pu=eq1.x_pu' reads 'x [pu]' over 'wt01 vs eq1'."""
    if "=" in name:
        a, b = split_pair(name)
        dev_a, _, field = a.partition(".")
        dev_b = b.partition(".")[0]
        field = field.removesuffix("_pu").removesuffix("_mw").replace("_", " ")
        return f"{field} [{unit}], {dev_a} (A) vs {dev_b} (B)" if unit else f"{field}, {dev_a} vs {dev_b}"
    label = signal_label(rec, name) if rec is not None else name
    return f"{label} [{unit}]" if unit else label


def series(rec, name: str) -> cmp.Series:
    """Stage-0 samples of a recorded signal."""
    s = select_signal(rec, name).stage0()
    return cmp.Series(name, s.unit, s.t_s, s.values)


def split_pair(spec: str):
    """'A=B' -> ('A', 'B'): the signal of run A and of run B; 'A' -> ('A', 'A')."""
    a, _, b = spec.partition("=")
    return a, (b or a)


def canonical_pair(rec_a, rec_b, spec: str) -> str:
    """A --signals entry with labels (P(17->16), |V17|) replaced by the signal names they stand for."""
    a, b = split_pair(spec)
    a, b = signal_labels(rec_a).get(a, a), signal_labels(rec_b).get(b, b)
    return a if a == b else f"{a}={b}"


def default_signals(rec_a, rec_b) -> list:
    names_a, names_b = set(signal_names(rec_a)), set(signal_names(rec_b))
    out = [n for n in DEFAULT_GRID_SIGNALS if n in names_a and n in names_b]
    for dev in rec_a.devices:
        if dev in rec_b.devices:
            out += [f"{dev}.{f}" for f in DEVICE_SPEEDS if f"{dev}.{f}" in names_a and f"{dev}.{f}" in names_b]
    return out


def _pct(x: float) -> str:
    return "-" if not np.isfinite(x) else f"{100 * x:.3f}"


def _g(x: float) -> str:
    return "-" if not np.isfinite(x) else f"{x:.5g}"


def _table(header, rows) -> list:
    cells = [list(map(str, header))] + [[str(c) for c in r] for r in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(header))]
    return ["  " + "  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in cells]


def report(results, labels, event_times, window_s, swing_s, rec=None) -> str:
    """The printed table of a list of SignalComparison (window_s: the window asked for; the one
    used, clipped to the runs, is each result's)."""
    whole = tuple(window_s) == WHOLE_RUN
    if results:
        window_s = results[0].window_s
    lines = [f"A = {labels[0]}", f"B = {labels[1]}",
             f"NRMSE = RMS(B - A) over [{window_s[0]:g}, {window_s[1]:g}] s{' (the whole run both cover)' * whole} "
             f"/ (max - min of A over the same "
             f"window), stage-0 samples."]
    dist = cmp.disturbance(event_times)
    if dist is not None:
        lines.append(f"First-swing peak = largest deviation from the value at the first event (t = {dist[0]:g} s) "
                     f"in ({dist[1]:g}, {dist[1] + swing_s:g}] s (after the disturbance's last event); "
                     f"error = (B - A) / |A| of the deviations; 'value' = of the peak values.")
    lines += _table(("signal", "NRMSE [%]", "max |B-A|", "range A", "peak A (t [s])", "peak B (t [s])",
                     "peak err [%]", "value err [%]"),
                    [(label_of(r.name, r.unit, rec), _pct(r.nrmse), _g(r.max_error), _g(r.range_a),
                      f"{_g(r.peak_a[1])} ({_g(r.peak_a[0])})", f"{_g(r.peak_b[1])} ({_g(r.peak_b[0])})",
                      _pct(r.peak_error), _pct(r.peak_value_error)) for r in results])
    for r in results:
        lines.append("")
        lines.append(f"Modes of {label_of(r.name, r.unit, rec)}, matrix pencil in [{r.modes_window_s[0]:.6g}, "
                     f"{r.modes_window_s[1]:.6g}] s (oscillatory, >= 5 % of the largest amplitude):")
        rows = []
        for i in range(max(min(len(r.modes_a), MAX_MODES), min(len(r.modes_b), MAX_MODES))):
            cols = [str(i + 1)]
            for modes in (r.modes_a, r.modes_b):
                if i < min(len(modes), MAX_MODES):
                    m = modes[i]
                    cols += [f"{m.frequency_hz:.4f}", f"{m.damping_ratio:.4f}", f"{m.amplitude:.4g}"]
                else:
                    cols += ["-", "-", "-"]
            rows.append(cols)
        if rows:
            lines += _table(("#", "A f [Hz]", "A zeta", "A amp", "B f [Hz]", "B zeta", "B amp"), rows)
        else:
            lines.append("  (no oscillatory modes fitted)")
    return "\n".join(lines)


def plot_overlay(runs, names, event_times, path: Path, title="", xlim=None, notes=None, rec=None) -> None:
    """One panel per signal, one line per run, events as dashed lines (Agg, no display).

    runs : list of (label, {signal name: Series})
    notes : optional {signal name: text} shown in each panel's corner (e.g. the NRMSE)
    """
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    fig = Figure(figsize=(10, 2.6 * len(names) + 1.2), layout="constrained")
    axes = np.atleast_1d(fig.subplots(len(names), 1, sharex=True))
    styles = [dict(color="black", lw=1.6), dict(color="tab:red", lw=1.2, ls="--"),
              dict(color="tab:blue", lw=1.2, ls="-."), dict(color="tab:green", lw=1.0, ls=":")]
    times = sorted(set(round(t, 9) for t in event_times))
    for ax, name in zip(axes, names):
        for k, (label, data) in enumerate(runs):
            s = data[name]
            ax.plot(s.t_s, s.values, label=label, **styles[k % len(styles)])
        unit = runs[0][1][name].unit
        ax.set_ylabel(label_of(name, unit, rec).replace(", ", "\n", 1))
        ax.grid(True, alpha=0.3)
        for t in times:
            ax.axvline(t, color="0.5", ls=":", lw=0.9)
        if notes and name in notes:
            ax.text(0.99, 0.04, notes[name], transform=ax.transAxes, ha="right", va="bottom", fontsize=8,
                    bbox=dict(boxstyle="round,pad=0.3", fc="white", ec="0.7", alpha=0.9))
        if xlim is not None:
            ax.set_xlim(*xlim)
    axes[-1].set_xlabel("time [s]")
    handles, labels = axes[0].get_legend_handles_labels()
    if times:
        handles.append(Line2D([], [], color="0.5", ls=":", lw=0.9))
        labels.append("events at " + ", ".join(f"{t:.4g} s" for t in times))
    fig.legend(handles, labels, loc="outside lower center", ncol=len(labels) if len(labels) <= 3 else 2,
               fontsize=9)
    if title:
        fig.suptitle(title)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=PLOT_DPI)


def compare_recordings(rec_a, rec_b, names, window_s=cmp.DEFAULT_WINDOW_S, swing_s=cmp.DEFAULT_SWING_S,
                       modes_window_s=None):
    """(list of SignalComparison, event times of A, {name: (Series A, Series B)})."""
    events = [e.t_s for e in rec_a.events]
    pairs = {}
    for n in names:
        na, nb = split_pair(n)
        sa, sb = series(rec_a, na), series(rec_b, nb)
        pairs[n] = (cmp.Series(n, sa.unit, sa.t_s, sa.values), cmp.Series(n, sb.unit, sb.t_s, sb.values))
    results = [cmp.compare_series(a, b, events, tuple(window_s), swing_s, modes_window_s)
               for a, b in pairs.values()]
    return results, events, pairs


def run(args) -> int:
    from wind_emulator.commands.analyze import scenario_name
    try:
        rec_a, rec_b = load_recording(args.bag_a), load_recording(args.bag_b)
        names = [canonical_pair(rec_a, rec_b, n) for n in args.signals] if args.signals else \
            default_signals(rec_a, rec_b)
        if not names:
            raise SignalError(f"{args.bag_a} and {args.bag_b} have no default signal in common; name them "
                              f"with --signals")
        for n in names:
            na, nb = split_pair(n)
            select_signal(rec_a, na)
            select_signal(rec_b, nb)
        labels = args.labels or [f"{rec.bag_dir}" + (f" ({scenario_name(rec)})" if scenario_name(rec) else "")
                                 for rec in (rec_a, rec_b)]
        results, events, pairs = compare_recordings(rec_a, rec_b, names, args.window, args.swing,
                                                    args.modes_window)
        print(report(results, labels, events, tuple(args.window), args.swing, rec_a))
        if args.plot is not None:
            runs = [(labels[0], {n: p[0] for n, p in pairs.items()}), (labels[1], {n: p[1] for n, p in pairs.items()})]
            notes = {r.name: f"NRMSE {100 * r.nrmse:.2f} % over [{r.window_s[0]:g}, {r.window_s[1]:g}] s"
                     for r in results}
            plot_overlay(runs, names, events, args.plot, title="wind-emulator compare", notes=notes, rec=rec_a)
            print(f"\nWrote figure {args.plot}")
    except (BagError, SignalError, ValueError) as err:
        print(f"{PROG}: error: {err}", file=sys.stderr)
        return 1
    except OSError as err:
        print(f"{PROG}: error: {err.filename + ': ' if err.filename else ''}{err.strerror or err}", file=sys.stderr)
        return 1
    return 0
