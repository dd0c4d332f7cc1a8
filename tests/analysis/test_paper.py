"""The paper study: published numbers, a one-run study beside them, the scalability table."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from analysis import paper, registry
from analysis.campaign import run_campaign
from analysis.report import load
from analysis.store import ResultsStore
from instances import generators

needs = pytest.mark.skipif(not (registry.available("creds") and registry.available("baseline")),
                           reason="needs creds and baseline")


def test_published_numbers_transcribed() -> None:
    pub = paper.published()
    assert "tab_SRresults" in pub["source"]
    idx = {(r["team"], r["observability"], r["n_fires"], r["method"]): r for r in pub["mission_indices"]}
    assert len(idx) == 24 and len(pub["convergence"]) == 12
    # spot checks against the LaTeX tables
    assert idx[("heterogeneous", "PO", 25, "creds")]["success_rate"] == 84
    assert idx[("homogeneous", "FO", 25, "baseline")]["success_rate"] == 78
    assert idx[("homogeneous", "FO", 15, "creds")]["completion_time_min"] == {
        "mean": 4.55, "std": 1.23, "includes_failures": False}
    assert idx[("heterogeneous", "FO", 25, "baseline")]["quench_time_min"]["mean"] == 233.15
    assert idx[("heterogeneous", "FO", 25, "baseline")]["quench_time_min"]["includes_failures"]
    conv = {(r["team"], r["n_fires"], r["method"]): r for r in pub["convergence"]}
    assert conv[("heterogeneous", 25, "baseline")]["convergence_rate"] == 78
    assert conv[("heterogeneous", 25, "creds")]["mean_iterations"] == 10.80


@needs
def test_small_study_tables_beside_paper(tmp_path: Path) -> None:
    tasks = paper.study_tasks(2, fires=(15,))
    tasks += paper.scalability_tasks(1, ratios=(1, 2), quench_rates=(20.0, 30.0), speeds=(30.0,))
    assert len({t.key for t in tasks}) == len(tasks)
    db = tmp_path / "p.db"
    with ResultsStore(db) as st:
        st.set_meta("paper_spread_rate", "0.07")
        s = run_campaign(tasks, st, jobs=2)
    assert s.failed == 0 and s.done == len(tasks)
    df = load(db)
    t = paper.tables(df)
    succ = t["success"]
    assert len(succ) == 2 * 2 * 2  # teams x obs x methods at 15 fires
    assert (succ["runs"] == 2).all()
    for r in succ.itertuples():
        assert math.isclose(r.diff, r.success_ours - r.success_paper)
        g = df[(df["instance_group"] == f"{r.team}-{r.obs}-15") & (df["method"] == r.method)]
        assert math.isclose(r.success_ours, 100.0 * g["success"].astype(bool).mean())
    ind = t["indices"]
    for r in ind.itertuples():
        g = df[(df["instance_group"] == f"{r.team}-{r.obs}-15") & (df["method"] == r.method)
               & df["success"].astype(bool)]
        if len(g):
            assert math.isclose(r.completion_time_ours, g["completion_time"].mean() / 60.0)
            assert math.isclose(r.fer_ours, g["fer"].mean())
    assert set(t["convergence"]["obs"]) == {"FO"}
    sc = t["scalability"]
    assert set(zip(sc["speed"], sc["quench_rate"], strict=True)) == {(20.0, 20.0), (20.0, 30.0), (30.0, 20.0)}
    assert set(sc["ratio"]) == {1.0, 2.0}
    paths = paper.write_outputs(db, tmp_path / "out", command="test")
    text = paths["paper.md"].read_text()
    assert "0.07 m/s" in text and "tab_SRresults" in text and "Machine:" in text
    assert "20 random stored missions rerun: 20 checked, 0 mismatches" in text
    for name in ("paper_success.csv", "paper_indices.csv", "paper_convergence.csv",
                 "paper_scalability.png", "paper_box_homogeneous.png"):
        assert (tmp_path / "out" / name).stat().st_size > 0
    assert len(pd.read_csv(tmp_path / "out" / "paper_success.csv")) == 8


def test_paper_cli_refuses_a_foreign_db(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from analysis.cli import main

    (tmp_path / "x.db").write_text("nope" * 50)
    assert main(["paper", "--runs", "1", "--out", str(tmp_path), "--db", str(tmp_path / "x.db"),
                 "--no-run"]) == 2
    assert "not a results store" in capsys.readouterr().err


def test_wilson_interval() -> None:
    lo, hi = paper.wilson(20, 20)
    assert hi == 100.0 and 83.0 < lo < 84.5  # 95% Wilson lower bound for 20/20 is 83.9%
    lo, hi = paper.wilson(50, 100)
    assert lo == pytest.approx(40.38, abs=0.05) and hi == pytest.approx(59.62, abs=0.05)
    assert all(math.isnan(x) for x in paper.wilson(0, 0))


def test_claims_logic_on_synthetic_tables() -> None:
    rows = []
    for team in paper.TEAMS:
        for obs in paper.OBS:
            for n in paper.FIRES:
                for m in paper.METHODS:
                    sr = 100.0 if n < 25 else (90.0 if m == "creds" else 80.0)
                    rows.append({"team": team, "obs": obs, "n_fires": n, "method": m,
                                 "success_ours": sr, "runs": 400})
    rows[-1]["success_ours"] = 70.0  # heterogeneous-PO-25 creds below its baseline
    conv = pd.DataFrame([{"team": "homogeneous", "n_fires": 15, "method": "creds", "convergence_ours": 100.0,
                          "iterations_ours": 10.0},
                         {"team": "homogeneous", "n_fires": 15, "method": "baseline", "convergence_ours": 90.0,
                          "iterations_ours": 11.0}])
    scal = pd.DataFrame({"speed": [20.0, 20.0, 30.0], "quench_rate": [20.0, 30.0, 20.0],
                         "ratio": [5.0, 5.0, 5.0], "failure_pct": [50.0, 10.0, 40.0]})
    cl = paper.claims({"success": pd.DataFrame(rows), "convergence": conv, "scalability": scal})
    got = dict(zip(cl["claim (paper)"], cl["holds here"], strict=True))
    assert got["CREDS succeeds in 100% of missions up to 4 fires per UAV (15, 20 fires)"] == "8/8"
    assert got["CREDS >= baseline success at 25 fires"] == "3/4"
    assert got["heterogeneous >= homogeneous team for CREDS at 25 fires"] == "1/2"
    assert got["the baseline needs at least 20% more iterations than CREDS"] == "0/1"
    assert got["raising the quench rate lowers failures more than raising the speed"] == "1/1"
    # the paper's +21 / +17 / +13: our +10 (FO), -10 (PO), -20 (team) with 400 runs per cell:
    # intervals of about +-6 pp exclude all three
    gains = ("the success gains of +21 (FO) and +17 (PO) points over the baseline and +13 of "
             "the heterogeneous team (25 fires)")
    assert got[gains] == "0/3"
    assert got["the homogeneous baseline does better under PO than under FO at 20 fires"] == "0/1"


def test_scenario_zscores_by_hand() -> None:
    paper_cell = {"success_rate": 90, "completion_time_min": {"mean": 5.0, "std": 2.0,
                                                              "includes_failures": False},
                  "quench_time_min": {"mean": 9.0, "std": 1.0, "includes_failures": True}}
    ours = paper.cell_figures([True] * 90 + [False] * 10, [5.0, 7.0] * 45, [1.0] * 90)
    z = paper.scenario_zscores(ours, paper_cell)
    assert z["success"] == pytest.approx(0.0)
    # completion: mean 6, sd of [5, 7]*45 (ddof 1), n 90; se = sqrt(sd^2/90 + 4/100)
    sd = float(np.std([5.0, 7.0] * 45, ddof=1))
    assert z["completion"] == pytest.approx((6.0 - 5.0) / math.sqrt(sd**2 / 90 + 4.0 / 100))
    assert "quench" not in z  # the paper's mean includes failures: not comparable
    # success 80 of 100 against 90 of 100: pooled p = 0.85
    low = paper.cell_figures([True] * 80 + [False] * 20, [5.0] * 80, [1.0] * 80)
    se = math.sqrt(0.85 * 0.15 / 100 + 0.85 * 0.15 / 100)
    assert paper.scenario_zscores(low, paper_cell)["success"] == pytest.approx(-0.1 / se)


def test_scenario_tasks_leave_the_preset_to_the_main_study() -> None:
    tasks = paper.scenario_tasks(1)
    groups = {t.group for t in tasks}
    assert not any(g.startswith(f"scen-r{generators.PAPER_SPREAD_RATE:g}-uniform-")
                   for g in groups)
    assert len(tasks) == (len(paper.SCENARIO_RATES) * len(paper.SCENARIO_LAYOUTS) - 1) * 12
    assert len({t.key for t in tasks}) == len(tasks)


def test_deadlock_claims_pair_the_variant_with_the_paper_settings() -> None:
    rows = []
    for k in range(4):
        common = {"kind": "mission", "instance_hash": f"h{k}", "seed": k,
                  "instance_name": f"paper-homo-5x20-set0-run{k}"}
        rows.append({**common, "instance_group": "homogeneous-FO-20", "method": "baseline",
                     "ok": k != 3, "converged": True})
        rows.append({**common, "instance_group": "dl-noremoval-homogeneous-20",
                     "method": "baseline", "ok": k < 2, "converged": False})
    # another set's run of the same group is not a pair
    rows.append({"kind": "mission", "instance_hash": "h9", "seed": 0, "ok": False,
                 "instance_name": "paper-homo-5x20-set2-run0", "converged": True,
                 "instance_group": "homogeneous-FO-20", "method": "baseline"})
    (got,) = paper.deadlock_claims(pd.DataFrame(rows))
    assert got["pairs"] == 4 and got["variant"] == "noremoval"
    assert got["success paper settings %"] == 75.0 and got["success variant %"] == 50.0
    assert got["paper only"] == 1 and got["variant only"] == 0  # run 2 saved only with removal
    assert got["converged paper settings %"] == 100.0 and got["converged variant %"] == 0.0
    cl = paper.claims({"success": pd.DataFrame(), "convergence": pd.DataFrame(),
                       "scalability": pd.DataFrame()}, None, [got])
    assert dict(zip(cl["claim (paper)"], cl["holds here"], strict=True))[
        "deadlock removal raises the baseline's success"] == "1/1"
