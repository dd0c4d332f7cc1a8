"""Issue 21, item 12: the solution reader and ``creds schema solution`` agree, and a claim is
checked to the precision it is written with (the README's ``"area": 5234.1``).

Each test reproduces what a user saw before the fix (and fails on that code).
"""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

import pytest

from analysis.cli import main
from instances import SolutionError, check_claims, make_result, solution_from_dict
from instances.io import printed_precision
from tests.paths import EXAMPLE


@pytest.fixture(scope="module")
def solved(example) -> dict[str, Any]:
    from analysis import registry

    res = registry.get("edf")(example)
    return res.to_solution(example, schedule=True)


def _with(doc: dict[str, Any], path: str, value: Any) -> dict[str, Any]:
    out = copy.deepcopy(doc)
    *parents, last = path.split(".")
    node: Any = out
    for key in parents:
        node = node[int(key)] if isinstance(node, list) else node[key]
    if isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value
    return out


GOOD = [
    ("status", "feasible"),
    ("status", "time_limit"),
    ("bound", None),
    ("bound", {"mitigated": 6, "area": 100.5, "min_count": 6, "count_proven": True}),
    ("bound", {"mitigated": 6, "area": None}),
    ("runtime_s", 0),
    ("runtime_s", 0.41),
    ("objective_name", "makespan"),
    ("objective", {}),
    ("objective", {"mitigated": 6.0}),
    ("info", {"anything": [1, 2]}),
    ("toolkit_version", "0.0+local"),
    ("fires.0.uav", None),
    ("fires.0.start", None),
    ("fires", []),
]

BAD = [
    ("runtime_s", "fast"),
    ("runtime_s", -1),
    ("runtime_s", True),
    ("method", 3),
    ("instance", ["x"]),
    ("toolkit_version", 1),
    ("bound", "x"),
    ("bound", {}),
    ("bound", {"mitigated": -1}),
    ("bound", {"mitigated": 6, "area": "low"}),
    ("bound", {"mitigated": 6, "count_proven": "yes"}),
    ("bound", {"mitigated": 6, "min_count": 1.5}),
    ("status", "weird"),
    ("objective_name", "speed"),
    ("objective", [1]),
    ("objective", {"area": "big"}),
    ("objective", {"mitigated": 2.5}),
    ("objective", {"mitigated": -1}),
    ("objective", {"success": "yes"}),
    ("objective", {"colour": 1}),
    ("instance_hash", "abc"),
    ("instance_hash", 7),
    ("info", [1]),
    ("fires", "x"),
    ("fires", [{"id": 3}]),
    ("fires", [{"uav": "U1"}]),
    ("fires.0.missed", "no"),
    ("fires.0.uav", 1),
    ("fires.0.completion", "late"),
    ("routes", {"U1": "f1"}),
    ("routes", {"U1": ["f1", "f1"]}),
    ("routes", {"U1": [""]}),
    ("routes", {"U1": [1]}),
    ("routes", ["f1"]),
]


def _validator():
    jsonschema = pytest.importorskip("jsonschema")
    from instances import schemas

    return jsonschema.Draft202012Validator(schemas.load("solution"))


@pytest.mark.parametrize(("path", "value"), GOOD)
def test_reader_and_schema_accept_the_same_documents(example, solved, path: str, value: Any) -> None:
    doc = _with(solved, path, value)
    assert not list(_validator().iter_errors(doc)), (path, value)
    solution_from_dict(doc, example, bind=False)


@pytest.mark.parametrize(("path", "value"), BAD)
def test_reader_and_schema_refuse_the_same_documents(example, solved, path: str, value: Any) -> None:
    # before: the reader accepted runtime_s "fast", method 3, bound "x", which the schema refuses
    doc = _with(solved, path, value)
    assert list(_validator().iter_errors(doc)), (path, value)
    with pytest.raises(SolutionError) as info:
        solution_from_dict(doc, example, bind=False, source="s.json")
    field = path.split(".")[0]
    assert f"s.json: {field}" in str(info.value) and "\n" not in str(info.value)


def test_evaluate_refuses_a_mistyped_field_in_one_line(tmp_path: Path, solved, capsys) -> None:
    sol = tmp_path / "s.json"
    sol.write_text(json.dumps(dict(solved, runtime_s="fast")))
    code = main(["evaluate", str(EXAMPLE), str(sol)])
    out, err = capsys.readouterr()
    assert code == 2 and out == "" and err.count("\n") == 1
    assert err.startswith(f"creds: error: {sol}: runtime_s: ")


def test_nan_is_not_json_in_a_solution(tmp_path: Path, example, solved) -> None:
    from instances import read_solution

    sol = tmp_path / "s.json"
    sol.write_text(json.dumps(solved).replace('"runtime_s": ', '"runtime_s": NaN, "x": ', 1))
    with pytest.raises(SolutionError, match="NaN is not a JSON number"):
        read_solution(sol, example)


def test_printed_precision() -> None:
    assert printed_precision(5234.1) == pytest.approx(0.05)
    assert printed_precision(812.0) == pytest.approx(0.05)
    assert printed_precision(812) == pytest.approx(0.5)
    assert printed_precision(0.31) == pytest.approx(0.005)
    assert printed_precision(1.5e-07) == pytest.approx(5e-09)
    assert printed_precision(5e20) == pytest.approx(5e19)


def test_a_solution_rounded_like_the_readme_is_accepted(tmp_path: Path, example, solved,
                                                        capsys) -> None:
    # before: "area": 5234.1 (the README's own example, rounded to one decimal) was refused
    from analysis import registry

    res = registry.get("edf")(example)
    doc = res.to_solution(example)
    rounded = {k: (round(v, 1) if isinstance(v, float) else v) for k, v in doc["objective"].items()}
    rounded["fer"] = round(doc["objective"]["fer"], 2)
    assert rounded["area"] != doc["objective"]["area"]
    check_claims(dict(doc, objective=rounded), res.evaluation)
    sol = tmp_path / "rounded.json"
    sol.write_text(json.dumps(dict(doc, objective=rounded)))
    assert main(["evaluate", str(EXAMPLE), str(sol)]) == 0, capsys.readouterr().err
    capsys.readouterr()
    # off by more than the last digit written: refused
    wrong = dict(rounded, area=round(rounded["area"] + 0.2, 1))
    with pytest.raises(SolutionError, match="objective.area: claimed"):
        check_claims(dict(doc, objective=wrong), res.evaluation)
    # counts exactly
    with pytest.raises(SolutionError, match="objective.mitigated"):
        check_claims(dict(doc, objective=dict(rounded, mitigated=rounded["mitigated"] - 1)),
                     res.evaluation)
    res2 = make_result(example, res.plan, "edf", "feasible", runtime_s=0.0)
    check_claims({"objective": {"area": round(res2.figures["area"])}}, res2.evaluation)
