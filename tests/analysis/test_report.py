"""Reports: gaps against a brute-force optimum stored as an exact run, tables, plots, CLI."""

from __future__ import annotations

import itertools
import json
import math
from pathlib import Path

import pandas as pd
import pytest

from analysis.campaign import build_tasks, make_task, run_campaign, run_task
from analysis.gaps import with_gaps
from analysis.report import load, prepare, summary, write_report
from analysis.store import ResultsStore
from instances import Instance, Plan, compare, evaluate, generators


def brute_force(inst: Instance) -> Plan:
    """Best plan over every assignment (or none) and every order: first principles."""
    m, n = inst.n_uavs, inst.n_fires
    best: Plan | None = None
    best_ev = None
    for assign in itertools.product(range(-1, m), repeat=n):
        groups = [[j for j in range(n) if assign[j] == i] for i in range(m)]
        for orders in itertools.product(*(itertools.permutations(g) for g in groups)):
            plan = Plan(tuple(tuple(o) for o in orders))
            ev = evaluate(inst, plan)
            if best_ev is None or compare(ev, best_ev) < 0:
                best, best_ev = plan, ev
    assert best is not None
    return best


def _optimum_row(inst: Instance, group: str) -> dict[str, object]:
    """A stored row for the brute-force optimum, as an exact method would write it."""
    task = make_task(inst, "enumerate", group=group)
    plan = brute_force(inst)
    fig = evaluate(inst, plan).figures()
    row = run_task(make_task(inst, "edf", group=group))  # template of the columns
    row.update(run_key=task.key, method="enumerate", method_kind="exact", status="optimal",
               params=json.dumps(task.params), routes=plan.to_ids(inst), error=None,
               bound={"mitigated": fig["mitigated"], "area": fig["area"]},
               bound_mitigated=fig["mitigated"], bound_value=fig["area"], **{
                   k: fig[k] for k in ("mitigated", "success", "area", "sum_start", "makespan",
                                       "quench_time", "fer")})
    return row


@pytest.fixture(scope="module")
def tiny_db(tmp_path_factory: pytest.TempPathFactory) -> Path:
    db = tmp_path_factory.mktemp("rep") / "tiny.db"
    insts = [generators.uniform(2, 4, seed=s, spread_rate=0.2) for s in range(8)]
    tasks = build_tasks([(i, "tiny") for i in insts], ["edf"], [0])
    with ResultsStore(db) as st:
        run_campaign(tasks, st, jobs=1)
        st.add_many(_optimum_row(i, "tiny") for i in insts)
    return db


def test_gaps_against_proven_optimum_are_nonnegative(tiny_db: Path) -> None:
    df = load(tiny_db)
    edf = df[df["method"] == "edf"]
    assert (edf["ref_kind"] == "optimum").all()
    assert (edf["gap_missed"] >= 0).all()
    ties = edf[edf["gap_missed"] == 0]
    assert (ties["gap_rel"] >= -1e-9).all()
    assert not df["negative"].any()
    # the optimum itself has gap 0 and is optimal
    opt = df[df["method"] == "enumerate"]
    assert (opt["at_optimum"]).all() and (opt["gap_rel"].abs() < 1e-12).all()
    # optimal flag is exactly "ties the optimum"
    for r in edf.itertuples():
        tie = r.gap_missed == 0 and abs(r.gap_rel) <= 1e-6
        assert r.at_optimum == tie


def test_bound_reference_when_nothing_is_proven() -> None:
    base = {"instance_hash": "h", "objective": "area", "kind": "solve", "n_fires": 5, "n_uavs": 2}
    rows = [dict(base, method="edf", status="feasible", mitigated=5, area=120.0,
                 bound_mitigated=None, bound_value=None),
            dict(base, method="milp", status="time_limit", mitigated=5, area=110.0,
                 bound_mitigated=5.0, bound_value=90.0),
            dict(base, method="cpsat", status="time_limit", mitigated=4, area=80.0,
                 bound_mitigated=5.0, bound_value=100.0)]
    df = with_gaps(pd.DataFrame(rows))
    assert (df["ref_kind"] == "bound").all()
    assert df["ref_value"].iloc[0] == 100.0  # tightest bound at the least count bound
    assert math.isclose(df["gap_rel"].iloc[0], 0.2)
    assert df["gap_missed"].iloc[2] == 1 and math.isnan(df["gap_rel"].iloc[2])
    assert not df["at_optimum"].any()  # never "optimal" against a bound


def test_summary_figures_match_rows(tiny_db: Path) -> None:
    df = load(tiny_db)
    s = summary(df).set_index("method")
    edf = df[df["method"] == "edf"]
    assert s.loc["edf", "runs"] == 8
    assert math.isclose(s.loc["edf", "success_rate"], 100.0 * edf["success"].astype(bool).mean())
    good = edf[edf["success"].astype(bool)]
    if len(good) > 1:
        assert math.isclose(s.loc["edf", "fer_mean"], good["fer"].mean())
        assert math.isclose(s.loc["edf", "fer_std"], good["fer"].std())
    assert s.loc["edf", "ref"] == "optimum 8/8"
    assert s.loc["edf", "at_optimum"] == int(edf["at_optimum"].sum())
    assert s.loc["edf", "optimal_pct"] == 0.0  # status-based: a heuristic never proves optimality
    assert s.loc["enumerate", "optimal_pct"] == 100.0


def test_write_report_files_and_statement(tiny_db: Path, tmp_path: Path) -> None:
    paths = write_report(tiny_db, tmp_path / "rep")
    text = paths["report.md"].read_text()
    assert "at the proven optimum in" in text and "**edf**" in text
    for name in ("summary.csv", "runs.csv", "success_vs_ratio.png", "indices_box.png",
                 "gap_distribution.png", "runtime_vs_size.png"):
        assert (tmp_path / "rep" / name).stat().st_size > 0
    assert len(pd.read_csv(paths["runs.csv"])) == 16


def test_report_cli_bad_input_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from analysis.cli import main

    assert main(["report", "--db", str(tmp_path / "missing.db"), "--out", str(tmp_path)]) == 2
    (tmp_path / "junk.db").write_text("junk" * 100)
    assert main(["report", "--db", str(tmp_path / "junk.db"), "--out", str(tmp_path)]) == 2
    with ResultsStore(tmp_path / "empty.db"):
        pass
    assert main(["report", "--db", str(tmp_path / "empty.db"), "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 3 and all(e.startswith("creds: error:") for e in err)


def test_prepare_decodes_params() -> None:
    inst = generators.uniform(2, 3, seed=0)
    row = run_task(make_task(inst, "edf", observability="partial", time_limit=2))
    df = prepare(pd.DataFrame([row]))
    assert df["observability"].iloc[0] == "partial" and df["time_limit"].iloc[0] == 2.0
    assert df["ratio"].iloc[0] == 1.5


def test_report_by_size_and_plot_axes(tiny_db: Path, tmp_path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from analysis.plots.plot_gap import plot_gap
    from analysis.plots.plot_indices_box import plot_indices_box
    from analysis.plots.plot_runtime import plot_runtime
    from analysis.plots.plot_success_ratio import plot_success_ratio

    paths = write_report(tiny_db, tmp_path / "r", plots=False, by_size=True)
    summ = pd.read_csv(paths["summary.csv"])
    assert set(summ["instance_group"]) == {"tiny 2x4"}
    df = load(tiny_db)
    fig, axes = plt.subplots(1, 4)
    assert plot_success_ratio(df, ax=axes[0]) is axes[0]
    assert plot_indices_box(df, "fer", ax=axes[1]) is axes[1]
    assert plot_gap(df, ax=axes[2]) is axes[2]
    assert plot_runtime(df, ax=axes[3]) is axes[3]
    # one success line per method, at the instances' fires-per-UAV ratio
    lines = axes[0].get_lines()
    assert sorted(ln.get_label() for ln in lines) == ["edf", "enumerate"]
    assert all(list(ln.get_xdata()) == [2.0] for ln in lines)
    plt.close(fig)
