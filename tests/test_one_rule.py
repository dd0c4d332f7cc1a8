"""Each rule of the problem is written once: a second copy of it anywhere in the packages fails here.

The rules and their one home:

* the timing rule (a UAV starts a fire on arrival, never before its ignition,
  and keeps it only if the start is strictly before the deadline):
  :func:`instances.physics.start_time` and :func:`~instances.physics.in_time`
  (array forms beside them);
* the radius rule ``r0 + s * max(t - t0, 0)``: :func:`instances.physics.radius_scalar`
  and :func:`~instances.physics.radius_at`;
* the fire expansion ratio: :func:`instances.evaluate.expansion_ratio`;
* the network-guided cutoff loop of the exact solvers (build, coarsen and
  prune the time network for a cutoff): ``exact.driver``.

The scan reads the syntax tree of every module of the four packages, so a
copy is found whatever its names' spelling in the surrounding code, as long
as it mentions an ignition time (``t0``, ``ign``, ``ignition``...) inside a
``max``/``np.maximum``/``np.where``, or compares a time with one and assigns
it. Docstrings and comments are not code and are not read.
"""

from __future__ import annotations

import ast
import re
from collections.abc import Iterator
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("instances", "creds", "exact", "analysis")
HOMES = {Path("instances/physics.py")}
IGNITION = re.compile(r"^(t0|t0s|ign|ignition|ignitions|ignition_time|ignition_times)$")
MAXIMA = {"max", "maximum", "fmax", "where", "clip"}


def _modules() -> Iterator[Path]:
    for pkg in PACKAGES:
        for p in sorted((ROOT / pkg).rglob("*.py")):
            rel = p.relative_to(ROOT)
            if rel not in HOMES:
                yield rel


#: The rule's own functions: an ignition time passed to one of them is the rule called, not copied.
RULES = {"start_time", "start_times", "in_time", "in_times", "radius_scalar", "radius_at"}


def _mentions_ignition(node: ast.AST) -> bool:
    if isinstance(node, ast.Call) and _callee(node) in RULES:
        return False
    return any(IGNITION.match(x) for x in _leaves_outside_rules(node))


def _leaves_outside_rules(node: ast.AST) -> Iterator[str]:
    if isinstance(node, ast.Call) and _callee(node) in RULES:
        return
    if isinstance(node, ast.Name):
        yield node.id
    elif isinstance(node, ast.Attribute):
        yield node.attr
    for child in ast.iter_child_nodes(node):
        yield from _leaves_outside_rules(child)


def _callee(call: ast.Call) -> str:
    f = call.func
    return f.id if isinstance(f, ast.Name) else f.attr if isinstance(f, ast.Attribute) else ""


def _same(a: ast.AST, b: ast.AST) -> bool:
    return ast.dump(a) == ast.dump(b)


def copies_of_the_timing_rule(tree: ast.AST, source: str = "") -> list[int]:
    """Line numbers where ``tree`` restates the timing or radius rule.

    A ``max``/``np.maximum``/``np.where`` with an ignition time among its
    arguments (a fraction ``(t - t0) / (t1 - t0)`` of a segment is not one);
    ``if ts < t0: ts = t0`` and ``a if a > t0 else t0``. A line whose comment
    says ``not the timing rule`` (and why) is another rule that happens to
    look alike: sensing no earlier than ignition, a stopwatch.
    """
    lines = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and _callee(node) in MAXIMA:
            if any(_mentions_ignition(a) and not (isinstance(a, ast.BinOp) and isinstance(a.op, ast.Div))
                   for a in node.args):
                lines.append(node.lineno)
        elif isinstance(node, ast.If) and isinstance(node.test, ast.Compare):
            sides = [node.test.left, *node.test.comparators]
            ign = [s for s in sides if _mentions_ignition(s)]
            for stmt in node.body:
                if isinstance(stmt, ast.Assign) and any(_same(stmt.value, s) for s in ign):
                    lines.append(node.lineno)
        elif isinstance(node, ast.IfExp) and isinstance(node.test, ast.Compare):
            sides = [node.test.left, *node.test.comparators]
            ign = [s for s in sides if _mentions_ignition(s)]
            if any(_same(node.body, s) or _same(node.orelse, s) for s in ign):
                lines.append(node.lineno)
    text = source.splitlines()
    return sorted({n for n in lines if not (n <= len(text) and "not the timing rule" in text[n - 1])})


def test_the_scan_finds_a_copy() -> None:
    """The scan is not blind: each way of writing the rule again is caught."""
    for src in ("ts = max(t + d / v, t0[j])", "ts = np.maximum(arr, prep.t0[k])",
                "if ts < ign[j]:\n    ts = ign[j]", "ts = a if a > t0 else t0",
                "r = r0 + s * max(t - t0, 0.0)", "r = prep.radius + prep.spread * np.maximum(t - prep.t0, 0)"):
        assert copies_of_the_timing_rule(ast.parse(src)), src
    for src in ("ts = physics.start_time(t + d / v, t0[j])", "horizon = max(deadlines)",
                "r = physics.radius_scalar(r0, s, t0, t)", "f = max(0.0, (t - t0) / (t1 - t0))",
                "c = np.where(ok, cost(physics.start_times(e, prep.t0)), np.inf)",
                "x = max(now - t0, 1e-9)  # not the timing rule: a stopwatch"):
        assert not copies_of_the_timing_rule(ast.parse(src), src), src


@pytest.mark.parametrize("module", list(_modules()), ids=str)
def test_no_second_copy_of_the_timing_rule(module: Path) -> None:
    source = (ROOT / module).read_text()
    found = copies_of_the_timing_rule(ast.parse(source, str(module)), source)
    assert not found, (f"{module}: the timing or radius rule is written again at line(s) {found}; "
                       "call instances.physics.start_time / in_time / radius_scalar (or the array forms)")


def test_the_fire_expansion_ratio_is_computed_once() -> None:
    """Only :func:`instances.evaluate.expansion_ratio` divides by the mitigated fires' initial area."""
    pattern = re.compile(r"\(\s*\w+\s*-\s*(a0|initial_area)\s*\)\s*/\s*(a0|initial_area)")
    hits = [str(m) for m in _modules()
            if m != Path("instances/evaluate.py") and pattern.search((ROOT / m).read_text())]
    assert not hits, f"the FER is computed again in {hits}; call instances.evaluate.expansion_ratio"


def test_the_network_guided_cutoff_loop_lives_in_the_driver() -> None:
    """Only ``exact/driver.py`` (and the network itself) builds and prunes a network for a cutoff."""
    homes = {Path("exact/driver.py"), Path("exact/time_network.py")}
    found = [f"{m}:{node.lineno}" for m in _modules() if m.parts[0] == "exact" and m not in homes
             for node in ast.walk(ast.parse((ROOT / m).read_text(), str(m)))
             if isinstance(node, ast.Call) and _callee(node) in ("pruned_network", "lagrangian_prune")]
    assert not found, f"the cutoff loop is written again at {found}; use exact.driver"
