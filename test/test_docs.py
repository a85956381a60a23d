"""The repository documents itself: every reference in code, help texts, data files and docs
points to a file of the repository, and every cited section of docs/model.md and
docs/architecture.md exists (the design notes the project was built from are not part of it).
"""
import pathlib
import re
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
TEXT = (".py", ".md", ".yaml", ".yml", ".msg", ".srv", ".sh", ".xml", ".cfg", ".txt", ".toml")
#: numbered documents: a citation "docs/<doc> N[.M]" or "docs/<doc> section N" needs that heading
NUMBERED = ("docs/model.md", "docs/architecture.md")
#: references to notes outside the repository (what the test forbids)
OUTSIDE = [(re.compile(r"(?<![\w/.-])(?:model|architecture)\.md"), "a design note cited without docs/"),
           (re.compile(r"\.\./shared|ros2_toolchain|style guide|style\.md"), "a note outside the repository"),
           (re.compile(r"(?<![\w/.-])architecture (?:section|s\.) ?\d"), "an architecture section without docs/")]
#: a repository path in text: one of the top-level folders, then path characters, ending in a file type
PATH = re.compile(r"(?<![\w/.-])((?:docs|config|src|scripts|bench|test)/[\w./-]+\.(?:md|py|yaml|sh|csv|png|xml|msg|srv))")


def tracked_text_files():
    names = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout.split()
    return [n for n in names if n.endswith(TEXT) and not n.startswith("bags/") and (ROOT / n).is_file()]


def headings(doc: str) -> set:
    """Section numbers of a numbered document: '## 9. Parameters' -> '9', '### 9.3 ...' -> '9.3'."""
    return {m.group(1) for m in re.finditer(r"^#{2,4} (\d+(?:\.\d+)?)\.? ", (ROOT / doc).read_text(), re.M)}


def test_no_reference_leaves_the_repository():
    bad = []
    for name in tracked_text_files():
        if name == "test/test_docs.py":
            continue
        for k, line in enumerate((ROOT / name).read_text(errors="replace").splitlines(), 1):
            for pattern, what in OUTSIDE:
                if pattern.search(line):
                    bad.append(f"{name}:{k}: {what}: {line.strip()[:100]}")
    assert not bad, "\n".join(bad[:40])


def test_every_repository_path_mentioned_exists():
    missing = []
    for name in tracked_text_files():
        text = (ROOT / name).read_text(errors="replace")
        for m in PATH.finditer(text):
            path = m.group(1).rstrip(".")
            if any(c in path for c in "*{}<>") or re.search(r"/[A-Z_]+\.", path):   # patterns and placeholders
                continue
            if not (ROOT / path).exists():
                missing.append(f"{name}: {path}")
    assert not missing, "\n".join(sorted(set(missing))[:40])


@pytest.mark.parametrize("doc", NUMBERED)
def test_every_cited_section_exists(doc):
    have = headings(doc)
    assert len(have) > 5, have
    cite = re.compile(re.escape(doc) + r"(?:'s)?(?: sections?)? (\d+(?:\.\d+)?)(?:(?:-| and |, )(\d+(?:\.\d+)?))?")
    bad = []
    for name in tracked_text_files():
        for m in cite.finditer((ROOT / name).read_text(errors="replace")):
            for number in filter(None, m.groups()):
                number = number.rstrip(".")
                if number not in have and number.split(".")[0] not in have:
                    bad.append(f"{name}: {m.group(0)!r}: no section {number} in {doc}")
                elif "." in number and number not in have and any(h.startswith(number.split(".")[0] + ".") for h in have):
                    bad.append(f"{name}: {m.group(0)!r}: {doc} has no subsection {number}")
    assert not bad, "\n".join(bad[:40])


def test_the_parameter_tables_are_generated_from_the_declarations():
    """docs/parameters.md is what scripts/make_parameter_doc.py writes from the param()
    declarations the loader checks (regenerate it after changing a field), and it lists the
    fields a real file uses with the ranges the loader enforces."""
    import importlib.util
    spec = importlib.util.spec_from_file_location("make_parameter_doc", ROOT / "scripts" / "make_parameter_doc.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    text = module.render()
    assert (ROOT / "docs" / "parameters.md").read_text() == text, \
        "docs/parameters.md is out of date: run .venv/bin/python scripts/make_parameter_doc.py"
    assert "| `step_s` | float | s | (1e-05, 0.05] s |" in text                       # the scenario's, RUN_RANGES
    assert "| `cp_table.cp` | list of float | - | [0, 0.592593] |" in text              # Betz
    assert "| `machines[].exciter.tb_s` | float | s | [0, 100] s | 0 |" in text
