"""The paper study's parts: grid, calibration held out, paired statistics, ablation, sweep, robustness."""

from __future__ import annotations

import math
from collections import Counter
from typing import Any

import numpy as np
import pandas as pd
import pytest

from analysis import paper
from analysis.stats import mcnemar_exact


def test_grid_parts_and_their_settings() -> None:
    tasks, counts = paper.grid(4, 1)
    assert counts == {"main": 4, "peers PO": 2, "shared PO": 1, "range": 2, "ablation": 1,
                      "sweep": 1, "belief": 1, "scalability": 1, "centre sets": 4,
                      "scenario": 1, "deadlock": 1}
    assert len({t.key for t in tasks}) == len(tasks)
    by_group = Counter(t.group.split("-")[0] for t in tasks)
    assert {"homogeneous", "heterogeneous", "abl", "sweep", "belief", "scal"} <= set(by_group)
    for t in tasks:
        mi, op = t.params["mission"], t.params["options"]
        if "-POR-" in t.group:
            assert t.method in paper.RANGE_METHODS
            assert mi["sharing"] == "hops" and mi["comm_range"] == paper.COMM_RANGE
            assert op["comm_range"] == paper.COMM_RANGE and "max_iter" not in op
        elif "-POG-" in t.group:
            assert t.method in paper.METHODS and mi["sharing"] == "graph"
        elif t.group.endswith(tuple(f"-PO-{n}" for n in paper.FIRES)):
            assert mi["sharing"] == "none"  # the paper's D_i
            assert t.params["observability"] == "partial"
        else:
            assert "sharing" not in mi and t.params["observability"] == "full"
        if t.method == "cbba":
            assert "max_iter" not in op
        elif t.group.startswith("dl-"):
            # the deadlock claims' baseline variants: the paper's options and the variant's
            variant = t.group.split("-")[1]
            assert t.method == "baseline"
            assert op == {"max_iter": 15, **paper.DEADLOCK_VARIANTS[variant]}
        elif t.group.startswith("scal-"):
            # the cap grows with the fires per UAV (paper.scalability_cap)
            assert op["max_iter"] == paper.scalability_cap(t.n_uavs, t.n_fires)
            assert op["max_iter"] == max(15, 3 * -(-t.n_fires // t.n_uavs))
        elif t.method in ("creds", "baseline") and "-POR-" not in t.group:
            assert op["max_iter"] == 15
        if t.group.startswith("abl-"):
            assert op["cost"] in paper.ABLATION_COSTS and t.method == "creds"
        if t.group.startswith("belief-"):
            f = float(t.group.split("-")[1][1:])
            assert mi["belief_spread_rate"] == pytest.approx(f * 0.075)
        assert mi.get("report_messages") or t.group.startswith("scal-")
    # peers' PO at peers PO runs on set 0, the paper's two at main runs on every centre set
    po = Counter(t.method for t in tasks if t.group == "homogeneous-PO-25")
    n_sets = len(paper.STUDY_SETS)
    assert po == {"baseline": 4 * n_sets, "creds": 4 * n_sets, "creds-exchange": 2, "cbba": 2}
    sets = {t.instance_name.split("-set")[1].split("-")[0] for t in tasks
            if t.group == "homogeneous-PO-25" and t.method == "creds"}
    assert sets == {str(s) for s in paper.STUDY_SETS}
    sweep_sets = {t.group.split("-")[1] for t in tasks if t.group.startswith("sweep-")}
    assert sweep_sets == {f"set{s}" for s in paper.CAL_SETS}


def _sweep_rows(best: dict[int, float], runs: int = 10) -> list[dict[str, Any]]:
    """FO sweep rows whose success matches the paper's exactly at ``best[set]`` and is 0 elsewhere."""
    pub = {(r["team"], r["n_fires"], r["method"]): r["success_rate"]
           for r in paper.published()["mission_indices"] if r["observability"] == "FO"}
    rows = []
    for s in paper.CAL_SETS:
        for rate in (0.06, 0.07, 0.08):
            for (team, n, m), sr in pub.items():
                k_ok = round(sr * runs / 100) if rate == best[s] else 0
                for k in range(runs):
                    rows.append({"instance_group": f"sweep-set{s}-r{rate:g}-{team}-{n}",
                                 "method": m, "seed": k, "instance_hash": f"{s}{rate}{team}{n}{k}",
                                 "ok": k < k_ok})
    return rows


def test_calibration_fits_on_one_set_and_reports_the_others_held_out() -> None:
    best = {11: 0.07, 12: 0.07, 13: 0.08}
    cal = paper.calibration(pd.DataFrame(_sweep_rows(best)), boot=50)
    assert cal["fit_set"] == 11 and cal["fit_rate"] == 0.07
    assert cal["best"] == best
    held = cal["held_out"].set_index("set")
    assert list(held.index) == [12, 13]
    assert held.loc[12, "RMS at fitted rate (pp)"] == pytest.approx(held.loc[12, "RMS at own best (pp)"])
    # set 13 at the fitted rate 0.07 has success 0 everywhere: RMS = sqrt(mean(paper^2)) (runs of 10)
    pub = [round(r["success_rate"] / 10) * 10 for r in paper.published()["mission_indices"]
           if r["observability"] == "FO"]
    exact = [r["success_rate"] for r in paper.published()["mission_indices"] if r["observability"] == "FO"]
    assert held.loc[13, "RMS at fitted rate (pp)"] == pytest.approx(math.sqrt(np.mean(np.square(exact))))
    assert held.loc[13, "RMS at own best (pp)"] == pytest.approx(
        math.sqrt(np.mean(np.square(np.array(pub) - np.array(exact)))))
    assert cal["boot_range"] == (0.07, 0.07)
    assert paper.calibration(pd.DataFrame({"instance_group": ["x"], "method": ["creds"],
                                           "seed": [0], "ok": [True]})) == {}


def _mission(group: str, method: str, k: int, ok: bool, ct: float = 600.0, fer: float = 1.0,
             h: str | None = None) -> dict[str, Any]:
    return {"instance_group": group, "method": method, "seed": k, "instance_hash": h or f"h{k}",
            "ok": ok, "success": ok, "completion_time": ct if ok else np.nan, "fer": fer,
            "status": "feasible", "n_fires": 25, "n_uavs": 5, "iterations": 5.0,
            "converged": True, "info": "{}", "kind": "mission"}


def test_paired_stats_count_discordant_pairs_on_the_same_missions() -> None:
    rows = []
    for k in range(12):
        rows.append(_mission("homogeneous-PO-25", "creds", k, ok=k < 10, ct=600.0 + k))
        # cbba saves 2 missions creds loses? no: creds-only 3 (k = 7, 8, 9), cbba-only 1 (k = 11)
        rows.append(_mission("homogeneous-PO-25", "cbba", k, ok=(k < 7) or k == 11, ct=660.0 + k))
    t = paper.paired_stats(pd.DataFrame(rows))
    r = t.iloc[0]
    assert (r["a"], r["b"], r["pairs"]) == ("cbba", "creds", 12)
    assert (r["b (a only)"], r["c (b only)"]) == (1, 3)
    assert r["p McNemar"] == pytest.approx(2 * (1 + 4) / 16)
    assert r["both ok"] == 7 and r["completion a-b median (min)"] == pytest.approx(1.0)
    assert r["p completion (Wilcoxon)"] < 0.05


def test_ablation_pairs_with_the_dpmc_rows_of_the_same_runs() -> None:
    rows = [_mission("heterogeneous-FO-25", "creds", k, ok=True) for k in range(6)]
    rows += [_mission("abl-slack-heterogeneous-FO-25", "creds", k, ok=k < 1) for k in range(4)]
    t = paper.ablation_table(pd.DataFrame(rows)).set_index("cost")
    assert t.loc["dpmc", "runs"] == 4  # restricted to the ablation's runs
    assert t.loc["slack", "success %"] == 25.0
    assert (t.loc["slack", "b (alone only)"], t.loc["slack", "c (dpmc only)"]) == (0, 3)
    assert t.loc["slack", "p McNemar"] == pytest.approx(0.25)


def test_sweep_and_belief_tables_with_wilson_intervals() -> None:
    rows = [_mission(f"sweep-set{s}-r0.07-homogeneous-20", "creds", k, ok=k % 2 == 0,
                     h=f"{s}-{k}") for s in paper.CAL_SETS for k in range(10)]
    sw = paper.sweep_table(pd.DataFrame(rows))
    assert len(sw) == 1
    r = sw.iloc[0]
    assert (r["runs"], r["sets"], r["success_pct"]) == (30, 3, 50.0)
    assert (r["ci95_low"], r["ci95_high"]) == pytest.approx(paper.wilson(15, 30))
    rows = [_mission(f"belief-f{f:g}-heterogeneous-25", "cbba", k, ok=f >= 1.0 or k < 2)
            for f in (0.8, 1.0) for k in range(5)]
    b = paper.belief_table(pd.DataFrame(rows)).set_index("factor")
    assert b.loc[0.8, "success_pct"] == 40.0 and b.loc[1.0, "success_pct"] == 100.0


def test_fer_claim_and_scalability_convergence_claim() -> None:
    ind = []
    for o in paper.OBS:
        for n in paper.FIRES:
            for m, fer in (("creds", 1.0), ("baseline", 1.1 if n < 25 else 0.9)):
                ind.append({"team": "heterogeneous", "obs": o, "n_fires": n, "method": m,
                            "fer_ours": fer})
    scal = pd.DataFrame({"speed": [20.0, 20.0, 20.0], "quench_rate": [20.0, 30.0, 30.0],
                         "ratio": [5.0, 8.0, 9.0], "failure_pct": [10.0, 0.0, 50.0],
                         "converged_pct": [100.0, 100.0, 70.0]})
    cl = paper.claims({"success": pd.DataFrame(), "convergence": pd.DataFrame(),
                       "indices": pd.DataFrame(ind), "scalability": scal}).set_index("claim (paper)")
    fer = cl.loc["CREDS has lower or equal FER than the baseline in all heterogeneous cases"]
    assert fer["holds here"] == "4/6" and "heterogeneous-FO-25: 1.00 vs 0.90" in fer["exceptions"]
    sc = cl.loc["docs/planner.md: DPMC (CREDS) converges in every scalability run"]
    assert sc["holds here"] == "1/2" and "70% at ratio 9" in sc["exceptions"]


def test_paired_table_of_the_study_pairs_missions_by_instance_and_seed():
    rows = []
    # 6 missions: exchange succeeds on 4, creds on 2 of them (both on 2); one unpaired mission
    outcomes = [(True, True), (True, True), (True, False), (True, False), (False, False),
                (False, False)]
    for k, (ex, cr) in enumerate(outcomes):
        for m, ok in (("creds-exchange", ex), ("creds", cr)):
            rows.append({"instance_group": "heterogeneous-PO-25", "instance_hash": f"h{k}",
                         "seed": k, "method": m, "success": ok})
    rows.append({"instance_group": "heterogeneous-PO-25", "instance_hash": "h9", "seed": 9,
                 "method": "creds", "success": False})
    t = paper.paired_table(pd.DataFrame(rows), "creds-exchange", "creds")
    assert len(t) == 1
    r = t.iloc[0]
    assert (r["pairs"], r["b"], r["c"]) == (6, 2, 0)
    assert r["p (exact McNemar)"] == mcnemar_exact(2, 0).p_value == 0.5
    assert r["creds-exchange success %"] == pytest.approx(400 / 6)
    assert r["creds success %"] == pytest.approx(200 / 6)
    assert paper.paired_table(pd.DataFrame(rows[:1]), "creds-exchange", "creds").empty


def test_a_new_section_is_one_entry_of_the_list(tmp_path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    """A section appended to the list gets its runs into the grid and its lines onto the page."""
    from analysis.campaign import make_task, run_campaign
    from analysis.paper import page, study
    from analysis.store import ResultsStore
    from instances import generators

    inst = generators.uniform(2, 3, seed=1)

    def tasks(s: paper.Study) -> list:  # type: ignore[type-arg]
        return [make_task(inst, "edf", kind="mission", seed=k, group="toy")
                for k in range(s.counts["toy"])]

    def write(p: paper.Page) -> list[str]:
        toy = p.df[p.df["instance_group"] == "toy"]
        p.csv(toy[["seed", "success"]], "paper_toy.csv")
        return ["## Toy", "", f"{len(toy)} toy missions", ""]

    toy = paper.Section("toy", write, tasks, lambda s: {"toy": 2})
    monkeypatch.setattr(study, "SECTIONS", (*paper.SECTIONS, toy))
    monkeypatch.setattr(page, "SECTIONS", (*paper.SECTIONS, toy))
    grid_tasks, counts = paper.grid(1, 0)
    assert counts["toy"] == 2
    mine = [t for t in grid_tasks if t.group == "toy"]
    assert len(mine) == 2
    db = tmp_path / "toy.db"
    with ResultsStore(db) as st:
        assert run_campaign(mine, st, jobs=1).failed == 0
    paths = paper.write_outputs(db, tmp_path / "out", verify=0)
    assert "## Toy\n\n2 toy missions" in paths["paper.md"].read_text()
    assert pd.read_csv(paths["paper_toy.csv"])["seed"].tolist() == [0, 1]
