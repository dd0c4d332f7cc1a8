"""The paper claims table: each claim computed with the definition docs/planner.md states."""

from __future__ import annotations

import math
from pathlib import Path

import pandas as pd

from analysis import paper
from analysis.campaign import run_campaign
from analysis.report import load
from analysis.store import ResultsStore


def _missions(team: str, method: str, its: list[tuple[float, bool]]) -> list[dict[str, object]]:
    return [{"instance_group": f"{team}-FO-15", "method": method, "kind": "mission",
             "status": "feasible", "ok": True, "success": True, "n_fires": 15, "n_uavs": 5,
             "completion_time": 600.0, "quench_time": 900.0, "fer": 1.0,
             "iterations": it, "converged": conv} for it, conv in its]


def test_iterations_claim_uses_the_converged_runs_only() -> None:
    """A baseline run stopped at the cap (45 iterations) must not inflate the baseline's mean."""
    rows = []
    for team in paper.TEAMS:
        rows += _missions(team, "creds", [(10.0, True)] * 3)
        rows += _missions(team, "baseline", [(10.0, True), (10.0, True), (45.0, False)])
    tabs = paper.tables(pd.DataFrame(rows))
    cv = tabs["convergence"].set_index(["team", "method"])
    for team in paper.TEAMS:
        b = cv.loc[(team, "baseline")]
        assert b["iterations_ours"] == 10.0  # over the 2 converged runs
        assert math.isclose(b["iterations_ours_all"], 65.0 / 3)  # every run, for comparison
        assert b["converged_runs"] == 2
        assert math.isclose(b["convergence_ours"], 200.0 / 3)
    cl = paper.claims(tabs).set_index("claim (paper)")
    it = cl.loc["the baseline needs at least 20% more iterations than CREDS"]
    assert it["holds here"] == "0/2"  # over all runs (+117 %) it would read 2/2
    assert "converged" in it["how computed"] and "cap" in it["how computed"]
    assert cl["how computed"].str.len().gt(0).all()


def test_small_run_convergence_table_follows_the_stated_definition(tmp_path: Path) -> None:
    tasks = [t for t in paper.study_tasks(1, fires=(15,)) if t.params["observability"] == "full"]
    db = tmp_path / "p.db"
    with ResultsStore(db) as st:
        assert run_campaign(tasks, st, jobs=1).failed == 0
    df = load(db)
    tabs = paper.tables(df)
    for r in tabs["convergence"].itertuples():
        g = df[(df["instance_group"] == f"{r.team}-FO-15") & (df["method"] == r.method)]
        conv = g[g["converged"].fillna(False).astype(bool)]
        want = conv["iterations"].mean() if len(conv) else math.nan
        assert (math.isnan(want) and math.isnan(r.iterations_ours)) or math.isclose(r.iterations_ours, want)
        assert math.isclose(r.iterations_ours_all, g["iterations"].mean())
    paths = paper.write_outputs(db, tmp_path / "out", verify=0)
    text = paths["paper.md"].read_text()
    assert "how computed" in text and "mean over the `converged_runs` only" in text
    claims = pd.read_csv(paths["paper_claims.csv"])
    assert "how computed" in claims.columns
