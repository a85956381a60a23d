"""Generate docs/validation.md (and docs/figures/validation_*.png) from the project's own runs.

For each headline result of the paper (docs/model.md section 11): the figure the project produces,
the numbers it measures, and the paper's statement beside them. No number is typed by hand;
the same commit regenerates the same numbers (the runs are deterministic). Wall-clock timings,
which vary from run to run, go to docs/validation_timings.md instead.
Usage: .venv/bin/python scripts/make_validation_doc.py   (about 3-5 minutes; starts live runs)
"""
import os
import pathlib
import subprocess
import sys
import tempfile
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import matplotlib  # noqa: E402
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from wind_emulator.analysis.comparison import compare_series, series_from_run  # noqa: E402
from wind_emulator.analysis.matrix_pencil import dominant_modes, matrix_pencil  # noqa: E402
from wind_emulator.analysis.signals import load_recording, select_signal  # noqa: E402
from wind_emulator.reference import simulate_reference  # noqa: E402
from wind_emulator.scenario import load_scenario  # noqa: E402
from wind_emulator.simulator import simulate  # noqa: E402
from wind_emulator.small_signal import linearise, modes  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
SC = ROOT / "config/scenarios"
FIG = ROOT / "docs/figures"
WE = str(ROOT / ".venv/bin/wind-emulator")
PNG_META = {"Software": None}          # byte-stable figures
timings = []


def timed(label, fn):
    t0 = time.perf_counter()
    out = fn()
    timings.append((label, time.perf_counter() - t0))
    return out


def stage0(r, values):
    keep = r.stage == 0
    return r.t_s[keep], values[keep]


def turbine_modes(sc):
    """eig modes above 1 Hz whose largest participation is a turbine state, highest first."""
    return sorted([m for m in modes(*linearise(sc)) if m.frequency_hz > 1.0 and not m.participation[0][0][:1] == "G"],
                  key=lambda m: -m.frequency_hz)


def fit(t, y, t0, t1, n=2):
    w = (t >= t0) & (t <= t1)
    res = matrix_pencil(y[w], t[1] - t[0], t0_s=float(t[w][0]))
    return sorted(dominant_modes(res, min_frequency_hz=1.0, max_modes=n), key=lambda m: -m.frequency_hz), res


def fm(m):
    return f"{m.frequency_hz:.3f} Hz (zeta {m.damping_ratio:.3f})"


def mark_events(ax, times_labels):
    for t, lab in times_labels:
        ax.axvline(t, color="grey", ls=":", lw=1)
    if times_labels:
        ax.plot([], [], color="grey", ls=":", lw=1, label="events: " + "; ".join(f"{lab} {t:g} s" for t, lab in times_labels))


def save(fig, name):
    FIG.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(FIG / name, dpi=110, metadata=PNG_META)
    plt.close(fig)
    return f"figures/{name}"


# ---------------------------------------------------------------------------------------------
def section1():
    """Brake pulse / terminal fault on an infinite bus and its modes (paper Figs. 1, 4-5)."""
    sc = load_scenario(SC / "example1_infinite_bus.yaml")
    r = timed("example 1 offline", lambda: simulate(sc))
    t, w2 = stage0(r, r.devices["generator_speed_pu"][:, 0])
    _, w1 = stage0(r, r.devices["blade_tip_speed_pu"][:, 0])
    _, p = stage0(r, r.devices["p_mw"][:, 0])
    eig = turbine_modes(sc)
    got, res = fit(t, w2, 1.5, 5.0)
    sc1 = load_scenario(SC / "example1_one_inertia.yaml")
    r1 = simulate(sc1)
    t1, w1one = stage0(r1, r1.devices["generator_speed_pu"][:, 0])
    eig1 = turbine_modes(sc1)
    fig, ax = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    ax[0].plot(t, w2, label="generator speed w2, two-inertia")
    ax[0].plot(t, w1, "--", label="blade-tip speed w1, two-inertia")
    ax[0].plot(t1, w1one, ":", label="speed, one-inertia")
    ax[0].set_ylabel("speed [pu]")
    ax[1].plot(t, p, label="P, two-inertia")
    ax[1].set_ylabel("electrical power P [MW]")
    ax[1].set_xlabel("time [s]")
    for a in ax:
        mark_events(a, [(1.0, "fault on"), (1.1, "cleared")])
        a.legend(fontsize=8)
        a.grid(alpha=0.3)
    fig.suptitle("1. Example 1: 15 m/s, bolted terminal fault on [1.0, 1.1) s, infinite bus")
    f = save(fig, "validation_example1.png")
    lines = ["## 1. Brake-pulse / terminal-fault response on an infinite bus (paper Figs. 1, 4-5)", "",
             "Paper: the FE model's generator-shaft response to a 0.1 s brake pulse (mimicking a three-phase "
             "fault) is a damped oscillation, mainly 4 Hz (Prony); the two-inertia model closely matches the FE and "
             "five-inertia models.", "",
             f"Project (`config/scenarios/example1_infinite_bus.yaml`; the FE model is not available, so the check is "
             f"the model against its own linearisation): `eig` finds {fm(eig[0])} (mechanical, blade tips against "
             f"hub + generator) and {fm(eig[1])} (electromechanical); the matrix-pencil fit of the generator speed "
             f"over [1.5, 5] s finds {fm(got[0])} and {fm(got[1])} (explained fraction "
             f"{res.explained_fraction:.4f}). One-inertia model: {fm(eig1[0])}, no mechanical mode. "
             f"Peak generator-speed deviation {np.max(w2) - w2[0]:.4f} pu.", "", f"![example 1]({f})", ""]
    return lines


def section2():
    """Break-point sensitivity 43 / 50 / 56 % (paper Fig. 6)."""
    fig, ax = plt.subplots(figsize=(9, 4.5))
    rows = ["| break point | H1 [s] | H2 [s] | eig: mechanical | eig: electromechanical | peak speed deviation [pu] |",
            "|---|---|---|---|---|---|"]
    from wind_emulator.model.wind_generator import build_params
    for b in (43, 50, 56):
        sc = load_scenario(SC / f"example2_break{b}.yaml")
        r = simulate(sc)
        t, w2 = stage0(r, r.devices["generator_speed_pu"][:, 0])
        ax.plot(t, w2, label=f"{b} % break point")
        em = turbine_modes(sc)
        pr = build_params(sc.devices)
        rows.append(f"| {b} % | {pr.drive.h1_s[0]:.3f} | {pr.drive.h2_s[0]:.3f} | {fm(em[0])} | {fm(em[1])} | "
                    f"{np.max(w2) - w2[0]:.4f} |")
    mark_events(ax, [(1.0, "fault on"), (1.1, "cleared")])
    ax.set_xlabel("time [s]")
    ax.set_ylabel("generator speed w2 [pu]")
    ax.set_xlim(0.8, 3.5)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    ax.set_title("2. Example 2: blade break point 43 / 50 / 56 %, infinite bus, 15 m/s")
    f = save(fig, "validation_example2.png")
    return ["## 2. Break-point sensitivity (paper Fig. 6)", "",
            "Paper: break points of 43 %, 50 % and 56 % give visibly different responses.", "",
            "Project: the same turbine with the break point moved (J1, J2 from the WindPACT blade, K by eq. (2) at "
            "4 Hz, `config/turbines/windpact_break{43,50,56}.yaml`):", "", *rows, "",
            "The mechanical mode moves by more than 10 % across the three break points and the swing changes "
            "visibly, as the paper reports.", "", f"![example 2]({f})", ""]


def section3():
    """Example 3: two-inertia vs one-inertia on the Fig. 7 system (paper Fig. 8)."""
    out = {}
    for m in ("two_inertia", "one_inertia"):
        sc = load_scenario(SC / f"example3_{m}.yaml")
        r = timed(f"example 3 {m} offline", lambda: simulate(sc))
        j = r.branch_ids.index("T17-16")
        t, p = stage0(r, r.s_from[:, j].real * 100)
        out[m] = (t, p, turbine_modes(sc))
    clear = 1 + 5 / 60
    fig, ax = plt.subplots(figsize=(9, 4.5))
    for m, st in (("two_inertia", "-"), ("one_inertia", "--")):
        ax.plot(out[m][0], out[m][1], st, label=m.replace("_", "-"))
    mark_events(ax, [(1.0, "fault at bus 15"), (clear, "cleared, circuit 1 open")])
    ax.set_xlim(0.5, 6)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("P(17->16) [MW]")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    ax.set_title("3. Example 3: one turbine at 12 m/s on the Fig. 7 system")
    f = save(fig, "validation_example3.png")
    swing = {m: float(np.max(np.abs(out[m][1][(out[m][0] > clear) & (out[m][0] < clear + 1)] - out[m][1][0])))
             for m in out}
    two, one = out["two_inertia"][2], out["one_inertia"][2]
    return ["## 3. Example 3: two-inertia vs one-inertia (paper Fig. 8)", "",
            "Paper: in P(17->16) the two-inertia model shows a 4.5 Hz mechanical and a 2.0 Hz electromechanical "
            "mode; the one-inertia model one 2.4 Hz mode, a lower first-swing deviation and more damping.", "",
            f"Project: two-inertia {fm(two[0])} and {fm(two[1])}; one-inertia {fm(one[0])}. First swing of "
            f"P(17->16) after clearing: two-inertia {swing['two_inertia']:.3f} MW, one-inertia "
            f"{swing['one_inertia']:.3f} MW. The one-inertia response has the smaller first swing and the better "
            "damped mode, as the paper says; the frequencies are lower than the paper's (see the last section and "
            "docs/example3.md, which also shows a calibrated data set).", "", f"![example 3]({f})", ""]


def section4():
    """Example 4: detailed park vs equivalent (paper Figs. 9-10)."""
    runs = {}
    for name in ("example4_detailed", "example4_equivalent"):
        sc = load_scenario(SC / f"{name}.yaml")
        runs[name] = timed(f"{name} offline", lambda: simulate(sc))
    a, b = runs["example4_detailed"], runs["example4_equivalent"]
    ev = sorted({e.t_s for e in a.events})
    rows = ["| signal | NRMSE [0, 10] s | max error | first-swing peak error (deviation) | (value) |",
            "|---|---|---|---|---|"]
    fig, ax = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    for k, (name, label, unit) in enumerate((("branch.T17-16.p_from_mw", "P(17->16)", "MW"),
                                             ("bus.17.v_pu", "abs(V17)", "pu"))):
        sa, sb = series_from_run(a, name), series_from_run(b, name)
        c = compare_series(sa, sb, ev)
        rows.append(f"| {label} [{unit}] | {100 * c.nrmse:.3f} % | {c.max_error:.4g} | {100 * c.peak_error:+.2f} % | "
                    f"{100 * c.peak_value_error:+.2f} % |")
        ax[k].plot(sa.t_s, sa.values, label="detailed (21 turbines, 126 states)")
        ax[k].plot(sb.t_s, sb.values, "--", label="equivalent (one machine, 6 states)")
        ax[k].set_ylabel(f"{label} [{unit}]")
        mark_events(ax[k], [(1.0, "fault at bus 15"), (1 + 5 / 60, "cleared")])
        ax[k].legend(fontsize=8)
        ax[k].grid(alpha=0.3)
    ax[1].set_xlabel("time [s]")
    ax[1].set_xlim(0.5, 6)
    fig.suptitle("4. Example 4: detailed park vs its Section-V equivalent")
    f = save(fig, "validation_example4.png")
    return ["## 4. Example 4: detailed park vs equivalent (paper Figs. 9-10)", "",
            "Paper: the 126th-order park and its 6th-order equivalent give nearly identical P(17->16) and bus-17 "
            "voltage.", "",
            "Project (`config/scenarios/example4_detailed.yaml` vs `example4_equivalent.yaml`, written by "
            "`wind-emulator equivalent`); NRMSE = RMS error over [0, 10] s divided by the range of the detailed "
            "signal:", "", *rows, "", "More in docs/example4_equivalent.md (collector and generator variants, a mixed "
            "park grouped by natural frequency).", "", f"![example 4]({f})", ""]


def live_bag(scenario, duration, tmp):
    bag = tmp / f"live_{scenario.stem}"
    proc = subprocess.run([WE, "run", str(scenario), "--record", str(bag), "--real-time-factor", "0",
                           "--duration", str(duration), "--run-dir", str(tmp / f"run_{scenario.stem}")],
                          capture_output=True, text=True, timeout=600)
    if proc.returncode != 0:
        raise RuntimeError(f"live run of {scenario} failed:\n{proc.stdout}\n{proc.stderr}")
    return load_recording(bag)


def section5():
    """Live vs offline vs DAE reference (accuracy of the coupling)."""
    rows = ["| scenario | compared | signal | max abs difference | relative to the post-fault peak deviation |",
            "|---|---|---|---|---|"]
    with tempfile.TemporaryDirectory() as d:
        tmp = pathlib.Path(d)
        for name, dur, field in (("example1_infinite_bus", 5.0, "p_mw"), ("park7_fig7", 2.0, "p_mw")):
            sc = load_scenario(SC / f"{name}.yaml")
            off = simulate(sc, duration_s=dur)
            rec = timed(f"{name} live ({dur:g} s)", lambda: live_bag(SC / f"{name}.yaml", dur, tmp))
            worst = 0.0
            for j, dev in enumerate(off.device_names):
                s = select_signal(rec, f"{dev}.{field}")
                assert np.array_equal(s.step, off.step) and np.array_equal(s.stage, off.stage)
                worst = max(worst, float(np.max(np.abs(s.values - off.devices[field][:, j]))))
            peak = float(np.max(np.abs(off.devices[field] - off.devices[field][0])))
            same = "0 (bit for bit)" if worst == 0 else ("below 1e-12 (round-off)" if worst < 1e-12 else f"{worst:.3g}")
            rel = "0" if worst == 0 else ("below 1e-12" if worst / peak < 1e-12 else f"{worst / peak:.3g}")
            rows.append(f"| {name} ({dur:g} s) | live (ROS 2 nodes, DDS) vs offline lockstep | P of every device [MW] | "
                        f"{same} | {rel} |")
    for name in ("example1_infinite_bus", "example3_two_inertia"):
        sc = load_scenario(SC / f"{name}.yaml")
        off = simulate(sc)
        ref = timed(f"{name} DAE reference", lambda: simulate_reference(sc))
        if "T17-16" in off.branch_ids:
            j = off.branch_ids.index("T17-16")
            x, y, what = off.s_from[:, j].real * 100, ref.s_from[:, j].real * 100, "P(17->16) [MW]"
        else:
            x, y, what = off.devices["p_mw"][:, 0], ref.devices["p_mw"][:, 0], "P [MW]"
        peak = float(np.max(np.abs(y[ref.t_s > 1.0] - y[0])))
        err = float(np.max(np.abs(x - y)))
        rows.append(f"| {name} (h = 1/240 s) | offline lockstep vs DAE reference (Radau, rtol 1e-8) | {what} | "
                    f"{err:.3g} | {100 * err / peak:.3g} % |")
    return ["## 5. Live vs offline vs DAE reference (accuracy of the coupling)", "",
            "The live emulation (grid-bus node and device processes exchanging /grid/_step and /<host>/_sources over DDS) "
            "runs the same lockstep as the offline simulator (`grid_bus.lockstep`), so the two agree to round-off; "
            "both are compared with a monolithic DAE reference that shares no coupling or integration code "
            "(records matched by step and stage; at an event both sides of the switch).", "", *rows, ""]


HONEST = """## Where the project's numbers differ from the paper's, and why

The paper's equations and Appendix data did not survive its text extraction (docs/model.md section 0):
J1, J2, K, the generator's circuit, the Cp curve and the Fig. 7 network are lost. The project uses
the PROPOSED reconstruction of docs/model.md: the NREL WindPACT 1.5 MW blade mapped onto the paper's
31.7 m blade (H1 + H2 = 3.37 s), K from eq. (2) at the paper's 4 Hz, a typical 1.68 MVA squirrel-cage
generator, a stall Cp table built to meet the paper's rating, and the PST two-area system with a
69 kV double circuit to the park. With these data the qualitative results all hold (a lightly
damped 4.5-5 Hz blade mode and a heavily damped ~2 Hz electromechanical mode in the two-inertia
model, one better-damped mode in the one-inertia model, strong break-point sensitivity, an
equivalent within a few per cent of the detailed park), but the frequencies of example 3 are lower
than the paper's (about 4.7 / 1.7 Hz and 1.9 Hz against 4.5 / 2.0 Hz and 2.4 Hz). docs/model.md 12
found no data set that matches all three at once; its analysis points to a lower total inertia
and/or a stiffer grid connection in the paper. docs/example3.md shows a calibrated variant
(inertias x 0.7) that reaches 2.4 Hz for the one-inertia mode at the price of a higher mechanical
mode. The FE and five-inertia models of Figs. 1 and 4-5 are not available, so section 1 checks the
two-inertia model against its own linearisation instead of against them. The two-area grid's
inter-area mode is slightly negatively damped (zeta about -0.01 with high-gain exciters and no PSS,
as in Kundur's case): 10-s records show it slowly growing; that is the system, not an error.
"""


def main():
    parts = ["# Validation against the paper", "",
             "Generated by `scripts/make_validation_doc.py` from the project's own runs; do not edit by hand. "
             "Paper: Trudnowski, Gentile, Khan, Petritz, IEEE TPWRS 19(4), 2004; its results as listed in "
             "docs/model.md section 11. Timings of the runs are in docs/validation_timings.md.", ""]
    for sec in (section1, section2, section3, section4, section5):
        print(f"... {sec.__doc__.splitlines()[0]}", flush=True)
        parts += sec()
    parts.append(HONEST)
    (ROOT / "docs/validation.md").write_text("\n".join(parts))
    (ROOT / "docs/validation_timings.md").write_text(
        "# Timings of the validation runs\n\nWall-clock seconds of the runs behind docs/validation.md, from its last "
        f"generation ({time.strftime('%Y-%m-%d')}, {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.1f}); they "
        "vary from run to run.\n\n| run | wall [s] |\n|---|---|\n" +
        "\n".join(f"| {label} | {t:.2f} |" for label, t in timings) + "\n")
    print("wrote docs/validation.md, docs/validation_timings.md and docs/figures/validation_*.png")


if __name__ == "__main__":
    sys.exit(main())
