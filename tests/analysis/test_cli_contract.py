"""The command-line contract: options checked before any work, exit statuses, solutions bound
to their instance, standard input, Ctrl-C, atomic output, strict JSON, progress on a terminal
only, drawable ids, fast start.
"""

from __future__ import annotations

import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
import warnings
from pathlib import Path
from typing import Any

import pytest

from tests.paths import EXAMPLE as _EXAMPLE

from .cli_helpers import CREDS, example_doc, one_error_line, run_cli

EXAMPLE = str(_EXAMPLE)



def other_instance(tmp: Path) -> str:
    """The example with one fire moved: same ids, another instance."""
    doc = example_doc()
    doc["fires"][0]["x"] += 50
    p = tmp / "other.json"
    p.write_text(json.dumps(doc))
    return str(p)


def solve_json(capsys: pytest.CaptureFixture[str], instance: str, tmp: Path,
               method: str = "edf") -> Path:
    code, out, _ = run_cli(["solve", instance, "-m", method, "--json"], capsys)
    assert code == 0
    p = tmp / "sol.json"
    p.write_text(out)
    return p


# -- solutions bound to instances -------------------------------------------------------


@pytest.mark.parametrize("command", ["evaluate", "show"])
def test_solution_of_another_instance_is_refused(tmp_path: Path, capsys, command: str) -> None:
    sol = solve_json(capsys, EXAMPLE, tmp_path)
    other = other_instance(tmp_path)
    args = [command, other, str(sol)] + (["-o", str(tmp_path / "m.png")] if command == "show" else [])
    code, out, err = run_cli(args, capsys)
    assert code == 2 and out == ""
    assert one_error_line(err) and "instance_hash" in err and "another instance" in err
    assert not (tmp_path / "m.png").exists()


def test_solution_carries_hash_and_version(tmp_path: Path, capsys) -> None:
    doc = json.loads(solve_json(capsys, EXAMPLE, tmp_path).read_text())
    from instances import read_instance, toolkit_version

    assert doc["instance_hash"] == read_instance(EXAMPLE).content_hash
    assert doc["toolkit_version"] == toolkit_version()


def test_evaluate_refuses_unknown_status(tmp_path: Path, capsys) -> None:
    sol = solve_json(capsys, EXAMPLE, tmp_path)
    doc = json.loads(sol.read_text())
    doc["status"] = "weird"
    sol.write_text(json.dumps(doc))
    code, out, err = run_cli(["evaluate", EXAMPLE, str(sol)], capsys)
    assert code == 2 and out == "" and one_error_line(err)
    assert "status" in err and "weird" in err


def test_evaluate_refuses_a_claimed_objective_it_does_not_reproduce(tmp_path: Path, capsys) -> None:
    sol = solve_json(capsys, EXAMPLE, tmp_path)
    doc = json.loads(sol.read_text())
    doc["objective"]["area"] = doc["objective"]["area"] / 2 + 1.0
    doc["objective"]["mitigated"] = 6
    sol.write_text(json.dumps(doc))
    code, out, err = run_cli(["evaluate", EXAMPLE, str(sol)], capsys)
    assert code == 2 and out == "" and one_error_line(err)
    assert "objective." in err and "evaluator gives" in err


def test_evaluate_accepts_its_own_solution(tmp_path: Path, capsys) -> None:
    sol = solve_json(capsys, EXAMPLE, tmp_path, method="creds")
    code, out, err = run_cli(["evaluate", EXAMPLE, str(sol), "--json"], capsys)
    assert code == 0 and err == ""
    assert json.loads(out)["status"] == "feasible"


def test_solution_without_hash_needs_the_same_name(tmp_path: Path, capsys) -> None:
    """Old or hand-written files: a name of another instance is refused; else a note."""
    routes = {"U1": ["f1", "f3", "f2"], "U2": ["f5", "f6", "f4"]}
    wrong = tmp_path / "wrong.json"
    wrong.write_text(json.dumps({"format": "creds-solution/1", "instance": "elsewhere",
                                 "routes": routes}))
    code, _, err = run_cli(["evaluate", EXAMPLE, str(wrong)], capsys)
    assert code == 2 and one_error_line(err) and "elsewhere" in err
    right = tmp_path / "right.json"
    right.write_text(json.dumps({"format": "creds-solution/1", "instance": "paper-example",
                                 "routes": routes}))
    code, _, err = run_cli(["evaluate", EXAMPLE, str(right)], capsys)
    assert code == 0 and "creds: note:" in err and "no instance_hash" in err


def test_resume_refuses_a_store_of_another_version(tmp_path: Path, capsys) -> None:
    db = tmp_path / "b.db"
    args = ["benchmark", EXAMPLE, "--methods", "edf", "--jobs", "1", "--db", str(db)]
    assert run_cli(args, capsys)[0] == 0
    con = sqlite3.connect(db)
    con.execute("UPDATE runs SET toolkit_version='0.0.1'")
    con.commit()
    con.close()
    code, _, err = run_cli([*args, "--resume"], capsys)
    assert code == 2 and one_error_line(err) and "another creds-toolkit version" in err


def test_run_key_includes_the_version() -> None:
    from analysis.store import run_key

    assert run_key("h", "edf", "solve", {}, 0, "1.0") != run_key("h", "edf", "solve", {}, 0, "1.1")


# -- options checked before any work ----------------------------------------------------


def test_benchmark_unknown_method_option_fails_before_any_run(tmp_path: Path, capsys) -> None:
    db = tmp_path / "b.db"
    t0 = time.perf_counter()
    code, _, err = run_cli(["benchmark", "lib:tiny", "--methods", "creds", "--option",
                            "creds.nosuch=3", "--jobs", "1", "--db", str(db)], capsys)
    assert code == 2 and one_error_line(err) and "nosuch" in err
    assert not db.exists()
    assert time.perf_counter() - t0 < 10


def test_benchmark_export_format_checked_first(tmp_path: Path, capsys) -> None:
    db = tmp_path / "b.db"
    code, _, err = run_cli(["benchmark", EXAMPLE, "--methods", "edf", "--jobs", "1", "--db",
                            str(db), "--export", str(tmp_path / "out.xlsx")], capsys)
    assert code == 2 and one_error_line(err) and "--export" in err
    assert not db.exists()


def test_benchmark_unreachable_scheduler(tmp_path: Path, capsys) -> None:
    db = tmp_path / "b.db"
    t0 = time.perf_counter()
    code, _, err = run_cli(["benchmark", EXAMPLE, "--methods", "edf", "--db", str(db),
                            "--scheduler", "tcp://127.0.0.1:1"], capsys)
    assert code == 2 and one_error_line(err) and "scheduler" in err
    assert time.perf_counter() - t0 < 12
    assert not db.exists()


def test_benchmark_failed_runs_exit_1_with_summary_and_messages(tmp_path: Path, capsys) -> None:
    from instances import generators

    generators.generate_set(tmp_path / "s9", "uniform", 2, seed=3, n_uavs=2, n_fires=9)
    db = tmp_path / "b.db"
    code, out, err = run_cli(["benchmark", str(tmp_path / "s9"), "--methods", "edf,enumerate",
                              "--jobs", "1", "--db", str(db)], capsys)
    assert code == 1
    assert "campaign summary" in out and "optimal" in out  # the table is the output
    assert "2 runs failed" in err and "enumerate: 2 runs" in err and "at most 8" in err


@pytest.mark.parametrize("value", ["nan", "inf", "1e400", "-inf"])
@pytest.mark.parametrize("command", [
    ["solve", EXAMPLE, "-m", "edf", "--time-limit"],
    ["simulate", EXAMPLE, "--planner", "edf", "--horizon"],
    ["generate", "--size"],
])
def test_non_finite_numbers_rejected(capsys, command: list[str], value: str) -> None:
    code, out, err = run_cli([*command, value], capsys)
    assert code == 2 and out == "" and one_error_line(err)


def test_generate_size_limit_fails_at_once(tmp_path: Path, capsys) -> None:
    t0 = time.perf_counter()
    code, _, err = run_cli(["generate", "--uavs", "2", "--fires", "1000000000", "-o",
                            str(tmp_path / "x.json")], capsys)
    assert code == 2 and one_error_line(err) and "100000" in err
    assert time.perf_counter() - t0 < 5 and not (tmp_path / "x.json").exists()
    code, _, err = run_cli(["generate", "--uavs", "20000", "-o", str(tmp_path / "x.json")], capsys)
    assert code == 2 and one_error_line(err)
    code, _, err = run_cli(["generate", "--fires", "100000", "--count", "1000", "--out-dir",
                            str(tmp_path / "set")], capsys)
    assert code == 2 and one_error_line(err) and not (tmp_path / "set").exists()


def test_generate_out_dir_without_count_writes_one_file(tmp_path: Path, capsys) -> None:
    code, out, _ = run_cli(["generate", "--out-dir", str(tmp_path / "dd")], capsys)
    assert code == 0 and out == ""
    files = list((tmp_path / "dd").glob("*.json"))
    assert len(files) == 1 and json.loads(files[0].read_text())["format"] == "creds-instance/1"


def test_generate_does_not_overwrite_without_force(tmp_path: Path, capsys) -> None:
    p = tmp_path / "g.json"
    p.write_text("keep")
    code, _, err = run_cli(["generate", "-o", str(p)], capsys)
    assert code == 2 and one_error_line(err) and "--force" in err
    assert p.read_text() == "keep"
    assert run_cli(["generate", "-o", str(p), "--force"], capsys)[0] == 0
    assert json.loads(p.read_text())["format"] == "creds-instance/1"


def test_simulate_plot_creates_its_folder(tmp_path: Path, capsys) -> None:
    png = tmp_path / "missing" / "dir" / "x.png"
    code, _, err = run_cli(["simulate", EXAMPLE, "--planner", "edf", "--plot", str(png)], capsys)
    assert code == 0, err
    assert png.read_bytes()[:4] == b"\x89PNG"
    assert [p.name for p in png.parent.iterdir()] == ["x.png"]  # no temporary file left


def test_solve_option_reaches_the_method(tmp_path: Path, capsys) -> None:
    from instances import generators, write_instance

    inst = tmp_path / "nine.json"
    write_instance(generators.uniform(2, 9, 5), inst)
    code, _, err = run_cli(["solve", str(inst), "-m", "enumerate"], capsys)
    assert code == 2 and "max_fires" in err
    code, out, err = run_cli(["solve", str(inst), "-m", "enumerate", "--option", "max_fires=9",
                              "--json"], capsys)
    assert code == 0, err
    assert json.loads(out)["status"] == "optimal"
    code, _, err = run_cli(["solve", str(inst), "-m", "edf", "--option", "nosuch=1"], capsys)
    assert code == 2 and one_error_line(err) and "nosuch" in err


def test_solve_and_compare_take_log(capsys) -> None:
    code, out, _ = run_cli(["solve", EXAMPLE, "-m", "edf", "--log", "--json"], capsys)
    assert code == 0 and json.loads(out)["method"] == "edf"
    code, out, _ = run_cli(["compare", EXAMPLE, "--methods", "edf", "--verbose", "--json",
                            "--option", "edf.nosuch=1"], capsys)
    assert code == 2


def test_solve_reads_standard_input() -> None:
    proc = subprocess.run([*CREDS, "solve", "-", "-m", "edf", "--json"], input=Path(EXAMPLE).read_text(),
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["instance"] == "paper-example"
    proc = subprocess.run([*CREDS, "solve", "-", "-m", "edf"], input="", capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 2 and one_error_line(proc.stderr) and "<stdin>" in proc.stderr


# -- Ctrl-C -------------------------------------------------------------------------------


def test_ctrl_c_during_start_up_exits_130_without_traceback() -> None:
    """SIGINT at several moments of `creds solve` (most of them during its imports).

    A SIGINT that arrives while CPython itself is still initialising (processing
    the site-packages ``.pth`` files, before any code of the toolkit runs) ends
    the interpreter with CPython's own ``Fatal Python error: init_import_site``,
    and one that arrives before the first line of ``analysis.cli`` has run gives
    CPython's default KeyboardInterrupt traceback with no frame of the toolkit;
    nothing of the toolkit can run that early. On a loaded machine that window
    can last longer than the first delays, so such a case is recognised and the
    test goes on to later delays until it has seen the toolkit's own handling.
    """
    codes = []
    for delay in (0.05, 0.1, 0.15, 0.2, 0.3, 0.5, 0.8, 1.2):
        proc = subprocess.Popen([*CREDS, "solve", EXAMPLE, "-m", "creds"], stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True)
        time.sleep(delay)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
        if "Fatal Python error: init_import_site" in err:
            continue  # before the interpreter could run any code (docstring)
        if "Traceback" in err and not any(f"{os.sep}{pkg}{os.sep}" in err
                                          for pkg in ("analysis", "instances", "creds", "exact")):
            # interrupted in the interpreter's own start (``-c``'s first statement, before the
            # first line of analysis.cli ran): no code of the toolkit on the stack
            continue
        assert "Traceback" not in err and "KeyboardInterrupt" not in err, err
        # -SIGINT only if the signal came before the interpreter installed its handler
        assert proc.returncode in (0, 130, -signal.SIGINT), (proc.returncode, err)
        if proc.returncode == 130:
            assert err.strip() == "creds: interrupted"  # click adds a newline after ^C
        codes.append(proc.returncode)
        if 130 in codes and delay >= 0.3:
            break
    assert 130 in codes


def test_interrupted_report_leaves_no_partial_folder(tmp_path: Path, capsys, monkeypatch) -> None:
    db = tmp_path / "b.db"
    assert run_cli(["benchmark", EXAMPLE, "--methods", "edf", "--jobs", "1", "--db", str(db)],
                   capsys)[0] == 0
    import analysis.report as report

    real = report.write_plots

    def plots_then_ctrl_c(df: Any, out: Path) -> Any:
        real(df, out)  # the PNGs are written, report.md not yet
        raise KeyboardInterrupt

    monkeypatch.setattr(report, "write_plots", plots_then_ctrl_c)
    out = tmp_path / "rep"
    code, _, err = run_cli(["report", "--db", str(db), "--out", str(out)], capsys)
    assert code == 130 and err.strip().endswith("interrupted")
    assert not out.exists()
    assert list(tmp_path.iterdir()) == [db] or all(p.name.startswith("b.db") for p in tmp_path.iterdir())
    monkeypatch.setattr(report, "write_plots", real)
    assert run_cli(["report", "--db", str(db), "--out", str(out)], capsys)[0] == 0
    assert (out / "report.md").exists() and list(out.glob("*.png"))


def test_solution_file_written_atomically(tmp_path: Path, capsys, monkeypatch) -> None:
    """A failure while writing leaves the earlier file untouched and no temporary file."""
    target = tmp_path / "s.json"
    target.write_text("old")
    import instances.io as io

    def boom(*a: Any, **k: Any) -> str:
        raise KeyboardInterrupt

    monkeypatch.setattr(io, "solution_json", boom)
    code, _, _ = run_cli(["solve", EXAMPLE, "-m", "edf", "-o", str(target), "--force"], capsys)
    assert code == 130
    assert target.read_text() == "old" and [p.name for p in tmp_path.iterdir()] == ["s.json"]


# -- strict JSON ----------------------------------------------------------------------------


def _strict(text: str) -> Any:
    def bad(token: str) -> Any:
        raise AssertionError(f"non-finite JSON number {token}")

    doc = json.loads(text, parse_constant=bad)
    json.dumps(doc, allow_nan=False)
    return doc


def unbounded(instance: Any, **kwargs: Any) -> Any:
    """A method whose statistics hold infinities (as ``routes``' ``cg_count_lp`` can)."""
    from instances import Plan, make_result

    return make_result(instance, Plan.from_ids(instance, {}), "unbounded", "time_limit",
                       runtime_s=0.0, bound={"mitigated": instance.n_fires, "area": float("-inf")},
                       info={"cg_count_lp": float("inf"), "gap": float("nan")})


@pytest.fixture
def unbounded_method(monkeypatch: pytest.MonkeyPatch) -> str:
    try:
        from analysis import registry

        registry.register("unbounded", unbounded, kind="heuristic")
        yield "unbounded"
        registry.unregister("unbounded")
    except ImportError:  # the registry before it moved
        from creds import registry as old

        spec = old.MethodSpec("unbounded", f"{__name__}:unbounded", "heuristic", "test")
        monkeypatch.setitem(old.METHODS, "unbounded", spec)
        yield "unbounded"


def test_infinite_statistics_give_strict_json(tmp_path: Path, capsys, unbounded_method: str) -> None:
    """``creds solve --json`` failed with 'Out of range float values are not JSON compliant'."""
    out_file = tmp_path / "s.json"
    code, out, err = run_cli(["solve", EXAMPLE, "-m", unbounded_method, "--json", "-o",
                              str(out_file)], capsys)
    assert code == 0, err
    doc = _strict(out)
    assert doc["info"]["cg_count_lp"] is None and doc["bound"]["area"] is None
    assert _strict(out_file.read_text())["info"]["gap"] is None


def test_every_json_output_is_strict(tmp_path: Path, capsys) -> None:
    sol = solve_json(capsys, EXAMPLE, tmp_path)
    commands = [
        ["solve", EXAMPLE, "-m", "creds", "--json", "--schedule"],
        ["solve", EXAMPLE, "-m", "enumerate", "--json"],
        ["evaluate", EXAMPLE, str(sol), "--json"],
        ["simulate", EXAMPLE, "--planner", "edf", "--json"],
        ["convergence", "--runs", "1", "--fires", "15", "--teams", "homogeneous", "--json"],
        ["compare", EXAMPLE, "--methods", "edf,creds", "--json"],
    ]
    for args in commands:
        code, out, err = run_cli(args, capsys)
        assert code == 0, (args, err)
        _strict(out)


# -- progress on a terminal only ----------------------------------------------------------


def _as_terminal(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(sys.stdout, "isatty", lambda: True, raising=False)
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True, raising=False)
    monkeypatch.setattr("os.isatty", lambda fd: True)
    monkeypatch.setenv("TERM", "xterm")
    monkeypatch.delenv("NO_COLOR", raising=False)


CONVERGENCE = ["convergence", "--runs", "2", "--fires", "15", "--teams", "homogeneous",
               "--costs", "dpmc"]


def test_convergence_progress_on_a_terminal(capsys, monkeypatch) -> None:
    code, _, err = run_cli(CONVERGENCE, capsys)
    assert code == 0 and "planner runs" not in err  # not a terminal: quiet
    _as_terminal(monkeypatch)
    code, _, err = run_cli([*CONVERGENCE, "--json"], capsys)
    assert code == 0 and "planner runs" not in err  # --json: quiet
    code, _, err = run_cli(CONVERGENCE, capsys)
    assert code == 0 and "planner runs" in err


def test_animation_progress_on_a_terminal(tmp_path: Path, capsys, monkeypatch) -> None:
    gif = tmp_path / "a" / "r.gif"
    args = ["simulate", EXAMPLE, "--planner", "edf", "--animate", str(gif), "--frames", "3",
            "--force"]
    code, _, err = run_cli(args, capsys)
    assert code == 0 and "rendering" not in err and gif.read_bytes()[:3] == b"GIF"
    _as_terminal(monkeypatch)
    code, _, err = run_cli(args, capsys)
    assert code == 0 and "rendering" in err


def test_report_progress_on_a_terminal(tmp_path: Path, capsys, monkeypatch) -> None:
    db = tmp_path / "b.db"
    assert run_cli(["benchmark", EXAMPLE, "--methods", "edf", "--jobs", "1", "--db", str(db)],
                   capsys)[0] == 0
    code, _, err = run_cli(["report", "--db", str(db), "--out", str(tmp_path / "r1"),
                            "--no-plots"], capsys)
    assert code == 0 and "writing report" not in err
    _as_terminal(monkeypatch)
    code, _, err = run_cli(["report", "--db", str(db), "--out", str(tmp_path / "r2"),
                            "--no-plots"], capsys)
    assert code == 0 and "writing report" in err


# -- unicode ids ----------------------------------------------------------------------------


def test_show_draws_ids_of_any_script_without_warnings(tmp_path: Path, capsys) -> None:
    doc = example_doc()
    doc["name"] = "例"
    for k, f in enumerate(doc["fires"]):
        f["id"] = f"火{k}"
    doc["uavs"][0]["id"] = "無人機"
    inst = tmp_path / "u.json"
    inst.write_text(json.dumps(doc, ensure_ascii=False), encoding="utf-8")
    code, out, _ = run_cli(["solve", str(inst), "-m", "edf", "--json"], capsys)
    sol = tmp_path / "u.sol.json"
    sol.write_text(out, encoding="utf-8")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        code, _, err = run_cli(["show", str(inst), str(sol), "-o", str(tmp_path / "u.png")], capsys)
    assert code == 0, err
    assert [str(w.message) for w in caught] == []
    assert "missing from" not in err
    assert (tmp_path / "u.png").read_bytes()[:4] == b"\x89PNG"


def test_drawable_keeps_ids_distinct() -> None:
    from analysis.cli.display import drawable

    assert drawable("f1") == "f1" and drawable("Ж") == "Ж"  # DejaVu Sans has Cyrillic
    assert drawable("火1") != drawable("災1") and drawable("火1").isascii()


# -- fast start -------------------------------------------------------------------------


HEAVY = ("numpy", "pandas", "pyarrow", "networkx", "dask", "distributed", "matplotlib", "cvxpy",
         "ortools", "scipy")


def _imported_after(args: list[str]) -> list[str]:
    code = ("import sys, io, contextlib\nfrom analysis.cli import main\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            f"    rc = main({args!r})\n"
            f"print(rc, [m for m in {HEAVY!r} if m in sys.modules])")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    rc, _, mods = proc.stdout.strip().partition(" ")
    assert rc == "0", proc.stderr
    return list(eval(mods))  # noqa: S307 - our own print of a list of names


def test_help_imports_nothing_heavy() -> None:
    assert _imported_after(["--help"]) == []


def test_solve_imports_only_what_it_needs() -> None:
    heavy = _imported_after(["solve", "lib:paper-example"])
    assert not {"pandas", "pyarrow", "dask", "distributed", "matplotlib", "cvxpy"} & set(heavy)


def test_help_lists_every_command(capsys) -> None:
    code, out, _ = run_cli(["--help"], capsys)
    assert code == 0
    from analysis.cli import cli

    names = cli.list_commands(None)  # type: ignore[arg-type]
    assert {"solve", "evaluate", "benchmark", "report"} <= set(names)
    for name in names:
        assert name in out
        c, o, _ = run_cli([name, "--help"], capsys)
        assert c == 0 and "Usage:" in o


def test_compare_and_benchmark_read_standard_input(tmp_path: Path) -> None:
    text = Path(EXAMPLE).read_text()
    proc = subprocess.run([*CREDS, "compare", "-", "--methods", "edf", "--json"], input=text,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert [r["instance"] for r in _strict(proc.stdout)] == ["paper-example"]
    db = tmp_path / "s.db"
    proc = subprocess.run([*CREDS, "benchmark", "-", "--methods", "edf", "--jobs", "1", "--db",
                           str(db)], input=text, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert "campaign summary" in proc.stdout


def test_instances_import_is_light() -> None:
    code = ("import sys, instances; instances.Instance; "
            "print([m for m in ('pandas', 'scipy', 'matplotlib', 'networkx', 'click', 'rich') "
            "if m in sys.modules])")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0 and proc.stdout.strip() == "[]", proc.stderr


def test_resume_refuses_a_store_keyed_without_the_version(tmp_path: Path, capsys) -> None:
    """A store of before the version entered the key would have every run rerun, twice stored."""
    db = tmp_path / "b.db"
    args = ["benchmark", EXAMPLE, "--methods", "edf", "--jobs", "1", "--db", str(db)]
    assert run_cli(args, capsys)[0] == 0
    assert run_cli([*args, "--resume"], capsys)[0] == 0  # same version: nothing to do
    import hashlib

    from analysis.store import canonical_json

    con = sqlite3.connect(db)
    h, method, kind, params, seed = con.execute(
        "SELECT instance_hash, method, kind, params, seed FROM runs").fetchone()
    old = hashlib.sha256(canonical_json({"instance": h, "method": method, "kind": kind,
                                         "params": json.loads(params), "seed": seed})
                         .encode()).hexdigest()
    con.execute("UPDATE runs SET run_key=?", (old,))
    con.commit()
    con.close()
    code, _, err = run_cli([*args, "--resume"], capsys)
    assert code == 2 and one_error_line(err) and "run keys" in err
