"""`wind-emulator import` and `wind-emulator powerflow` (src/wind_emulator/wind_emulator/commands/):

- import writes a network YAML with a header saying where it came from, which load_case reads back
  to the imported case exactly (MATPOWER case14 as ANDES ships it, the RAW book case);
- powerflow of the book case (YAML, and the same case as RAW) prints the published power flow
  quoted in config/networks/two_area_book.yaml and docs/model.md 10 (to its printed digits);
- powerflow --csv writes exactly the columns bus,v_pu,angle_deg,p_mw,q_mvar with the solution;
- bad input exits 2 with the precise message.
"""
import csv
import pathlib

import numpy as np
import pytest

from grid_bus.network.case import load_case
from grid_bus.network.importers import import_network
from grid_bus.network.ybus import BranchArrays, branch_flows, shunt_admittances
from wind_emulator.cli import main
from wind_emulator.commands.powerflow import solve_case

ROOT = pathlib.Path(__file__).resolve().parents[1]
BOOK = ROOT / "config" / "networks" / "two_area_book.yaml"
BOOK_RAW = ROOT / "config" / "networks" / "two_area_book.raw"


def case14():
    andes = pytest.importorskip("andes")
    return pathlib.Path(andes.get_case("matpower/case14.m"))


@pytest.mark.parametrize("source", ["case14", "book_raw"])
def test_import_writes_a_yaml_that_load_case_reads_back(tmp_path, capsys, source):
    src = case14() if source == "case14" else BOOK_RAW
    out = tmp_path / "networks" / "imported.yaml"
    assert main(["import", str(src), "-o", str(out)]) == 0
    printed = capsys.readouterr().out
    assert f"imported {src}" in printed and f"wrote {out}" in printed
    text = out.read_text()
    assert text.startswith(f"# Network case imported by `wind-emulator import {src.name}`")
    assert f"# imported {src} (" in text
    assert load_case(out) == import_network(src).case


def test_import_names_the_case(tmp_path, capsys):
    out = tmp_path / "x.yaml"
    assert main(["import", str(BOOK_RAW), "-o", str(out), "--name", "book_from_raw"]) == 0
    assert load_case(out).name == "book_from_raw"


def test_import_refuses_an_output_that_is_not_yaml(tmp_path, capsys):
    assert main(["import", str(BOOK_RAW), "-o", str(tmp_path / "x.raw")]) == 2
    assert "the output is a network YAML file; give it the suffix .yaml" in capsys.readouterr().err


def test_import_of_a_bad_file_exits_2_naming_the_line(tmp_path, capsys):
    bad = tmp_path / "bad.raw"
    bad.write_text(BOOK_RAW.read_text().replace("0 / END OF FIXED SHUNT DATA", "3,'2',1, 0.0\n0 / END OF FIXED SHUNT DATA")
                   .replace("0 / END OF TWO-TERMINAL DC DATA", "'DC', 1, 5.0, 500.0\n0 / END OF TWO-TERMINAL DC DATA"))
    assert main(["import", str(bad), "-o", str(tmp_path / "x.yaml")]) == 2
    err = capsys.readouterr().err
    line = bad.read_text().splitlines().index("'DC', 1, 5.0, 500.0") + 1
    assert f"wind-emulator import: error: {bad}: line {line}: two-terminal dc line data" in err
    assert not (tmp_path / "x.yaml").exists()


# published power flow of the book case (the YAML's header, docs/model.md 10): generation [pu],
# |V| of the load buses, generator bus angles [deg], each to its printed digits
PUBLISHED_P_Q = {"1": (7.0721, 1.5166), "2": (7.00, 1.5001), "11": (7.16, 1.5363), "12": (7.00, 1.4978)}
PUBLISHED_V = {"3": 0.9862, "13": 0.9866, "4": 0.9799, "14": 0.9774}
PUBLISHED_ANGLE = {"1": 18.5, "2": 8.653, "11": -6.632, "12": -16.690}


@pytest.mark.parametrize("path", [BOOK, BOOK_RAW], ids=["yaml", "raw"])
def test_powerflow_prints_the_published_power_flow(path, capsys):
    assert main(["powerflow", str(path)]) == 0
    lines = capsys.readouterr().out.splitlines()
    table = {f[0]: [float(x) for x in f[1:]] for f in (ln.split() for ln in lines[2:]) if f and f[0] != "sum"}
    assert sorted(table) == sorted(b.id for b in load_case(BOOK).buses)
    for bus, (p, q) in PUBLISHED_P_Q.items():
        # half a unit of the last printed digit (0.00005 pu = 0.005 MW); P of a pv bus is its set point
        assert table[bus][2] == pytest.approx(100 * p, abs=0.0051 if bus == "1" else 1e-6)
        assert table[bus][3] == pytest.approx(100 * q, abs=0.0051)
    assert table["101"][3] == pytest.approx(98.59, abs=0.011)            # Q(101) 0.9859 pu
    for bus, v in PUBLISHED_V.items():
        assert table[bus][0] == pytest.approx(v, abs=5.1e-5)
    for bus, a in PUBLISHED_ANGLE.items():
        assert table[bus][1] == pytest.approx(a, abs=5.1e-4 if bus != "1" else 0.051)
    assert table["4"][2:] == pytest.approx([-976.0, -100.0], abs=1e-6)   # the loads, net injection


@pytest.mark.parametrize("source", ["yaml", "raw", "case14"])
def test_powerflow_csv_has_exactly_the_columns_and_the_solution(tmp_path, capsys, source):
    path = {"yaml": BOOK, "raw": BOOK_RAW}.get(source) or case14()
    out = tmp_path / "pf.csv"
    assert main(["powerflow", str(path), "--csv", str(out)]) == 0
    printed = capsys.readouterr()
    if source != "yaml":                                  # the import summary, apart from the table
        assert f"imported {path}" in printed.err and "imported" not in printed.out
    assert out.read_text().splitlines()[0] == "bus,v_pu,angle_deg,p_mw,q_mvar"
    rows = list(csv.DictReader(out.open()))
    case = load_case(path) if source == "yaml" else import_network(path).case
    sol = solve_case(case)
    assert [r["bus"] for r in rows] == sol.bus_ids
    got = np.array([[float(r[k]) for k in ("v_pu", "angle_deg", "p_mw", "q_mvar")] for r in rows])
    want = np.column_stack([np.abs(sol.v), np.degrees(np.angle(sol.v)), sol.s_mva.real, sol.s_mva.imag])
    assert got == pytest.approx(want, rel=1e-15, abs=1e-12)                # written at full precision
    # invariant: what the buses inject is what the branches lose (S_from + S_to) and the fixed
    # shunts take (|V|^2 conj(y)), computed from the branch model apart from the solver
    s_from, s_to = branch_flows(sol.v, BranchArrays(case), [b.closed for b in case.branches])
    taken = 100 * ((s_from + s_to).sum() + (np.abs(sol.v) ** 2 * np.conj(shunt_admittances(case))).sum())
    assert complex(got[:, 2].sum(), got[:, 3].sum()) == pytest.approx(taken, abs=1e-8)
    assert taken.real > 0


@pytest.mark.parametrize("name", ["net.txt", "net.psse"])
def test_powerflow_of_an_unknown_file_type_names_the_allowed_ones(tmp_path, capsys, name):
    (tmp_path / name).write_text("x")
    assert main(["powerflow", str(tmp_path / name)]) == 2
    err = capsys.readouterr().err
    assert "unknown network file type" in err
    assert ".yaml, .yml (network YAML), .raw (PSS/E RAW), .m (MATPOWER), .mat (MATPOWER)" in err


def test_powerflow_into_a_pipe_closed_early_ends_without_a_traceback(tmp_path):
    """`wind-emulator powerflow NETWORK | head -1` on a network whose table outgrows the pipe (a
    1,000-turbine park, 1,002 buses): exit 141 (128 + SIGPIPE, as a shell reports it) and nothing
    on stderr (it ended in a BrokenPipeError traceback)."""
    import subprocess
    import sys
    sys.path.insert(0, str(ROOT / "bench"))
    from large_park import write_park
    network = write_park(1000, tmp_path).parent / "park1000_network.yaml"
    proc = subprocess.Popen([str(ROOT / ".venv" / "bin" / "wind-emulator"), "powerflow", str(network)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    first = proc.stdout.readline()
    proc.stdout.close()                       # the reader leaves, as head does after its line
    code, err = proc.wait(timeout=120), proc.stderr.read()
    assert first.startswith(b"park1000: 1002 buses")
    assert (code, err) == (141, b""), err.decode()
