"""`wind-emulator eig SCENARIO.yaml`: small-signal modes at the scenario's initial point."""
import pathlib

from wind_emulator.commands import load_scenario_or_report


def add_arguments(p):
    p.add_argument("scenario", type=pathlib.Path, help="scenario YAML file")
    p.add_argument("--all", action="store_true", help="also list real (non-oscillatory) eigenvalues")


def run(args) -> int:
    from wind_emulator.small_signal import linearise, mode_table, modes
    sc = load_scenario_or_report(args.scenario, "eig")
    if sc is None:
        return 2
    a, labels = linearise(sc)
    ms = modes(a, labels)
    if not args.all:
        ms = [m for m in ms if m.frequency_hz > 1e-6]
    print(f"{sc.data.name}: {a.shape[0]} states, linearised at the initial point (network solved algebraically)")
    print(mode_table(ms))
    return 0
