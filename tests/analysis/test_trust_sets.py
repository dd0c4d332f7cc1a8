"""A set appears whole or not at all, and benchmark refuses a mixed folder."""

from __future__ import annotations

import csv
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from .cli_helpers import CREDS, one_line_error, run_cli


def gen(folder: Path, count: int, capsys: pytest.CaptureFixture[str], *extra: str,
        seed: int = 0) -> tuple[int, str, str]:
    return run_cli(["generate", "--uavs", "2", "--fires", "4", "--seed", str(seed),
                    "--count", str(count), "--out-dir", str(folder), *extra], capsys)


def test_generate_refuses_a_non_empty_folder(tmp_path: Path, capsys) -> None:
    d = tmp_path / "D"
    assert gen(d, 3, capsys)[0] == 0
    before = sorted(p.name for p in d.iterdir())
    code, _, err = gen(d, 3, capsys, seed=1)
    assert code == 2
    one_line_error(err, "--out-dir", str(d), "not empty")
    assert sorted(p.name for p in d.iterdir()) == before  # nothing added: no mixed set


def test_generate_force_replaces_only_its_own_set(tmp_path: Path, capsys) -> None:
    d = tmp_path / "D"
    assert gen(d, 3, capsys)[0] == 0
    assert gen(d, 2, capsys, "--force", seed=5)[0] == 0
    files = sorted(p.name for p in d.glob("*.json"))
    with open(d / "index.csv", newline="") as fh:
        assert sorted(r["file"] for r in csv.DictReader(fh)) == files
    assert len(files) == 2
    # a file the generator did not write is never deleted: refused instead
    (d / "notes.txt").write_text("mine")
    code, _, err = gen(d, 2, capsys, "--force", seed=6)
    assert code == 2
    one_line_error(err, "--out-dir", "notes.txt")
    assert (d / "notes.txt").read_text() == "mine" and len(list(d.glob("*.json"))) == 2


def test_generate_into_an_empty_folder_leaves_no_temporary_folder(tmp_path: Path, capsys) -> None:
    d = tmp_path / "D"
    d.mkdir()
    assert gen(d, 3, capsys)[0] == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["D"]
    assert len(list(d.glob("*.json"))) == 3 and (d / "index.csv").is_file()


def test_failed_generate_leaves_no_partial_set(tmp_path: Path, capsys, monkeypatch) -> None:
    from instances import generators

    real = generators.write_instance
    calls = {"n": 0}

    def dies_on_the_third(inst, path):  # type: ignore[no-untyped-def]
        calls["n"] += 1
        if calls["n"] == 3:
            raise KeyboardInterrupt
        return real(inst, path)

    monkeypatch.setattr(generators, "write_instance", dies_on_the_third)
    code, _, err = gen(tmp_path / "D", 10, capsys)
    assert code == 130 and "interrupted" in err
    assert list(tmp_path.iterdir()) == []  # neither D nor its temporary sibling


@pytest.mark.skipif(sys.platform == "win32", reason="SIGINT to a child process")
def test_ctrl_c_during_generate_leaves_no_partial_set(tmp_path: Path) -> None:
    d = tmp_path / "D"
    proc = subprocess.Popen([*CREDS, "generate", "--uavs", "3", "--fires", "400", "--count",
                             "5000", "--out-dir", str(d)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, cwd=tmp_path)
    try:
        deadline = time.monotonic() + 60
        # wait until the set is half-written (some files in the temporary folder)
        while time.monotonic() < deadline:
            partial = [p for p in tmp_path.iterdir() if p.name.startswith(".D.partial")]
            if partial and len(list(partial[0].glob("*.json"))) >= 3:
                break
            assert proc.poll() is None, proc.communicate()
            time.sleep(0.05)
        else:
            pytest.fail("generate wrote no file within 60 s")
        assert not d.exists()  # the set's folder appears only when complete
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 130 and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


def test_benchmark_refuses_a_folder_with_a_file_the_index_does_not_list(tmp_path: Path,
                                                                         capsys) -> None:
    d = tmp_path / "D"
    assert gen(d, 3, capsys)[0] == 0
    other = tmp_path / "E"
    assert gen(other, 1, capsys, seed=9)[0] == 0
    stray = next(other.glob("*.json"))
    os.replace(stray, d / stray.name)  # a mixed set: index.csv lists 3, the folder holds 4
    db = tmp_path / "r.db"
    code, out, err = run_cli(["benchmark", str(d), "-m", "edf", "--db", str(db), "-j", "1"],
                             capsys)
    assert code == 2 and out == ""
    one_line_error(err, str(d), stray.name, "index.csv")
    assert not db.exists()


def test_benchmark_refuses_a_folder_missing_a_listed_file(tmp_path: Path, capsys) -> None:
    d = tmp_path / "D"
    assert gen(d, 3, capsys)[0] == 0
    gone = sorted(d.glob("*.json"))[1]
    gone.unlink()
    code, _, err = run_cli(["benchmark", str(d), "-m", "edf", "--db", str(tmp_path / "r.db")],
                           capsys)
    assert code == 2
    one_line_error(err, str(d), gone.name, "missing")


def test_benchmark_refuses_a_file_edited_after_the_index(tmp_path: Path, capsys) -> None:
    import json

    d = tmp_path / "D"
    assert gen(d, 2, capsys)[0] == 0
    f = sorted(d.glob("*.json"))[0]
    doc = json.loads(f.read_text())
    doc["uavs"][0]["speed"] = 3.5
    f.write_text(json.dumps(doc))
    code, _, err = run_cli(["benchmark", str(d), "-m", "edf", "--db", str(tmp_path / "r.db")],
                           capsys)
    assert code == 2
    one_line_error(err, str(d), f.name, "hash")


def test_benchmark_runs_a_consistent_set_and_a_folder_without_index(tmp_path: Path,
                                                                     capsys) -> None:
    from analysis.campaign import expand_instances

    d = tmp_path / "D"
    assert gen(d, 3, capsys)[0] == 0
    assert len(expand_instances([str(d)])) == 3
    (d / "index.csv").unlink()  # a plain folder of instance files is still a set
    assert len(expand_instances([str(d)])) == 3
    for name in ("tiny", "paper", "scale", "paper-large"):  # the shipped sets agree with their index
        assert expand_instances([f"lib:{name}"])


def test_team_only_with_the_paper_kind(capsys) -> None:
    code, out, err = run_cli(["generate", "--kind", "uniform", "--team", "homogeneous"], capsys)
    assert code == 2 and out == ""
    one_line_error(err, "--team", "paper")
    assert run_cli(["generate", "--kind", "paper", "--team", "homogeneous"], capsys)[0] == 0


def test_a_non_paper_setting_is_not_named_like_a_shipped_instance(capsys) -> None:
    import json

    from instances import library

    code, out, _ = run_cli(["generate", "--kind", "paper", "--fires", "15", "--spread-rate",
                            "0.5"], capsys)
    assert code == 0
    name = json.loads(out)["name"]
    shipped = {p.stem for p in (library.ROOT / "paper").glob("*.json")}
    assert name not in shipped and "custom" in name
    code, out, _ = run_cli(["generate", "--kind", "paper", "--fires", "15"], capsys)
    assert json.loads(out)["name"] == "paper-hetero-5x15-set0-run0" in shipped
