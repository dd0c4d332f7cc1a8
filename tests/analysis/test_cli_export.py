"""``creds export`` and ``creds import-solution``: a model another solver reads, and its values back.

The done-when test of issue 23, item 5: every ``lib:tiny`` instance is
exported as MPS, solved by HiGHS from the file alone (its own reader, not
this toolkit's model), and the values read back score the certified optimum
of the set's ``best.csv``.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from analysis.cli import main
from instances import evaluate, read_instance, read_solution
from instances.library import ROOT as LIBRARY

from .cli_helpers import one_line_error, run_cli

TINY = LIBRARY / "tiny"
BEST = {r["name"]: r for r in csv.DictReader(open(TINY / "best.csv", newline="", encoding="utf-8"))}


def _highs_solve(model: Path, solution: Path) -> float:
    """Solve ``model`` with HiGHS from the file (zero gap) and write its raw solution file."""
    import highspy

    h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    # a solver's default relative gap (1e-4) may stop short of the optimum: ask for zero,
    # as a user wanting the optimum would
    h.setOptionValue("mip_rel_gap", 0.0)
    assert h.readModel(str(model)) == highspy.HighsStatus.kOk
    h.run()
    assert h.getModelStatus() == highspy.HighsModelStatus.kOptimal
    assert h.writeSolution(str(solution), 0) == highspy.HighsStatus.kOk
    return float(h.getInfo().objective_function_value)


def _optimum(name: str) -> tuple[int, float]:
    row = BEST[name]
    assert row["proven"] == "True", name
    return int(row["best_mitigated"]), float(row["best_area"])


@pytest.mark.parametrize("name", sorted(BEST))
def test_mps_of_every_tiny_instance_solved_elsewhere_scores_the_proven_optimum(
        name: str, tmp_path: Path, capsys) -> None:
    """All 24 instances: export, solve the file, import, evaluate.

    Each takes two or three HiGHS solves of the cut loop and one of the file (one to four
    seconds on a busy two-core machine, the 3x6 instances the slowest); all 24 are kept,
    since each one is a different certified optimum the file must reach.
    """
    inst = read_instance(TINY / f"{name}.json")
    mps, sol, out = tmp_path / "m.mps", tmp_path / "m.sol", tmp_path / "s.json"
    code, stdout, err = run_cli(["export", f"lib:tiny/{name}", "--format", "mps", "-o", str(mps)],
                                capsys)
    assert code == 0 and stdout == "", err
    assert "tight" in err and "not tight" not in err, err
    value = _highs_solve(mps, sol)
    code, stdout, err = run_cli(["import-solution", f"lib:tiny/{name}", str(sol), "-o", str(out)],
                                capsys)
    assert code == 0 and stdout == "", err
    plan, doc = read_solution(out, inst)
    ev = evaluate(inst, plan)
    count, area = _optimum(name)
    assert ev.mitigated == count
    assert ev.area == pytest.approx(area, rel=1e-6)
    # the file's objective is the figure at the optimum (its offset is W times the count)
    assert value == pytest.approx(area, rel=1e-6)
    assert doc["objective"]["area"] == pytest.approx(area, rel=1e-6)


def test_lp_round_trip_and_the_three_value_formats_give_one_solution(tmp_path: Path,
                                                                    capsys) -> None:
    import highspy

    name = "tiny-3x5-c3"
    lp = tmp_path / "m.lp"
    assert main(["export", f"lib:tiny/{name}", "--format", "lp", "-o", str(lp)]) == 0
    text = lp.read_text()
    assert text.startswith("\\ creds-toolkit") and "assign_U1_f1" in text
    raw = tmp_path / "m.highs"
    _highs_solve(lp, raw)
    h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    h.readModel(str(lp))
    h.setOptionValue("mip_rel_gap", 0.0)
    h.run()
    names = h.getLp().col_names_
    x = h.getSolution().col_value
    # Gurobi's .sol (comments, NAME VALUE), SCIP's (a header, only the non-zeros, "(obj:..)")
    gurobi = tmp_path / "m.sol"
    gurobi.write_text("# Solution for model creds\n# Objective value = 1\n"
                      + "".join(f"{n} {v!r}\n" for n, v in zip(names, x, strict=True)))
    scip = tmp_path / "scip.sol"
    scip.write_text("solution status: optimal solution found\nobjective value: 1\n"
                    + "".join(f"{n}  {v!r} \t(obj:0)\n" for n, v in zip(names, x, strict=True)
                              if abs(v) > 1e-12))
    table = tmp_path / "m.csv"
    table.write_text("name,value\n" + "".join(f"{n},{v!r}\n" for n, v in zip(names, x, strict=True)))
    docs = []
    for k, values in enumerate((raw, gurobi, scip, table)):
        out = tmp_path / f"s{k}.json"
        code, _, err = run_cli(["import-solution", f"lib:tiny/{name}", str(values), "-o",
                                str(out)], capsys)
        assert code == 0, err
        doc = json.loads(out.read_text())
        docs.append({key: doc[key] for key in ("routes", "objective", "status", "method")})
        assert doc["info"]["imported"]["format"] == ["highs", "sol", "sol", "csv"][k]
    assert all(d == docs[0] for d in docs)
    assert docs[0]["objective"]["mitigated"] == _optimum(name)[0]
    assert docs[0]["objective"]["area"] == pytest.approx(_optimum(name)[1], rel=1e-6)
    # the file creds evaluate scores
    code, stdout, err = run_cli(["evaluate", f"lib:tiny/{name}", str(tmp_path / "s0.json"),
                                 "--json"], capsys)
    assert code == 0, err
    assert json.loads(stdout)["objective"]["mitigated"] == _optimum(name)[0]


def test_untightened_export_is_a_valid_model_with_a_lower_bound(tmp_path: Path, capsys) -> None:
    name = "tiny-2x4-u4"  # the one whose first model's optimum is not the true optimum
    mps, sol, out = tmp_path / "m.mps", tmp_path / "m.sol", tmp_path / "s.json"
    code, _, err = run_cli(["export", f"lib:tiny/{name}", "--format", "mps", "--rounds", "0",
                            "-o", str(mps)], capsys)
    assert code == 0 and "not tightened" in err, err
    assert any("not tightened" in line for line in mps.read_text().splitlines()[:8])
    value = _highs_solve(mps, sol)
    assert main(["import-solution", f"lib:tiny/{name}", str(sol), "-o", str(out)]) == 0
    capsys.readouterr()
    count, area = _optimum(name)
    ev = evaluate(read_instance(TINY / f"{name}.json"), read_solution(out, read_instance(
        TINY / f"{name}.json"))[0])
    assert value < area * (1 - 1e-9)  # a relaxation: below the optimum
    assert ev.mitigated <= count and (ev.mitigated < count or ev.area >= area * (1 - 1e-9))


def test_csv_export_of_an_instance_and_of_a_solution(tmp_path: Path, capsys) -> None:
    from instances.csv_io import read_instance_csv, read_routes_csv

    folder = tmp_path / "tables"
    code, _, err = run_cli(["export", "lib:paper-example", "--format", "csv", "-o", str(folder)],
                           capsys)
    assert code == 0, err
    inst = read_instance(LIBRARY / "paper-example.json")
    assert read_instance_csv(folder).to_json() == inst.to_json()
    sol = tmp_path / "s.json"
    assert main(["solve", "lib:paper-example", "-m", "edf", "-o", str(sol)]) == 0
    capsys.readouterr()
    code, _, err = run_cli(["export", str(sol), "--format", "csv", "-o", str(folder)], capsys)
    assert code == 0, err
    plan, _ = read_solution(sol, inst)
    routes = read_routes_csv(folder / "routes.csv")
    assert {u: r for u, r in plan.to_ids(inst).items() if r} == routes


@pytest.mark.parametrize("args,words", [
    (["export", "missing.json", "--format", "mps", "-o", "{tmp}/m.mps"], ["missing.json"]),
    (["export", "lib:paper-example", "--format", "xls", "-o", "{tmp}/m.mps"], ["--format"]),
    (["export", "lib:paper-example", "--format", "mps", "-o", "{tmp}/m.lp"], [".mps"]),
    (["export", "lib:paper-example", "--format", "mps", "-o", "{tmp}/old.mps"], ["--force"]),
    (["export", "lib:paper-example", "--format", "csv", "-o", "{tmp}/old.mps"], ["not a folder"]),
    (["export", "lib:paper-example", "--format", "mps", "-o", "/proc/m.mps"], ["cannot write"]),
    (["export", "lib:paper-example", "--format", "mps", "--objective", "makespan",
      "--time-limit", "0", "-o", "{tmp}/m.mps"], ["--time-limit"]),
    (["export", "{tmp}/sol.json", "--format", "mps", "-o", "{tmp}/m.mps"], ["only", "csv"]),
    (["import-solution", "lib:paper-example", "{tmp}/none.sol", "-o", "{tmp}/s.json"],
     ["none.sol", "no such file"]),
    (["import-solution", "lib:paper-example", "{tmp}/bad.sol", "-o", "{tmp}/s.json"],
     ["bad.sol", "not a variable", "x_1"]),
    (["import-solution", "lib:paper-example", "{tmp}/frac.csv", "-o", "{tmp}/s.json"],
     ["frac.csv", "0 or 1"]),
    (["import-solution", "lib:paper-example", "{tmp}/nan.csv", "-o", "{tmp}/s.json"],
     ["nan.csv", "line 2", "finite"]),
    (["import-solution", "lib:paper-example", "{tmp}/empty.sol", "-o", "{tmp}/s.json"],
     ["empty.sol", "no value"]),
    (["import-solution", "lib:paper-example", "{tmp}/infeasible.highs", "-o", "{tmp}/s.json"],
     ["infeasible.highs", "no primal solution"]),
    (["import-solution", "lib:paper-example", "{tmp}/bad.sol", "-o", "{tmp}/old.mps"],
     ["--force"]),
    (["import-solution", "lib:paper-example", "{tmp}/bad.sol", "--format", "mps", "-o",
      "{tmp}/s.json"], ["--format"]),
])
def test_bad_input_is_one_line_and_status_2(args: list[str], words: list[str], tmp_path: Path,
                                            capsys) -> None:
    (tmp_path / "old.mps").write_text("keep")
    (tmp_path / "bad.sol").write_text("# a model of something else\nx_1 1\n")
    (tmp_path / "frac.csv").write_text("assign_U1_f1,0.5\n")
    (tmp_path / "nan.csv").write_text("name,value\nassign_U1_f1,nan\n")
    (tmp_path / "empty.sol").write_text("# nothing\n")
    (tmp_path / "infeasible.highs").write_text("Model status\nInfeasible\n\n"
                                               "# Primal solution values\nNone\n")
    (tmp_path / "sol.json").write_text(json.dumps({"format": "creds-solution/1", "routes": {}}))
    code, out, err = run_cli([a.replace("{tmp}", str(tmp_path)) for a in args], capsys)
    assert code == 2 and out == ""
    one_line_error(err, *words)
    assert (tmp_path / "old.mps").read_text() == "keep"


def test_values_of_another_instance_with_the_same_ids_are_refused(tmp_path: Path,
                                                                 capsys) -> None:
    mps, sol = tmp_path / "m.mps", tmp_path / "m.sol"
    assert main(["export", "lib:tiny/tiny-2x4-u4", "--format", "mps", "-o", str(mps)]) == 0
    capsys.readouterr()
    _highs_solve(mps, sol)
    code, _, err = run_cli(["import-solution", "lib:tiny/tiny-2x4-c1", str(sol), "-o",
                            str(tmp_path / "s.json")], capsys)
    assert code == 2
    one_line_error(err, "violate", "not a solution", "tiny-2x4-c1")
    assert not (tmp_path / "s.json").exists()


def test_stdout_stays_clean_with_the_solver_log(tmp_path: Path) -> None:
    """As a process: HiGHS's banner and log (--log) reach stderr, never stdout."""
    import subprocess

    from tests.paths import ROOT

    from .cli_helpers import CREDS

    mps = tmp_path / "m.mps"
    p = subprocess.run([*CREDS, "export", "lib:tiny/tiny-2x4-c1", "--format", "mps", "-o",
                        str(mps), "--log"], capture_output=True, text=True, cwd=ROOT,
                       timeout=300)
    assert p.returncode == 0 and p.stdout == "", (p.stdout[-400:], p.stderr[-400:])
    assert "HiGHS" in p.stderr and "wrote" in p.stderr
    sol = tmp_path / "m.sol"
    _highs_solve(mps, sol)
    p = subprocess.run([*CREDS, "import-solution", "lib:tiny/tiny-2x4-c1", str(sol), "-o",
                        str(tmp_path / "s.json")], capture_output=True, text=True, cwd=ROOT,
                       timeout=300)
    assert p.returncode == 0 and p.stdout == "", p.stderr[-400:]
