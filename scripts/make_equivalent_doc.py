"""Generate docs/example4_equivalent.md and its figures from the project's own runs (numbers not
typed by hand): example 4's detailed park against its Section-V equivalent (paper Figs. 9-10),
the collector and generator variants, and the mixed park (43 % / 56 % break points, mixed winds
and lines) lumped into one group against one group per natural frequency.

It first rewrites the generated configuration it documents (config/scenarios/example4_equivalent.yaml
with its data files, config/scenarios/park_mixed20.yaml with its network), then runs everything
offline. The main comparisons go through bags and the `compare` command's code; the variant
studies use the same metric functions on the in-memory results.
Usage: .venv/bin/python scripts/make_equivalent_doc.py   (about 5 minutes)
"""
import pathlib
import sys
import tempfile

import numpy as np

from wind_emulator.analysis import comparison as cmp
from wind_emulator.analysis.signals import load_recording
from wind_emulator.commands.compare import compare_recordings, label_of, plot_overlay
from wind_emulator.equivalent import (DEFAULT_COLLECTOR, DEFAULT_GENERATOR, group_summary, plan_equivalent,
                                      write_equivalent)
from wind_emulator.model.park import COLLECTOR_METHODS, DEFAULT_TOLERANCE
from wind_emulator.park_generator import MIXED20, Site, mixed20_files, write_park
from wind_emulator.run_bag import write_run_bag
from wind_emulator.scenario import load_scenario
from wind_emulator.simulator import simulate

ROOT = pathlib.Path(__file__).resolve().parents[1]
CONFIG = ROOT / "config"
DOC = ROOT / "docs" / "example4_equivalent.md"
FIGURES = ROOT / "docs" / "figures"
EX4 = CONFIG / "scenarios" / "example4_detailed.yaml"
EX4_EQ = CONFIG / "scenarios" / "example4_equivalent.yaml"
MIXED = CONFIG / "scenarios" / "park_mixed20.yaml"
P, V, Q = "branch.T17-16.p_from_mw", "bus.17.v_pu", "branch.T17-16.q_from_mvar"
#: thresholds of the issue (example 4) and of the heterogeneous finding
LIMITS = dict(p_nrmse=0.02, v_nrmse=0.005, p_peak=0.03, reduction=0.25)
FINDING_WINDOW_S = (1.0, 4.0)   # the first 3 s after the fault (fault at 1.0 s)


def rel(path) -> str:
    return str(pathlib.Path(path).resolve().relative_to(ROOT))


def regenerate():
    """Rewrite the generated configuration documented here."""
    write_equivalent(plan_equivalent(load_scenario(EX4)), EX4_EQ)
    for path, text in mixed20_files(CONFIG).items():
        path.write_text(text)


def to_bag(scenario_path, bag_dir):
    sc = load_scenario(scenario_path)
    result = simulate(sc)
    if result.status != "finished":
        raise SystemExit(f"{scenario_path}: {result.status}: {result.message}")
    write_run_bag(result, bag_dir, sc, extra=dict(method="lockstep", step_s=result.h))
    return bag_dir


def pct(x, digits=2) -> str:
    return "-" if x is None or not np.isfinite(x) else f"{100 * x:.{digits}f} %"


def yes(ok) -> str:
    return "yes" if ok else "**no**"


def md_table(header, rows) -> list:
    cell = lambda c: str(c).replace("|", "\\|")
    return ["| " + " | ".join(cell(h) for h in header) + " |", "|" + "|".join("---" for _ in header) + "|"] + \
        ["| " + " | ".join(cell(c) for c in r) + " |" for r in rows]


def compare_runs(ra, rb, names, window=cmp.DEFAULT_WINDOW_S):
    events = [e.t_s for e in ra.events]
    return {n: cmp.compare_series(cmp.series_from_run(ra, n), cmp.series_from_run(rb, n), events, window)
            for n in names}


def variant(scenario, tmp, tag, **kwargs):
    """Plan, write and simulate an equivalent; returns (plan, result)."""
    plan = plan_equivalent(scenario, **kwargs)
    path = tmp / f"{tag}.yaml"
    write_equivalent(plan, path)
    return plan, simulate(load_scenario(path))


def initial_error(ra, rb, name):
    a, b = cmp.series_from_run(ra, name), cmp.series_from_run(rb, name)
    return float(b.values[0] - a.values[0])


def main() -> int:
    regenerate()
    FIGURES.mkdir(parents=True, exist_ok=True)
    tmp = pathlib.Path(tempfile.mkdtemp(prefix="equivalent_doc_"))
    out = []
    sc4 = load_scenario(EX4)
    plan4 = plan_equivalent(sc4)

    # --- 1. example 4, detailed vs equivalent, through bags and the compare code -----------
    print("example 4: detailed and equivalent runs", file=sys.stderr)
    bag_d, bag_e = to_bag(EX4, tmp / "ex4_detailed"), to_bag(EX4_EQ, tmp / "ex4_equivalent")
    rec_d, rec_e = load_recording(bag_d), load_recording(bag_e)
    res4, events4, pairs4 = compare_recordings(rec_d, rec_e, [P, V, Q])
    by = {r.name: r for r in res4}
    runs = [("detailed park (21 turbines, 126th order)", {n: p[0] for n, p in pairs4.items()}),
            ("equivalent (1 device, 6th order)", {n: p[1] for n, p in pairs4.items()})]
    notes = {r.name: f"NRMSE {100 * r.nrmse:.2f} % over [0, 10] s" for r in res4}
    plot_overlay(runs, [P, V], events4, FIGURES / "example4_equivalent.png",
                 title="Example 4: detailed park vs Section-V equivalent (paper Figs. 9-10)", notes=notes, rec=rec_d)
    plot_overlay(runs, [P, V, Q], events4, FIGURES / "example4_equivalent_zoom.png",
                 title="Example 4, first swings", xlim=(0.9, 3.0), rec=rec_d)
    checks = [("NRMSE of P(17->16), [0, 10] s", by[P].nrmse, LIMITS["p_nrmse"]),
              ("NRMSE of abs(V17), [0, 10] s", by[V].nrmse, LIMITS["v_nrmse"]),
              ("first-swing peak of P: error of the peak value", abs(by[P].peak_value_error), LIMITS["p_peak"]),
              ("first-swing peak of P: error of the peak deviation", abs(by[P].peak_error), LIMITS["p_peak"])]

    # --- 2. collector and generator variants (example 4 and the mixed park) ---------------
    print("collector and generator variants", file=sys.stderr)
    rd4 = simulate(sc4)
    rows_var = []
    for gen in ("rated", "running_slip"):
        for col in COLLECTOR_METHODS:
            plan, rb = variant(sc4, tmp, f"ex4_{col}_{gen}", collector=col, generator=gen)
            c = compare_runs(rd4, rb, [P, V, Q])
            z = plan.groups[0].z_collector_pu
            rows_var.append((f"`{col}`" + (" (default)" if col == DEFAULT_COLLECTOR and gen == DEFAULT_GENERATOR
                                           else ""), f"`{gen}`", f"{z.real:.5f} + j{z.imag:.5f}",
                             f"{initial_error(rd4, rb, P):+.3f}", f"{initial_error(rd4, rb, Q):+.3f}",
                             f"{initial_error(rd4, rb, V):+.5f}", pct(c[P].nrmse, 3), pct(c[V].nrmse, 3),
                             pct(c[Q].nrmse, 3), pct(c[P].peak_error), pct(c[P].peak_value_error),
                             pct(c[V].peak_error)))

    # --- 3. where the error comes from: identical turbines, then only the winds differing --
    print("diagnostic parks", file=sys.stderr)
    t50, gen_file = CONFIG / "turbines" / "windpact_break50.yaml", CONFIG / "generators" / "ig_1p68.yaml"
    diag = {"identical: 21 x 11 m/s, 2 km": [Site(str(t50), str(gen_file), 11.0, 2.0)] * 21,
            "lines differ: 21 x 11 m/s, 1/2/3 km": [Site(str(t50), str(gen_file), 11.0, l)
                                                     for l in [1.0] * 7 + [2.0] * 7 + [3.0] * 7],
            "winds differ: 14/11/8 m/s, 21 x 2 km": [Site(str(t50), str(gen_file), w, 2.0)
                                                      for w in [14.0] * 7 + [11.0] * 7 + [8.0] * 7]}
    rows_diag = []
    for k, (label, sites) in enumerate(diag.items()):
        sp, _ = write_park(sites, tmp / f"diag{k}.yaml", tmp / f"diag{k}_net.yaml", CONFIG / "networks" / "fig7.yaml",
                           separate_transformers=False)
        sc = load_scenario(sp)
        write_equivalent(plan_equivalent(sc), tmp / f"diag{k}_eq.yaml")
        steps = [None, sc.h / 4] if k == 0 else [None]
        for h in steps:
            ra, rb = simulate(sc, h=h), simulate(load_scenario(tmp / f"diag{k}_eq.yaml"), h=h)
            c = compare_runs(ra, rb, [P, V])
            rows_diag.append((label, f"{(h or sc.h) * 1e3:.4g} ms", pct(c[P].nrmse, 3), pct(c[V].nrmse, 3),
                              pct(c[P].peak_error), f"{initial_error(ra, rb, Q):+.3f}"))

    # --- 4. the mixed park: one group vs one group per natural frequency --------------------
    print("mixed park", file=sys.stderr)
    scm = load_scenario(MIXED)
    plan_pf, plan_og = plan_equivalent(scm), plan_equivalent(scm, one_group=True)
    plan_ff = plan_equivalent(scm, frequency="free_free")
    write_equivalent(plan_pf, tmp / "mixed_per_frequency.yaml")
    write_equivalent(plan_og, tmp / "mixed_one_group.yaml")
    bag_md = to_bag(MIXED, tmp / "mixed_detailed")
    bag_pf = to_bag(tmp / "mixed_per_frequency.yaml", tmp / "mixed_pf")
    bag_og = to_bag(tmp / "mixed_one_group.yaml", tmp / "mixed_og")
    rec_md, rec_pf, rec_og = (load_recording(b) for b in (bag_md, bag_pf, bag_og))
    finding = {}
    for window in (FINDING_WINDOW_S, cmp.DEFAULT_WINDOW_S):
        r_pf, ev_m, pairs_pf = compare_recordings(rec_md, rec_pf, [P, V], window)
        r_og, _, pairs_og = compare_recordings(rec_md, rec_og, [P, V], window)
        finding[window] = ({r.name: r for r in r_pf}, {r.name: r for r in r_og})
    runs_m = [("detailed mixed park (20 turbines)", {n: p[0] for n, p in pairs_pf.items()}),
              (f"per-frequency equivalent ({len(plan_pf.groups)} devices)", {n: p[1] for n, p in pairs_pf.items()}),
              ("one-group equivalent (1 device)", {n: p[1] for n, p in pairs_og.items()})]
    plot_overlay(runs_m, [P, V], ev_m, FIGURES / "park_mixed20_equivalents.png",
                 title="Mixed park (43 % / 56 % break points): one group vs one group per natural frequency",
                 xlim=(0.9, 4.0), rec=rec_md)
    pf, og = finding[FINDING_WINDOW_S]
    pf10, og10 = finding[cmp.DEFAULT_WINDOW_S]
    reduction = 1.0 - pf[P].nrmse / og[P].nrmse
    holds = reduction >= LIMITS["reduction"]
    rows_mixed_var = []
    rdm = simulate(scm)
    for col in ("parallel", "power_weighted", "split", "loss_preserving"):
        c = {}
        for tag, kw in (("og", dict(one_group=True)), ("pf", {})):
            _, rb = variant(scm, tmp, f"mixed_{col}_{tag}", collector=col, **kw)
            c[tag] = compare_runs(rdm, rb, [P, V], FINDING_WINDOW_S)
        rows_mixed_var.append((f"`{col}`" + (" (default)" if col == DEFAULT_COLLECTOR else ""),
                               pct(c["og"][P].nrmse, 3), pct(c["pf"][P].nrmse, 3),
                               pct(1 - c["pf"][P].nrmse / c["og"][P].nrmse, 1),
                               pct(c["og"][V].nrmse, 3), pct(c["pf"][V].nrmse, 3)))

    # --- 5. the document ---------------------------------------------------------------------
    g4 = plan4.groups[0]
    out += ["# Example 4: detailed wind park vs its Section-V equivalent",
            "",
            "Generated by `scripts/make_equivalent_doc.py` from the project's own runs (numbers not typed by "
            "hand); regenerate with `.venv/bin/python scripts/make_equivalent_doc.py`. Paper: Trudnowski et al., "
            "IEEE TPWRS 2004, Section V and Figs. 9-10; model spec: docs/model.md sections 7 and 10.",
            "",
            "Reproduce the main comparison from the command line:",
            "",
            "```",
            f"wind-emulator equivalent {rel(EX4)} -o {rel(EX4_EQ)}",
            f"wind-emulator simulate {rel(EX4)} --out bags/example4_detailed",
            f"wind-emulator simulate {rel(EX4_EQ)} --out bags/example4_equivalent",
            "wind-emulator compare bags/example4_detailed bags/example4_equivalent "
            "--signals branch.T17-16.p_from_mw bus.17.v_pu --plot example4.png",
            "```",
            "",
            "## Definitions",
            "",
            "* NRMSE: RMS of (equivalent - detailed) over the window ([0, 10] s unless stated) divided by the "
            "range (max - min) of the detailed run's signal over the same window; stage-0 samples (one per "
            "step, h = 1/240 s).",
            f"* First-swing peak: the largest deviation from the value at the first event (the fault, 1.0 s) in "
            f"the {cmp.DEFAULT_SWING_S:g} s after the disturbance's last event (clearing and line trip at "
            f"1.0833 s); the equivalent's peak is its extreme of the same sign. Error of the deviation = "
            f"(dev_B - dev_A) / |dev_A|; error of the value = (y_B - y_A) / |y_A| at the peaks. The fault-on "
            f"interval is excluded: there P(17->16) is ~0 in both runs, set by the fault.",
            "* Modes: matrix pencil of each run from one step after the last event to 10 s "
            "(`wind_emulator.analysis.comparison`).",
            "",
            "## The equivalent",
            "",
            f"`{rel(EX4_EQ)}` (written by `wind-emulator equivalent`, defaults: grouping by the mechanical "
            f"mode on an infinite bus with tolerance {100 * DEFAULT_TOLERANCE:g} %, generator `{DEFAULT_GENERATOR}`, "
            f"collector `{DEFAULT_COLLECTOR}`):",
            "",
            "```"] + group_summary(g4) + ["```", ""]
    out += ["## Detailed vs equivalent (paper Figs. 9-10)", "",
            "![P(17->16) and abs(V17), detailed vs equivalent](figures/example4_equivalent.png)", "",
            "![first swings](figures/example4_equivalent_zoom.png)", ""]
    out += md_table(("signal", "NRMSE", "max abs error", "range (detailed)", "first-swing peak detailed (t)",
                     "equivalent (t)", "error of the deviation", "error of the value"),
                    [(label_of(r.name, r.unit, rec_d), pct(r.nrmse, 3), f"{r.max_error:.4g}", f"{r.range_a:.4g}",
                      f"{r.peak_a[1]:+.4g} ({r.peak_a[0]:.4g} s)", f"{r.peak_b[1]:+.4g} ({r.peak_b[0]:.4g} s)",
                      pct(r.peak_error), pct(r.peak_value_error)) for r in res4])
    out += ["", "Thresholds of the issue:", ""]
    out += md_table(("check", "measured", "limit", "met"),
                    [(name, pct(x, 3), pct(lim, 1), yes(x <= lim)) for name, x, lim in checks])
    value_ok, dev_ok = checks[2][1] <= checks[2][2], checks[3][1] <= checks[3][2]
    slip_lp = next(r for r in rows_var if r[0].startswith(f"`{DEFAULT_COLLECTOR}`") and r[1] == "`running_slip`")
    out += ["",
            f"The first-swing peak *value* of P is {'within' if value_ok else 'outside'} 3 % "
            f"({pct(by[P].peak_value_error)}); the peak *deviation* from the pre-fault flow "
            f"({by[P].peak_a[1]:+.2f} MW) is {'within 3 % too' if dev_ok else 'not'} "
            f"({pct(by[P].peak_error)}). The sections below show where the difference comes from "
            "(lumping turbines at different loadings into one induction generator; identical turbines "
            "reproduce the detailed park to the lockstep's own error) and that the running-slip variant of "
            f"the generator averaging changes the deviation error to {slip_lp[9]} (V peak deviation "
            f"{slip_lp[11]}).", "",
            "Modes (matrix pencil, after the last event):", ""]
    for r in res4:
        rows = []
        for i in range(max(len(r.modes_a), len(r.modes_b))):
            ma = r.modes_a[i] if i < len(r.modes_a) else None
            mb = r.modes_b[i] if i < len(r.modes_b) else None
            rows.append((i + 1,) + tuple(x for m in (ma, mb) for x in (
                (f"{m.frequency_hz:.3f}", f"{m.damping_ratio:.3f}", f"{m.amplitude:.3g}") if m else ("-", "-", "-"))))
        out += [f"{label_of(r.name, r.unit, rec_d)}, window [{r.modes_window_s[0]:.4g}, {r.modes_window_s[1]:.4g}] s:", ""]
        out += md_table(("#", "detailed f [Hz]", "zeta", "amplitude", "equivalent f [Hz]", "zeta", "amplitude"), rows)
        out.append("")
    out += ["## Collector and generator variants", "",
            "Initial errors are equivalent - detailed at t = 0 (P, Q in MW / Mvar, V in pu); NRMSE over "
            "[0, 10] s. Collector methods (`wind_emulator.model.park`): `parallel` = the feeders in parallel; "
            "`power_weighted` = sum P_i^2 Z_i / (sum P_i)^2 over the whole feeder (docs/model.md 7.4's line rule); "
            "`split` = docs/model.md 7.4 proper (transformer branches in parallel, line branches power-weighted; "
            "example 4's feeders are single transformer+line branches, so it equals `parallel` here); "
            "`loss_preserving` = sum abs(I_i)^2 Z_i / abs(sum I_i)^2 with the initial feeder currents (the "
            "collector's complex losses at t = 0 exact); `flow_matching` = the impedance that makes the "
            "equivalent deliver exactly the detailed park's initial P and Q into bus 17. Generator: `rated` = "
            "docs/model.md 7.3 (rotor branch averaged at s = 1, the paper's rule); `running_slip` = its variant "
            "(rotor branch averaged at each member's initial slip).", ""]
    out += md_table(("collector", "generator", "Z [pu, 100 MVA]", "dP0", "dQ0", "dV0", "NRMSE P", "NRMSE V",
                     "NRMSE Q", "P peak dev.", "P peak value", "V peak dev."), rows_var)
    rated = [r for r in rows_var if r[1] == "`rated`"]
    num = lambda text: float(text.rstrip(" %"))
    best_p, best_v = min(num(r[6]) for r in rated), min(num(r[7]) for r in rated)
    default = next(r for r in rated if r[0].startswith(f"`{DEFAULT_COLLECTOR}`"))
    fm = next(r for r in rated if r[0].startswith("`flow_matching`"))
    low = min(g4.members, key=lambda m: m.wind_mps)
    out += ["",
            f"Choice of the default collector (`{DEFAULT_COLLECTOR}`): with the paper's generator rule its NRMSE "
            f"of P and V ({default[6]}, {default[7]}) is within {num(default[6]) - best_p:.3f} and "
            f"{num(default[7]) - best_v:.3f} percentage points of the best collector here (and see the mixed "
            "park in the section on heterogeneous parks); it uses no proxy (the feeder currents include the "
            f"turbines' magnetising current, which P-weighting ignores: at {low.wind_mps:g} m/s a turbine "
            f"delivers {low.s_out_pu.real * 100:.3f} MW and absorbs {-low.s_out_pu.imag * 100:.3f} Mvar), and it "
            "makes the collector's t = 0 losses exact. `parallel` (equal terminal voltages) leaves larger "
            f"initial Q and V errors; `flow_matching` makes t = 0 exact but needs a larger reactance "
            f"({fm[2]} pu) to absorb the reactive power the lumped generator lacks, which changes the swing "
            f"(P peak deviation {fm[9]}, V {fm[11]}): matching the initial flow with the collector alone does "
            "not make a better equivalent.", ""]
    out += ["## Where the remaining error comes from", "",
            "Parks written by `wind_emulator.park_generator` (feeders as in example 4), each lumped with the "
            "defaults:", ""]
    out += md_table(("park", "step h", "NRMSE P", "NRMSE V", "P peak dev.", "dQ0 [Mvar]"), rows_diag)
    fall = num(rows_diag[0][2]) / max(num(rows_diag[1][2]), 1e-12)
    out += ["",
            "Identical turbines give the detailed response to the lockstep's coupling error (the detailed "
            "park's 21 devices are coupled through bus 17 with one exchange per step), which falls "
            f"{fall:.1f}-fold at h/4 (second order): the equivalent itself is exact there (the aggregation of "
            "identical machines returns the single-machine pu values, test/test_park_equivalent.py). "
            "Different line lengths barely matter (the pad-mount impedance dominates the feeders). Different "
            "winds cause nearly all of example 4's error: the turbines run at different slips and currents, "
            "and one averaged generator absorbs less reactive power than the sum (the I^2 X terms are convex), "
            "so bus 17 starts slightly higher and the first swing overshoots.", ""]
    out += ["## Heterogeneous park: group by natural frequency or lump everything?", "",
            f"`{rel(MIXED)}` (`wind_emulator.park_generator.MIXED20`: {MIXED20['n_turbines']} turbines, "
            f"the 43 % and 56 % break-point turbines in turn, winds {MIXED20['winds_mps'][0]:g}-"
            f"{MIXED20['winds_mps'][1]:g} m/s, lines {MIXED20['lines_km'][0]:g}-{MIXED20['lines_km'][1]:g} km, "
            f"seed {MIXED20['seed']}, fixed before any run; separate pad-mount and line branches). Per-frequency "
            f"equivalent (default grouping) against the one-group equivalent (`--one-group`):", "",
            "```"]
    for g in plan_pf.groups:
        out += group_summary(g)
    out += ["one group:"] + group_summary(plan_og.groups[0]) + ["```", "",
            "![mixed park](figures/park_mixed20_equivalents.png)", ""]
    rows = []
    for window, (a_pf, a_og) in finding.items():
        for n in (P, V):
            red = 1.0 - a_pf[n].nrmse / a_og[n].nrmse
            rows.append((f"[{window[0]:g}, {window[1]:g}] s", label_of(n, a_og[n].unit, rec_d), pct(a_og[n].nrmse, 3),
                         pct(a_pf[n].nrmse, 3), pct(red, 1)))
    out += md_table(("window", "signal", "NRMSE one group", "NRMSE per frequency", "per frequency lower by"), rows)
    out += ["",
            f"**Finding**: over the first 3 s after the fault, the per-frequency equivalent's NRMSE of "
            f"P(17->16) is {pct(pf[P].nrmse, 3)} against {pct(og[P].nrmse, 3)} for the one-group equivalent, "
            f"{pct(reduction, 1)} lower (required: at least {pct(LIMITS['reduction'], 0)}): "
            f"{'the claim holds' if holds else 'the claim does NOT hold for this park'}. The one-group "
            f"equivalent has one torsional mode, {plan_og.groups[0].equivalent_frequency_hz:.3f} Hz on an "
            f"infinite bus, between the members' "
            + " and ".join(f"{g.frequency_range_hz[0]:.2f}-{g.frequency_range_hz[1]:.2f} Hz" for g in plan_pf.groups)
            + f"; the NRMSE of abs(V17) gains only {pct(1 - pf[V].nrmse / og[V].nrmse, 1)} from the split. "
            "Modes of P(17->16) fitted after the last event (3.5-6.5 Hz: the turbines' torsional modes seen through "
            "the network):", ""]
    mode_rows = []
    for label, res in (("detailed", pf10[P].modes_a), ("per frequency", pf10[P].modes_b),
                       ("one group", og10[P].modes_b)):
        mech = sorted((m for m in res if 3.5 <= m.frequency_hz <= 6.5), key=lambda m: m.frequency_hz)
        mode_rows.append((label, "; ".join(f"{m.frequency_hz:.3f} Hz (zeta {m.damping_ratio:.3f}, "
                                           f"amplitude {m.amplitude:.3g} MW)" for m in mech) or "-"))
    out += md_table(("run", "modes of P(17->16) in 3.5-6.5 Hz"), mode_rows)
    out += ["",
            "The same with each collector method (paper's generator rule, window [1, 4] s):", ""]
    out += md_table(("collector", "NRMSE P one group", "NRMSE P per frequency", "lower by", "NRMSE V one group",
                     "NRMSE V per frequency"), rows_mixed_var)
    spans = sorted(g.frequency_range_hz for g in plan_pf.groups)
    gap = spans[-1][0] / spans[0][1] if len(spans) > 1 else float("nan")
    spread = max(hi / lo - 1 for lo, hi in spans)
    out += ["",
            "## Which natural frequency", "",
            "The paper groups turbines of equal \"mechanical natural frequency\", the w_n of its eq. (2), "
            "\"the first-mode mechanical lead-lag natural frequency with the system connected to infinite bus\". "
            "The default grouping computes exactly that: the torsional mode (blade tips against the hub) of each "
            "turbine's linearised 6th-order model with its terminals on a 1-pu infinite bus at its own wind. "
            "The generator-free alternative (`--frequency free_free`, eq. (2) inverted) cannot separate the "
            "project's turbines: docs/model.md 9.3 calibrates every break point's K to the same 4 Hz with eq. (2), so "
            f"the mixed park becomes {len(plan_ff.groups)} group{'s' if len(plan_ff.groups) != 1 else ''} with it"
            + (", i.e. the one-group equivalent" if len(plan_ff.groups) == 1 else "") + ". On the infinite bus "
            f"the two turbine types of the mixed park are {100 * (gap - 1):.1f} % apart, while one type spreads "
            f"by at most {100 * spread:.2f} % over its winds (example 4's 8-14 m/s: "
            f"{100 * (g4.frequency_range_hz[1] / g4.frequency_range_hz[0] - 1):.2f} %), hence the default "
            f"tolerance of {100 * DEFAULT_TOLERANCE:g} %.", ""]
    DOC.parent.mkdir(parents=True, exist_ok=True)
    DOC.write_text("\n".join(out) + "\n")
    print(f"wrote {rel(DOC)} and figures in {rel(FIGURES)}", file=sys.stderr)
    for name, x, lim in checks:
        print(f"{name}: {100 * x:.3f} % (limit {100 * lim:g} %)", file=sys.stderr)
    print(f"mixed park: NRMSE P [1, 4] s one group {100 * og[P].nrmse:.3f} %, per frequency "
          f"{100 * pf[P].nrmse:.3f} %, lower by {100 * reduction:.1f} %", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
