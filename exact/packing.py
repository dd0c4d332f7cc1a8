"""HiGHS set-packing primitives over route columns (highspy, no cvxpy: the models need
LP reduced costs and reach 10^5 columns)."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
import scipy.sparse as sp

#: Seconds of HiGHS MIP set-up per column: on the 387k-column model of a 5x25 paper
#: instance, MILPs given 5.0 s and 2.9 s took 6.0 s and 7.3 s. A MILP whose limit is
#: below its estimated set-up is not started (it would overrun and prove nothing).
MIP_SETUP_S_PER_COLUMN = 1e-5


@dataclass
class PackingSolve:
    """One HiGHS solve of a set-packing model (:func:`_highs_packing`).

    Attributes
    ----------
    x
        The column values (``None`` when HiGHS has no primal solution).
    value
        The objective (``inf`` without a solution).
    optimal
        Proven optimal.
    runtime
        Seconds in HiGHS.
    infeasible
        HiGHS proved the model infeasible (with a cutoff: no cheaper solution).
    bound
        The proven lower bound (``-inf`` if none).
    rc
        The LP's reduced costs (an optimal LP only; ``None`` otherwise and for MILPs).
    """

    x: npt.NDArray[np.float64] | None
    value: float
    optimal: bool
    runtime: float
    infeasible: bool
    bound: float = -math.inf
    rc: npt.NDArray[np.float64] | None = None


def _highs_packing(A: sp.csc_matrix, row_lo: npt.NDArray[np.float64], row_hi: npt.NDArray[np.float64],
                   cost: npt.NDArray[np.float64], integer: bool, time_limit: float,
                   seed: int, keep: npt.NDArray[np.bool_] | None = None,
                   start: npt.NDArray[np.bool_] | None = None,
                   cutoff: float | None = None) -> PackingSolve:
    """One HiGHS solve of ``min cost x, row_lo <= A x <= row_hi, 0 <= x <= 1`` (highspy).

    ``keep`` restricts the columns (others fixed to 0); ``start`` is a feasible
    0/1 solution handed to the MILP as its first incumbent. Returns a
    :class:`PackingSolve`.
    """
    import highspy

    from .solvers import quiet, solver_log, solver_output

    if keep is not None and integer:
        # solve over the kept columns only: HiGHS's MIP set-up grows with the columns
        # passed, even fixed ones
        idx = np.flatnonzero(keep)
        sub = _highs_packing(A[:, idx], row_lo, row_hi, np.asarray(cost)[idx], True, time_limit,
                             seed, start=None if start is None else np.asarray(start)[idx],
                             cutoff=cutoff)
        if sub.x is not None:
            x = np.zeros(A.shape[1])
            x[idx] = sub.x
            sub.x = x
        return sub
    N = A.shape[1]
    if integer and N * MIP_SETUP_S_PER_COLUMN > time_limit:
        time_limit = 0.0  # HiGHS would overrun the limit before it first checks it
    if time_limit <= 0.0:  # no time left: passing a large model alone can take a second
        return PackingSolve(x=None, value=math.inf, optimal=False, runtime=0.0, infeasible=False)
    with quiet():
        h = highspy.Highs()
    for k, v in (("output_flag", bool(integer and solver_log())), ("mip_rel_gap", 0.0),
                 ("mip_abs_gap", 1e-9),
                 ("presolve", "off"), ("threads", 1), ("random_seed", int(seed) % 2**31),
                 ("mip_feasibility_tolerance", 1e-9), ("primal_feasibility_tolerance", 1e-9)):
        h.setOptionValue(k, v)
    if math.isfinite(time_limit):
        h.setOptionValue("time_limit", max(0.05, float(time_limit)))
    if integer and cutoff is not None and math.isfinite(cutoff):
        # nodes whose bound reaches the cutoff are pruned: "infeasible" then proves that no
        # solution is cheaper than the cutoff
        h.setOptionValue("objective_bound", float(cutoff))
    lp = highspy.HighsLp()
    lp.num_col_, lp.num_row_ = N, A.shape[0]
    lp.col_cost_ = np.asarray(cost, dtype=float)
    lp.col_lower_ = np.zeros(N)
    lp.col_upper_ = np.ones(N) if keep is None else keep.astype(float)
    lp.row_lower_ = np.asarray(row_lo, dtype=float)
    lp.row_upper_ = np.asarray(row_hi, dtype=float)
    lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    lp.a_matrix_.start_ = A.indptr
    lp.a_matrix_.index_ = A.indices
    lp.a_matrix_.value_ = A.data
    if integer:
        lp.integrality_ = [highspy.HighsVarType.kInteger] * N
    h.passModel(lp)
    if integer and start is not None:
        sol0 = highspy.HighsSolution()
        sol0.col_value = np.asarray(start, dtype=float)
        sol0.value_valid = True
        h.setSolution(sol0)
    t = time.perf_counter()
    if integer and math.isfinite(time_limit):
        # HiGHS checks its time limit only now and then (on wide models it ran seconds past
        # it): the interrupt callbacks stop it at the deadline
        deadline = t + max(0.05, float(time_limit))

        def stop(event: Any) -> None:
            if time.perf_counter() > deadline:
                event.interrupt()

        h.cbSimplexInterrupt.subscribe(stop)
        h.cbMipInterrupt.subscribe(stop)
    with solver_output():
        h.run()
    info = h.getInfo()
    status = h.getModelStatus()
    has = int(info.primal_solution_status) == 2
    optimal = status == highspy.HighsModelStatus.kOptimal and has
    sol = h.getSolution()
    out = PackingSolve(x=np.asarray(sol.col_value) if has else None,
                       value=float(info.objective_function_value) if has else math.inf,
                       optimal=optimal, runtime=time.perf_counter() - t,
                       infeasible=status == highspy.HighsModelStatus.kInfeasible)
    if integer:
        b = float(info.mip_dual_bound)
        out.bound = b if math.isfinite(b) else -math.inf
        if optimal:
            out.bound = min(out.value, max(out.bound, out.value - 1e-9 * max(1.0, abs(out.value))))
    else:
        out.bound = out.value if optimal else -math.inf
        out.rc = np.asarray(sol.col_dual) if optimal else None
    return out


