"""`wind-emulator analyze DIR`: summary table, plots, modes and CSV export of a recorded run.

Always prints a summary of the bag: devices (name, bus, model, turbines), duration, records,
events, and per device P [MW], Q [Mvar], V [pu], generator and blade-tip speed [pu] before the
first event (the last stage-0 record at or before its time, i.e. still without it) and their
minimum and maximum after it (every record after that one, stage-2 records included). Then,
as asked:

- ``--plot FILE.png``: P, Q, terminal voltage, generator and blade-tip speed of every device
  against time (all records, so each switch shows both sides), events marked;
- ``--modes SIGNAL --window T0 T1``: matrix-pencil fit (analysis.matrix_pencil) of the
  stage-0 samples of SIGNAL in [T0, T1] s, which must lie inside the record and be uniformly
  spaced; prints frequency, damping ratio and amplitude of the modes, largest amplitude first,
  and the explained fraction;
- ``--csv FILE [--signals A B ...]``: one row per step with the stage-0 records (the solution
  at t_k; the stage-2 records just after events are left out), a time column ``t_s`` and one
  column per signal named as in ``--signals`` (default: every device signal); empty where a
  signal has no record at that time. The first line is the header, no comment lines;
- ``--list-signals``: every signal of the bag, with its unit and short label (instead of the
  summary);
- ``--ride-through CODE``: per device, whether the voltage at its bus left a grid code's
  envelope after the run's first fault, whether and when it tripped, and whether that trip was
  permitted (analysis.ride_through; CODE a shipped code, config/grid_codes/, or a file).

Signal names: ``<device>.<field>`` (e.g. ``wt01.generator_speed_pu``), ``bus.<id>.v_pu``,
``branch.<id>.p_from_mw``, ``machine.<name>.speed_pu``, or the short labels of grid signals
(``|V17|``, ``P(17->16)``); see wind_emulator.analysis.signals.
"""
import csv
import sys
from pathlib import Path

import numpy as np

from grid_bus.schema import ConfigError
from wind_emulator.analysis import matrix_pencil as mp
from wind_emulator.analysis import ride_through
from wind_emulator.analysis.signals import (
    SignalError, TIME_TOL_S, device_signal_names, load_recording, labels_by_name, select_signal, signal_names,
    stage0_table, uniform_window, unit_of,
)
from wind_emulator.bag.coverage import step_coverage
from wind_emulator.bag.errors import BagError

PROG = "wind-emulator analyze"
#: (DeviceState field, label with unit) of the summary and the plot panels
QUANTITIES = (("p_mw", "P [MW]"), ("q_mvar", "Q [Mvar]"), ("v_pu", "V [pu]"),
              ("generator_speed_pu", "generator speed [pu]"),
              ("blade_tip_speed_pu", "blade-tip speed [pu]"))
#: y-axis labels of the plot panels, where they differ from the summary's
PLOT_LABELS = {"v_pu": "terminal voltage [pu]"}
PLOT_DPI = 120


def scenario_name(rec) -> str:
    """The scenario a bag was made from: the run record's ``scenario_name``, else the
    ``scenario`` of its resolved parameters (offline bags), else ''."""
    parameters = rec.run_record.get("parameters")
    fallback = parameters.get("scenario", "") if isinstance(parameters, dict) else ""
    return str(rec.run_record.get("scenario_name") or fallback or "")


def add_arguments(parser) -> None:
    parser.add_argument("bag_dir", metavar="DIR", type=Path, help="bag directory")
    parser.add_argument("--plot", metavar="FILE.png", type=Path,
                        help="write a figure of P, Q, V and the speeds of every device")
    parser.add_argument("--modes", metavar="SIGNAL",
                        help="matrix-pencil modes of SIGNAL (needs --window)")
    parser.add_argument("--window", nargs=2, type=float, metavar=("T0", "T1"),
                        help="time window of --modes [s]")
    parser.add_argument("--order", type=int, metavar="M",
                        help="model order of --modes (default: from the Hankel singular "
                             "values, see analysis.matrix_pencil.model_order)")
    parser.add_argument("--max-modes", type=int, default=10, metavar="N",
                        help="print at most N modes (default 10)")
    parser.add_argument("--csv", metavar="FILE", type=Path,
                        help="write stage-0 records (one row per step, column t_s [s] and "
                             "one per signal) as CSV")
    parser.add_argument("--signals", nargs="+", metavar="NAME",
                        help="signals of --csv (default: every device signal)")
    parser.add_argument("--list-signals", action="store_true",
                        help="list every signal of the bag (name, unit, short label) instead of the summary")
    parser.add_argument("--ride-through", metavar="CODE",
                        help="judge each device's trips against a grid code's voltage envelope (a shipped code: "
                             "ferc_661a, eon_2006, nerc_prc_024_2; or a grid-code file; docs/protection.md)")


def signal_list(rec) -> str:
    """Every signal name of a recording with its unit and, for grid signals, its short label."""
    labels = labels_by_name(rec)
    names = signal_names(rec)
    rows = [(n, unit_of(n) or "-", labels.get(n, "")) for n in names]
    return "\n".join([f"{len(names)} signals of {rec.bag_dir} (a name or its label selects it):"]
                     + _table(("name", "unit", "label"), rows))


# --- summary ----------------------------------------------------------------------------

def _fmt(x: float, width: int = 11) -> str:
    return f"{'-':>{width}}" if not np.isfinite(x) else f"{x:>{width}.5g}"


def _table(header, rows) -> list:
    """Left-aligned text columns."""
    cells = [list(map(str, header))] + [[str(c) for c in row] for row in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(header))]
    return ["  " + "  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in cells]


def pre_post_split(dev, t_event_s: float):
    """(index of the pre-event record, mask of the records after it) of a device.

    The pre-event record is the last stage-0 record with t <= t_event (at an event step the
    stage-0 record is the solution before the event); everything after it is post-event.
    Without a record at or before t_event: (None, all records).
    """
    before = np.flatnonzero((dev.t_s <= t_event_s + TIME_TOL_S) & (dev.stage == 0))
    if before.size == 0:
        return None, np.ones(dev.n, dtype=bool)
    i = int(before[-1])
    after = np.zeros(dev.n, dtype=bool)
    after[i + 1:] = True
    return i, after


def summary(rec) -> str:
    """The summary table of a Recording."""
    first, last = rec.t_range_s
    lines = [f"Bag: {rec.bag_dir}"]
    scenario = scenario_name(rec)
    if scenario:
        lines.append(f"Scenario: {scenario}")
    duration = last - first if np.isfinite(first) else 0.0
    n_steps = max((int(np.count_nonzero(d.stage == 0)) for d in rec.devices.values()),
                  default=0)
    lines.append(f"Duration: {duration:.6g} s (t = {first:.6g} ... {last:.6g} s); "
                 f"{rec.n_messages} records on {len(rec.topics)} topics, {n_steps} steps")
    for steps in step_coverage(rec.bag_dir).values():
        if steps.missing.size:             # a gap is never silent: the CSV has empty cells there
            lines.append(f"Warning: {steps.topic} holds {steps.describe()}")
    lines.append(f"Devices ({len(rec.devices)}):")
    if rec.devices:
        lines += _table(("name", "bus", "model", "n_turbines", "rated [MVA]", "topic"),
                        [(d.name, d.bus, d.model, d.n_turbines,
                          f"{d.rated_mva:g}" if np.isfinite(d.rated_mva) else "-", d.topic)
                         for d in rec.devices.values()])
    lines.append(f"Events ({len(rec.events)}):" if rec.events else "Events: none")
    if rec.events:
        lines += _table(("t [s]", "step", "kind", "target", "description", "requester"),
                        [(f"{e.t_s:.6g}", e.step, e.kind, e.target, e.description, e.requester)
                         for e in rec.events])
    if not rec.devices:
        return "\n".join(lines)
    if rec.events:
        t_event = rec.events[0].t_s
        lines.append(f"Device values: pre-event = last stage-0 record at or before the first "
                     f"event (t = {t_event:.6g} s), min/max over the records after it:")
    else:
        t_event = first
        lines.append("Device values (no events): initial value, min/max over the run:")
    rows = []
    for d in rec.devices.values():
        i, after = pre_post_split(d, t_event)
        for f, label in QUANTITIES:
            if f not in d.fields:
                continue
            values = d.fields[f]
            post = values[after]
            rows.append((d.name, label, _fmt(values[i] if i is not None else np.nan),
                         _fmt(post.min() if post.size else np.nan),
                         _fmt(post.max() if post.size else np.nan)))
    lines += _table(("device", "quantity", "pre-event", "post min", "post max"), rows)
    return "\n".join(lines)


# --- plot -------------------------------------------------------------------------------

def event_groups(events) -> list:
    """Events grouped by time (one group per instant), in time order: [(t_s, [Event])]."""
    groups = []
    for e in events:
        if groups and abs(e.t_s - groups[-1][0]) <= TIME_TOL_S:
            groups[-1][1].append(e)
        else:
            groups.append((e.t_s, [e]))
    return groups


def plot(rec, path: Path) -> None:
    """Multi-panel figure of the device quantities, saved as an image (Agg, no display).

    One panel per quantity (QUANTITIES), one line per device with all its records (so both
    sides of a switch show); each event instant is a dashed line numbered at the top, and the
    numbers are explained in the legend below the panels.
    """
    from matplotlib.figure import Figure  # draws with Agg, no pyplot state or display
    from matplotlib.lines import Line2D

    if not rec.devices:
        raise SignalError(f"{rec.bag_dir}: no DeviceState topics to plot")
    groups = event_groups(rec.events)
    fig = Figure(figsize=(11, 2.0 * len(QUANTITIES) + 1.0 + 0.2 * len(groups)),
                 layout="constrained")
    axes = fig.subplots(len(QUANTITIES), 1, sharex=True)
    for ax, (f, label) in zip(axes, QUANTITIES):
        for d in rec.devices.values():
            if f in d.fields:
                ax.plot(d.t_s, d.fields[f], lw=1.0, label=d.name)
        ax.set_ylabel(PLOT_LABELS.get(f, label))
        ax.grid(True, alpha=0.3)
        for t, _ in groups:
            ax.axvline(t, color="0.35", ls="--", lw=0.9)
    first, last = rec.t_range_s
    span = max(last - first, TIME_TOL_S)
    previous, level = -np.inf, 0
    for number, (t, _) in enumerate(groups, 1):
        level = level + 1 if t - previous < 0.03 * span else 0  # stagger close labels
        previous = t
        axes[0].annotate(str(number), xy=(t, 1.0), xycoords=("data", "axes fraction"),
                         xytext=(2, -2 - 10 * (level % 4)), textcoords="offset points",
                         va="top", ha="left", fontsize=8, color="0.2",
                         bbox=dict(boxstyle="square,pad=0.1", fc="white", ec="none", alpha=0.8))
    axes[-1].set_xlabel("time [s]")
    n_dev = len(rec.devices)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside right upper", fontsize=8, title="device",
               ncol=1 + (n_dev - 1) // 30)
    if groups:
        marks = [Line2D([], [], color="0.35", ls="--", lw=0.9) for _ in groups]
        texts = [f"{number}: t = {t:.6g} s  " + "; ".join(
                     f"{e.kind} {e.target}".strip() + (f" ({e.description})" if e.description
                                                       else "") for e in group)
                 for number, (t, group) in enumerate(groups, 1)]
        fig.legend(marks, texts, loc="outside lower left", fontsize=8, title="events",
                   alignment="left", frameon=False)
    title = scenario_name(rec) or rec.bag_dir.name
    fig.suptitle(f"{title}: device outputs ({n_dev} device{'s' if n_dev != 1 else ''})")
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=PLOT_DPI)


# --- modes ------------------------------------------------------------------------------

def fit_modes(rec, name: str, t0_s: float, t1_s: float, order=None):
    """Matrix-pencil fit of the stage-0 samples of signal ``name`` in [t0_s, t1_s].

    Returns (signal, t_s, PencilResult).
    """
    signal = select_signal(rec, name)
    t, y, dt = uniform_window(signal, t0_s, t1_s, mp.MIN_SAMPLES)
    return signal, t, mp.matrix_pencil(y, dt, t0_s=float(t[0]), order=order)


def modes_report(rec, name, t0_s, t1_s, order=None, max_modes=10) -> str:
    signal, t, result = fit_modes(rec, name, t0_s, t1_s, order)
    shown = result.modes[:max_modes]
    lines = [f"Modes of {signal.label}: matrix pencil of the stage-0 samples in "
             f"[{t[0]:.6g}, {t[-1]:.6g}] s (N = {t.size}, dt = {result.dt_s:.6g} s), "
             f"mean {result.mean:.6g} {signal.unit} removed; amplitude and phase at "
             f"t = {t[0]:.6g} s; largest amplitude first",
             mp.mode_table(result, shown, signal.unit)]
    if len(result.modes) > len(shown):
        lines.insert(-1, f"  ({len(result.modes) - len(shown)} more modes of smaller "
                         f"amplitude not shown; --max-modes)")
    return "\n".join(lines)


# --- CSV --------------------------------------------------------------------------------

def write_csv(rec, path: Path, names) -> tuple:
    """Write the stage-0 table of ``names``; returns (rows, columns) written."""
    t, values, _ = stage0_table(rec, names)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(["t_s", *names])
        for ti, row in zip(t, values):
            writer.writerow([f"{ti:.9f}", *("" if not np.isfinite(v) else repr(float(v))
                                            for v in row)])
    return t.size, len(names) + 1


# --- command ----------------------------------------------------------------------------

def run(args) -> int:
    if args.modes is not None and args.window is None:
        print(f"{PROG}: error: --modes {args.modes} needs --window T0 T1 [s]", file=sys.stderr)
        return 2
    if args.window is not None and args.modes is None:
        print(f"{PROG}: error: --window is the time window of --modes SIGNAL, which is "
              f"missing", file=sys.stderr)
        return 2
    if args.signals is not None and args.csv is None:
        print(f"{PROG}: error: --signals selects the columns of --csv FILE, which is missing",
              file=sys.stderr)
        return 2
    try:
        code = ride_through.load_grid_code(args.ride_through) if args.ride_through else None
    except (ConfigError, ValueError) as err:
        print(f"{PROG}: error: {err}", file=sys.stderr)
        return 2
    try:
        rec = load_recording(args.bag_dir)
        if args.list_signals:
            print(signal_list(rec))
            return 0
        csv_names = None
        if args.csv is not None:
            csv_names = args.signals or device_signal_names(rec)
            if not csv_names:
                raise SignalError(f"{rec.bag_dir}: no device signals to export; name them "
                                  f"with --signals")
        for name in [args.modes] * (args.modes is not None) + (csv_names or []):
            select_signal(rec, name)  # an unknown name fails before anything is written
        print(summary(rec))
        if code is not None:
            print()
            print(ride_through.report(code, rec))
        if args.modes is not None:
            print()
            print(modes_report(rec, args.modes, *args.window, order=args.order,
                               max_modes=args.max_modes))
        if args.plot is not None:
            plot(rec, args.plot)
            print(f"\nWrote figure {args.plot}")
        if args.csv is not None:
            n_rows, n_cols = write_csv(rec, args.csv, csv_names)
            print(f"\nWrote {args.csv}: {n_rows} rows (stage-0 records) x {n_cols} columns")
    except (BagError, SignalError, mp.PencilError, ride_through.RideThroughError) as err:
        print(f"{PROG}: error: {err}", file=sys.stderr)
        return 1
    except OSError as err:
        where = f"{err.filename}: " if err.filename else ""
        print(f"{PROG}: error: {where}{err.strerror or err}", file=sys.stderr)
        return 1
    return 0
