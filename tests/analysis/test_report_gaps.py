"""Report fidelity: gaps to optima, best-known values and bounds never mixed; statuses shown."""

from __future__ import annotations

import math
from pathlib import Path

import pandas as pd
import pytest

from analysis import reference
from analysis.campaign import make_task, run_task
from analysis.cli import main
from analysis.report import gap_tables, load, summary, write_report
from analysis.store import ResultsStore
from instances import generators, objectives


def _time_limited(inst, like: dict) -> dict:  # type: ignore[no-untyped-def]
    """An exact run that stopped at its time limit: the plan of ``like``, a bound at half its area."""
    task = make_task(inst, "enumerate", time_limit=30.0, group="g")
    row = dict(like, run_key=task.key, method="enumerate", method_kind="exact", status="time_limit",
               params=task.params)
    row.update(bound={"mitigated": row["mitigated"], "area": 0.5 * row["area"]},
               bound_mitigated=row["mitigated"], bound_value=0.5 * row["area"])
    return row


@pytest.fixture(scope="module")
def mixed_db(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """4 instances: 2 with a proven optimum (enumerate), 2 where enumerate hit its time limit."""
    db = tmp_path_factory.mktemp("mixed") / "m.db"
    insts = [generators.uniform(2, 4, seed=s, spread_rate=0.15, name=f"m{s}") for s in range(4)]
    rows = []
    for k, inst in enumerate(insts):
        edf = run_task(make_task(inst, "edf", group="g"))
        rows.append(edf)
        if k < 2:
            # the same time limit as the time-limited runs: one run setting
            rows.append(run_task(make_task(inst, "enumerate", group="g", time_limit=30.0)))
        else:
            rows.append(_time_limited(inst, run_task(make_task(inst, "greedy", group="g"))))
    with ResultsStore(db) as st:
        st.add_many(rows)
        for inst in insts:
            st.add_instance(inst.content_hash, inst.to_dict())
    return db


def test_exact_runs_at_time_limit_are_shown_as_such(mixed_db: Path, tmp_path: Path) -> None:
    s = summary(load(mixed_db)).set_index("method")
    assert s.loc["enumerate", "statuses"] == "optimal 2, time_limit 2"
    assert s.loc["enumerate", "optimal_pct"] == 50.0  # status optimal, not "ties the reference"
    assert s.loc["edf", "optimal_pct"] == 0.0
    assert s.loc["enumerate", "ref"] == "optimum 2/4, best-known 2/4, bound 2/4"
    text = write_report(mixed_db, tmp_path / "r", plots=False)["report.md"].read_text()
    assert "optimal 2, time_limit 2" in text and "`time_limit` in 2 of 4 runs" in text


def test_gap_mean_never_mixes_optima_and_bounds(mixed_db: Path, tmp_path: Path) -> None:
    df = load(mixed_db)
    s = summary(df).set_index("method")
    edf = df[df["method"] == "edf"]
    opt = edf[edf["opt_source"] != ""]
    assert len(opt) == 2 and (edf[edf["opt_source"] == ""]["bound_source"] != "").all()
    want = [objectives.rel_gap(r.area, r.opt_value) for r in opt.itertuples() if r.gap_opt_missed == 0]
    assert math.isclose(s.loc["edf", "gap_opt_mean_pct"], 100.0 * sum(want) / len(want))
    bnd = edf[edf["bound_source"] != ""]
    assert s.loc["edf", "gap_bound_runs"] == 2 == len(bnd)
    # a bound at half the area: the exact run's own gap to it is 100 %, shown only as a bound gap
    assert s.loc["enumerate", "gap_bound_max_pct"] == pytest.approx(100.0)
    assert s.loc["enumerate", "gap_opt_max_pct"] == pytest.approx(0.0, abs=1e-9)
    titles = [t for t, _, _ in gap_tables(summary(df))]
    assert titles == ["Gap to proven optima", "Gap to best-known values (not proven)",
                      "Gap to proven bounds (upper estimates)"]
    # the prose quotes the figure of the optimum table, with the same definition
    paths = write_report(mixed_db, tmp_path / "r", plots=False)
    text = paths["report.md"].read_text()
    opt_table = text.split("## Gap to proven optima")[1].split("## ")[0]
    line = next(ln for ln in text.splitlines() if ln.startswith("- **edf**"))
    pct = f"{s.loc['edf', 'gap_opt_mean_pct']:.2f}"
    assert f"mean gap to the optimum {pct}%" in line and f"| {pct} |" in opt_table
    runs = pd.read_csv(paths["runs.csv"])
    assert "gap_rel" not in runs.columns and {"gap_opt_rel", "gap_best_rel", "gap_bound_rel"} <= set(runs.columns)


def test_gap_plot_draws_bound_gaps_apart(mixed_db: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from analysis.plots.plot_gap import plot_gap

    fig, ax = plt.subplots()
    plot_gap(load(mixed_db), ax=ax)
    labels = [t.get_text() for t in ax.get_xticklabels()]
    ex = [lab for lab in labels if lab.startswith("enumerate")]
    assert len(ex) == 3 and any("\nopt " in lab for lab in ex) and any("\nbound " in lab for lab in ex)
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "to a proven bound (upper estimate)" in legend
    assert "reference" in ax.get_ylabel()
    plt.close(fig)


def test_report_reference_file_certifies_the_time_limited_instances(mixed_db: Path, tmp_path: Path,
                                                                    capsys: pytest.CaptureFixture[str]) -> None:
    df = load(mixed_db)
    refs = reference.ReferenceSet()
    for r in df[(df["method"] == "enumerate") & (df["status"] == "time_limit")].itertuples():
        refs.add(reference.Reference(name=r.instance_name, hash=r.instance_hash,
                                     best_mitigated=int(r.mitigated), best_value=float(r.area),
                                     proven=True, best_method="oracle"))
    ref_file = reference.write(refs, tmp_path / "mine.csv")
    assert main(["report", "--db", str(mixed_db), "--out", str(tmp_path / "r"), "--no-plots",
                 "--reference", str(ref_file)]) == 0
    summ = pd.read_csv(tmp_path / "r" / "summary.csv").set_index("method")
    assert summ.loc["edf", "ref"] == "optimum 4/4"
    assert "mine.csv" in summ.loc["edf", "ref_source"]
    assert summ.loc["enumerate", "statuses"] == "optimal 2, time_limit 2"  # still shown as such
