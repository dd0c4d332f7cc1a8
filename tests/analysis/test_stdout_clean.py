"""Every method's ``--json --log`` output: stdout holds exactly the JSON, the logs go to stderr.

Solver libraries write to file descriptor 1 directly (HiGHS 1.16 prints its
banner there as soon as its output is switched on); the command line keeps
descriptor 1 on stderr while it runs, so no library can reach stdout.
"""

from __future__ import annotations

import csv
import io
import json
import os
import subprocess
import sys

import pytest

from tests.paths import ROOT

METHODS = ["edf", "creds", "baseline", "greedy", "creds-exchange", "cbba", "milp", "cpsat",
           "routes", "enumerate"]
#: what each exact backend's own log prints on stderr with --log
SOLVER_LOG_MARK = {"milp": "HiGHS", "routes": "HiGHS", "cpsat": "CP-SAT"}


def _creds(*args: str, env_extra: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    env = {k: v for k, v in os.environ.items() if k != "CREDS_SOLVER_LOG"}
    env.update(env_extra or {})
    return subprocess.run([sys.executable, "-c", "from analysis.cli import run; run()", *args],
                          capture_output=True, text=True, cwd=ROOT, env=env, timeout=300)


@pytest.mark.parametrize("method", METHODS)
def test_solve_json_log_keeps_stdout_parsable(method: str) -> None:
    # tiny-2x4-c1: small, and the exact backends really start their solvers on it
    p = _creds("solve", "lib:tiny/tiny-2x4-c1", "--method", method, "--json", "--log",
               "--time-limit", "20")
    assert p.returncode == 0, p.stderr[-800:]
    doc = json.loads(p.stdout)
    assert doc["format"] == "creds-solution/1" and doc["method"] == method
    assert p.stderr.strip(), "--log printed nothing on stderr"
    mark = SOLVER_LOG_MARK.get(method)
    if mark is not None:
        assert mark in p.stderr, f"{method} --log did not show the {mark} log"


def test_solver_log_env_alone_keeps_stdout_parsable() -> None:
    p = _creds("solve", "lib:paper-example", "--method", "routes", "--json",
               env_extra={"CREDS_SOLVER_LOG": "1"})
    assert p.returncode == 0, p.stderr[-800:]
    assert json.loads(p.stdout)["method"] == "routes"
    assert "HiGHS" in p.stderr


@pytest.mark.parametrize("fmt", ["--json", "--csv"])
def test_compare_machine_output_with_log(fmt: str) -> None:
    p = _creds("compare", "lib:paper-example", "--methods", "creds,milp,cpsat,routes", fmt,
               "--log", "--time-limit", "20")
    assert p.returncode == 0, p.stderr[-800:]
    if fmt == "--json":
        json.loads(p.stdout)
    else:
        rows = list(csv.DictReader(io.StringIO(p.stdout)))
        assert {r["method"] for r in rows} >= {"creds", "milp", "cpsat", "routes"}
    assert "HiGHS" in p.stderr


def test_library_into_a_closed_pipe_exits_0() -> None:
    p = subprocess.run(f"{sys.executable} -c 'from analysis.cli import run; run()' library "
                       "| head -1", shell=True, capture_output=True, text=True, cwd=ROOT,
                       timeout=120, executable="/bin/bash",
                       env={**os.environ, "PYTHONUNBUFFERED": ""})
    assert p.stdout.startswith("lib:")
    p2 = subprocess.run(["/bin/bash", "-c", f"{sys.executable} -c 'from analysis.cli import run;"
                         " run()' library | head -1 >/dev/null; echo ${PIPESTATUS[0]}"],
                        capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert p2.stdout.strip() == "0", p2.stderr


def test_simulate_json_log_keeps_stdout_parsable() -> None:
    p = _creds("simulate", "lib:paper-example", "--json", "--log", "--no-trace")
    assert p.returncode == 0, p.stderr[-800:]
    doc = json.loads(p.stdout)
    assert doc["format"] == "creds-mission/1" and "losses" in doc
    assert "creds: iteration" in p.stderr  # the planner's progress, one line per iteration
