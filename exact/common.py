"""The exact backends' shared names, re-exported for callers outside ``exact`` from the modules that hold them.

:mod:`exact.problem` (the prepared problem, the budget), :mod:`exact.bounds`
(bounds, statuses, :func:`finish`), :mod:`exact.incumbent` (plans scored by the
evaluator, start plans), :mod:`exact.solvers` (HiGHS, CP-SAT, silencing),
:mod:`exact.options` (option checks).
"""

from __future__ import annotations

from .bounds import REL_TOL, Bound, bound_dict, finish, trivial_count_bound, trivial_figure_bound
from .incumbent import best_start, check_start_plans, keep_better, local_routes, plan_key
from .options import check_common_args
from .problem import DEADLINE_EPS, BoolArray, Budget, FloatArray, Prepared, prepare
from .solvers import MilpOutcome, cpsat_solver, quiet, solve_highs, solver_log, solver_output

__all__ = [
    "DEADLINE_EPS", "REL_TOL", "BoolArray", "Bound", "Budget", "FloatArray", "MilpOutcome",
    "Prepared", "best_start", "bound_dict", "check_common_args", "check_start_plans",
    "cpsat_solver", "finish", "keep_better", "local_routes", "plan_key", "prepare", "quiet",
    "solve_highs", "solver_log", "solver_output", "trivial_count_bound", "trivial_figure_bound",
]
