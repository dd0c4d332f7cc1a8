"""Solver wrappers: HiGHS through cvxpy (honest incumbent and bound), CP-SAT's set-up, and stdout silencing.

``creds solve --json`` must print exactly one JSON object, so every solver run
here is silenced (or, with ``CREDS_SOLVER_LOG=1``, its log sent to stderr).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any


class _QuietStdout:
    """Silence standard output for a block: file descriptor 1 and :data:`sys.stdout`.

    ``creds solve --json`` must print exactly one JSON object, so solver
    chatter is silenced at both levels: C++ code (HiGHS, CP-SAT) writes straight
    to the descriptor, Python code (cvxpy's verbose report) to
    :data:`sys.stdout`.
    """

    def _target(self) -> int:
        import os

        return os.open(os.devnull, os.O_WRONLY)

    def __enter__(self) -> None:
        import os
        import sys

        sys.stdout.flush()
        self._saved = os.dup(1)
        self._null = self._target()
        os.dup2(self._null, 1)
        self._py = sys.stdout
        sys.stdout = open(os.dup(self._null), "w", encoding="utf-8", errors="replace",
                             closefd=True)

    def __exit__(self, *exc: object) -> None:
        import os
        import sys

        try:
            sys.stdout.flush()
            sys.stdout.close()
        except (OSError, ValueError):
            pass
        sys.stdout = self._py
        os.dup2(self._saved, 1)
        os.close(self._saved)
        os.close(self._null)


def quiet() -> _QuietStdout:
    """Context manager silencing fd 1 (see :class:`_QuietStdout`)."""
    return _QuietStdout()


def solver_log() -> bool:
    """Whether the solvers' own logs are wanted: ``CREDS_SOLVER_LOG=1`` (``creds ... --log``)."""
    import os

    return os.environ.get("CREDS_SOLVER_LOG", "") not in ("", "0")


class _StdoutToStderr(_QuietStdout):
    """Send standard output to stderr for a block (descriptor 1 and :data:`sys.stdout`):
    solver logs reach stderr, and ``--json`` output on stdout stays clean."""

    def _target(self) -> int:
        import os
        import sys

        sys.stderr.flush()
        return os.dup(2)


def cpsat_solver(workers: int, seed: int, time_limit: float) -> Any:
    """A CP-SAT solver set up as every backend here uses it.

    ``workers`` search threads, the seed reduced to CP-SAT's range, the time
    limit when it is finite, Python's Ctrl-C handling left in place (a
    ``KeyboardInterrupt`` once the solve returns), and with :func:`solver_log` the search log
    (``log_search_progress``) sent to stderr through a callback, never to
    stdout.
    """
    import sys

    from ortools.sat.python import cp_model

    solver = cp_model.CpSolver()
    # CP-SAT's own SIGINT handler stays installed after the solve and then ends the process
    # at the next Ctrl-C (exit 130, no KeyboardInterrupt, no clean-up): Python keeps its own
    solver.parameters.catch_sigint_signal = False
    solver.parameters.num_workers = int(workers)
    solver.parameters.random_seed = int(seed) % (2**31)
    if math.isfinite(time_limit):
        solver.parameters.max_time_in_seconds = max(0.05, float(time_limit))
    if solver_log():
        solver.parameters.log_search_progress = True
        solver.parameters.log_to_stdout = False

        def to_stderr(line: str) -> None:
            sys.stderr.write(line + "\n")

        solver.log_callback = to_stderr
    return solver


def solver_output() -> _QuietStdout:
    """Context for a solver run: its log on stderr with :func:`solver_log`, else silenced."""
    return _StdoutToStderr() if solver_log() else _QuietStdout()


@dataclass
class MilpOutcome:
    """What a HiGHS MILP solve (through cvxpy) really produced.

    ``has_solution`` is read from HiGHS's primal solution status, not from
    cvxpy's status: on a time limit without incumbent cvxpy still reports
    values (zeros).
    """

    has_solution: bool
    proven: bool
    value: float  # incumbent objective (minimisation), inf without incumbent
    bound: float  # proven lower bound on the minimum (-inf if none)
    status: str
    runtime: float


def solve_highs(prob: Any, time_limit: float, *, integral_objective: bool = False,
                seed: int = 0, presolve: bool = True, cutoff: float | None = None) -> MilpOutcome:
    """Solve a cvxpy minimisation with HiGHS and report incumbent and bound honestly.

    ``presolve=False`` is much faster on the set-packing models (thousands of
    columns, a few dense rows), where HiGHS's presolve dominates the run time
    and does not honour the time limit.
    """
    import cvxpy as cp

    opts: dict[str, Any] = {
        "mip_rel_gap": 0.0,
        "mip_abs_gap": 0.999 if integral_objective else 1e-9,
        "output_flag": solver_log(),
        "random_seed": int(seed) % (2**31 - 1),
        "threads": 1,
        "mip_feasibility_tolerance": 1e-9,
        "primal_feasibility_tolerance": 1e-9,
    }
    if not presolve:
        opts["presolve"] = "off"
    if cutoff is not None and math.isfinite(cutoff):
        # HiGHS prunes every node whose bound reaches the cutoff: "infeasible" then means
        # that no solution is better than the cutoff, i.e. the optimum is >= cutoff
        opts["objective_bound"] = float(cutoff)
        # the cutoff is a known incumbent's value: primal heuristics can only find plans
        # the caller already has or worse ones, so the effort goes to the bound instead
        opts["mip_heuristic_effort"] = 0.0
    if math.isfinite(time_limit):
        opts["time_limit"] = max(0.05, float(time_limit))
    t = time.perf_counter()
    import warnings

    with solver_output(), warnings.catch_warnings():
        # cvxpy warns "Solution may be inaccurate" on HiGHS time limits; the primal solution
        # status is checked below instead
        warnings.simplefilter("ignore", UserWarning)
        try:
            # cvxpy sets HiGHS's log_to_console from ``verbose``: the log needs both
            prob.solve(solver=cp.HIGHS, verbose=solver_log(), **opts)
        except cp.SolverError as exc:
            return MilpOutcome(False, False, math.inf, -math.inf, f"error: {exc}",
                               time.perf_counter() - t)
    info = prob.solver_stats.extra_stats if prob.solver_stats is not None else None
    status = str(prob.status)
    has = bool(info is not None and int(info.primal_solution_status) == 2
               and prob.value is not None and math.isfinite(prob.value))
    proven = status == "optimal" and has
    value = float(prob.value) if has else math.inf
    bound = -math.inf
    if info is not None:
        b = float(info.mip_dual_bound)
        if math.isfinite(b):
            bound = b
    if proven:
        bound = max(bound, value) if not math.isfinite(bound) else bound
    if status == "infeasible":
        bound = math.inf if cutoff is None else float(cutoff)
    return MilpOutcome(has, proven, value, bound, status, time.perf_counter() - t)
