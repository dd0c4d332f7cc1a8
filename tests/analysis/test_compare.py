"""``creds compare``: one table, gaps against the exact optimum, JSON/CSV, bad input."""

from __future__ import annotations

import io
import json

import pandas as pd
import pytest

from analysis import registry
from analysis.cli import main
from analysis.cli.compare import compare_rows

EXACT = "enumerate"


@pytest.mark.skipif(not registry.available(EXACT), reason="needs the enumeration method")
def test_compare_gaps_against_enumeration() -> None:
    methods = [m for m in ("edf", "creds", "baseline") if registry.available(m)] + [EXACT]
    df = compare_rows(["lib:paper-example"], methods)
    assert list(df["method"]) == methods
    assert (df["ref"] == "optimum").all()
    opt = df[df["method"] == EXACT].iloc[0]
    assert opt["status"] == "optimal" and opt["optimal"]
    heur = df[df["method"] != EXACT]
    assert (heur["gap_missed"] >= 0).all()
    assert (heur.loc[heur["gap_missed"] == 0, "gap_rel"] >= -1e-9).all()
    # a heuristic that mitigates as many fires with the same area is optimal, and only then
    for r in heur.itertuples():
        same = r.mitigated == opt["mitigated"] and abs(r.area - opt["area"]) <= 1e-6 * opt["area"]
        assert r.optimal == same


def test_compare_json_and_csv(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["compare", "lib:paper-example", "--methods", "edf", "--json"]) == 0
    recs = json.loads(capsys.readouterr().out)
    assert len(recs) == 1 and recs[0]["method"] == "edf" and recs[0]["ref"] == "none"
    assert main(["compare", "lib:paper-example", "--methods", "edf", "--csv"]) == 0
    df = pd.read_csv(io.StringIO(capsys.readouterr().out))
    assert list(df["method"]) == ["edf"] and df["area"].iloc[0] == pytest.approx(recs[0]["area"])
    assert main(["compare", "lib:paper-example", "--methods", "edf"]) == 0
    assert "paper-example" in capsys.readouterr().out


@pytest.mark.parametrize("args", [
    ["compare", "missing.json", "--methods", "edf"],
    ["compare", "lib:paper-example", "--methods", "nope"],
    ["compare", "lib:paper-example", "--methods", "edf", "--json", "--csv"],
    ["benchmark", "lib:paper-example", "--methods", "edf", "--seeds", "x"],
])
def test_bad_input_one_line_exit_2(args: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    assert main(args) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    lines = [ln for ln in err.strip().splitlines() if "rror" in ln]
    assert len(lines) == 1, err  # one error line (click adds its usage hint for bad options)


def test_benchmark_option_parsing() -> None:
    import click

    from analysis.cli.benchmark import parse_options, parse_seeds

    assert parse_options(("creds.w1=3", 'creds.cost="baseline"', "edf.x=abc")) == {
        "creds": {"w1": 3, "cost": "baseline"}, "edf": {"x": "abc"}}
    for bad in ("w1=3", "creds.w1", ".w1=3"):
        with pytest.raises(click.BadParameter):
            parse_options((bad,))
    assert parse_seeds("0-3,7,2") == [0, 1, 2, 3, 7]
    for bad in ("3-1", "-1", "a", ""):
        with pytest.raises(click.BadParameter):
            parse_seeds(bad)


def test_benchmark_option_reaches_the_method(tmp_path, capsys: pytest.CaptureFixture[str]) -> None:
    from analysis.store import ResultsStore

    db = tmp_path / "o.db"
    assert main(["benchmark", "lib:paper-example", "--methods", "creds", "--db", str(db),
                 "--jobs", "1", "--kind", "both", "--option", "creds.w1=3"]) == 0
    with ResultsStore(db) as st:
        rows = st.rows()
    assert len(rows) == 2 and {r["kind"] for r in rows} == {"solve", "mission"}
    assert all(r["params"]["options"] == {"w1": 3} and r["status"] != "error" for r in rows)
    # an option the method does not take fails before any run, nothing is stored
    bad = tmp_path / "bad.db"
    assert main(["benchmark", "lib:paper-example", "--methods", "edf", "--db", str(bad),
                 "--jobs", "1", "--option", "edf.bogus=1"]) == 2
    assert not bad.exists()
    assert main(["benchmark", "lib:paper-example", "--methods", "edf", "--db", str(db),
                 "--option", "creds.w1=3"]) == 2


def test_benchmark_retry_failed_and_export(tmp_path, capsys: pytest.CaptureFixture[str]) -> None:
    from analysis.store import ResultsStore
    from instances import generators, write_instance

    inst = tmp_path / "nine.json"  # enumerate refuses more than 8 fires: its runs fail
    write_instance(generators.uniform(2, 9, 1), inst)
    db = tmp_path / "r.db"
    base = ["benchmark", str(inst), "--methods", "edf,enumerate", "--db", str(db), "--jobs", "1",
            "--seeds", "0-1"]
    assert main(base + ["--no-progress"]) == 1  # failed runs: exit status 1
    assert main(base + ["--resume", "--retry-failed", "--export", str(tmp_path / "r.parquet")]) == 1
    err = capsys.readouterr().err
    assert "deleted 2 failed runs" in err
    assert "2 runs stored now (2 failed)" in err
    df = pd.read_parquet(tmp_path / "r.parquet")
    assert len(df) == 4 and set(df["method"]) == {"edf", "enumerate"}
    with ResultsStore(db) as st:
        assert len(st) == 4
    assert main(base + ["--retry-failed"]) == 2  # needs --resume
