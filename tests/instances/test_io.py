"""creds-solution/1 reading and writing."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from instances import (
    Plan,
    SolutionError,
    Status,
    make_result,
    read_solution,
    write_solution,
)


def test_solution_round_trip(example, tmp_path: Path) -> None:
    plan = Plan([(0, 2, 1), (4, 5, 3)])
    res = make_result(example, plan, "hand", Status.FEASIBLE, runtime_s=0.5)
    p = write_solution(res, example, tmp_path / "s.json", schedule=True)
    doc = json.loads(p.read_text())
    assert doc["format"] == "creds-solution/1"
    assert doc["routes"] == {"U1": ["f1", "f3", "f2"], "U2": ["f5", "f6", "f4"]}
    assert doc["objective"] == res.figures
    assert set(doc["objective"]) >= {"mitigated", "area", "sum_start", "makespan", "quench_time", "fer", "success"}
    assert doc["bound"] is None and doc["status"] == "feasible"
    assert len(doc["fires"]) == 6
    back, _ = read_solution(p, example)
    assert back == plan


@pytest.mark.parametrize(
    ("routes", "match"),
    [
        ({"U1": ["f1", "f9"]}, "unknown fire 'f9'"),
        ({"U1": ["f1"], "U2": ["f1"]}, "'f1' appears twice"),
        ({"U1": ["f1", "f1"]}, "'f1' appears twice"),
        ({"U7": ["f1"]}, "unknown UAV 'U7'"),
        ({"U1": "f1"}, "must be a list"),
        (["f1"], "must be an object"),
    ],
)
def test_bad_routes(example, tmp_path: Path, routes, match: str) -> None:
    p = tmp_path / "bad.json"
    p.write_text(json.dumps({"format": "creds-solution/1", "routes": routes}))
    with pytest.raises(SolutionError, match=match) as info:
        read_solution(p, example)
    assert str(info.value).startswith(str(p))


def test_bad_solution_documents(example, tmp_path: Path) -> None:
    p = tmp_path / "bad.json"
    p.write_text(json.dumps({"format": "creds-solution/2", "routes": {}}))
    with pytest.raises(SolutionError, match="unknown format"):
        read_solution(p, example)
    p.write_text(json.dumps({"format": "creds-solution/1"}))
    with pytest.raises(SolutionError, match="routes: missing"):
        read_solution(p, example)
    p.write_text("{not json")
    with pytest.raises(SolutionError, match="malformed JSON"):
        read_solution(p, example)
