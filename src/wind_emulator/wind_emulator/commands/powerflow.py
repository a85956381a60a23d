"""`wind-emulator powerflow CASE [--csv FILE]`: the power flow of a network case (YAML, PSS/E RAW
or MATPOWER), solved by the emulator's own initialisation (GridHalf.initialise: Newton-Raphson
with Q limits, grid_bus.network.power_flow), printed per bus: |V| [pu], angle [deg] and the
net injection P + jQ = generation - load [MW, Mvar] (fixed shunts are part of the network).
Angles as solved: each swing bus at its own angle. The CSV has the columns
`bus,v_pu,angle_deg,p_mw,q_mvar`.
"""
import csv
from dataclasses import dataclass
import pathlib
import sys

import numpy as np

PROG = "wind-emulator powerflow"
CSV_COLUMNS = ("bus", "v_pu", "angle_deg", "p_mw", "q_mvar")


def add_arguments(p):
    p.add_argument("case", type=pathlib.Path,
                   help="network file: YAML (config/networks), PSS/E RAW (.raw) or MATPOWER (.m, .mat)")
    p.add_argument("--csv", type=pathlib.Path, metavar="FILE", help=f"also write the table as CSV ({','.join(CSV_COLUMNS)})")


@dataclass(frozen=True)
class BusSolution:
    """The solved power flow of a case, per bus in case order (pu on the case's system base)."""
    bus_ids: list
    v: np.ndarray          # complex voltages [pu]
    s_mva: np.ndarray      # complex net injection generation - load [MW + j Mvar]
    max_mismatch_pu: float
    pv_to_pq: list         # bus ids held at a Q limit


def solve_case(case) -> BusSolution:
    """The case's power flow as the emulator initialises a run without devices (GridHalf)."""
    from grid_bus.grid_half import GridHalf
    from grid_bus.lockstep import RUN_DEFAULTS
    # the step plays no part in a power flow
    grid = GridHalf(case, [], [], np.zeros(0, dtype=complex), RUN_DEFAULTS["step_s"])
    grid.initialise(lambda v_dev: np.zeros(0, dtype=complex))
    res = grid.power_flow_result
    return BusSolution(grid.bus_ids, res.v, res.s_bus * case.base_mva, res.max_mismatch_pu,
                       [grid.bus_ids[k] for k in res.pv_to_pq])


def rows(sol: BusSolution) -> list[tuple]:
    """(bus, v_pu, angle_deg, p_mw, q_mvar) per bus."""
    return [(b, float(abs(v)), float(np.degrees(np.angle(v))), float(s.real), float(s.imag))
            for b, v, s in zip(sol.bus_ids, sol.v, sol.s_mva)]


def run(args) -> int:
    from grid_bus.network.case import load_case
    from grid_bus.network.importers import SUFFIXES, import_network
    from grid_bus.network.power_flow import SolveError
    from grid_bus.schema import ConfigError
    try:
        if args.case.suffix.lower() in SUFFIXES:           # the import summary on stderr, the table on stdout
            result = import_network(args.case)
            print("\n".join(result.summary.lines()), file=sys.stderr)
            case = result.case
        else:
            case = load_case(args.case)
        sol = solve_case(case)
    except (ConfigError, SolveError) as err:
        print(f"{PROG}: error: {err}", file=sys.stderr)
        return 2
    table = rows(sol)
    print(f"{case.name}: {len(case.buses)} buses, {len(case.branches)} branches; power flow converged, largest "
          f"mismatch {sol.max_mismatch_pu:.2g} pu ({case.system.describe()}); P, Q: generation - load at the bus")
    if sol.pv_to_pq:
        print(f"held at a Q limit (pv -> pq): {', '.join(sol.pv_to_pq)}")
    width = max([len("bus")] + [len(r[0]) for r in table])
    print(f"{'bus':<{width}}  {'|V| [pu]':>10}  {'angle [deg]':>12}  {'P [MW]':>12}  {'Q [Mvar]':>12}")
    for b, vm, va, p, q in table:                        # + 0.0: no "-0.0000" for a round-off
        print(f"{b:<{width}}  {vm:10.6f}  {va:12.6f}  {round(p, 4) + 0.0:12.4f}  {round(q, 4) + 0.0:12.4f}")
    total = sol.s_mva.sum()
    print(f"{'sum':<{width}}  {'':10}  {'':12}  {total.real:12.4f}  {total.imag:12.4f}  (P: the losses)")
    if args.csv:
        try:
            with open(args.csv, "w", newline="") as fh:
                w = csv.writer(fh)
                w.writerow(CSV_COLUMNS)
                w.writerows([(b, repr(vm), repr(va), repr(p), repr(q)) for b, vm, va, p, q in table])
        except OSError as err:
            print(f"{PROG}: error: cannot write {args.csv} ({err.strerror})", file=sys.stderr)
            return 2
        print(f"wrote {args.csv}")
    return 0
