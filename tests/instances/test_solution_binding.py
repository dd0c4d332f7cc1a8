"""creds-solution/1: bound to its instance by content hash, strict JSON, atomic files."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from instances import (
    Plan,
    SolutionError,
    binding_note,
    check_claims,
    json_safe,
    make_result,
    read_instance,
    read_solution,
    solution_from_dict,
    write_solution,
)
from tests.paths import EXAMPLE


def _result(example, info=None):
    plan = Plan.from_ids(example, {"U1": ["f1", "f3", "f2"], "U2": ["f5", "f6", "f4"]})
    return make_result(example, plan, "hand", "time_limit", runtime_s=1.0,
                       bound={"mitigated": 6, "area": float("-inf")}, info=info)


def test_non_finite_figures_become_null(example, tmp_path: Path) -> None:
    """The routes case: ``info["cg_count_lp"]`` infinite made ``--json`` fail."""
    res = _result(example, info={"cg_count_lp": math.inf, "gap": math.nan, "ok": 1.5,
                                 "nested": [{"x": -math.inf}]})
    doc = res.to_solution(example, schedule=True)
    text = json.dumps(doc, allow_nan=False)  # raised ValueError before
    assert doc["info"]["cg_count_lp"] is None and doc["info"]["gap"] is None
    assert doc["info"]["nested"] == [{"x": None}] and doc["bound"]["area"] is None
    assert doc["info"]["ok"] == 1.5
    p = write_solution(res, example, tmp_path / "s.json")
    assert "Infinity" not in p.read_text() and "NaN" not in p.read_text()
    assert json.loads(text)["instance_hash"] == example.content_hash


def test_json_safe_converts_numpy() -> None:
    import numpy as np

    out = json_safe({"a": np.float64("inf"), "b": np.arange(2), 3: (np.int64(4),)})
    assert out == {"a": None, "b": [0, 1], "3": [4]}


def test_solution_of_another_instance_refused(example) -> None:
    other = read_instance(EXAMPLE)
    doc = _result(example).to_solution(example)
    doc["instance_hash"] = "0" * 64
    with pytest.raises(SolutionError, match="another instance"):
        solution_from_dict(doc, other, source="s.json")
    plan, _ = solution_from_dict(doc, other, bind=False)
    assert plan.to_ids(other)["U1"] == ["f1", "f3", "f2"]


def test_solution_without_hash(example) -> None:
    doc = {"format": "creds-solution/1", "instance": "paper-example", "routes": {"U1": ["f1"]}}
    _, got = solution_from_dict(doc, example)
    assert "no instance_hash" in (binding_note(got, example) or "")
    with pytest.raises(SolutionError, match="made for instance 'x'"):
        solution_from_dict({**doc, "instance": "x"}, example)
    assert binding_note(_result(example).to_solution(example), example) is None


def test_check_claims(example) -> None:
    res = _result(example)
    doc = res.to_solution(example)
    check_claims(doc, res.evaluation)
    with pytest.raises(SolutionError, match="status: unknown status 'weird'"):
        check_claims({**doc, "status": "weird"}, res.evaluation)
    bad = {**doc, "objective": {**doc["objective"], "area": doc["objective"]["area"] + 1.0}}
    with pytest.raises(SolutionError, match="objective.area: claimed"):
        check_claims(bad, res.evaluation, source="s.json")
    with pytest.raises(SolutionError, match="objective.success"):
        check_claims({**doc, "objective": {"success": not doc["objective"]["success"]}},
                     res.evaluation)


def test_write_solution_is_atomic(example, tmp_path: Path, monkeypatch) -> None:
    p = tmp_path / "s.json"
    write_solution(_result(example), example, p)
    before = p.read_text()
    import instances.io as io

    def fail(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(io, "solution_json", fail)
    with pytest.raises(KeyboardInterrupt):
        write_solution(_result(example), example, p)
    assert p.read_text() == before and [q.name for q in tmp_path.iterdir()] == ["s.json"]
    monkeypatch.undo()
    plan, _ = read_solution(p, example)
    assert plan.to_ids(example)["U2"] == ["f5", "f6", "f4"]


def test_instance_from_stdin(example) -> None:
    import io as _io

    from instances import InstanceError, read_instance_stream

    inst = read_instance_stream(_io.StringIO(example.to_json()))
    assert inst.content_hash == example.content_hash
    with pytest.raises(InstanceError, match="<stdin>: malformed JSON"):
        read_instance_stream(_io.StringIO("{"))
