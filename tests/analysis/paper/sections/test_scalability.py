"""The scalability section: missions, exact runs and static plans of the grid, the optimum beside the heuristics."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from analysis import paper
from analysis.campaign import run_campaign
from analysis.paper.sections.scalability import scalability_by_instance
from analysis.report import load
from analysis.store import ResultsStore
from exact import enumeration

#: A small grid: one configuration (20 m/s, 20 m^2/s), 5 and 10 fires, one run, at a spread
#: rate where not every fire can be saved, so the optimum and the heuristics differ.
GRID = {"ratios": (1, 2), "quench_rates": (20.0,), "speeds": (), "spread_rate": 0.2}


@pytest.fixture(scope="module")
def small_study(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A store with the small grid's missions, exact runs (``routes``) and static plans."""
    tasks = paper.scalability_tasks(1, **GRID)
    tasks += paper.scalability_exact_tasks(1, "routes", 30.0, **GRID)
    db = tmp_path_factory.mktemp("scal") / "s.db"
    with ResultsStore(db) as st:
        st.set_meta("paper_spread_rate", "0.2")
        s = run_campaign(tasks, st, jobs=1)
    assert s.failed == 0 and s.done == len(tasks)
    return db


def test_exact_tasks_are_static_solves_of_the_missions_instances() -> None:
    missions = paper.scalability_tasks(2, **GRID)
    extra = paper.scalability_exact_tasks(1, "routes", 60.0, **GRID)
    assert {t.method for t in missions} == set(paper.SCAL_METHODS)
    assert all(t.kind == "solve" for t in extra)
    exact = [t for t in extra if t.group.startswith("scal-exact-")]
    static = [t for t in extra if t.group.startswith("scal-static-")]
    assert len(exact) == 2 and len(static) == 2 * len(paper.SCAL_METHODS)
    assert all(t.method == "routes" and t.params["time_limit"] == 60.0 for t in exact)
    # the first run of each point, the very instances of its missions, with the missions' options
    run0 = {t.instance_hash: t for t in missions if t.seed == 0}
    assert {t.instance_hash for t in extra} == set(run0)
    for t in static:
        m = next(x for x in missions if x.instance_hash == t.instance_hash and x.method == t.method)
        assert t.params["options"] == m.params["options"] and t.seed == m.seed


def test_grid_adds_the_exact_runs_of_every_scalability_point_or_the_first_k() -> None:
    plain, counts = paper.grid(1, 2)
    assert "scalability exact" not in counts
    tasks, counts = paper.grid(1, 2, exact="routes", exact_time_limit=5.0)
    assert counts["scalability exact"] == 2
    exact = [t for t in tasks if t.group.startswith("scal-exact-")]
    points = 7 * len(paper.SCAL_RATIOS)  # (speed, quench rate) configurations x ratios
    assert len(exact) == 2 * points and {t.params["time_limit"] for t in exact} == {5.0}
    tasks, counts = paper.grid(1, 2, exact="routes", exact_scal_runs=1)
    assert counts["scalability exact"] == 1
    exact = [t for t in tasks if t.group.startswith("scal-exact-")]
    assert len(exact) == points and {t.instance_name for t in exact} <= {
        t.instance_name for t in plain if t.group.startswith("scal-v") and t.seed == 0}


def test_the_optimum_is_never_above_the_heuristics(small_study: Path) -> None:
    df = load(small_study)
    inst = scalability_by_instance(df)
    assert len(inst) == 2 and inst["exact_mitigated"].notna().all()
    assert (inst["exact_status"] == "optimal").all()
    for r in inst.itertuples():
        # the exact plan is never worse than the start heuristics' (CREDS and the baseline among
        # them), and its proven bound is at least what it found
        assert r.creds_plan <= r.exact_mitigated <= r.exact_bound <= r.n_fires
        assert r.baseline_plan <= r.exact_mitigated
        # under FO the mission executes the static plan: it succeeds when the plan saves all
        assert r.creds_ok == float(r.creds_plan == r.n_fires)
        assert r.baseline_ok == float(r.baseline_plan == r.n_fires)
    # on 5 fires the optimum is the enumeration oracle's
    five = inst[inst["n_fires"] == 5].iloc[0]
    from instances import Instance

    doc = next(t for t in paper.scalability_exact_tasks(1, "routes", 30.0, **GRID)
               if t.instance_hash == five["instance_hash"]).instance
    assert five["exact_mitigated"] == enumeration.solve(Instance.from_dict(doc)).figures["mitigated"]
    tab = paper.scalability_table(df)
    assert len(tab) == 2 and (tab["proven"] == tab["exact_instances"]).all()
    assert (tab["optimal_lost_pct"] == tab["optimal_lost_found_pct"]).all()  # all proven: no band
    for r in tab.itertuples():
        assert r.optimal_lost_pct <= min(r.creds_lost_pct, r.baseline_lost_pct) + 1e-9
        assert r.optimal_failure_pct <= min(r.failure_pct, r.baseline_failure_pct) + 1e-9
        g = inst[inst["ratio"] == r.ratio]
        assert r.optimal_lost_pct == pytest.approx(
            100.0 * float(((g["n_fires"] - g["exact_mitigated"]) / g["n_fires"]).mean()))
    # at this spread rate the heuristics lose fires the optimum saves
    assert (tab["creds_lost_pct"] > tab["optimal_lost_pct"]).any()


def test_page_names_the_counts_and_draws_the_optimum(small_study: Path, tmp_path: Path) -> None:
    paths = paper.write_outputs(small_study, tmp_path, command="test", verify=0)
    text = paths["paper.md"].read_text()
    sec = text[text.index("## Scalability"):]
    assert "proven on **2 of 2 instances**" in sec and "`routes` (time limit 30 s" in sec
    assert "Failure (%), CREDS / baseline / optimum:" in sec
    assert "Fires not saved (%), mean over the instances: CREDS / baseline / optimum:" in sec
    assert "| 20 | 20 | 1/1 | 1/1 |" in sec  # proven / solved per point
    assert "best any planner could achieve" in sec
    csv = pd.read_csv(tmp_path / "paper_scalability.csv")
    assert {"proven", "exact_instances", "optimal_lost_pct", "optimal_failure_pct",
            "creds_lost_pct", "baseline_failure_pct"} <= set(csv.columns)
    assert (tmp_path / "paper_scalability.png").stat().st_size > 0


def _rows(bound: float | None, status: str) -> list[dict[str, object]]:
    """A fake store's rows of one 10-fire instance: CREDS' and the baseline's mission and plan, an exact run."""
    base = {"instance_hash": "h", "n_fires": 10, "n_uavs": 5, "converged": 1, "runtime_s": 1.0,
            "status": "ok", "bound_mitigated": np.nan, "time_limit": np.nan}
    return [{**base, "instance_group": "scal-v20-q20", "kind": "mission", "method": "creds",
             "ok": False, "mitigated": 3},
            {**base, "instance_group": "scal-v20-q20", "kind": "mission", "method": "baseline",
             "ok": False, "mitigated": 2},
            {**base, "instance_group": "scal-static-v20-q20", "kind": "solve", "method": "creds",
             "ok": False, "mitigated": 6},
            {**base, "instance_group": "scal-static-v20-q20", "kind": "solve", "method": "baseline",
             "ok": False, "mitigated": 5},
            {**base, "instance_group": "scal-exact-v20-q20", "kind": "solve", "method": "routes",
             "ok": False, "mitigated": 7, "status": status, "bound_mitigated": bound,
             "time_limit": 60.0}]


def test_an_unproven_count_counts_with_its_bound() -> None:
    tab = paper.scalability_table(pd.DataFrame(_rows(9.5, "time_limit")))
    r = tab.iloc[0]
    assert r["proven"] == 0 and r["exact_instances"] == 1
    # the bound (9 fires) gives the least failure possible, the best plan found (7) the band's top
    assert r["optimal_lost_pct"] == pytest.approx(10.0)
    assert r["optimal_lost_found_pct"] == pytest.approx(30.0)
    assert r["optimal_failure_pct"] == r["optimal_failure_found_pct"] == 100.0
    # the heuristics' fires not saved come from their static plans, not the stopped missions
    assert r["creds_lost_pct"] == pytest.approx(40.0) and r["baseline_lost_pct"] == pytest.approx(50.0)
    assert r["failure_pct"] == r["baseline_failure_pct"] == 100.0
    cells = paper.sections.scalability._cells(
        tab, ["creds_lost_pct", "baseline_lost_pct"], "optimal_lost_pct")
    assert cells.iloc[0]["ratio 2"] == "40 / 50 / 10-30"
    # no bound stored: the trivial one (every fire), and a proven run has no band
    assert paper.scalability_table(pd.DataFrame(_rows(None, "time_limit"))).iloc[0][
        "optimal_lost_pct"] == 0.0
    done = paper.scalability_table(pd.DataFrame(_rows(7.0, "optimal"))).iloc[0]
    assert done["proven"] == 1 and done["optimal_lost_pct"] == done["optimal_lost_found_pct"] == 30.0


def test_without_exact_runs_the_table_has_no_optimum_columns() -> None:
    rows = [r for r in _rows(9.0, "optimal") if r["instance_group"] == "scal-v20-q20"]
    tab = paper.scalability_table(pd.DataFrame(rows))
    assert list(tab.columns) == ["speed", "quench_rate", "ratio", "runs", "failure_pct",
                                 "converged_pct", "baseline_runs", "baseline_failure_pct"]
    creds_only = paper.scalability_table(pd.DataFrame(rows[:1]))
    assert "baseline_failure_pct" not in creds_only and creds_only.iloc[0]["failure_pct"] == 100.0


def test_page_of_a_partly_solved_grid_states_the_bound_and_the_subset(tmp_path: Path) -> None:
    from analysis.paper.section import Page
    from analysis.paper.sections import scalability

    second = [{**r, "instance_hash": "h2"} for r in _rows(9.0, "optimal")
              if r["instance_group"] == "scal-v20-q20"]  # a second run: missions only
    page = Page(pd.DataFrame(_rows(9.5, "time_limit") + second), tmp_path, db=tmp_path / "x.db",
                meta={})
    text = "\n".join(scalability.write(page))
    assert "proven on **0 of 1 instances**" in text and "`routes` (time limit 60 s" in text
    assert "over the solved instances only" in text
    assert "| 20 | 20 | 100 / 100 / 100 |" in text  # failure: CREDS / baseline / optimum
    assert "| 20 | 20 | 40 / 50 / 10-30 |" in text  # fires not saved, the optimum's band
    assert "| 20 | 20 | 0/1 |" in text
    assert (tmp_path / "paper_scalability.png").stat().st_size > 0


def test_cli_passes_exact_scal_runs_and_quotes_it(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                  monkeypatch: pytest.MonkeyPatch) -> None:
    from tests.analysis.cli_helpers import one_line_error, run_cli

    got: dict[str, object] = {}
    monkeypatch.setattr(paper, "run_study", lambda db, **kw: got.update(kw) or {
        "run_now": 0, "already_stored": 0, "failed": 0, "elapsed_s": 0.0})
    monkeypatch.setattr(paper, "write_outputs", lambda db, out, **kw: got.update(command=kw["command"]) or {})
    code, _, err = run_cli(["paper", "--runs", "2", "--scal-runs", "4", "--out", str(tmp_path),
                            "--exact", "routes", "--exact-scal-runs", "3", "--no-progress"], capsys)
    assert code == 0, err
    assert got["exact_scal_runs"] == 3 and got["exact"] == "routes"
    assert "--exact routes --exact-time-limit 60 --exact-scal-runs 3" in str(got["command"])
    code, _, err = run_cli(["paper", "--out", str(tmp_path), "--exact-scal-runs", "-1"], capsys)
    assert code == 2 and "--exact-scal-runs" in err
    one_line_error(err)
