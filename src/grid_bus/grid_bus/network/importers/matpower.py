"""MATPOWER cases (.m, .mat) into the fields of a network case.

Columns and meanings: MATPOWER User's Manual, Appendix B (Data File Format), version 2 case
struct. A .m file is read here (`read_m_file`: the `mpc.NAME = VALUE;` assignments of a case
function, matrices `[...]` of numbers (Inf and NaN too) with rows ended by ';' or a line end,
cell arrays `{...}` of quoted strings, scalars; '%' starts a comment; a malformed value is
refused with its line), a .mat file (MATPOWER's `savecase`: a struct `mpc`, or the fields as
variables) by scipy.io.loadmat. Every
quantity leaves here in pu on the case's baseMVA (MW/baseMVA, Mvar/baseMVA; branch r, x, b are
already pu on it), which the network case keeps.

- bus (BUS_I, BUS_TYPE, PD, QD, GS, BS, AREA, VM, VA, BASE_KV, ...): type 3 swing, 2 pv, 1 pq,
  4 isolated (left out with everything at it); PD + jQD a Load (constant power in the power flow;
  the dynamics take the Load defaults, constant impedance, as MATPOWER has no load model);
  GS + jBS a Shunt (MW, Mvar at 1 pu). BASE_KV = 0 ("not given") becomes 1 kV, a placeholder:
  the per-unit data do not depend on it.
- gen (GEN_BUS, PG, QG, QMAX, QMIN, VG, MBASE, GEN_STATUS, ...): case_fields.generator_buses.
- branch (F_BUS, T_BUS, BR_R, BR_X, BR_B, RATE_A-C, TAP, SHIFT, BR_STATUS, ...): TAP = 0 is a
  line (ratio 1); SHIFT [deg] the phase shift at the from end, as Branch.shift_deg.
- gencost, areas, ratings, angle limits: not part of the network case (listed in the summary).
"""
import pathlib
import re

import numpy as np

from grid_bus.network.importers.case_fields import BusRecord, CaseFields, GeneratorRecord, Item, generator_buses
from grid_bus.network.importers.comments import before_comment
from grid_bus.network.importers.summary import ImportSummary
from grid_bus.schema import ConfigError

BUS_KINDS = {1: "pq", 2: "pv", 3: "swing", 4: "isolated"}
PLACEHOLDER_KV = 1.0   #: base kV written for a bus whose BASE_KV is 0 (not given) [kV]


def read_mpc(path) -> dict:
    """The case struct of a .m or .mat file: baseMVA, bus, gen, branch (and bus_name if given)."""
    path = pathlib.Path(path)
    if not path.is_file():
        raise ConfigError(f"{path}: no such file")
    if path.suffix.lower() == ".mat":
        import scipy.io
        try:
            data = scipy.io.loadmat(str(path), squeeze_me=True, struct_as_record=False)
        except (ValueError, OSError, NotImplementedError) as err:
            raise ConfigError(f"{path}: not a MATLAB .mat file scipy can read ({err})") from None
        src = data["mpc"] if "mpc" in data else None
        get = (lambda k: getattr(src, k, None)) if src is not None else data.get
        mpc = {k: get(k) for k in ("baseMVA", "bus", "gen", "branch", "bus_name") if get(k) is not None}
    else:
        mpc = read_m_file(path)
    for key in ("baseMVA", "bus", "gen", "branch"):
        if key not in mpc:
            raise ConfigError(f"{path}: no mpc.{key} found; a MATPOWER case needs baseMVA, bus, gen and branch")
    for key, cols in (("bus", 13), ("gen", 8), ("branch", 11)):
        mpc[key] = np.atleast_2d(np.asarray(mpc[key], dtype=float))
        if mpc[key].size and mpc[key].shape[1] < cols:
            raise ConfigError(f"{path}: mpc.{key} has {mpc[key].shape[1]} columns; the format has at least {cols}")
    return mpc


_ASSIGNMENT = re.compile(r"^\s*mpc\.(\w+)\s*=\s*(.*)$")
_CLOSING = {"[": "]", "{": "}"}


def _number(token: str, where: str) -> float:
    try:
        return float(token)                  # float() reads Inf, -Inf and NaN as MATLAB writes them
    except ValueError:
        raise ConfigError(f"{where}: {token!r} is not a number") from None


def read_m_file(path) -> dict:
    """{name: value} of the `mpc.NAME = VALUE;` assignments of a MATPOWER case file: a matrix as a
    list of rows (lists of floats), a cell array as a list of strings, a scalar as a float or a
    string. ConfigError naming the file and line of what cannot be read."""
    path = pathlib.Path(path)
    try:
        lines = path.read_text(errors="strict").splitlines()
    except (OSError, UnicodeDecodeError) as err:
        raise ConfigError(f"{path}: cannot read it as a MATPOWER case ({err})") from None
    mpc, k = {}, 0
    while k < len(lines):
        m = _ASSIGNMENT.match(before_comment(lines[k], "%"))
        k += 1
        if not m:
            continue
        name, rest, start = m.group(1), m.group(2).strip(), k
        where = f"{path}:{start}: mpc.{name}"
        if rest[:1] in _CLOSING:
            close, body = _CLOSING[rest[0]], []              # (line number, text) inside the brackets
            text = rest[1:]
            while close not in text:
                body.append((k, text))
                if k >= len(lines):
                    raise ConfigError(f"{where}: its '{rest[0]}' is never closed by '{close}'")
                text = before_comment(lines[k], "%")
                k += 1
            body.append((k, text[:text.index(close)]))
            if close == "}":
                mpc[name] = [q for _, t in body for q in re.findall(r"'([^']*)'", t)]
                continue
            rows = [(n, row) for n, t in body for row in t.split(";") if row.strip()]
            values = [[_number(tok, f"{path}:{n}: mpc.{name}") for tok in re.split(r"[\s,]+", row.strip())]
                      for n, row in rows]
            for (n, _), row in zip(rows, values):
                if len(row) != len(values[0]):
                    raise ConfigError(f"{path}:{n}: mpc.{name}: a row of {len(row)} values where the first has "
                                      f"{len(values[0])}")
            mpc[name] = values
        else:
            value = rest.split(";")[0].strip()
            mpc[name] = value.strip("'") if value.startswith("'") else _number(value, where)
    return mpc


def read_matpower(path, name: str) -> tuple[CaseFields, ImportSummary]:
    """The case fields (pu on baseMVA) and the summary of a MATPOWER case; ConfigError with the file."""
    path = pathlib.Path(path)
    mpc = read_mpc(path)
    s = float(mpc["baseMVA"])
    summary = ImportSummary(str(path), f"MATPOWER ({path.suffix.lower()})", s, None)
    case = CaseFields(name, s, None, base_where="mpc.baseMVA")
    try:
        _convert(mpc, case, summary)
    except ConfigError as err:
        raise ConfigError(f"{path}: {err}") from None
    return case, summary


def _convert(mpc, case: CaseFields, summary: ImportSummary):
    s = case.base_mva
    names = [str(n).strip() for n in np.atleast_1d(mpc.get("bus_name", []))]
    names = names if len(names) == len(mpc["bus"]) else [""] * len(mpc["bus"])
    buses, load_q, no_kv = [], {}, []
    for k, row in enumerate(mpc["bus"]):
        bid, kind = _id(row[0]), BUS_KINDS.get(int(row[1]))
        where = f"bus row {k + 1} (bus {bid})"
        if kind is None:
            raise ConfigError(f"{where}: BUS_TYPE = {row[1]:g} is not one of 1, 2, 3, 4")
        kv = row[9]
        if kv == 0:
            kv = PLACEHOLDER_KV
            no_kv.append(bid)
        buses.append(BusRecord(bid, names[k], float(kv), kind, float(row[7]), float(row[8]), where))
        if kind == "isolated":
            if row[2] or row[3] or row[4] or row[5]:
                summary.ignored.append(f"{where}: load and shunt at isolated bus {bid}")
            continue
        if row[2] or row[3]:
            case.loads.append(Item(where, {"id": f"LD{bid}", "bus": bid, "p_pu": row[2] / s, "q_pu": row[3] / s}))
            load_q[bid] = float(row[3])
            summary.took("loads")
        if row[4] or row[5]:
            case.shunts.append(Item(where, {"id": f"SH{bid}", "bus": bid, "g_pu": row[4] / s, "b_pu": row[5] / s}))
            summary.took("shunts")
    if no_kv:
        summary.converted.append(f"BASE_KV = 0 (not given) at {len(no_kv)} bus(es) ({', '.join(no_kv[:8])}"
                                 f"{', ...' if len(no_kv) > 8 else ''}): written as {PLACEHOLDER_KV:g} kV, a placeholder")
    if case.loads:
        summary.converted.append(f"{len(case.loads)} load(s) PD + jQD: constant power in the power flow, the Load "
                                 "defaults (constant impedance) in the dynamics unless --loads says otherwise; set "
                                 "the shares in the YAML")
    gens = [GeneratorRecord(_id(g[0]), f"{k + 1} at bus {_id(g[0])}", float(g[1]), float(g[3]), float(g[4]),
                            float(g[5]), g[7] > 0, f"gen row {k + 1}", mbase_mva=float(g[6]))
            for k, g in enumerate(mpc["gen"])]
    generator_buses(buses, gens, load_q, case, summary)
    summary.took("buses", len(case.buses))
    kinds = {b.id: b.kind for b in buses}
    seen = {}
    for k, br in enumerate(mpc["branch"]):
        f, t = _id(br[0]), _id(br[1])
        where = f"branch row {k + 1} ({f}-{t})"
        for b in (f, t):
            if b not in kinds:
                raise ConfigError(f"{where}: bus {b} is not in mpc.bus")
        if "isolated" in (kinds[f], kinds[t]):
            summary.ignored.append(f"{where}: branch at an isolated bus")
            continue
        tap, shift = float(br[8]), float(br[9])
        kind = "T" if (tap not in (0.0, 1.0) or shift != 0.0) else "L"
        base = f"{kind}{f}-{t}"
        seen[base] = seen.get(base, 0) + 1
        case.branches.append(Item(where, {
            "id": base if seen[base] == 1 else f"{base}-{seen[base]}", "from_bus": f, "to_bus": t,
            "r_pu": float(br[2]), "x_pu": float(br[3]), "b_pu": float(br[4]), "ratio": tap if tap else 1.0,
            "shift_deg": shift, "closed": bool(br[10] > 0)}))
        summary.took("transformers" if kind == "T" else "lines")
    for key in ("gencost", "area", "areas"):
        if len(mpc.get(key, [])):
            summary.ignored.append(f"mpc.{key}: not part of the network case")
    summary.ignored.append("ratings (RATE_A-C), angle limits, P limits: not part of the network case; MBASE: only the "
                           "machine base of --machines classical")


def _id(value) -> str:
    """A MATPOWER bus number as the case's bus id."""
    if not float(value).is_integer():
        raise ConfigError(f"bus number {value!r} should be a whole number")
    return str(int(value))
