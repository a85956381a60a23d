"""Study files (`config/studies/*.yaml`, docs/studies.md): a base scenario, the values to vary,
what to compute per case; expanded here into the cases of a sweep.

Cases: every combination of the `grid` axes' values (the first axis varies slowest), each
combined with every one of `samples.n` seeded random draws of the `samples` axes (numpy's
default_rng(seed); a draw is uniform in [low, high], or one of `choices` with equal chances).
Each case is the base scenario with its values set, then loaded and validated as a scenario file
is, so that a value out of range stops the study before any run with the field, the case and
what is allowed.

Paths (an axis's `path`), on the base scenario's `scenario:` mapping:
- a field: `duration_s`, `step_s`, or `devices[SEL].FIELD`, `events[SEL].FIELD`, where SEL is
  `*` (every entry), an index (`0`), a name (`wt01`, devices only) or a comma-separated list of
  names (`wt01,wt02`: a group of turbines);
- `fault.duration_s`, `fault.bus`, `fault.r_pu`, `fault.x_pu`: the scenario's K-th apply_fault
  (`fault_event`, default 1); its duration moves what clears it (its own `duration_s`, or the
  clear_fault of its bus and every event at that instant, wind_emulator.studies.cct.fault_event),
  its bus moves its clear_fault events with it;
- `model`: every device on `two_inertia` or `one_inertia`, or `equivalent`: the park reduced to
  its equivalent (`wind-emulator equivalent`).
"""
import copy
import dataclasses
import hashlib
import itertools
import json
import pathlib
import re
import typing

import numpy as np

from grid_bus.schema import ConfigError, from_dict, param, read_yaml, resolve_path
from wind_emulator.scenario import load_scenario
from wind_emulator.studies.cct import DEFAULT_TOLERANCE_S, fault_event, with_model

#: what a study can compute per case (docs/studies.md)
COMPUTE = ("outcome", "cct", "first_swing", "min_voltage", "settling", "modes")
MODELS = ("two_inertia", "one_inertia", "equivalent")
FAULT_FIELDS = ("duration_s", "bus", "r_pu", "x_pu")
_PATH = re.compile(r"^(?P<list>devices|events)\[(?P<sel>[^\]]+)\]\.(?P<field>\w+)$")


@dataclasses.dataclass(frozen=True)
class Axis:
    """One quantity a study varies: values (a grid axis), or a draw (a samples axis)."""
    path: str = param("", "what is varied (docs/studies.md, Paths)")
    name: str = param("", "the column of the results table (default: the path)", default="")
    values: tuple[typing.Any, ...] = param(doc="the values of a grid axis", default=())
    uniform: tuple[float, ...] = param(doc="[low, high] of a samples axis drawn uniformly", default=())
    choices: tuple[typing.Any, ...] = param(doc="the values a samples axis draws from, with equal chances", default=())

    @property
    def column(self) -> str:
        return self.name or self.path


@dataclasses.dataclass(frozen=True)
class Samples:
    n: int = param("-", "random draws; each is combined with every grid point", (1, 1_000_000))
    seed: int = param("-", "seed of numpy's default_rng", (0, 2**63 - 1))
    axes: tuple[Axis, ...] = param(doc="the axes drawn")


@dataclasses.dataclass(frozen=True)
class CctSettings:
    event: int = param("-", "which apply_fault of the scenario (1 = its first)", (1, 10_000), default=1)
    tolerance_s: float = param("s", "width of the final bracket", (1e-6, 1.0), default=DEFAULT_TOLERANCE_S)
    max_duration_s: float | None = param("s", "longest fault searched (default: half the time from the fault to "
                                              "the end)", (1e-6, 1e6), default=None)


@dataclasses.dataclass(frozen=True)
class Plot:
    x: str = param("", "column on the x axis")
    y: str = param("", "column on the y axis")
    by: str = param("", "one line per value of this column", default="")


@dataclasses.dataclass(frozen=True)
class StudyData:
    """A study file (top-level key `study`)."""
    name: str = param("", "study name (file names of its outputs)")
    scenario: str = param("", "base scenario file, relative to the study file")
    grid: tuple[Axis, ...] = param(doc="axes whose every combination is a case", default=())
    samples: Samples | None = param(doc="seeded random draws combined with the grid", default=None)
    compute: tuple[str, ...] = param(doc=f"what each case computes: {', '.join(COMPUTE)}", default=("outcome",))
    signals: tuple[str, ...] = param(doc="signals of first_swing, settling and modes (analysis.signals names)",
                                     default=())
    fault_event: int = param("-", "which apply_fault of the scenario the fault.* paths refer to (1 = its first)", (1, 10_000),
                             default=1)
    cct: CctSettings = param(doc="the critical-clearing-time search", default=CctSettings())
    settling_band: float = param("-", "settled: within this fraction of the largest deviation from the final value",
                                 (1e-6, 1.0), default=0.05)
    description: str = param("", "what the study shows", default="")
    plots: tuple[Plot, ...] = param(doc="summary plots (PNG)", default=())

    def validate(self):
        bad = [c for c in self.compute if c not in COMPUTE]
        if bad:
            raise ConfigError(f"compute: {bad[0]!r} is not known; allowed: {', '.join(COMPUTE)}")
        if "outcome" not in self.compute:
            raise ConfigError("compute: 'outcome' must be computed (every row has the run's status and cause)")
        needs = [c for c in ("first_swing", "settling", "modes") if c in self.compute]
        if needs and not self.signals:
            raise ConfigError(f"compute: {needs[0]} needs `signals` (e.g. [wt01.generator_speed_pu])")
        axes = list(self.grid) + (list(self.samples.axes) if self.samples else [])
        for k, a in enumerate(self.grid):
            if not a.values:
                raise ConfigError(f"grid[{k}] ({a.path}): values is empty or missing")
            if a.uniform or a.choices:
                raise ConfigError(f"grid[{k}] ({a.path}): a grid axis has values, not uniform or choices")
        for k, a in enumerate(self.samples.axes if self.samples else ()):
            if bool(a.uniform) == bool(a.choices) or a.values:
                raise ConfigError(f"samples.axes[{k}] ({a.path}): give exactly one of uniform: [low, high] and "
                                  "choices: [...]")
            if a.uniform and (len(a.uniform) != 2 or not a.uniform[0] < a.uniform[1]):
                raise ConfigError(f"samples.axes[{k}] ({a.path}): uniform = {list(a.uniform)}; give [low, high] "
                                  "with low < high")
        columns = [a.column for a in axes]
        dup = next((c for c in columns if columns.count(c) > 1), None)
        if dup:
            raise ConfigError(f"axes: two axes have the column {dup!r}; give one a `name`")
        for a in axes:
            check_path(a.path)


def check_path(path: str):
    """A ConfigError naming the path when it is not one of the module docstring's."""
    if path in ("duration_s", "step_s", "model") or path in {f"fault.{f}" for f in FAULT_FIELDS} or _PATH.match(path):
        return
    raise ConfigError(f"axis path {path!r} is not known; allowed: duration_s, step_s, model, "
                      f"{', '.join('fault.' + f for f in FAULT_FIELDS)}, devices[SEL].FIELD, events[SEL].FIELD "
                      "(SEL: *, an index, a name or names)")


@dataclasses.dataclass
class Case:
    """One case of a study: its number, its axis values by column, and the scenario to run."""
    index: int
    values: dict
    scenario: object = None          # wind_emulator.scenario.Scenario, loaded and validated

    @property
    def key(self) -> str:
        """A digest of the case's values: a resumed study recognises a case by it."""
        return hashlib.sha256(json.dumps(self.values, sort_keys=True, default=str).encode()).hexdigest()[:16]


@dataclasses.dataclass
class Study:
    data: StudyData
    path: pathlib.Path
    base_document: dict
    base: object                     # the base Scenario

    @property
    def axes(self) -> list:
        return list(self.data.grid) + (list(self.data.samples.axes) if self.data.samples else [])

    def points(self) -> list:
        """Every case's values by column, in case order (module docstring)."""
        grid = [dict(zip([a.column for a in self.data.grid], combo))
                for combo in itertools.product(*[a.values for a in self.data.grid])] or [{}]
        if not self.data.samples:
            return grid
        s = self.data.samples
        rng = np.random.default_rng(s.seed)
        draws = [{a.column: (float(rng.uniform(*a.uniform)) if a.uniform else
                             a.choices[int(rng.integers(len(a.choices)))]) for a in s.axes} for _ in range(s.n)]
        return [dict(g, **d) for g in grid for d in draws]

    def cases(self, tmp_dir) -> list:
        """Every case, its scenario loaded and validated (tmp_dir: where equivalents are written)."""
        paths = {a.column: a.path for a in self.axes}
        return [Case(i, values, self.case_scenario(i, values, paths, tmp_dir))
                for i, values in enumerate(self.points())]

    def case_scenario(self, i, values: dict, paths: dict, tmp_dir):
        doc = copy.deepcopy(self.base_document)
        sc = doc["scenario"]
        model = None
        for column, value in values.items():
            path = paths[column]
            if path == "model":
                model = value
            elif path.startswith("fault."):
                self._set_fault(sc, path.split(".", 1)[1], value, i, column)
            elif path in ("duration_s", "step_s"):
                sc[path] = value
            else:
                m = _PATH.match(path)
                for entry in self._select(sc, m.group("list"), m.group("sel"), path):
                    entry[m.group("field")] = value
        source = f"{self.path}: case {i} ({_describe(values)})"
        scenario = load_scenario(self.base.path, doc, source)
        if model is None:
            return scenario
        if model not in MODELS:
            raise ConfigError(f"{source}: model = {model!r}; allowed: {', '.join(MODELS)}")
        if model != "equivalent":
            return with_model(scenario, model)
        from wind_emulator.equivalent import plan_equivalent, write_equivalent
        out = pathlib.Path(tmp_dir) / f"case{i}_{scenario.data.name}_equivalent.yaml"
        write_equivalent(plan_equivalent(scenario), out)
        return load_scenario(out)

    def _select(self, sc, key, sel, path):
        entries = sc.get(key) or []
        if sel == "*":
            return entries
        if sel.isdigit():
            k = int(sel)
            if k >= len(entries):
                raise ConfigError(f"{self.path}: axis path {path!r}: the base scenario has {len(entries)} {key}")
            return [entries[k]]
        names = [n.strip() for n in sel.split(",")]
        by_name = {e.get("name"): e for e in entries}
        missing = [n for n in names if n not in by_name]
        if missing:
            raise ConfigError(f"{self.path}: axis path {path!r}: {missing[0]!r} is not a {key[:-1]} of the base "
                              f"scenario ({', '.join(map(str, by_name))})")
        return [by_name[n] for n in names]

    def _set_fault(self, sc, field, value, i, column):
        """The K-th apply_fault's field (module docstring); what clears it moves with it."""
        k, clearing = fault_event(self.base.data, self.data.fault_event)
        events = sc["events"]
        fault = events[k]
        if field == "duration_s":
            if not clearing:
                fault.pop("duration_cycles", None)
                fault["duration_s"] = value
            else:
                t = self.base.data.events[k].time_s + float(value)
                for j in clearing:
                    events[j].pop("at_cycles", None)
                    events[j]["at_s"] = t
        elif field == "bus":
            for j in [k] + [j for j in clearing if events[j]["kind"] == "clear_fault"]:
                events[j]["target"] = str(value)
        else:
            fault[field] = value


def _describe(values: dict) -> str:
    return ", ".join(f"{c} = {v!r}" for c, v in values.items())


def load_study(path) -> Study:
    """Load a study file and its base scenario; every error names the file and the field."""
    path = pathlib.Path(path)
    doc = read_yaml(path)
    if not isinstance(doc, dict) or "study" not in doc:
        raise ConfigError(f"{path}: the top-level key 'study' is missing")
    data = from_dict(StudyData, doc["study"], str(path), "study")
    scenario_path = resolve_path(data.scenario, path)
    base_document = read_yaml(scenario_path)
    base = load_scenario(scenario_path)
    if any(a.path.startswith("fault.") for a in list(data.grid) + list(data.samples.axes if data.samples else ())):
        try:
            fault_event(base.data, data.fault_event)
        except ConfigError as err:
            raise ConfigError(f"{path}: study.fault_event: {err}") from None
    return Study(data, path, base_document, base)


def study_digest(study: Study) -> str:
    """A digest of what decides a study's rows (the study and base scenario files as read)."""
    text = json.dumps([dataclasses.asdict(study.data), study.base_document], sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]

