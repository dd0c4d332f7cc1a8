"""The README and the docs list exactly the commands, methods and library figures the code has.

Issue 21, item 16: the method lists had lost ``creds-exchange`` and ``cbba``,
the command table ``creds best``, and docs/analysis.md still quoted 45 proven
``lib:paper`` optima after all 60 were proven. These tests read the lists and
figures out of the documents and compare them with the registry, the command
table of :mod:`analysis.cli` and the shipped ``index.csv`` / ``best.csv``.
"""

from __future__ import annotations

import csv
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
DESIGN = ROOT / "docs" / "design.md"
ANALYSIS = ROOT / "docs" / "analysis.md"
LIBRARY = ROOT / "instances" / "library"


def section(path: Path, heading: str) -> str:
    """The text of the section ``heading`` (a ``## `` line) up to the next ``## `` heading."""
    text = path.read_text(encoding="utf-8")
    m = re.search(rf"^## {re.escape(heading)}.*?$(.*?)(?=^## |\Z)", text, re.M | re.S)
    assert m, f"{path.name}: no section '## {heading}'"
    return m.group(1)


def between(text: str, start: str, end: str) -> str:
    i = text.index(start) + len(start)
    return text[i:text.index(end, i)]


def method_names(text: str) -> set[str]:
    """Back-quoted method-like names of a method list (``package `x``` mentions left out)."""
    text = re.sub(r"package `[^`]*`", "", text)
    return {t for t in re.findall(r"`([a-z][a-z0-9-]*)`", text)}


# -- commands ---------------------------------------------------------------------------


def readme_commands() -> set[str]:
    """``creds NAME`` of every row of the README's command table."""
    names: set[str] = set()
    for line in section(README, "The command line").splitlines():
        if not line.startswith("| `creds "):
            continue
        first = line.split(" | ")[0]
        names.update(re.findall(r"`creds ([a-z][a-z-]*)", first))
    return names


def registered_commands() -> set[str]:
    from analysis.cli import _table

    return set(_table())


def test_readme_command_table_lists_every_registered_command() -> None:
    documented, registered = readme_commands(), registered_commands()
    assert documented == registered, (f"missing from README: {sorted(registered - documented)}; "
                                      f"not a command: {sorted(documented - registered)}")


# -- methods ----------------------------------------------------------------------------


def builtin_methods() -> set[str]:
    from analysis.registry import BUILTINS

    return {s.name for s in BUILTINS}


def readme_methods() -> set[str]:
    text = section(README, "The command line")
    return method_names(between(text, "Methods (`creds methods`):", "Exact methods report"))


def design_methods() -> set[str]:
    text = section(DESIGN, "Methods")
    return method_names(between(text, "Built in:", "\n\n"))


@pytest.mark.parametrize("where,listed", [("README.md", readme_methods),
                                          ("docs/design.md", design_methods)])
def test_method_lists_name_every_builtin_method(where: str, listed) -> None:  # type: ignore[no-untyped-def]
    documented, builtin = listed(), builtin_methods()
    assert documented == builtin, (f"{where}: missing {sorted(builtin - documented)}; "
                                   f"not a method: {sorted(documented - builtin)}")


# -- library figures ----------------------------------------------------------------------


def library_sets() -> dict[str, tuple[int, int]]:
    """Per shipped set: (instances, proven optima) from its files, index.csv and best.csv."""
    out: dict[str, tuple[int, int]] = {}
    for d in sorted(p for p in LIBRARY.iterdir() if (p / "index.csv").is_file()):
        with open(d / "index.csv", newline="", encoding="utf-8") as fh:
            index = list(csv.DictReader(fh))
        with open(d / "best.csv", newline="", encoding="utf-8") as fh:
            best = list(csv.DictReader(fh))
        files = sorted(p.name for p in d.glob("*.json"))
        assert sorted(r["file"] for r in index) == files, f"{d.name}: index.csv and files differ"
        assert sorted(r["name"] for r in best) == sorted(r["name"] for r in index), d.name
        proven = sum(r["proven"].strip().lower() in ("true", "1", "yes") for r in best)
        out[d.name] = (len(files), proven)
    return out


def _proven_claim(text: str) -> int | None:
    """The number of proven optima a sentence claims, if it claims one."""
    for pat in (r"all (\d+) (?:optima )?(?:with a proven optimum|optima proven|proven)",
                r"(\d+) proven optim", r"all (\d+) with a proven"):
        m = re.search(pat, text)
        if m:
            return int(m.group(1))
    return None


def readme_library() -> dict[str, tuple[int, int | None]]:
    out: dict[str, tuple[int, int | None]] = {}
    for line in re.split(r"\n(?=\* )", section(README, "Shipped instances")):
        m = re.match(r"\* `lib:([a-z-]+)`: (\d+)", line)
        if m:
            out[m.group(1)] = (int(m.group(2)), _proven_claim(" ".join(line.split())))
    return out


def analysis_library() -> dict[str, tuple[int, int | None]]:
    out: dict[str, tuple[int, int | None]] = {}
    for line in ANALYSIS.read_text(encoding="utf-8").splitlines():
        m = re.match(r"\| `([a-z-]+)` \| (\d+)[,:] .*\| (.*) \|$", line)
        if m and m.group(1) in library_sets():
            out[m.group(1)] = (int(m.group(2)), _proven_claim(m.group(3)))
    return out


@pytest.mark.parametrize("where,quoted", [("README.md", readme_library),
                                          ("docs/analysis.md", analysis_library)])
def test_library_figures_match_the_shipped_sets(where: str, quoted) -> None:  # type: ignore[no-untyped-def]
    real = library_sets()
    doc = quoted()
    assert doc, f"{where}: no library figures found"
    for name, (count, proven) in doc.items():
        assert name in real, f"{where}: lib:{name} is not a shipped set"
        n, p = real[name]
        assert count == n, f"{where}: lib:{name} has {n} instances, the text says {count}"
        if proven is not None:
            assert proven == p, f"{where}: lib:{name} has {p} proven optima, the text says {proven}"
    if where == "README.md":
        assert set(doc) == set(real), f"{where}: sets not listed: {sorted(set(real) - set(doc))}"


def test_the_parsers_see_the_figures() -> None:
    """Guard against a parser that silently finds nothing to compare."""
    assert {"creds-exchange", "cbba", "routes"} <= readme_methods()
    assert {"creds-exchange", "cbba", "routes"} <= design_methods()
    assert {"best", "solve", "schema"} <= readme_commands()
    assert readme_library()["paper"][1] is not None
    assert analysis_library()["paper"][1] is not None
    assert analysis_library()["tiny"] == (24, 24)
