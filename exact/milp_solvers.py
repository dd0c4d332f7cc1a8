"""The MIP solver ``milp`` runs its models with: HiGHS by default, or another MIP solver cvxpy has installed.

HiGHS goes through :func:`exact.solvers.solve_highs` (time limit, seed, one
thread, zero gap, the objective cutoff, its own MIP bound). Any other solver
in both ``cvxpy.installed_solvers()`` and cvxpy's MIP-capable list is called
through ``problem.solve(solver=NAME)``. cvxpy has no common names for a time
limit, a zero optimality gap or a proven bound, so:

* the time limit and a zero gap are passed only to the solvers of
  :data:`SETTINGS` (SciPy's ``milp``, SCIP, Gurobi, CPLEX), in each one's own
  option names; another solver runs with its defaults and no time limit;
* a solver's ``optimal`` is taken as proven (bound = its value) only for the
  solvers of :data:`SETTINGS`, whose gap is set to zero; the bound of an
  unfinished solve is read where cvxpy exposes it
  (``problem.solver_stats.extra_stats["mip_dual_bound"]``, SciPy), else none;
* a cutoff becomes the row ``objective <= cutoff`` (HiGHS takes it as its
  ``objective_bound``): "infeasible" then means no solution within it.
"""

from __future__ import annotations

import math
import time
import warnings
from collections.abc import Callable
from typing import Any

from .solvers import MilpOutcome, solve_highs, solver_log, solver_output

#: The solver ``milp`` uses unless ``solver=NAME`` is given.
DEFAULT_SOLVER = "HIGHS"


def _scipy(seconds: float | None) -> dict[str, Any]:
    opts: dict[str, Any] = {"mip_rel_gap": 0.0, "disp": solver_log()}
    if seconds is not None:
        opts["time_limit"] = seconds
    return {"scipy_options": opts}


def _scip(seconds: float | None) -> dict[str, Any]:
    params: dict[str, Any] = {"limits/gap": 0.0, "limits/absgap": 1e-9}
    if seconds is not None:
        params["limits/time"] = seconds
    return {"scip_params": params}


def _gurobi(seconds: float | None) -> dict[str, Any]:
    opts: dict[str, Any] = {"MIPGap": 0.0, "MIPGapAbs": 1e-9, "Threads": 1}
    if seconds is not None:
        opts["TimeLimit"] = seconds
    return opts


def _cplex(seconds: float | None) -> dict[str, Any]:
    params: dict[str, Any] = {"mip.tolerances.mipgap": 0.0, "mip.tolerances.absmipgap": 1e-9,
                              "threads": 1}
    if seconds is not None:
        params["timelimit"] = seconds
    return {"cplex_params": params}


#: Per solver other than HiGHS, cvxpy's keyword arguments for a time limit (s, or ``None``)
#: and a zero gap. Only SCIPY is run by the tests here (the others' names are cvxpy's).
SETTINGS: dict[str, Callable[[float | None], dict[str, Any]]] = {
    "SCIPY": _scipy, "SCIP": _scip, "GUROBI": _gurobi, "CPLEX": _cplex,
}


def installed_mip_solvers() -> tuple[str, ...]:
    """The MIP-capable solvers cvxpy has installed, in cvxpy's order."""
    import cvxpy as cp
    from cvxpy.reductions.solvers.defines import MI_SOLVERS

    installed = set(cp.installed_solvers())
    return tuple(s for s in MI_SOLVERS if s in installed)


def check_solver(name: str) -> str:
    """``name`` upper-cased if it is an installed MIP solver, else a one-line ``ValueError``."""
    key = str(name).strip().upper()
    ok = installed_mip_solvers()
    if key not in ok:
        raise ValueError(f"milp: solver {name!r} is not an installed MIP solver; "
                         f"installed: {', '.join(ok) or 'none'}")
    return key


def solve_mip(prob: Any, objective: Any, solver: str, time_limit: float, *, seed: int = 0,
              cutoff: float | None = None, integral_objective: bool = False) -> MilpOutcome:
    """Solve the cvxpy minimisation ``prob`` (objective expression ``objective``) with ``solver``.

    HiGHS: :func:`exact.solvers.solve_highs`. Another solver: see the module
    docstring for what is passed and read. The outcome says honestly whether
    a solution exists, whether it is proven optimal and what bound is proven.
    """
    if solver == DEFAULT_SOLVER:
        try:
            return solve_highs(prob, time_limit, seed=seed, cutoff=cutoff,
                               integral_objective=integral_objective)
        except (IndexError, ValueError) as exc:
            # cvxpy 1.9 fails unpacking an empty HiGHS solution (time limit before any
            # incumbent): no solution and no bound
            return MilpOutcome(False, False, math.inf, -math.inf, f"error: {exc}", 0.0)
    import cvxpy as cp

    if cutoff is not None and math.isfinite(cutoff):
        prob = cp.Problem(prob.objective, [*prob.constraints, objective <= cutoff])
    settings = SETTINGS.get(solver)
    seconds = max(0.05, float(time_limit)) if math.isfinite(time_limit) else None
    kwargs = settings(seconds) if settings is not None else {}
    t = time.perf_counter()
    with solver_output(), warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        try:
            prob.solve(solver=solver, verbose=solver_log(), **kwargs)
        except cp.SolverError as exc:
            return MilpOutcome(False, False, math.inf, -math.inf, f"error: {exc}",
                               time.perf_counter() - t)
    status = str(prob.status)
    has = (status in ("optimal", "optimal_inaccurate", "user_limit")
           and prob.value is not None and math.isfinite(float(prob.value)))
    proven = has and status == "optimal" and settings is not None
    value = float(prob.value) if has else math.inf
    bound = value if proven else -math.inf
    extra = prob.solver_stats.extra_stats if prob.solver_stats is not None else None
    if not proven and settings is not None and isinstance(extra, dict):
        b = extra.get("mip_dual_bound")
        if b is not None and math.isfinite(float(b)):
            bound = float(b)
    if status == "infeasible":
        bound = math.inf if cutoff is None else float(cutoff)
    return MilpOutcome(has, proven, value, bound, status, time.perf_counter() - t)
