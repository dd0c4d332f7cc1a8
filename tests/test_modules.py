"""Every module of the four packages holds one concept: at most 700 lines, and a docstring saying what.

A module past the size limit holds several concepts (the large files of the
past held six to ten each); split it by concept instead of raising the limit.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("instances", "creds", "exact", "analysis")
MAX_LINES = 700
MODULES = sorted(p.relative_to(ROOT) for pkg in PACKAGES for p in (ROOT / pkg).rglob("*.py"))


@pytest.mark.parametrize("module", MODULES, ids=str)
def test_module_is_small_and_says_what_it_holds(module: Path) -> None:
    text = (ROOT / module).read_text()
    n = len(text.splitlines())
    assert n <= MAX_LINES, f"{module} has {n} lines (at most {MAX_LINES}): split it by concept"
    doc = ast.get_docstring(ast.parse(text))
    assert doc and doc.strip().splitlines()[0].strip(), f"{module} has no docstring saying what it holds"
