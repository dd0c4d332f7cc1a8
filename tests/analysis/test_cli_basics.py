"""The `creds` command: end-to-end runs and every bad-input class (exit 2, one line)."""

from __future__ import annotations

import copy
import json
import os
import subprocess
from pathlib import Path
from typing import Any

import pytest

from tests.paths import EXAMPLE

from .cli_helpers import CREDS, run_cli


def base_doc() -> dict[str, Any]:
    return json.loads((EXAMPLE).read_text())


def write(tmp: Path, name: str, doc: Any) -> str:
    p = tmp / name
    p.write_text(doc if isinstance(doc, str) else json.dumps(doc))
    return str(p)


def mutated(path: list[Any], value: Any) -> dict[str, Any]:
    doc = copy.deepcopy(base_doc())
    node: Any = doc
    for k in path[:-1]:
        node = node[k]
    node[path[-1]] = value
    return doc


INSTANCE_CASES = {
    "malformed": '{"format": "creds-instance/1", ',
    "unknown_format": mutated(["format"], "creds-instance/2"),
    "missing_field": {k: v for k, v in base_doc().items() if k != "fires"},
    "non_numeric": mutated(["fires", 1, "radius"], "big"),
    "non_finite": '{"format": "creds-instance/1", "area": {"width": 1000, "height": 1000}, '
                  '"uavs": [{"id": "U1", "x": 0, "y": 0, "speed": NaN, "quench_rate": 1, "sensing_radius": 1}], "fires": []}',
    "negative_rate": mutated(["fires", 0, "spread_rate"], -0.1),
    "zero_speed": mutated(["uavs", 0, "speed"], 0),
    "zero_quench": mutated(["uavs", 1, "quench_rate"], 0),
    "negative_radius": mutated(["fires", 2, "radius"], -5),
    "duplicate_id": mutated(["fires", 1, "id"], "f1"),
    "empty_uavs": mutated(["uavs"], []),
}


@pytest.mark.parametrize("case", sorted(INSTANCE_CASES))
@pytest.mark.parametrize("command", ["solve", "evaluate", "show"])
def test_bad_instance_exit_2_one_line(tmp_path: Path, capsys, case: str, command: str) -> None:
    inst = write(tmp_path, f"{case}.json", INSTANCE_CASES[case])
    sol = write(tmp_path, "sol.json", {"format": "creds-solution/1", "routes": {}})
    args = {"solve": ["solve", inst, "-m", "edf"], "evaluate": ["evaluate", inst, sol],
            "show": ["show", inst, "-o", str(tmp_path / "x.png")]}[command]
    code, out, err = run_cli(args, capsys)
    assert code == 2
    assert out == ""
    assert err.count("\n") == 1 and err.startswith("creds: error: ") and inst in err
    assert "Traceback" not in err


SOLUTION_CASES = {
    "unknown_fire": {"format": "creds-solution/1", "routes": {"U1": ["f1", "f99"]}},
    "fire_twice": {"format": "creds-solution/1", "routes": {"U1": ["f1"], "U2": ["f1"]}},
    "unknown_uav": {"format": "creds-solution/1", "routes": {"X": ["f1"]}},
    "unknown_format": {"format": "creds-solution/0", "routes": {}},
    "malformed": "{",
}


@pytest.mark.parametrize("case", sorted(SOLUTION_CASES))
def test_bad_solution_exit_2_one_line(tmp_path: Path, capsys, case: str) -> None:
    sol = write(tmp_path, f"{case}.json", SOLUTION_CASES[case])
    code, out, err = run_cli(["evaluate", str(EXAMPLE), sol], capsys)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and sol in err


@pytest.mark.parametrize("args", [
    ["solve", "missing.json"],
    ["solve", "lib:nope"],
    ["solve", str(EXAMPLE), "-m", "nosuch"],
    ["solve", str(EXAMPLE), "--objective", "cost"],
    ["solve", str(EXAMPLE), "--time-limit", "-1"],
    ["generate", "--kind", "uniform", "--count", "2"],
    ["generate", "--speed", "1,2,x"],
    ["nosuchcommand"],
])
def test_usage_errors_exit_2(capsys, args: list[str]) -> None:
    code, _out, err = run_cli(args, capsys)
    assert code == 2
    assert "Traceback" not in err and err.startswith("creds: error: ") and err.count("\n") == 1


def test_solve_json_is_a_solution(capsys) -> None:
    code, out, _ = run_cli(["solve", "lib:paper-example", "-m", "edf", "--json"], capsys)
    assert code == 0
    doc = json.loads(out)
    assert doc["format"] == "creds-solution/1" and doc["method"] == "edf"
    assert doc["status"] == "feasible" and doc["bound"] is None
    assert set(doc["routes"]) == {"U1", "U2"}


def test_evaluate_json_has_every_figure_and_schedule(tmp_path: Path, capsys) -> None:
    sol = write(tmp_path, "s.json", {"format": "creds-solution/1", "instance": "paper-example",
                                      "method": "hand", "routes": {"U1": ["f1", "f3", "f2"], "U2": ["f5", "f6", "f4"]}})
    code, out, _ = run_cli(["evaluate", str(EXAMPLE), sol, "--json"], capsys)
    assert code == 0
    doc = json.loads(out)
    assert doc["objective"]["mitigated"] == 6 and doc["objective"]["success"] is True
    assert set(doc["objective"]) == {"mitigated", "success", "area", "sum_start", "makespan", "quench_time", "fer"}
    assert [f["id"] for f in doc["fires"]] == [f"f{k}" for k in range(1, 7)]
    assert all(f["start"] is not None and not f["missed"] for f in doc["fires"])


def test_generate_file_and_set(tmp_path: Path, capsys) -> None:
    out_file = tmp_path / "g.json"
    assert run_cli(["generate", "--kind", "clustered", "--uavs", "3", "--fires", "9", "--seed", "4",
                    "-o", str(out_file)], capsys)[0] == 0
    again = tmp_path / "g2.json"
    assert run_cli(["generate", "--kind", "clustered", "--uavs", "3", "--fires", "9", "--seed", "4",
                    "-o", str(again)], capsys)[0] == 0
    assert out_file.read_bytes() == again.read_bytes()
    code, _, _ = run_cli(["generate", "--kind", "paper", "--fires", "15", "--team", "homogeneous",
                          "--count", "3", "--out-dir", str(tmp_path / "set")], capsys)
    assert code == 0
    assert len(list((tmp_path / "set").glob("*.json"))) == 3 and (tmp_path / "set" / "index.csv").exists()


def test_show_writes_png(tmp_path: Path, capsys) -> None:
    sol = write(tmp_path, "s.json", {"format": "creds-solution/1", "routes": {"U1": ["f1", "f3", "f2"]}})
    png = tmp_path / "map.png"
    code, _, _ = run_cli(["show", str(EXAMPLE), sol, "-o", str(png)], capsys)
    assert code == 0 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_help_on_every_command(capsys) -> None:
    from analysis.cli import cli

    for name in cli.list_commands(None):  # type: ignore[arg-type]  # lazy: not all loaded yet
        code, out, _ = run_cli([name, "--help"], capsys)
        assert code == 0 and "Usage:" in out


def test_shell_run_has_no_traceback(tmp_path: Path) -> None:
    """As a new user would: a real process, bad file, exit status 2, one line."""
    bad = write(tmp_path, "bad.json", mutated(["uavs", 0, "speed"], -1))
    env = dict(os.environ)
    proc = subprocess.run([*CREDS, "solve", bad, "-m", "edf"], capture_output=True, text=True, env=env)
    assert proc.returncode == 2
    assert proc.stdout == ""
    assert proc.stderr.strip().count("\n") == 0
    assert "uavs[0].speed" in proc.stderr and "Traceback" not in proc.stderr
