"""A PSS/E RAW file (v32, v33) split into its blocks of records, each with its line number.

Each data line is split here (`_tokens`, the standard library's csv reader: comma-separated
values, single-quoted names that may hold commas, blanks and slashes, `/` starting a comment,
numbers converted). The block
layout is the PSS/E v33 Program Operation Manual's: the case identification (3 lines), then the
blocks in BLOCKS order, each ended by a line `0 / ...`, the file by `Q`. A transformer record
takes 4 lines (two windings, K = 0) or 5 (three windings); every other record one line.
"""
import csv
from dataclasses import dataclass, field
import pathlib

from grid_bus.network.importers.comments import before_comment
from grid_bus.schema import ConfigError

VERSIONS = (32, 33)
BLOCKS = ("bus", "load", "fixed shunt", "generator", "branch", "transformer", "area interchange",
          "two-terminal dc line", "vsc dc line", "impedance correction table", "multi-terminal dc line",
          "multi-section line grouping", "zone", "inter-area transfer", "owner", "facts device",
          "switched shunt", "gne device", "induction machine")


@dataclass(frozen=True)
class Record:
    """One record: the line number of its first line (1-based) and one tuple of values per line."""
    line: int
    rows: tuple

    def value(self, row: int, col: int, default=None):
        """Value `col` of line `row` of the record (0-based), `default` when the line is shorter
        or the value is empty (PSS/E's rule for trailing data left out). A value whose default is
        a number must be one (a ConfigError names its line and position otherwise)."""
        r = self.rows[row] if row < len(self.rows) else ()
        v = r[col] if col < len(r) else ""
        if v == "":
            if default is None:
                raise ConfigError(f"line {self.line + row}: value {col + 1} is missing and has no default")
            return default
        if isinstance(default, (int, float)) and not isinstance(v, (int, float)):
            raise ConfigError(f"line {self.line + row}: value {col + 1} = {v!r} is not a number")
        return v


@dataclass
class RawFile:
    """The case identification and the records of every block."""
    path: pathlib.Path
    version: int
    sbase_mva: float
    frequency_hz: float
    title: tuple
    blocks: dict = field(default_factory=dict)   # block name -> [Record]


def _value(field: str):
    """A field as an int, a float or (a name, quotes removed) a string; '' when empty."""
    text = field.strip()
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def _tokens(text: str) -> tuple:
    """The values of a data line: comma-separated (blanks around them ignored), names in single
    quotes (which may hold commas, blanks and slashes), '/' starting a comment."""
    data = before_comment(text, "/")
    if not data.strip():
        return ()
    return tuple(_value(f) for f in next(csv.reader([data], quotechar="'", skipinitialspace=True)))


def read_raw(path) -> RawFile:
    """Read a RAW file into its blocks; a ConfigError names the file, the line and what to do."""
    path = pathlib.Path(path)
    try:
        lines = path.read_text(errors="replace").splitlines()
    except OSError as err:
        raise ConfigError(f"{path}: cannot read ({err.strerror})") from None
    if len(lines) < 3:
        raise ConfigError(f"{path}: {len(lines)} lines; a RAW file starts with 3 lines of case identification")
    head = _tokens(lines[0])
    ic = head[0] if head else 0
    if ic not in (0, ""):
        raise ConfigError(f"{path}: line 1: IC = {ic!r}; only a base case (IC = 0) can be imported, "
                          "not change data")
    rev = head[2] if len(head) > 2 else ""
    if rev not in VERSIONS:
        raise ConfigError(f"{path}: line 1: RAW version REV = {rev!r} is not supported "
                          f"(allowed: {', '.join(map(str, VERSIONS))}); save the case as version 33")
    sbase = head[1] if len(head) > 1 and head[1] != "" else 100.0
    freq = head[5] if len(head) > 5 and head[5] != "" else 60.0
    for k, v in ((2, sbase), (6, freq)):
        if not isinstance(v, (int, float)) or not v > 0:
            raise ConfigError(f"{path}: line 1: value {k} ({'SBASE' if k == 2 else 'BASFRQ'}) = {v!r} "
                              "should be a number > 0")
    raw = RawFile(path, int(rev), float(sbase), float(freq), (lines[1].strip(), lines[2].strip()),
                  {b: [] for b in BLOCKS})
    block, pending = 0, None
    for n, text in enumerate(lines[3:], start=4):
        if text.strip().upper().startswith("Q"):
            break
        values = _tokens(text)
        if not values:
            raise ConfigError(f"{path}: line {n}: empty line; each data line holds a record, "
                              "'0 /' ends a block and 'Q' the file")
        if values == (0,) and pending is None:
            block += 1
            continue
        if block >= len(BLOCKS):
            raise ConfigError(f"{path}: line {n}: data after the last block ({BLOCKS[-1]} data) of a "
                              f"version {raw.version} file; end the file with 'Q'")
        name = BLOCKS[block]
        if pending is None:
            pending = Record(n, (values,))
        else:
            pending = Record(pending.line, pending.rows + (values,))
        size = (4 if pending.value(0, 2, 0) == 0 else 5) if name == "transformer" else 1
        if len(pending.rows) == size:
            raw.blocks[name].append(pending)
            pending = None
    if pending is not None:
        raise ConfigError(f"{path}: line {pending.line}: the transformer record is cut short by the end of the file")
    return raw
