"""Generate docs/protection_example4.md and its figure from the project's own runs (numbers not
typed by hand): the paper's example-4 park (21 turbines on three feeders, the bus-15 fault and
the L15-16 trip at its clearing) with each turbine's protection (config/protection/
type1_undervoltage.yaml) and no-load compensation (config/turbines/windpact_break50_compensated.yaml),
the fault's duration swept in cycles: which turbines trip, by which relay and when, with and
without the compensation, the detailed park against its Section-V equivalent, and the
ride-through verdict of each against FERC Order 661-A.

It first writes the scenario it documents (config/scenarios/example4_protection.yaml, from
config/scenarios/example4_detailed.yaml), then runs everything offline (a few seconds).
Usage: .venv/bin/python scripts/make_protection_doc.py
"""
import pathlib
import sys
import tempfile

import numpy as np
import yaml

from grid_bus import yaml_text
from wind_emulator.analysis.ride_through import device_verdicts, load_grid_code
from wind_emulator.equivalent import plan_equivalent, write_equivalent
from wind_emulator.scenario import load_scenario
from wind_emulator.simulator import simulate

ROOT = pathlib.Path(__file__).resolve().parents[1]
CONFIG = ROOT / "config"
EX4 = CONFIG / "scenarios" / "example4_detailed.yaml"
SCENARIO = CONFIG / "scenarios" / "example4_protection.yaml"
TURBINE = CONFIG / "turbines" / "windpact_break50_compensated.yaml"
PROTECTION = CONFIG / "protection" / "type1_undervoltage.yaml"
DOC = ROOT / "docs" / "protection_example4.md"
FIGURE = ROOT / "docs" / "figures" / "protection_example4.png"
CYCLES = range(4, 15)              # fault durations swept [cycles of 60 Hz]
FAULT_CYCLES = 60                  # the fault's start, 1 s
DURATION_S = 5.0


def scenario_text(turbine=TURBINE, fault_cycles=5) -> str:
    """example4_detailed with protection and compensation on every turbine, 5 s, the fault cleared
    (and L15-16_1 tripped) after fault_cycles."""
    doc = yaml.safe_load(EX4.read_text())
    sc = doc["scenario"]
    sc["name"], sc["duration_s"] = "example4_protection", DURATION_S
    for d in sc["devices"]:
        d["turbine"] = yaml_text.relative(turbine, SCENARIO.parent)
        d["protection"] = yaml_text.relative(PROTECTION, SCENARIO.parent)
    for ev in sc["events"][1:]:
        ev["at_cycles"] = FAULT_CYCLES + fault_cycles
    head = ["# Example 4 (paper Figs. 9-10) with each turbine's grid protection (config/protection/",
            "# type1_undervoltage.yaml) and no-load compensation (400 kvar, config/turbines/",
            "# windpact_break50_compensated.yaml): the bus-15 fault of 5 cycles, 5 s. docs/protection_example4.md",
            "# sweeps the fault's duration. Written by scripts/make_protection_doc.py."]
    return "\n".join(head) + "\n" + yaml_text.dump(doc)


def variant(directory, cycles, compensated=True, equivalent=False) -> pathlib.Path:
    """The scenario with a fault of `cycles`, with or without the capacitors, or its equivalent."""
    path = directory / f"e4p_{cycles}_{int(compensated)}.yaml"
    text = scenario_text(TURBINE if compensated else CONFIG / "turbines" / "windpact_break50.yaml", cycles)
    # paths relative to config/scenarios: write next to it, in a temporary directory of the same depth
    text = text.replace("../", str(CONFIG) + "/")
    path.write_text(text)
    if not equivalent:
        return path
    out = directory / f"e4p_{cycles}_{int(compensated)}_eq.yaml"
    write_equivalent(plan_equivalent(load_scenario(path)), out)
    return out


def trips(result) -> dict:
    """device -> (relay, signal time [s]) of each relay trip."""
    return {e.target: (e.description.split()[1], e.t_s) for e in result.events if e.kind == "relay_trip"}


def tripped_turbines(result, found) -> int:
    return int(sum(result.device_meta[d][2] for d in found))


def run_all(directory):
    rows = []
    for compensated in (False, True):
        for cycles in CYCLES:
            det = simulate(load_scenario(variant(directory, cycles, compensated)))
            eq = simulate(load_scenario(variant(directory, cycles, compensated, equivalent=True)))
            rows.append(dict(compensated=compensated, cycles=cycles, detailed=det, equivalent=eq,
                             det_trips=trips(det), eq_trips=trips(eq)))
    return rows


def ride_through(result) -> str:
    idx = {b: i for i, b in enumerate(result.bus_ids)}
    verdicts = device_verdicts(load_grid_code("ferc_661a"), result.events, result.t_s,
                               lambda bus: np.abs(result.v_bus[:, idx[bus]]),
                               {d: result.device_meta[d][0] for d in result.device_names})
    bad = sum(v.verdict.startswith("VIOLATION") for v in verdicts)
    tripped = sum(v.tripped_s is not None for v in verdicts)
    return f"{tripped} tripped, {bad} in violation"


def plot(rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=True, layout="constrained")
    for ax, compensated in zip(axes, (False, True)):
        sel = [r for r in rows if r["compensated"] == compensated]
        c = [r["cycles"] for r in sel]
        ax.step(c, [tripped_turbines(r["detailed"], r["det_trips"]) for r in sel], where="mid", lw=2,
                label="detailed park (21 turbines)")
        ax.step(c, [tripped_turbines(r["equivalent"], r["eq_trips"]) for r in sel], where="mid", ls="--",
                label="Section-V equivalent (turbines it stands for)")
        ax.set_title("with 400 kvar per turbine" if compensated else "without compensation")
        ax.set_xlabel("bolted fault at bus 15 [cycles]")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("turbines tripped by their protection")
    axes[0].legend(loc="upper left", fontsize=8)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def render(rows) -> str:
    out = ["# Example 4 with turbine protection: which turbines trip, and does the equivalent trip alike",
           "",
           "Generated by `scripts/make_protection_doc.py` from offline runs (do not edit by hand). The",
           "paper's example-4 park (docs/model.md 10: 21 turbines, 1-7 at 14 m/s on 1 km feeders, 8-14 at",
           "11 m/s on 2 km, 15-21 at 8 m/s on 3 km) with each turbine's protection",
           f"(`{PROTECTION.relative_to(ROOT)}`: under-voltage 0.8 pu for 0.5 s and 0.3 pu for 0.1 s,",
           "over-voltage, frequency, rate of change of frequency and over-speed; breaker 0.05 s) and,",
           f"on the right, no-load compensation (`{TURBINE.relative_to(ROOT)}`: 400 kvar per turbine); the",
           "bolted fault at bus 15 from t = 1 s, cleared with the L15-16_1 trip after the given number of",
           "cycles (example 4's is 5); 5 s runs. The shipped scenario is `config/scenarios/example4_protection.yaml`",
           "(5 cycles). The equivalent is `wind-emulator equivalent` of each case (one group: every turbine",
           "of example 4 has the same natural frequency), carrying its members' relays (docs/protection.md).",
           "", f"![tripped turbines against fault duration]({FIGURE.relative_to(DOC.parent)})", "",
           "| compensation | fault [cycles] | detailed: turbines tripped | by | signal [s] | equivalent: turbines tripped | by | signal [s] | FERC 661-A (detailed) |",
           "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        def cell(found, result):
            if not found:
                return ["0", "-", "-"]
            relays = sorted({v[0] for v in found.values()})
            times = sorted({round(v[1], 4) for v in found.values()})
            return [str(tripped_turbines(result, found)), ", ".join(relays),
                    f"{times[0]:.4f}" + (f" to {times[-1]:.4f}" if len(times) > 1 else "")]
        out.append("| " + " | ".join(["400 kvar" if r["compensated"] else "none", str(r["cycles"]),
                                      *cell(r["det_trips"], r["detailed"]), *cell(r["eq_trips"], r["equivalent"]),
                                      ride_through(r["detailed"])]) + " |")
    onset = {(c, kind): next((r["cycles"] for r in rows if r["compensated"] == c and r[f"{kind}_trips"]), None)
             for c in (False, True) for kind in ("det", "eq")}
    if None in onset.values():
        raise SystemExit(f"a configuration never trips over {CYCLES.start}-{CYCLES.stop - 1} cycles ({onset}): "
                         "widen CYCLES to find its onset")
    first_signal = {(c, kind): min(v[1] for v in next(r for r in rows if r["compensated"] == c
                                                      and r["cycles"] == onset[c, kind])[f"{kind}_trips"].values())
                    for c in (False, True) for kind in ("det", "eq")}
    partial = [r["cycles"] for r in rows if 0 < len(r["det_trips"]) < 21]
    together = all(len({round(v[1], 9) for v in r["det_trips"].values()}) <= 1 for r in rows)
    ferc_bad = sorted({r["cycles"] for r in rows if "0 in violation" not in ride_through(r["detailed"])})
    h = rows[0]["detailed"].h
    base = next(r for r in rows if not r["compensated"])
    at_fault = lambda res: float(res.devices["v_pu"][np.flatnonzero(res.step == round(FAULT_CYCLES / 60 / h))[-1], 0])
    v_det, v_eq = at_fault(base["detailed"]), at_fault(base["equivalent"])
    out += ["", "## What it shows", "",
            f"- Without compensation the detailed park starts to trip at a fault of {onset[False, 'det']} cycles, with",
            f"  400 kvar per turbine at {onset[True, 'det']} cycles: the capacitors hold the terminals up during the",
            f"  fault, so the 0.3 pu stage picks up {round((first_signal[True, 'det'] - first_signal[False, 'det']) / h)} "
            "steps later (its signal at "
            f"{first_signal[False, 'det']:.4f} s without, {first_signal[True, 'det']:.4f} s with them), as well as before it.",
            ("- Every turbine that trips trips at the same step, by the same relay: the bolted fault pulls all 21"
             " terminals below the 0.3 pu stage together, whatever their feeder, and the 0.8 pu stage's 0.5 s is"
             " longer than any feeder's post-fault recovery. The three feeders, which differ in the swing"
             " (docs/example4_equivalent.md), do not differ in the trip with these settings."
             if together and not partial else
             f"- The feeders trip apart: partial trips at {partial} cycles."),
            f"- The equivalent's relays pick up later than its members': its signal comes at "
            f"{first_signal[False, 'eq']:.4f} s without compensation ({round((first_signal[False, 'eq'] - first_signal[False, 'det']) / h)} "
            f"step(s) after the detailed park's) and {first_signal[True, 'eq']:.4f} s with it, so it starts to trip at "
            f"{onset[False, 'eq']} and {onset[True, 'eq']} cycles"
            + (f": at {onset[False, 'det']} cycles without compensation the detailed park loses all 21 turbines and "
               "the equivalent none." if onset[False, 'eq'] != onset[False, 'det'] else "."),
            f"  The fault-time voltage at the equivalent's terminals sits {v_eq - v_det:.3f} pu above its members' "
            f"({v_eq:.3f} against {v_det:.3f} pu at wt01 as the fault strikes, both decaying with the generators' flux;"
            " one collector branch and one averaged generator for 21 feeders and machines, docs/model.md 7.3-7.4),"
            " and a definite-time stage turns that into a whole step of fault duration. The paper's equivalencing"
            " is judged on the swing; near a relay's threshold it can also misplace the trip. And one device"
            " standing for 21 turbines trips all or none: a setting near one feeder's own post-fault recovery would"
            " trip some feeders of the detailed park and not others.",
            f"- Against FERC 661-A (9 cycles at 0 V, docs/protection.md) the trips at {ferc_bad} cycles are violations:"
            " the 0.3 pu / 0.1 s stage gives its signal while the fault is still on, inside the 9 cycles the code asks"
            " a plant to ride through, and its breaker opens (0.05 s later) after the clearing, with the voltage back"
            " inside the envelope. Longer faults (10 cycles and more) leave the envelope before the opening: their"
            " trips are permitted.",
            ""]
    return "\n".join(out)


def main():
    SCENARIO.write_text(scenario_text())
    load_scenario(SCENARIO)
    with tempfile.TemporaryDirectory() as tmp:
        rows = run_all(pathlib.Path(tmp))
    plot(rows, FIGURE)
    DOC.write_text(render(rows))
    print(f"wrote {SCENARIO.relative_to(ROOT)}, {DOC.relative_to(ROOT)}, {FIGURE.relative_to(ROOT)}", file=sys.stderr)


if __name__ == "__main__":
    main()
