"""The easy/hard/open status of a reference file: kept current by creds best and benchmark --reference."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from analysis import reference
from analysis.campaign import build_tasks, run_campaign
from analysis.store import ResultsStore
from instances import generators, write_instance
from tests.analysis.cli_helpers import one_line_error, run_cli


def test_status_rule() -> None:
    assert reference.status_of(False, None) == "open"
    assert reference.status_of(False, 1.0) == "open"
    assert reference.status_of(True, reference.EASY_S) == "easy"
    assert reference.status_of(True, reference.EASY_S + 0.001) == "hard"
    assert reference.status_of(True, None) == "hard"  # a proof of unknown time is not easy


def _open_file(path: Path, inst_path: Path) -> None:
    """A tagged reference file holding the instance as ``open`` with a poor best plan."""
    from instances import read_instance

    inst = read_instance(inst_path)
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=["name", "hash", "n_uavs", "n_fires", "best_method",
                                           "best_mitigated", "best_area", "proven", "bound_mitigated",
                                           "bound_area", "bound_method", "status", "best_routes"],
                           lineterminator="\n")
        w.writeheader()
        w.writerow({"name": inst.name, "hash": inst.content_hash, "n_uavs": inst.n_uavs,
                    "n_fires": inst.n_fires, "best_method": "someone", "best_mitigated": 0,
                    "best_area": "", "proven": False, "bound_mitigated": "", "bound_area": "",
                    "bound_method": "", "status": "open", "best_routes": ""})


def _rows(path: Path) -> list[dict[str, str]]:
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def test_a_proof_makes_an_open_entry_easy_and_keeps_the_proof_time(tmp_path: Path) -> None:
    inst = generators.uniform(2, 4, seed=3, name="st-2x4")
    p = write_instance(inst, tmp_path / "st.json")
    ref = tmp_path / "best.csv"
    _open_file(ref, p)
    db = tmp_path / "r.db"
    with ResultsStore(db) as st:
        run_campaign(build_tasks([(inst, "g")], ["edf", "enumerate"], [0]), st, jobs=1)
    refs = reference.read(ref)
    with ResultsStore(db, readonly=True) as st:
        s = reference.update_from_store(refs, st.dataframe())
    assert s.improved  # a plan where the file had none
    reference.write(refs, ref)
    row = _rows(ref)[0]
    assert row["proven"] == "True" and row["status"] == "easy"
    assert 0 <= float(row["proof_s"]) <= reference.EASY_S
    assert row["best_method"] == "enumerate" or row["best_mitigated"] == row["bound_mitigated"]


def test_a_slow_proof_is_hard(tmp_path: Path) -> None:
    inst = generators.uniform(2, 4, seed=3, name="st-2x4")
    old = reference.Reference(name=inst.name, hash=inst.content_hash, best_mitigated=0,
                              best_value=None, extra={"status": "open"})
    cand = reference.Reference(name=inst.name, hash=inst.content_hash, best_mitigated=4,
                               best_value=10.0, proven=True, bound_mitigated=4, bound_value=10.0,
                               best_method="m", extra={"proof_s": "120.5"})
    new = reference._with_status(old, reference.merge(old, cand), cand)
    assert new.extra["status"] == "hard" and new.extra["proof_s"] == "120.5"
    # a faster proof of the same optimum later makes it easy
    faster = reference.replace(cand, extra={"proof_s": "2.0"})
    again = reference._with_status(new, reference.merge(new, faster), faster)
    assert again.extra["status"] == "easy" and again.extra["proof_s"] == "2.0"


def test_benchmark_reference_updates_the_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    inst = generators.uniform(2, 4, seed=5, name="st-b")
    p = write_instance(inst, tmp_path / "b.json")
    ref = tmp_path / "best.csv"
    _open_file(ref, p)
    code, out, err = run_cli(["benchmark", str(p), "--methods", "edf,enumerate", "--jobs", "1",
                              "--db", str(tmp_path / "b.db"), "--reference", str(ref),
                              "--no-progress"], capsys)
    assert code == 0, err
    assert "improved: st-b" in out
    row = _rows(ref)[0]
    assert row["status"] == "easy" and row["proven"] == "True"


def test_benchmark_reference_bad_values(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    inst = generators.uniform(2, 4, seed=5, name="st-b")
    p = write_instance(inst, tmp_path / "b.json")
    db = tmp_path / "b.db"
    code, _, err = run_cli(["benchmark", str(p), "--methods", "edf", "--jobs", "1", "--db", str(db),
                            "--reference", str(tmp_path / "ref.txt"), "--no-progress"], capsys)
    assert code == 2
    one_line_error(err, "ref.txt", ".csv or .json")
    bad = tmp_path / "bad.csv"
    bad.write_text("name,hash\n,\n", encoding="utf-8")
    code, _, err = run_cli(["benchmark", str(p), "--methods", "edf", "--jobs", "1", "--db", str(db),
                            "--reference", str(bad), "--no-progress"], capsys)
    assert code == 2
    one_line_error(err, "bad.csv")
    assert not db.exists()  # refused before any run


def test_library_lists_a_sets_members_with_status(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run_cli(["library", "tiny"], capsys)
    assert code == 0, err
    lines = out.splitlines()
    assert len(lines) == 24 and all(line.startswith("lib:tiny/tiny-") for line in lines)
    assert "24 instances" in err
    code, out, _ = run_cli(["library", "tiny", "--status", "open"], capsys)
    assert code == 0 and out == ""  # every tiny optimum is certified
    code, _, err = run_cli(["library", "no-such-set"], capsys)
    assert code == 2
    one_line_error(err, "no-such-set", "tiny")
