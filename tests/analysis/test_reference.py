"""Reference optima: shipped best.csv, --reference files (by name and content hash), creds best."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pandas as pd
import pytest

from analysis import reference
from analysis.campaign import build_tasks, expand_instances, make_task, run_campaign, run_task
from analysis.cli import main
from analysis.cli.compare import compare_rows
from analysis.report import load, summary, write_report
from analysis.store import ResultsStore
from instances import generators, objectives, write_instance
from instances.library import ROOT

TINY = "tiny-2x4-u0"


def _shipped_row(name: str) -> dict[str, str]:
    with open(ROOT / "tiny" / "best.csv", newline="", encoding="utf-8") as fh:
        return next(r for r in csv.DictReader(fh) if r["name"] == name)


def test_shipped_best_csv_is_read_by_name_and_hash() -> None:
    refs = reference.shipped()
    row = _shipped_row(TINY)
    ent = refs.get(TINY, row["hash"], "area")
    assert ent is not None and ent.proven and ent.source == "lib:tiny"
    assert ent.best_value == float(row["best_area"]) and ent.best_mitigated == int(row["best_mitigated"])
    assert refs.get("renamed", row["hash"], "area") is None  # the name must match too
    assert refs.get(TINY, "0" * 64, "area") is None  # and the content hash
    assert refs.get(TINY, row["hash"], "makespan") is None  # best.csv is for the area objective


def test_compare_on_a_shipped_instance_uses_its_certified_optimum() -> None:
    row = _shipped_row(TINY)
    df = compare_rows([f"lib:tiny/{TINY}"], ["edf"])
    r = df.iloc[0]
    assert r["ref"] == "optimum" and r["ref_source"].startswith("lib:tiny")
    assert r["ref_value"] == pytest.approx(float(row["best_area"]))
    if r["gap_missed"] == 0:
        assert r["gap_opt_rel"] == pytest.approx(objectives.rel_gap(r["area"], float(row["best_area"])))


def test_heuristic_only_campaign_on_lib_tiny_reports_the_shipped_reference(tmp_path: Path) -> None:
    db = tmp_path / "h.db"
    with ResultsStore(db) as st:
        run_campaign(build_tasks(expand_instances(["lib:tiny"]), ["edf"], [0]), st, jobs=1)
    s = summary(load(db)).set_index("method")
    assert s.loc["edf", "ref"] == "optimum 24/24"
    assert s.loc["edf", "ref_source"].startswith("lib:tiny")
    text = write_report(db, tmp_path / "rep", plots=False)["report.md"].read_text()
    assert "## Gap to proven optima" in text and "lib:tiny" in text


def _instance_file(tmp_path: Path) -> tuple[Path, dict[str, object]]:
    inst = generators.uniform(2, 4, seed=5, spread_rate=0.1)
    p = write_instance(inst, tmp_path / "mine.json")
    edf = run_task(make_task(inst, "edf"))
    return p, {"inst": inst, "edf": edf}


@pytest.mark.parametrize("fmt", ["csv", "json"])
def test_user_reference_file_is_used_by_compare(tmp_path: Path, fmt: str,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    p, d = _instance_file(tmp_path)
    inst, edf = d["inst"], d["edf"]
    opt_area = 0.8 * float(edf["area"])  # type: ignore[index]
    ent = reference.Reference(name=inst.name, hash=inst.content_hash,  # type: ignore[attr-defined]
                              best_mitigated=int(edf["mitigated"]), best_value=opt_area,  # type: ignore[index]
                              proven=True, best_method="oracle")
    ref_file = reference.write(reference.ReferenceSet([ent]), tmp_path / f"ref.{fmt}")
    assert main(["compare", str(p), "--methods", "edf", "--json", "--reference", str(ref_file)]) == 0
    (rec,) = json.loads(capsys.readouterr().out)
    assert rec["ref"] == "optimum" and rec["ref_source"] == f"ref.{fmt} (oracle)"
    assert rec["gap_rel"] == pytest.approx(0.25)  # (area - 0.8 area) / (0.8 area)
    # the same file under another instance name does not apply
    other = write_instance(inst.__class__.from_dict({**inst.to_dict(), "name": "other"}),  # type: ignore[attr-defined]
                           tmp_path / "other.json")
    assert main(["compare", str(other), "--methods", "edf", "--json", "--reference", str(ref_file)]) == 0
    assert json.loads(capsys.readouterr().out)[0]["ref"] == "none"


@pytest.mark.parametrize("text, what", [
    ("name,best_area\nx,1\n", "missing column 'hash'"),
    ("name,hash,best_mitigated,best_area,proven\nx,abc,2,many,False\n", "row 2.best_area: not a number"),
    ("name,hash,best_mitigated,best_area,proven\nx,abc,,,True\n", "a proven entry needs"),
])
def test_bad_reference_file_one_line_exit_2(tmp_path: Path, text: str, what: str,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.csv"
    bad.write_text(text)
    assert main(["compare", "lib:paper-example", "--methods", "edf", "--reference", str(bad)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("creds: error: bad.csv") and what in err[0], err


def _store(db: Path, rows: list[dict[str, object]]) -> None:
    with ResultsStore(db) as st:
        st.add_many(rows)


def test_creds_best_keeps_only_proven_or_better_values(tmp_path: Path,
                                                       capsys: pytest.CaptureFixture[str]) -> None:
    inst = generators.uniform(2, 4, seed=7, spread_rate=0.1)
    edf = run_task(make_task(inst, "edf"))
    db1, ref_file = tmp_path / "a.db", tmp_path / "best.csv"
    _store(db1, [edf])
    assert main(["best", "--db", str(db1), "--reference", str(ref_file)]) == 0
    assert "1 new" in capsys.readouterr().err  # "wrote ...: N new" is a message (stderr)
    (ent,) = reference.read(ref_file).entries()
    assert (ent.name, ent.hash, ent.best_method, ent.proven) == (inst.name, inst.content_hash, "edf", False)
    assert ent.best_value == pytest.approx(edf["area"])
    assert ent.extra["toolkit_version"] == edf["toolkit_version"] and ent.extra["found_at"]
    assert json.loads(ent.extra["best_routes"]) == edf["routes"]
    # a proven optimum from an exact run replaces it and sets the bound
    opt = run_task(make_task(inst, "enumerate"))
    assert opt["status"] == "optimal"
    _store(tmp_path / "b.db", [opt])
    assert main(["best", "--db", str(tmp_path / "b.db"), "--reference", str(ref_file)]) == 0
    (ent2,) = reference.read(ref_file).entries()
    assert ent2.proven and ent2.best_method == "enumerate"
    assert (ent2.bound_mitigated, ent2.bound_value) == (ent2.best_mitigated, ent2.best_value)
    better_or_equal = objectives.compare({"mitigated": opt["mitigated"], "area": opt["area"]},
                                         {"mitigated": edf["mitigated"], "area": edf["area"]})
    assert better_or_equal <= 0
    capsys.readouterr()
    # the worse heuristic again changes nothing
    assert main(["best", "--db", str(db1), "--reference", str(ref_file)]) == 0
    assert "1 unchanged" in capsys.readouterr().err
    assert reference.read(ref_file).entries()[0].best_method == "enumerate"


def test_creds_best_reports_a_plan_below_a_proven_optimum(tmp_path: Path,
                                                          capsys: pytest.CaptureFixture[str]) -> None:
    inst = generators.uniform(2, 4, seed=7, spread_rate=0.1)
    edf = run_task(make_task(inst, "edf"))
    wrong = reference.Reference(name=inst.name, hash=inst.content_hash,
                                best_mitigated=int(edf["mitigated"]), best_value=2.0 * float(edf["area"]),
                                proven=True, best_method="wrong")
    ref_file = reference.write(reference.ReferenceSet([wrong]), tmp_path / "best.json")
    db = tmp_path / "a.db"
    _store(db, [edf])
    assert main(["best", "--db", str(db), "--reference", str(ref_file)]) == 1
    assert "conflict" in capsys.readouterr().err
    assert reference.read(ref_file).entries()[0].best_method == "wrong"  # kept; the user decides


def test_creds_best_bad_input_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["best", "--db", str(tmp_path / "none.db"), "--reference", str(tmp_path / "b.csv")]) == 2
    assert main(["best", "--db", str(tmp_path / "none.db"), "--reference", str(tmp_path / "b.txt")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and all(e.startswith("creds: error:") for e in err)


def test_legacy_best_csv_round_trips(tmp_path: Path) -> None:
    src = ROOT / "tiny" / "best.csv"
    out = tmp_path / "best.csv"
    out.write_text(src.read_text())
    reference.write(reference.read(out), out)
    a, b = reference.read(src), reference.read(out)
    assert [(r.key, r.best_value, r.proven, r.bound_value) for r in a.entries()] == \
        [(r.key, r.best_value, r.proven, r.bound_value) for r in b.entries()]
    head = pd.read_csv(out, nrows=0).columns
    assert "best_area" in head and "objective" not in head  # the shipped layout is kept
