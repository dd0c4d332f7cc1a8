"""The modules of each package import each other without cycles (lazy imports included)."""

from __future__ import annotations

import ast
from pathlib import Path

import networkx as nx
import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("package", ["instances", "creds", "exact"])
def test_no_import_cycle_inside_a_package(package):
    g = nx.DiGraph()
    for p in (ROOT / package).rglob("*.py"):
        mod = ".".join(p.relative_to(ROOT).with_suffix("").parts)
        if mod.endswith(".__init__"):
            continue  # a package's __init__ re-exports its modules
        g.add_node(mod)
        base = mod.rsplit(".", 1)[0]
        for node in ast.walk(ast.parse(p.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and node.level == 1 and node.module:
                g.add_edge(mod, f"{base}.{node.module}")
            elif isinstance(node, ast.ImportFrom) and node.level == 1:
                for a in node.names:
                    g.add_edge(mod, f"{base}.{a.name}")
            elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith(package + "."):
                g.add_edge(mod, node.module)
    g.remove_nodes_from([n for n in list(g) if n.endswith(".__init__") or n == package])
    cycles = list(nx.simple_cycles(g))
    assert not cycles, cycles[:5]
