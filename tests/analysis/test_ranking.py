"""Ranking views: performance profiles, primal integral, success by axis, paired tests, the report."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import pandas as pd
import pytest

from analysis.axes import by_axis, derive_axes, instance_axes
from analysis.primal import primal_gap, primal_integral, primal_runs, primal_steps
from analysis.ranking import (
    best_known,
    paired_tests,
    profile_summary,
    run_measures,
    time_profile,
    value_profile,
)
from analysis.stats import wilson
from instances import generators


def _run(method: str, inst: str, mitigated: int, area: float, runtime: float, seed: int = 0,
         **kw: Any) -> dict[str, Any]:
    row = {"method": method, "instance_hash": inst, "instance_name": inst, "objective": "area",
           "kind": "solve", "status": "feasible", "seed": seed, "mitigated": mitigated,
           "area": area, "runtime_s": runtime, "n_uavs": 1, "n_fires": 3,
           "success": mitigated == 3, "method_kind": "heuristic"}
    row.update(kw)
    return row


#: Two methods, three shared instances (and one only A ran), one seed each.
#: i1: both reach the best (100), A twice as fast; i2: B reaches 100, A is 10 % above;
#: i3: B mitigates 3 fires at area 200, A only 2 (fewer fires: never within any gap).
FRAME = [_run("A", "i1", 3, 100.0, 1.0), _run("B", "i1", 3, 100.0, 2.0),
         _run("A", "i2", 3, 110.0, 1.0), _run("B", "i2", 3, 100.0, 4.0),
         _run("A", "i3", 2, 50.0, 0.5), _run("B", "i3", 3, 200.0, 8.0),
         _run("A", "i4", 3, 10.0, 0.1)]


def _at(profile: pd.DataFrame, method: str, col: str, x: float) -> float:
    p = profile[(profile["method"] == method) & (profile[col] <= x)].sort_values(col)
    return float(p["share"].iloc[-1])


def test_time_profile_by_hand() -> None:
    runs = run_measures(pd.DataFrame(FRAME))
    solved = runs.set_index(["method", "instance_hash"])["solved"]
    assert solved[("A", "i1")] and not solved[("A", "i2")] and not solved[("A", "i3")]
    assert solved[("B", "i1")] and solved[("B", "i2")] and solved[("B", "i3")]
    tp = time_profile(runs)
    assert set(tp["instances"]) == {3}  # i4: only A ran it
    assert _at(tp, "A", "tau", 1.0) == pytest.approx(1 / 3)
    assert _at(tp, "A", "tau", 1e9) == pytest.approx(1 / 3)   # unsolved: infinite ratio
    assert _at(tp, "B", "tau", 1.0) == pytest.approx(2 / 3)   # fastest solver of i2 and i3
    assert _at(tp, "B", "tau", 1.999) == pytest.approx(2 / 3)
    assert _at(tp, "B", "tau", 2.0) == pytest.approx(1.0)     # i1: 2 s against A's 1 s
    assert tp.loc[tp["tau"] == 2.0, "log2_tau"].iloc[0] == pytest.approx(1.0)


def test_value_profile_by_hand() -> None:
    vp = value_profile(run_measures(pd.DataFrame(FRAME)))
    assert _at(vp, "A", "gap", 0.0) == pytest.approx(1 / 3)
    assert _at(vp, "A", "gap", 0.0999) == pytest.approx(1 / 3)
    assert _at(vp, "A", "gap", 0.1) == pytest.approx(2 / 3)
    assert vp[vp["method"] == "A"]["share"].max() == pytest.approx(2 / 3)  # i3: fewer fires
    assert _at(vp, "B", "gap", 0.0) == pytest.approx(1.0)
    summ = profile_summary(time_profile(run_measures(pd.DataFrame(FRAME))), vp).set_index("method")
    assert summ.loc["B", "solved %"] == pytest.approx(100.0)
    assert summ.loc["A", "within 10 %"] == pytest.approx(200 / 3)
    assert summ.loc["A", "within 1 %"] == pytest.approx(100 / 3)


def test_profiles_average_seeds_tolerance_and_time_floor() -> None:
    rows = [*FRAME,
            _run("A", "i1", 3, 100.0 * (1 + 1e-7), 1.0, seed=1),   # within the tolerance: solved
            _run("A", "i2", 3, 100.0, 0.0, seed=1)]                 # solved at 0 s: counts as 1 ms
    runs = run_measures(pd.DataFrame(rows))
    assert runs[(runs["method"] == "A") & (runs["seed"] == 1)]["solved"].all()
    tp = time_profile(runs)
    # i1: both seeds of A at ratio 1 (1/3); i2: seed 1 fastest (1/2 of 1/3), seed 0 unsolved
    assert _at(tp, "A", "tau", 1.0) == pytest.approx(1 / 3 + 1 / 6)
    # B on i2 (4 s) against A's 1 ms floor: ratio 4000
    assert _at(tp, "B", "tau", 3999.0) == pytest.approx(2 / 3)
    assert _at(tp, "B", "tau", 4000.5) == pytest.approx(1.0)


def test_best_known_uses_the_proven_reference() -> None:
    rows = [_run("A", "i1", 3, 120.0, 1.0, opt_mitigated=3.0, opt_value=100.0),
            _run("B", "i1", 3, 130.0, 1.0, opt_mitigated=3.0, opt_value=100.0)]
    best = best_known(pd.DataFrame(rows)).loc[("i1", "area")]
    assert best["best_figure"] == 100.0 and bool(best["proven"])
    assert run_measures(pd.DataFrame(rows))["gap"].tolist() == pytest.approx([0.2, 0.3])


def test_one_method_has_no_profile() -> None:
    runs = run_measures(pd.DataFrame([r for r in FRAME if r["method"] == "A"]))
    assert time_profile(runs).empty and value_profile(runs).empty
    assert paired_tests(pd.DataFrame([r for r in FRAME if r["method"] == "A"])).empty


# -- primal integral -------------------------------------------------------------------------

HISTORY = [{"t": 0.5, "kind": "bound", "mitigated": 3, "area": 50.0},
           {"t": 1.0, "kind": "incumbent", "mitigated": 2, "area": 20.0},     # fewer fires: gap 1
           {"t": 2.0, "kind": "incumbent", "mitigated": 3, "area": 150.0},    # 50 / 150 = 1/3
           {"t": 4.0, "kind": "incumbent", "mitigated": 3, "area": 100.0}]    # at the best: 0


def test_primal_integral_of_a_step_history_by_hand() -> None:
    times, gaps = primal_steps(HISTORY, "area", 3.0, 100.0)
    assert times.tolist() == [0.0, 2.0, 4.0]
    assert gaps.tolist() == pytest.approx([1.0, 1 / 3, 0.0])
    # 1 on [0, 2), 1/3 on [2, 4), 0 on [4, 10]
    assert primal_integral(times, gaps, 10.0) == pytest.approx(2.0 + 2.0 / 3.0)
    assert primal_integral(times, gaps, 3.0) == pytest.approx(2.0 + 1.0 / 3.0)
    assert primal_gap(3, 0.0, 3.0, 0.0) == 0.0 and primal_gap(2, 0.0, 3.0, 10.0) == 1.0
    assert primal_gap(3, 400.0, 3.0, 100.0) == pytest.approx(0.75)


def test_primal_runs_use_the_time_limit_and_name_runs_without_history() -> None:
    info = json.dumps({"runner": {"history": HISTORY}})
    rows = [_run("routes", "i1", 3, 100.0, 5.0, method_kind="exact", status="optimal", info=info,
                 time_limit=10.0),
            # no time limit: the horizon is the runtime; its own plan arrives at the end (6 s)
            _run("routes", "i2", 3, 100.0, 6.0, method_kind="exact", status="optimal",
                 info=json.dumps({"runner": {"history": []}}), time_limit=math.nan),
            _run("milp", "i1", 3, 100.0, 1.0, method_kind="exact", status="optimal", info="{}",
                 time_limit=10.0),
            _run("edf", "i1", 3, 150.0, 0.01)]
    runs, left = primal_runs(pd.DataFrame(rows))
    assert left == ["milp"]
    got = runs.set_index("instance_hash")
    assert got.loc["i1", "primal_integral"] == pytest.approx(2.0 + 2.0 / 3.0)
    assert got.loc["i1", "horizon_s"] == 10.0 and got.loc["i1", "first_incumbent_s"] == 2.0
    assert got.loc["i2", "primal_integral"] == pytest.approx(6.0)
    assert got.loc["i2", "primal_integral_norm"] == pytest.approx(1.0)


# -- axes ------------------------------------------------------------------------------------


def test_axes_derived_without_meta_axes() -> None:
    hom = generators.uniform(2, 7, seed=1)
    het = generators.popup(3, 8, seed=2, speed=[20.0, 26.0, 16.0], quench_rate=[20.0, 26.0, 16.0])
    assert "axes" not in hom.meta
    a = derive_axes(hom.to_dict())
    assert a == {"team": "homogeneous", "n_uavs": 2, "fires_per_uav": 4, "ignition": "zero"}
    b = derive_axes(het.to_dict())
    assert b["team"] == "heterogeneous" and b["ignition"] == "popup" and b["fires_per_uav"] == 3
    doc = dict(hom.to_dict(), meta={"axes": {"team": "mixed", "layout": "clustered"}})
    assert derive_axes(doc) == {"team": "mixed", "n_uavs": 2, "fires_per_uav": 4, "ignition": "zero",
                                "layout": "clustered"}
    df = pd.DataFrame([{"instance_hash": "h1", "n_uavs": 2, "n_fires": 7},
                       {"instance_hash": "h2", "n_uavs": 5, "n_fires": 25}])
    ax = instance_axes(df, {"h1": hom.to_dict()})
    assert ax.loc["h1", "axes_source"] == "derived" and ax.loc["h2", "axes_source"] == "sizes"
    assert ax.loc["h2", "fires_per_uav"] == 5 and pd.isna(ax.loc["h2", "team"])


def test_by_axis_wilson_and_optimum_columns() -> None:
    rows = [_run("A", f"h{k % 2}", 3 if k < 7 else 2, 100.0 + k, 1.0, seed=k) for k in range(10)]
    df = pd.DataFrame(rows).assign(ok=lambda d: d["success"].astype(bool))
    df["gap_opt_missed"] = [0.0] * 7 + [1.0] * 3
    df["gap_opt_rel"] = [0.1] * 7 + [math.nan] * 3
    docs = {"h0": {"uavs": [{"speed": 20, "quench_rate": 20}], "fires": [{"ignition_time": 0}] * 3},
            "h1": {"uavs": [{"speed": 20, "quench_rate": 20}], "fires": [{"ignition_time": 0}] * 3}}
    t = by_axis(df, instance_axes(df, docs))
    team = t[t["axis"] == "team"].iloc[0]
    assert team["value"] == "homogeneous" and team["runs"] == 10 and team["successes"] == 7
    assert team["success_pct"] == pytest.approx(70.0)
    assert (team["wilson_lo_pct"], team["wilson_hi_pct"]) == pytest.approx(wilson(7, 10))
    assert team["wilson_lo_pct"] == pytest.approx(39.68, abs=0.01)
    assert team["wilson_hi_pct"] == pytest.approx(89.22, abs=0.01)
    assert team["opt_runs"] == 10 and team["opt_count_pct"] == pytest.approx(70.0)
    assert team["opt_gap_mean_pct"] == pytest.approx(10.0)


# -- paired tests ----------------------------------------------------------------------------


def test_paired_tests_mcnemar_wilcoxon_holm() -> None:
    rows = []
    for k in range(6):
        rows.append(_run("A", f"i{k}", 3, 100.0 + k, 1.0))
        rows.append(_run("B", f"i{k}", 3 if k == 0 else 2, 120.0 + 2 * k, 1.0))
        rows.append(_run("C", f"i{k}", 3, 90.0 + 2 * k, 1.0))  # A - C = 10 - k: distinct, positive
    df = pd.DataFrame(rows).assign(ok=lambda d: d["success"].astype(bool))
    t = paired_tests(df).set_index(["a", "b"])
    ab = t.loc[("A", "B")]
    assert ab["instances"] == 6 and ab["a only"] == 5 and ab["b only"] == 0
    assert ab["p McNemar"] == pytest.approx(0.0625)  # 2 / 2^5
    assert ab["same count"] == 1                       # only i0: both mitigate 3
    ac = t.loc[("A", "C")]
    assert ac["same count"] == 6 and ac["median a-b"] == pytest.approx(7.5)
    assert ac["p Wilcoxon"] == pytest.approx(0.03125)  # all six differences of one sign: 2 / 2^6
    assert t["p Wilcoxon"].notna().all()
    assert ac["p Wilcoxon (Holm)"] == pytest.approx(3 * 0.03125)  # smallest of a family of 3
    assert ab["p McNemar (Holm)"] == pytest.approx(min(1.0, 3 * 0.0625))


# -- the report ------------------------------------------------------------------------------

VIEWS = ("profile_time.csv", "profile_value.csv", "profile_runs.csv", "primal_integral.csv",
         "primal_integral_runs.csv", "by_axis.csv", "paired_tests.csv")
PLOTS = ("profile_time.png", "profile_value.png", "primal_integral.png", "by_axis.png")


@pytest.fixture(scope="module")
def small_db(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """4 tiny instances (one with pop-up fires): edf and greedy, and enumerate with a time limit."""
    from analysis.campaign import build_tasks, run_campaign
    from analysis.store import ResultsStore

    db = tmp_path_factory.mktemp("rank") / "r.db"
    insts = [generators.uniform(2, 4, seed=s, spread_rate=0.2, name=f"u{s}") for s in range(3)]
    insts.append(generators.popup(2, 4, 7, name="p7"))
    pairs = [(i, "g") for i in insts]
    tasks = build_tasks(pairs, ["edf", "greedy"], [0]) + build_tasks(pairs, ["enumerate"], [0],
                                                                     time_limit=5.0)
    with ResultsStore(db) as st:
        run_campaign(tasks, st, jobs=1)
    return db


def test_report_writes_and_names_the_ranking_views(small_db: Path, tmp_path: Path) -> None:
    from analysis.cli import main

    out = tmp_path / "rep"
    assert main(["report", "--db", str(small_db), "--out", str(out)]) == 0
    text = (out / "report.md").read_text()
    assert "## Ranking" in text
    for name in (*VIEWS, *PLOTS):
        assert (out / name).stat().st_size > 0, name
        assert f"`{name}`" in text, name
    assert "Skipped" not in text
    prim = pd.read_csv(out / "primal_integral.csv")
    assert prim["setting"].tolist() == ["enumerate"] and (prim["primal_integral_mean"] > 0).all()
    # the exact method solves every instance: its time-profile share reaches 1
    tp = pd.read_csv(out / "profile_time.csv")
    assert tp[tp["setting"] == "enumerate"]["share"].max() == pytest.approx(1.0)
    axes = pd.read_csv(out / "by_axis.csv")
    assert {"team", "ignition", "fires_per_uav"} <= set(axes["axis"])
    assert set(axes.loc[axes["axis"] == "ignition", "value"]) == {"popup", "zero"}
    assert len(pd.read_csv(out / "paired_tests.csv")) == 3


def test_report_without_plots_and_with_one_method(small_db: Path, tmp_path: Path) -> None:
    from analysis.report import write_report
    from analysis.store import ResultsStore

    paths = write_report(small_db, tmp_path / "np", plots=False)
    for name in VIEWS:
        assert name in paths and paths[name].is_file()
    assert not list((tmp_path / "np").glob("*.png"))
    # one method, no exact run: every view but the axes is skipped with a line
    one = tmp_path / "one.db"
    with ResultsStore(small_db, readonly=True) as src, ResultsStore(one) as dst:
        dst.add_many(r for r in src.rows() if r["method"] == "edf")
    text = write_report(one, tmp_path / "one")["report.md"].read_text()
    assert text.count("- Skipped:") == 3
    assert (tmp_path / "one" / "by_axis.png").is_file()
    assert not (tmp_path / "one" / "profile_time.png").exists()


def test_missions_only_skip_the_solve_views(tmp_path: Path) -> None:
    from analysis.campaign import make_task, run_task
    from analysis.gaps import with_gaps
    from analysis.ranking_report import write_ranking
    from analysis.report import prepare, setting_labels
    from analysis.store import rows_frame

    insts = [generators.uniform(2, 4, seed=s, spread_rate=0.2) for s in range(2)]
    rows = [run_task(make_task(i, m, kind="mission")) for i in insts for m in ("edf", "greedy")]
    df = with_gaps(prepare(rows_frame(rows)))
    lines, paths = write_ranking(df.assign(setting=setting_labels(df)), tmp_path, plots=False)
    assert sorted(paths) == ["by_axis.csv"]
    assert sum(line.startswith("- Skipped:") for line in lines) == 3
    assert set(pd.read_csv(paths["by_axis.csv"])["setting"]) == {"edf", "greedy"}
