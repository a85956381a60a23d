"""`wind-emulator cct SCENARIO [--event K] [--tolerance S] [--max-duration S] [--models ...] [--json]`:
the critical clearing time of a scenario's fault by bisection on the run's verdict, one row per
model (wind_emulator.studies.cct; docs/model.md 14 for the verdict)."""
import argparse
import json
import pathlib
import sys
import tempfile

from grid_bus.schema import ConfigError
from wind_emulator.commands import load_scenario_or_report

PROG = "wind-emulator cct"
MODEL_CHOICES = ("two_inertia", "one_inertia", "equivalent")


def _models(text: str) -> list:
    models = [m.strip() for m in text.split(",") if m.strip()]
    bad = [m for m in models if m not in MODEL_CHOICES]
    if not models or bad:
        raise argparse.ArgumentTypeError(f"{text!r}: give a comma-separated list of {', '.join(MODEL_CHOICES)}")
    return models


def add_arguments(p):
    from wind_emulator.studies.cct import DEFAULT_TOLERANCE_S
    p.add_argument("scenario", type=pathlib.Path, help="scenario YAML file (or the name of a shipped one)")
    p.add_argument("--event", type=int, default=1, metavar="K",
                   help="which apply_fault event of the scenario (1 = its first, the default)")
    p.add_argument("--tolerance", type=float, default=DEFAULT_TOLERANCE_S, metavar="S",
                   help=f"width of the final bracket [s] (default {DEFAULT_TOLERANCE_S:g}); the runs take the "
                        "scenario's step divided by the smallest whole number that resolves it")
    p.add_argument("--max-duration", type=float, default=None, metavar="S",
                   help="longest fault searched [s] (default: half the time from the fault to the end of the run)")
    p.add_argument("--models", type=_models, default=None, metavar="LIST",
                   help="one row per model of the same case: two_inertia, one_inertia (every device on that "
                        "model), equivalent (the park equivalent of `wind-emulator equivalent`); default: the "
                        "scenario as given")
    p.add_argument("--json", action="store_true", help="also print the result as one last JSON line")


def _variant(sc, model, tmp):
    from wind_emulator.equivalent import plan_equivalent, write_equivalent
    from wind_emulator.scenario import load_scenario
    from wind_emulator.studies.cct import with_model
    if model != "equivalent":
        return with_model(sc, model)
    path = pathlib.Path(tmp) / f"{sc.data.name}_equivalent.yaml"
    write_equivalent(plan_equivalent(sc), path)
    return load_scenario(path)


def run(args) -> int:
    from wind_emulator.studies.cct import critical_clearing, fault_event, resolving_step
    sc = load_scenario_or_report(args.scenario, "cct")
    if sc is None:
        return 2
    try:
        i, clearing = fault_event(sc.data, args.event)
        h = resolving_step(sc.h, args.tolerance)
    except ConfigError as err:
        print(f"{PROG}: error: {err}", file=sys.stderr)
        return 2
    fault = sc.data.events[i]
    moves = ("its own duration" if not clearing else
             "the events at its clearing (" + ", ".join(f"{sc.data.events[j].kind} {sc.data.events[j].target}"
                                                       for j in clearing) + ")")
    m = round(sc.h / h)
    step = "the scenario's own" if m == 1 else f"the scenario's {sc.h * 1e3:.6g} ms / {m}"
    print(f"cct of {sc.data.name}: apply_fault at bus {fault.target} at t = {fault.time_s:g} s (event {args.event}), "
          f"cleared by {moves}; bisection to {args.tolerance:g} s with runs at h = {h * 1e3:.6g} ms ({step}), "
          f"each run {sc.data.duration_s:g} s", flush=True)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for model in args.models or [""]:
            try:
                case = _variant(sc, model, tmp) if model else sc
                rows.append(critical_clearing(case, args.event, args.tolerance, args.max_duration, model,
                                              report=lambda text: print(text, file=sys.stderr, flush=True)))
            except (ConfigError, RuntimeError) as err:
                print(f"{PROG}: error: {model or sc.data.name}: {err}", file=sys.stderr)
                return 2 if isinstance(err, ConfigError) else 1
    fmt = lambda v: "-" if v is None else f"{v:.6f}"
    print(f"{'model':<13} {'stable (s)':>11} {'unstable (s)':>13} {'runs':>5} {'wall (s)':>9}  cause of the unstable bound")
    for r in rows:
        print(f"{r.model:<13} {fmt(r.stable_s):>11} {fmt(r.unstable_s):>13} {r.runs:>5} {r.wall_s:>9.2f}  {r.cause}")
    if args.json:
        print(json.dumps(rows[0].as_dict() if len(rows) == 1 else {"rows": [r.as_dict() for r in rows]}))
    return 0
