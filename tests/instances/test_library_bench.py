"""``lib:bench``: at least 500 instances from recorded seeds, each with a status, most proven."""

from __future__ import annotations

import csv
import importlib.util
import json
from collections import Counter
from pathlib import Path
from types import ModuleType

import pytest

from instances import Plan, evaluate, read_instance
from instances.library import ROOT

BENCH = ROOT / "bench"
SCRIPT = Path(__file__).resolve().parents[2] / "benchmarks" / "build_library.py"


def _rows(name: str) -> list[dict[str, str]]:
    with open(BENCH / name, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def _script() -> ModuleType:
    spec = importlib.util.spec_from_file_location("build_library", SCRIPT)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_bench_has_500_instances_each_with_a_status_and_most_proven() -> None:
    index = _rows("index.csv")
    best = {r["name"]: r for r in _rows("best.csv")}
    assert len(index) == len(best) >= 500
    status = Counter(r["status"] for r in best.values())
    assert set(status) <= {"easy", "hard", "open"}
    assert (status["easy"] + status["hard"]) >= 0.8 * len(best), status
    for r in best.values():
        assert (r["status"] != "open") == (r["proven"] == "True"), r["name"]
        if r["status"] == "easy":
            assert float(r["proof_s"]) <= 60.0, r["name"]
    # every axis of the issue is there
    for axis, values in (("team", {"homogeneous", "heterogeneous", "mixed"}),
                         ("layout", {"uniform", "clustered"}), ("ignition", {"zero", "popup"}),
                         ("spread", {"lo", "mid", "hi"})):
        assert {r[axis] for r in index} == values, axis
    fpu = {float(r["fires_per_uav"]) for r in index}
    assert min(fpu) == 2 and max(fpu) == 10
    sizes = {(int(r["n_uavs"]), int(r["n_fires"])) for r in index}
    assert {(5, 10), (20, 100), (50, 250), (50, 500)} <= sizes


def test_bench_best_plans_rescore_to_their_values() -> None:
    index = {r["name"]: r for r in _rows("index.csv")}
    for b in _rows("best.csv")[::7]:  # a seventh of the set: every size, fast
        inst = read_instance(BENCH / index[b["name"]]["file"])
        assert inst.content_hash == b["hash"]
        ev = evaluate(inst, Plan.from_ids(inst, json.loads(b["best_routes"])))
        assert ev.mitigated == int(b["best_mitigated"])
        assert ev.area == pytest.approx(float(b["best_area"]), rel=1e-9)
        if b["bound_mitigated"]:
            assert ev.mitigated <= int(b["bound_mitigated"])
            if int(b["bound_mitigated"]) == ev.mitigated and b["bound_area"]:
                assert ev.area >= float(b["bound_area"]) * (1 - 1e-9)


def test_bench_is_regenerated_from_its_recorded_seeds() -> None:
    mod = _script()
    insts = mod.bench()
    index = _rows("index.csv")
    assert [i.name for i in insts] == [r["name"] for r in index]
    for inst, row in list(zip(insts, index, strict=True))[::13]:
        assert inst.content_hash == row["hash"] == read_instance(BENCH / row["file"]).content_hash
        assert inst.meta["axes"]["team"] == row["team"]


def test_bench_instance_is_deterministic_and_at_the_papers_density() -> None:
    mod = _script()
    a = mod.bench_instance(10, 30, "mixed", "clustered", "popup", "hi", 7)
    b = mod.bench_instance(10, 30, "mixed", "clustered", "popup", "hi", 7)
    assert a.content_hash == b.content_hash
    assert a.width == pytest.approx(1000.0 * 2 ** 0.5)
    assert (a.ignition_time > 0).sum() == 9  # 30 % of the fires pop up later
    assert len(set(a.speed.tolist())) > 1 and not (a.speed == a.quench_rate).all()
    c = mod.bench_instance(10, 30, "mixed", "clustered", "popup", "hi", 8)
    assert c.content_hash != a.content_hash
