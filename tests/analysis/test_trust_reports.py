"""Reports that never pool run settings, validated reference files, the benchmark summary,
message channels, read-only stores and the exit status of ``creds compare``."""

from __future__ import annotations

import csv
import hashlib
import os
import sqlite3
from pathlib import Path
from typing import Any

import pandas as pd
import pytest

from analysis import reference
from analysis.campaign import build_tasks, expand_instances, make_task, run_task
from analysis.cli import main
from analysis.report import load, summary, write_report
from analysis.store import ResultsStore
from instances import generators, library, write_instance
from tests.paths import ROOT

from .cli_helpers import one_error_line, run_cli


def _sha(p: Path) -> str:
    return hashlib.sha256(p.read_bytes()).hexdigest()


@pytest.fixture(scope="module")
def small_set(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """3 instances of 2 UAVs x 4 fires (enumerate proves them in milliseconds)."""
    out = tmp_path_factory.mktemp("trust") / "s4"
    generators.generate_set(out, "uniform", 3, seed=5, n_uavs=2, n_fires=4)
    return out


def _store(db: Path, rows: list[dict[str, Any]], insts: list[Any] = ()) -> Path:  # type: ignore[assignment]
    with ResultsStore(db) as st:
        st.add_many(rows)
        for inst in insts:
            st.add_instance(inst.content_hash, inst.to_dict())
    return db


def _rows(small_set: Path, methods: list[str], **kw: Any) -> list[dict[str, Any]]:
    return [run_task(t) for t in build_tasks(expand_instances([str(small_set)]), methods, [0], **kw)]


# -- the run key is the whole setting ------------------------------------------------------


def test_report_keeps_options_objectives_and_time_limits_apart(small_set: Path, tmp_path: Path,
                                                               capsys: pytest.CaptureFixture[str]) -> None:
    db = tmp_path / "abl.db"
    rows = (_rows(small_set, ["creds"]) + _rows(small_set, ["creds"], options={"creds": {"cost": "baseline"}})
            + _rows(small_set, ["creds"], objective="makespan")
            + _rows(small_set, ["creds"], time_limit=5.0))
    _store(db, rows)
    s = summary(load(db))
    assert len(s) == 4 and set(s["runs"]) == {3}  # not one row of 12 runs
    assert set(s["options"]) == {"", "cost=baseline"}
    assert set(s["objective"]) == {"area", "makespan"}
    code, _, _ = run_cli(["report", "--db", str(db), "--out", str(tmp_path / "r"), "--no-plots"], capsys)
    assert code == 0
    text = (tmp_path / "r" / "report.md").read_text()
    header = next(ln for ln in text.splitlines() if ln.startswith("| kind |"))
    assert "| options |" in header and "| objective |" in header and "| time limit (s) |" in header
    assert "cost=baseline" in text and "makespan" in text
    csv_rows = pd.read_csv(tmp_path / "r" / "summary.csv")
    assert len(csv_rows) == 4


def test_a_setting_column_appears_only_when_it_varies(small_set: Path, tmp_path: Path) -> None:
    db = _store(tmp_path / "one.db", _rows(small_set, ["edf", "enumerate"]))
    text = write_report(db, tmp_path / "r", plots=False)["report.md"].read_text()
    header = next(ln for ln in text.splitlines() if ln.startswith("| kind |"))
    assert "options" not in header and "objective" not in header and "time limit" not in header
    assert "- **edf** (" in text  # no setting words when only the method varies


def _mixed_kinds_db(small_set: Path, tmp_path: Path) -> Path:
    """edf: static solves under full and partial observability, and missions (partial)."""
    rows = (_rows(small_set, ["edf", "enumerate"])
            + _rows(small_set, ["edf"], observability=["partial"])
            + _rows(small_set, ["edf"], kinds=["mission"], observability=["partial"]))
    insts = [i for i, _ in expand_instances([str(small_set)])]
    return _store(tmp_path / "kinds.db", rows, insts)


def test_plots_draw_one_series_per_run_kind_and_observability(small_set: Path, tmp_path: Path,
                                                             monkeypatch: pytest.MonkeyPatch) -> None:
    import analysis.plots.plot_gap as pg
    import analysis.plots.plot_success_ratio as ps

    seen: dict[str, list[str]] = {}

    def wrap(mod: Any, name: str) -> None:
        orig = getattr(mod, name)

        def f(*a: Any, **k: Any) -> Any:
            ax = orig(*a, **k)
            if name == "plot_success_ratio":
                seen[name] = [t.get_text() for t in ax.get_legend().get_texts()]
            else:
                seen[name] = [t.get_text() for t in ax.get_xticklabels()]
            return ax

        monkeypatch.setattr(mod, name, f)

    wrap(ps, "plot_success_ratio")
    wrap(pg, "plot_gap")
    db = _mixed_kinds_db(small_set, tmp_path)
    paths = write_report(db, tmp_path / "r")
    assert "success_vs_ratio.png" in paths and "gap_distribution.png" in paths
    edf = [lab for lab in seen["plot_success_ratio"] if lab.startswith("edf")]
    # static full, static partial and missions: three lines, never one average
    assert sorted(edf) == ["edf, mission, partial obs.", "edf, solve, full obs.", "edf, solve, partial obs."]
    boxes = [lab.split("\n")[0] for lab in seen["plot_gap"] if lab.startswith("edf")]
    assert "edf, solve, partial obs." in boxes and "edf, solve, full obs." in boxes
    assert not any("mission" in b for b in boxes)  # missions have no reference


def test_setting_labels_name_only_what_varies_within_a_method() -> None:
    from analysis.report import setting_labels

    df = pd.DataFrame({"method": ["edf", "routes", "routes"], "options": ["", "", ""],
                       "objective": ["area"] * 3, "time_limit": [float("nan"), 2.0, 10.0],
                       "kind": ["solve"] * 3, "observability": ["full"] * 3})
    assert list(setting_labels(df)) == ["edf, no time limit", "routes, limit 2 s", "routes, limit 10 s"]
    assert list(setting_labels(df.iloc[:2])) == ["edf", "routes"]


# -- the benchmark summary -----------------------------------------------------------------


def test_benchmark_summary_uses_optima_already_in_the_store(small_set: Path, tmp_path: Path,
                                                            capsys: pytest.CaptureFixture[str]) -> None:
    db = tmp_path / "b.db"
    code, _, _ = run_cli(["benchmark", str(small_set), "--methods", "enumerate", "--jobs", "1",
                          "--db", str(db)], capsys)
    assert code == 0
    code, out, err = run_cli(["benchmark", str(small_set), "--methods", "edf", "--jobs", "1",
                              "--db", str(db)], capsys)
    assert code == 0
    edf = next(ln for ln in (out + err).splitlines() if ln.strip().startswith("edf"))
    assert "%" in edf, edf  # was "-": the optima proven by the first campaign were ignored
    # the summary is the command's output: stdout; progress and messages stay on stderr
    assert "campaign summary" in out and "campaign summary" not in err
    report = summary(load(db)).set_index("method")
    assert report.loc["edf", "gap_opt_runs"] == 3


def test_benchmark_summary_shows_best_known_gaps_like_the_report(tmp_path: Path,
                                                                 capsys: pytest.CaptureFixture[str]) -> None:
    db = tmp_path / "sc.db"
    name = "paper-xl/paper-hetero-custom-20x100-set0-run0"
    # the set's best.csv holds creds-exchange's plan (unproven) for this instance
    best = pd.read_csv(library.path(name).parent / "best.csv").set_index("name")
    assert best.loc[name.split("/")[1], "best_method"] == "creds-exchange"
    # the stored plan is that of the exchange before its multi-UAV moves: those options
    # reproduce it (the default exchange now finds a better plan, a new best-known value)
    from creds.exchange import planner

    old = [f"--option=creds-exchange.{k}={v}" for k, v in planner.LARGE_DEFAULTS.items()]
    code, out, _ = run_cli(["benchmark", f"lib:{name}", "--methods", "edf,creds-exchange",
                            "--jobs", "1", "--db", str(db), *old], capsys)
    assert code == 0
    assert "to best-known (>=)" in out  # was "-" under "gap to optimum" only
    ex = next(ln for ln in out.splitlines() if ln.strip().startswith("creds-exchange"))
    assert "0.00% (1 runs)" in ex, out
    edf = next(ln for ln in out.splitlines() if ln.strip().startswith("edf"))
    assert "runs miss" in edf  # "runs miss fires", cut to the column when a setting column shows
    s = summary(load(db)).set_index("method")
    assert s.loc["creds-exchange", "gap_best_runs"] == 1 and s.loc["edf", "gap_best_runs"] == 1


def test_benchmark_summary_has_one_row_per_setting(small_set: Path, tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run_cli(["benchmark", str(small_set), "--methods", "edf", "--jobs", "1",
                            "--kind", "both", "--observability", "both", "--db",
                            str(tmp_path / "k.db")], capsys)
    assert code == 0
    lines = [ln for ln in out.splitlines() if ln.strip().startswith("edf")]
    assert len(lines) == 4, out  # solve/mission x full/partial, never one row of 12 runs
    head = next(ln for ln in out.splitlines() if "method" in ln)
    assert "kind" in head and "observability" in head
    assert all(" 3 " in ln for ln in lines)


# -- "wrote ..." on stderr -----------------------------------------------------------------


def test_wrote_messages_go_to_stderr(small_set: Path, tmp_path: Path,
                                     capsys: pytest.CaptureFixture[str]) -> None:
    db = _store(tmp_path / "w.db", _rows(small_set, ["edf"]))
    code, out, err = run_cli(["report", "--db", str(db), "--out", str(tmp_path / "r"), "--no-plots"], capsys)
    assert code == 0 and out == "" and "wrote " in err
    code, out, err = run_cli(["best", "--db", str(db), "--reference", str(tmp_path / "b.csv")], capsys)
    assert code == 0 and "wrote " not in out and "wrote " in err
    code, out, err = run_cli(["generate", "--uavs", "2", "--fires", "3", "--count", "2", "--out-dir",
                              str(tmp_path / "g")], capsys)
    assert code == 0 and out == "" and "wrote 2 instances" in err


# -- reference files validated -------------------------------------------------------------


def _ref_file(tmp_path: Path, small_set: Path, edit: dict[str, str] | None = None,
              duplicate: bool = False) -> Path:
    inst = expand_instances([str(small_set)])[0][0]
    row = {"name": inst.name, "hash": inst.content_hash, "n_uavs": "2", "n_fires": "4",
           "best_method": "enumerate", "best_mitigated": "4", "best_area": "1234.5", "proven": "True",
           "bound_mitigated": "", "bound_area": "", "bound_method": "",
           "best_routes": '{"U1": ["f1", "f2"], "U2": ["f3", "f4"]}'}
    row.update(edit or {})
    p = tmp_path / "mine.csv"
    with open(p, "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=list(row), lineterminator="\n")
        w.writeheader()
        w.writerow(row)
        if duplicate:
            w.writerow({**row, "best_area": "1.5"})
    return p


@pytest.mark.parametrize(("edit", "duplicate", "row", "words"), [
    ({}, True, "row 3", "second entry"),
    ({"best_area": "-5"}, False, "row 2.best_area", "non-negative"),
    ({"best_area": "0"}, False, "row 2.best_area", "impossible"),
    ({"best_mitigated": "1000"}, False, "row 2.best_mitigated", "of 4 fires"),
    ({"best_routes": "{U1: [f1"}, False, "row 2.best_routes", "not routes"),
    ({"best_routes": '{"U1": "f1"}'}, False, "row 2.best_routes", "not routes"),
    ({"bound_mitigated": "3"}, False, "row 2.best_mitigated", "above the entry's proven bound"),
])
@pytest.mark.parametrize("command", ["report", "compare"])
def test_bad_reference_files_are_refused_naming_the_row(small_set: Path, tmp_path: Path,
                                                        capsys: pytest.CaptureFixture[str], command: str,
                                                        edit: dict[str, str], duplicate: bool, row: str,
                                                        words: str) -> None:
    ref = _ref_file(tmp_path, small_set, edit, duplicate)
    db = _store(tmp_path / "x.db", _rows(small_set, ["edf"]))
    args = (["report", "--db", str(db), "--out", str(tmp_path / "r"), "--no-plots"] if command == "report"
            else ["compare", str(small_set), "--methods", "edf"])
    code, out, err = run_cli([*args, "--reference", str(ref)], capsys)
    assert code == 2 and out == "", err
    assert one_error_line(err) and f"mine.csv: {row}" in err and words in err, err
    assert not (tmp_path / "r").exists()


def test_a_count_above_the_instance_is_refused_when_the_file_omits_n_fires(
        small_set: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    ref = _ref_file(tmp_path, small_set, {"best_mitigated": "1000", "n_fires": ""})
    code, out, err = run_cli(["compare", str(small_set), "--methods", "edf", "--reference", str(ref)], capsys)
    assert code == 2 and out == ""
    assert one_error_line(err) and "mine.csv: row 2.best_mitigated" in err and "of 4 fires" in err


def test_shipped_reference_files_pass_the_checks() -> None:
    assert len(reference.shipped()) > 0


def test_compare_flags_a_gap_below_a_proven_optimum(small_set: Path, tmp_path: Path,
                                                    capsys: pytest.CaptureFixture[str]) -> None:
    inst = expand_instances([str(small_set)])[0][0]
    edf = run_task(make_task(inst, "edf"))
    # a wrong "proven optimum": the same count, a larger area than edf's plan
    ref = _ref_file(tmp_path, small_set, {"best_mitigated": str(edf["mitigated"]),
                                          "best_area": repr(edf["area"] * 1.8)})
    path = tmp_path / "one.json"
    write_instance(inst, path)
    code, out, err = run_cli(["compare", str(path), "--methods", "edf", "--reference", str(ref)], capsys)
    assert code == 0
    assert "(!)" in out and "-44.44%" in out
    assert "creds: warning: edf on" in err and "beats the proven optimum of mine.csv" in err


def test_compare_flags_a_file_optimum_contradicted_by_a_proof(small_set: Path, tmp_path: Path,
                                                              capsys: pytest.CaptureFixture[str]) -> None:
    inst = expand_instances([str(small_set)])[0][0]
    opt = run_task(make_task(inst, "enumerate"))
    assert opt["status"] == "optimal"
    # the file claims a better optimum than the one enumerate proves
    ref = _ref_file(tmp_path, small_set, {"best_mitigated": str(opt["mitigated"]),
                                          "best_area": repr(opt["area"] * 0.5)})
    path = tmp_path / "one.json"
    write_instance(inst, path)
    code, _, err = run_cli(["compare", str(path), "--methods", "enumerate", "--reference", str(ref)],
                           capsys)
    assert code == 0
    warn = [ln for ln in err.splitlines() if ln.startswith("creds: warning:")]
    assert len(warn) == 1 and "mine.csv: row 2" in warn[0] and "contradicts the stored optimal run" in warn[0]


def test_creds_best_flags_a_file_optimum_contradicted_by_a_stored_proof(
        small_set: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    inst = expand_instances([str(small_set)])[0][0]
    opt = run_task(make_task(inst, "enumerate"))
    db = _store(tmp_path / "p.db", [opt])
    ref = _ref_file(tmp_path, small_set, {"best_mitigated": str(opt["mitigated"]),
                                          "best_area": repr(opt["area"] * 0.5)})
    code, _, err = run_cli(["best", "--db", str(db), "--reference", str(ref)], capsys)
    assert code == 0
    warn = [ln for ln in err.splitlines() if ln.startswith("creds: warning:")]
    assert len(warn) == 1 and "mine.csv: row 2" in warn[0] and "stored proof" in warn[0]
    (ent,) = reference.read(ref).entries()  # kept as it was, and still readable
    assert ent.best_value == pytest.approx(opt["area"] * 0.5) and ent.bound_mitigated is None


# -- read-only commands never write their store --------------------------------------------


@pytest.mark.parametrize("command", ["report", "best"])
def test_read_only_commands_refuse_an_empty_file_and_leave_it_empty(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], command: str) -> None:
    notes = tmp_path / "notes.txt"
    notes.write_bytes(b"")
    args = (["report", "--db", str(notes), "--out", str(tmp_path / "r")] if command == "report"
            else ["best", "--db", str(notes), "--reference", str(tmp_path / "b.csv")])
    code, out, err = run_cli(args, capsys)
    assert code == 2 and out == "" and one_error_line(err) and "notes.txt" in err
    assert "not a results store" in err
    assert notes.read_bytes() == b""  # was turned into a 36 KB SQLite file
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt"]


def test_read_only_commands_refuse_a_foreign_sqlite_file_untouched(tmp_path: Path,
                                                                   capsys: pytest.CaptureFixture[str]) -> None:
    db = tmp_path / "other.db"
    con = sqlite3.connect(db)
    con.execute("CREATE TABLE x (a)")
    con.commit()
    con.close()
    before = _sha(db)
    code, _, err = run_cli(["report", "--db", str(db), "--out", str(tmp_path / "r")], capsys)
    assert code == 2 and one_error_line(err) and "not a results store" in err
    assert _sha(db) == before
    with sqlite3.connect(db) as con:
        assert [r[0] for r in con.execute("SELECT name FROM sqlite_master")] == ["x"]


def test_report_and_best_leave_the_store_file_byte_for_byte(small_set: Path, tmp_path: Path,
                                                            capsys: pytest.CaptureFixture[str]) -> None:
    db = _store(tmp_path / "s.db", _rows(small_set, ["edf"]))
    con = sqlite3.connect(db)
    con.execute("PRAGMA journal_mode=DELETE")  # as a copied or archived store may be
    con.close()
    before = _sha(db)
    assert main(["report", "--db", str(db), "--out", str(tmp_path / "r"), "--no-plots"]) == 0
    assert main(["best", "--db", str(db), "--reference", str(tmp_path / "b.csv")]) == 0
    capsys.readouterr()
    assert _sha(db) == before  # the writer opening set WAL mode (a write) on a read


def test_read_only_store_connection_refuses_writes(small_set: Path, tmp_path: Path) -> None:
    db = _store(tmp_path / "s.db", _rows(small_set, ["edf"]))
    with ResultsStore(db, readonly=True) as st:
        assert len(st) == 3 and not st.dataframe().empty
        with pytest.raises(sqlite3.OperationalError, match="readonly"):
            st._con.execute("CREATE TABLE z (a)")
    with pytest.raises(FileNotFoundError):
        ResultsStore(tmp_path / "none.db", readonly=True)
    assert not (tmp_path / "none.db").exists()


@pytest.mark.skipif(hasattr(os, "geteuid") and os.geteuid() == 0,
                    reason="root writes read-only files anyway")
@pytest.mark.parametrize("journal", ["DELETE", "WAL"])
def test_a_read_only_store_file_can_be_reported(small_set: Path, tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str], journal: str) -> None:
    folder = tmp_path / "ro"
    folder.mkdir()
    db = _store(folder / "s.db", _rows(small_set, ["edf"]))
    con = sqlite3.connect(db)
    con.execute(f"PRAGMA journal_mode={journal}")
    con.close()
    db.chmod(0o444)
    folder.chmod(0o555)  # no -shm file can be made beside a WAL store: read as immutable
    code, _, err = run_cli(["report", "--db", str(db), "--out", str(tmp_path / "r"), "--no-plots"], capsys)
    assert code == 0, err
    code, _, err = run_cli(["best", "--db", str(db), "--reference", str(tmp_path / "b.csv")], capsys)
    assert code == 0, err
    folder.chmod(0o755)


# -- compare exits 1 when a method fails ---------------------------------------------------


@pytest.mark.parametrize("fmt", [[], ["--json"], ["--csv"]])
def test_compare_exits_1_after_the_table_when_a_method_fails(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                             fmt: list[str]) -> None:
    path = tmp_path / "nine.json"
    write_instance(generators.uniform(2, 9, seed=1, name="nine"), path)
    code, out, err = run_cli(["compare", str(path), "--methods", "edf,enumerate", *fmt], capsys)
    assert code == 1
    assert "edf" in out and "enumerate" in out  # the table is printed first, with both rows
    assert "creds: 1 of 2 runs failed" in err and "Traceback" not in err


# -- an exact method is never worse than a heuristic that ran ------------------------------


def test_a_backend_without_a_bound_still_returns_the_best_start_plan() -> None:
    from analysis import registry
    from analysis.runner import exact_method
    from instances import Plan, Status
    from instances.result import make_result

    def lazy(instance: Any, *, objective: str = "area", time_limit: float | None = None,
             seed: int = 0, state: Any = None, observed: Any = None) -> Any:
        """An exact plug-in that ignores start plans and reports no bound."""
        return make_result(instance, Plan.empty(instance.n_uavs), "lazy", Status.FEASIBLE,
                           started=0.0, objective=objective, state=state)

    inst = generators.uniform(2, 5, seed=3, name="five")
    res = exact_method("lazy", lazy)(inst)
    best = min((registry.get(h)(inst) for h in registry.START_HEURISTICS if registry.available(h)),
               key=lambda r: (-r.figures["mitigated"], r.figures["area"]))
    assert res.figures["mitigated"] == best.figures["mitigated"] > 0  # was the empty plan: 0 fires
    assert res.figures["area"] == pytest.approx(best.figures["area"])
    assert res.info["runner"]["replaced_by_start_plan"] and res.bound is not None


def test_readme_states_when_an_exact_plan_can_be_worse_than_a_heuristic() -> None:
    text = " ".join((ROOT / "README.md").read_text().split())
    assert "never worse than that of any heuristic that ran" in text
    assert "so their plan is never worse than those" not in text
