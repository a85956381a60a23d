"""`wind-emulator simulate SCENARIO.yaml --out DIR [--reference] [--step H]`: offline run to a bag."""
import math
import pathlib
import sys

from wind_emulator.commands import load_scenario_or_report


def add_arguments(p):
    p.add_argument("scenario", type=pathlib.Path, help="scenario YAML file")
    p.add_argument("--out", type=pathlib.Path, help="bag directory to write (default: bags/<scenario name>)")
    p.add_argument("--reference", action="store_true", help="use the monolithic DAE reference (Radau)")
    p.add_argument("--step", type=float, default=None, metavar="H", help="step h [s] (default: the scenario's)")
    p.add_argument("--no-progress", action="store_true", help="do not draw the progress bar")


def run(args) -> int:
    from wind_emulator.reference import reference_refusal, simulate_reference
    from wind_emulator.run_bag import write_run_bag
    from wind_emulator.simulator import simulate
    from grid_bus.network.case import voltage_sources
    sc = load_scenario_or_report(args.scenario, "simulate")
    if sc is None:
        return 2
    if args.step is not None:
        ratio = sc.h / args.step if math.isfinite(args.step) and args.step > 0 else math.nan
        if not math.isfinite(ratio) or abs(ratio - round(ratio)) > 1e-9:
            print(f"wind-emulator simulate: --step {args.step} must be > 0 and divide the scenario step "
                  f"{sc.h:.12g} s", file=sys.stderr)
            return 2
    out = args.out or pathlib.Path("bags") / sc.data.name
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        print(f"wind-emulator simulate: --out {out}: already exists and is not an empty directory; a bag is never "
              "overwritten: give another directory or remove it", file=sys.stderr)
        return 2
    refusal = reference_refusal(sc) if args.reference else ""
    if refusal:
        print(f"wind-emulator simulate: --reference: {refusal}; run without --reference", file=sys.stderr)
        return 2
    method = "DAE reference (Radau, rtol 1e-8)" if args.reference else "lockstep"
    print(f"simulating {sc.data.name}: {len(sc.devices)} devices, {sc.data.duration_s:g} s, "
          f"h = {args.step or sc.h:.6g} s, {method}; voltage sources in the dynamics: {voltage_sources(sc.case)}")
    if args.reference:
        result = simulate_reference(sc, progress=not args.no_progress)
    else:
        result = simulate(sc, h=args.step, progress=not args.no_progress)
    simulated = float(result.t_s[-1]) if result.t_s.size else 0.0
    wall = max(result.counters.get("wall_s", 0.0), 1e-9)
    print(f"{result.message}; {simulated:g} s simulated in {wall:.2f} s wall ({simulated / wall:.1f}x real time)")
    write_run_bag(result, out, sc, extra=dict(method=method, step_s=result.h))
    print(f"bag: {out}")
    return 0 if result.status == "finished" else 1
