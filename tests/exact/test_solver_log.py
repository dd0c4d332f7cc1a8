"""``--log`` shows the solvers' own progress on stderr and keeps ``--json`` on stdout clean."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _solve(*args: str) -> subprocess.CompletedProcess[str]:
    env = {k: v for k, v in os.environ.items() if k != "CREDS_SOLVER_LOG"}
    return subprocess.run([sys.executable, "-c", "from analysis.cli import run; run()", "solve",
                           *args], capture_output=True, text=True, cwd=ROOT, env=env, timeout=120)


def test_log_puts_highs_and_branch_and_price_progress_on_stderr():
    p = _solve("lib:paper/paper-hetero-5x20-set0-run1", "--method", "routes", "--json",
               "--time-limit", "30", "--log")
    assert p.returncode == 0, p.stderr[-500:]
    doc = json.loads(p.stdout)  # stdout holds exactly the solution
    assert doc["format"] == "creds-solution/1"
    assert "exact.branch_price" in p.stderr and "iteration" in p.stderr
    assert "MIP" in p.stderr  # HiGHS's own log


def test_without_log_stderr_stays_quiet():
    p = _solve("lib:paper/paper-hetero-5x20-set0-run1", "--method", "routes", "--json",
               "--time-limit", "30")
    assert p.returncode == 0, p.stderr[-500:]
    json.loads(p.stdout)
    assert "MIP" not in p.stderr and "iteration" not in p.stderr


def test_ctrl_c_after_a_cpsat_solve_is_a_keyboard_interrupt() -> None:
    """CP-SAT's own SIGINT handler would outlive the solve and end the process at the next Ctrl-C."""
    import subprocess
    import sys

    code = ("import os, signal, time\n"
            "from exact import cpsat\n"
            "from instances import generators\n"
            "cpsat.solve(generators.paper(6, n_uavs=2, run=0), time_limit=5)\n"
            "try:\n"
            "    os.kill(os.getpid(), signal.SIGINT)\n"
            "    time.sleep(2)\n"
            "except KeyboardInterrupt:\n"
            "    print('interrupted')\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0 and proc.stdout.strip() == "interrupted", (proc.returncode, proc.stderr)
