"""Write docs/parameters.md: every field of the configuration files (scenario, turbine,
generator, protection, grid code, network case, study), with its unit, allowed values and default, from the param()
declarations of the code (grid_bus.schema.field_rows), so the table cannot drift from the checks
that load the files. test/test_docs.py fails when the committed file is not what this writes.

    .venv/bin/python scripts/make_parameter_doc.py
"""
import pathlib
import sys

from grid_bus.network.case import NetworkCase
from grid_bus.schema import field_rows
from wind_emulator.analysis.ride_through import GridCode
from wind_emulator.model.induction_generator import GeneratorData
from wind_emulator.model.protection import ProtectionData
from wind_emulator.model.turbine import TurbineData
from wind_emulator.scenario import ScenarioData
from wind_emulator.studies.study import StudyData

DOC = pathlib.Path(__file__).resolve().parents[1] / "docs" / "parameters.md"
FILES = (("Scenario files", "scenario", ScenarioData, "config/scenarios/"),
         ("Turbine files", "turbine", TurbineData, "config/turbines/"),
         ("Generator files", "generator", GeneratorData, "config/generators/"),
         ("Protection files (docs/protection.md)", "protection", ProtectionData, "config/protection/"),
         ("Grid-code files (docs/protection.md)", "grid_code", GridCode, "config/grid_codes/"),
         ("Network case files", "network", NetworkCase, "config/networks/"),
         ("Study files (docs/studies.md)", "study", StudyData, "config/studies/"))


def render() -> str:
    out = ["# Configuration parameters", "",
           "Every field of the YAML files the emulator reads, generated from the declarations the loader",
           "checks them against (`scripts/make_parameter_doc.py`; do not edit by hand). A value outside",
           "its allowed range stops loading with an error naming the file, the field and the range.",
           "Ranges: `[a, b]` includes the bounds, `(a, b)` excludes them. A field with a default may be",
           "left out; `none` means the block is absent. Units as in docs/model.md 1 (pu on the device or",
           "machine base unless a field says system base).", ""]
    for title, key, cls, where in FILES:
        out += [f"## {title} (top-level key `{key}`, e.g. `{where}`)", "",
                "| field | type | unit | allowed | default | meaning |", "|---|---|---|---|---|---|"]
        for path, tp, unit, allowed, default, doc in field_rows(cls):
            cells = [f"`{path}`", tp, unit or "", allowed, default, doc]
            out.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
        out.append("")
    return "\n".join(out)


if __name__ == "__main__":
    DOC.write_text(render())
    print(f"wrote {DOC}", file=sys.stderr)
