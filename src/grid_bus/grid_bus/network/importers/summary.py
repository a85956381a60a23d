"""What an import took from a file, what it changed to fit the network case, and what it left out.

Nothing is dropped silently: every record that is not in the case is named in `ignored`, every
value that was changed to fit (a base conversion, a control held at its set point) in
`converted`. `wind-emulator import` prints these lines and heads the YAML it writes with them.
"""
from collections import Counter
from dataclasses import dataclass, field


@dataclass
class ImportSummary:
    """The record of one import.

    source : str               the file read
    format : str               e.g. "PSS/E RAW v33", "MATPOWER (.m)"
    base_mva : float           the case's own system base [MVA], as written in the file
    frequency_hz : float|None  the case's system frequency [Hz]; None: the format has none
    dyr_source : str|None      the PSS/E dynamics data file read with it (None: none)
    imported : Counter         element kind -> records taken into the case
    converted : list[str]      each change made to fit the case, with where it was
    ignored : list[str]        each record left out, named, with where it was and why
    dynamics : str             what holds the voltage in the dynamics (importers.dynamics.dynamics_line)
    """
    source: str
    format: str
    base_mva: float = 100.0
    frequency_hz: float | None = None
    dyr_source: str | None = None
    imported: Counter = field(default_factory=Counter)
    converted: list = field(default_factory=list)
    ignored: list = field(default_factory=list)
    dynamics: str = ""

    def took(self, kind: str, n: int = 1):
        """Count n records of `kind` taken into the case."""
        self.imported[kind] += n

    def lines(self) -> list[str]:
        """The summary as text lines (no trailing newlines)."""
        freq = "not given in the file" if self.frequency_hz is None else f"{self.frequency_hz:g} Hz"
        dyr = f" with dynamic data {self.dyr_source}" if self.dyr_source else ""
        out = [f"imported {self.source} ({self.format}){dyr}: system base {self.base_mva:g} MVA, frequency {freq}",
               "  taken: " + (", ".join(f"{n} {kind}" for kind, n in sorted(self.imported.items(), key=_order))
                              or "nothing")]
        out += [self.dynamics] if self.dynamics else []
        out += (([f"  converted ({len(self.converted)}):"] + [f"    - {c}" for c in self.converted])
                if self.converted else ["  converted: nothing"])
        out += ([f"  ignored ({len(self.ignored)}):"] + [f"    - {i}" for i in self.ignored]
                if self.ignored else ["  ignored: nothing"])
        return out


ORDER = ("buses", "generators", "lines", "transformers", "loads", "shunts", "fixed shunts", "switched shunts",
         "machines", "exciters", "governors", "infinite buses", "wind generators")


def _order(item):
    kind = item[0]
    return (ORDER.index(kind) if kind in ORDER else len(ORDER), kind)
