"""The tiny library set: certified optima, heuristics never beat them, the report counts CREDS optima."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from analysis import registry
from analysis.campaign import build_tasks, expand_instances, run_campaign
from analysis.report import write_report
from analysis.store import ResultsStore
from instances import Plan, evaluate, objectives, read_instance
from instances.library import ROOT

TINY = ROOT / "tiny"
HEURISTICS = [m for m in ("edf", "greedy", "creds", "baseline") if registry.available(m)]


def _rows(name: str) -> list[dict[str, str]]:
    with open(TINY / name, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def test_tiny_set_index_and_best_values_are_consistent() -> None:
    index = {r["name"]: r for r in _rows("index.csv")}
    best = _rows("best.csv")
    assert len(index) == len(best) >= 20
    for b in best:
        inst = read_instance(TINY / index[b["name"]]["file"])
        assert inst.content_hash == b["hash"] == index[b["name"]]["hash"]
        assert b["proven"] == "True"
        # the stored best plan, re-scored by the evaluator, has the stored (optimal) value
        routes = json.loads(b["best_routes"])
        ev = evaluate(inst, Plan.from_ids(inst, routes))
        assert ev.mitigated == int(b["best_mitigated"]) == int(b["bound_mitigated"])
        assert ev.area == pytest.approx(float(b["best_area"]), rel=1e-9)
        assert float(b["bound_area"]) == pytest.approx(float(b["best_area"]), rel=1e-9)


def test_heuristic_gaps_nonnegative_against_certified_optima() -> None:
    best = {r["hash"]: r for r in _rows("best.csv")}
    for inst, _ in expand_instances([str(TINY)]):
        ref = best[inst.content_hash]
        opt = {"mitigated": int(ref["best_mitigated"]), "area": float(ref["best_area"])}
        for m in HEURISTICS:
            res = registry.get(m)(inst)
            g = objectives.gap(res.figures, opt)
            assert g["missed_extra"] >= 0, (m, inst.name)
            if g["missed_extra"] == 0:
                assert g["rel"] >= -1e-9, (m, inst.name, g)


@pytest.mark.skipif(not registry.available("enumerate"), reason="needs the enumeration method")
def test_enumeration_reproduces_the_certified_optima() -> None:
    best = {r["hash"]: r for r in _rows("best.csv")}
    insts = [i for i, _ in expand_instances([str(TINY)]) if i.n_fires <= 5][:6]
    for inst in insts:
        res = registry.get("enumerate")(inst)
        ref = best[inst.content_hash]
        assert str(res.status) == "optimal"
        assert res.figures["mitigated"] == int(ref["best_mitigated"])
        assert res.figures["area"] == pytest.approx(float(ref["best_area"]), rel=1e-9)


@pytest.mark.skipif(not (registry.available("enumerate") and registry.available("creds")),
                    reason="needs creds and enumerate")
def test_report_on_tiny_set_says_how_often_creds_is_optimal(tmp_path: Path) -> None:
    insts = expand_instances([str(TINY)])
    tasks = build_tasks(insts, ["creds", "enumerate"], [0])
    with ResultsStore(tmp_path / "tiny.db") as st:
        s = run_campaign(tasks, st, jobs=2)
    assert s.failed == 0
    text = write_report(tmp_path / "tiny.db", tmp_path / "rep", plots=False)["report.md"].read_text()
    line = next(ln for ln in text.splitlines() if ln.startswith("- **creds** (heuristic): at the proven optimum in"))
    assert f"of {len(insts)} runs with one" in line
    assert "WARNING" not in text  # no run below a proven optimum
