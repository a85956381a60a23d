"""Write the Fig. 7 park networks and scenarios from the rule of docs/model.md 10 (run from the repo root).

Turbine k of a park of n (n = 21: example 4; n = 7: the live-emulator test park) sits at bus
1700 + k (0.69 kV) behind its pad-mount transformer (0.5714 + j3.4286 pu on 100 MVA) in series
with l km of 34.5 kV line (0.0168 l + j0.0336 l pu): turbines 1-7 l = 1 km at 14 m/s, 8-14
l = 2 km at 11 m/s, 15-21 l = 3 km at 8 m/s. Usage: python scripts/make_park_cases.py
"""
import pathlib

ROOT = pathlib.Path(__file__).resolve().parents[1]
GROUPS = [(1, 14.0), (2, 11.0), (3, 8.0)]   # (feeder length [km], wind [m/s]) of turbines 1-7, 8-14, 15-21
FAULT = ['    - {kind: apply_fault, target: "15", at_s: 1.0, r_pu: 0.0, x_pu: 0.0}',
         '    - {kind: clear_fault, target: "15", at_cycles: 65}',
         '    - {kind: trip_branch, target: L15-16_1, at_cycles: 65}']


def group(k):
    return GROUPS[(k - 1) // 7]


def network(n):
    lines = [f"# {n} turbines at buses 1701-{1700 + n} (0.69 kV) on the Fig. 7 system (docs/model.md 10), each through",
             "# its pad-mount transformer (0.5714 + j3.4286 pu) in series with a 34.5 kV line of l km",
             "# (0.0168 l + j0.0336 l pu on 100 MVA): turbines 1-7 l = 1 km, 8-14 l = 2 km, 15-21 l = 3 km.",
             "# One branch per turbine (feeder + pad-mount, no line charging). Written by scripts/make_park_cases.py.",
             "network:", f"  name: fig7_park{n}", "  base: fig7.yaml", "  buses:"]
    lines += [f'    - {{id: "{1700 + k}", name: turbine {k:02d} terminals, base_kv: 0.69}}' for k in range(1, n + 1)]
    lines.append("  branches:")
    for k in range(1, n + 1):
        l = group(k)[0]
        lines.append(f'    - {{id: "F{1700 + k}", from_bus: "{1700 + k}", to_bus: "17", r_pu: {0.5714 + 0.0168 * l:.4f}, '
                     f'x_pu: {3.4286 + 0.0336 * l:.4f}}}   # {l} km')
    return "\n".join(lines) + "\n"


def scenario(n, name, header):
    lines = [*header, "scenario:", f"  name: {name}", f"  network: ../networks/fig7_park{n}.yaml", "  duration_s: 10.0",
             "  devices:"]
    for k in range(1, n + 1):
        lines.append(f'    - {{name: wt{k:02d}, bus: "{1700 + k}", model: two_inertia, turbine: ../turbines/windpact_break50.yaml,')
        lines.append(f'       generator: ../generators/ig_1p68.yaml, wind_mps: {group(k)[1]}}}')
    return "\n".join(lines + ["  events:", *FAULT]) + "\n"


def main():
    (ROOT / "config/networks/fig7_park21.yaml").write_text(network(21))
    (ROOT / "config/networks/fig7_park7.yaml").write_text(network(7))
    (ROOT / "config/scenarios/example4_detailed.yaml").write_text(scenario(21, "example4_detailed", [
        "# Example 4 (paper Figs. 9-10, docs/model.md 10): the 126th-order detailed park: 21 two-inertia",
        "# turbines (50 % break point) at buses 1701-1721 of the Fig. 7 system: 1-7 at 14 m/s on 1 km",
        "# feeders, 8-14 at 11 m/s on 2 km, 15-21 at 8 m/s on 3 km; the bus-15 fault of example 3; 10 s.",
        "# Written by scripts/make_park_cases.py."]))
    (ROOT / "config/scenarios/park7_fig7.yaml").write_text(scenario(7, "park7_fig7", [
        "# Seven turbines of example 4's first group (14 m/s, 1 km feeders) at buses 1701-1707 of the",
        "# Fig. 7 system with the bus-15 fault: the park of the live-emulator tests. Written by",
        "# scripts/make_park_cases.py."]))


if __name__ == "__main__":
    main()
