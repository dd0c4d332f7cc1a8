"""The network-guided cutoff loop is written once, in the driver (the timing rule: ``tests/test_one_rule.py``)."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2] / "exact"


def _calls(tree: ast.AST) -> list[ast.Call]:
    return [n for n in ast.walk(tree) if isinstance(n, ast.Call)]


def _name(call: ast.Call) -> str:
    f = call.func
    return f.id if isinstance(f, ast.Name) else f.attr if isinstance(f, ast.Attribute) else ""


def test_the_network_guided_cutoff_loop_lives_in_the_driver():
    # building, coarsening and pruning the network for a cutoff: exact.driver.NetworkGuide only
    found = []
    for path in sorted(ROOT.glob("*.py")):
        if path.name in ("driver.py", "time_network.py"):
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"))
        found += [f"{path.name}:{c.lineno}" for c in _calls(tree)
                  if _name(c) in ("pruned_network", "lagrangian_prune")]
    assert not found, found
