"""Route enumeration by label setting, then a set-packing MILP; column generation for bounds.

Phase A (enumeration). For each UAV a label-setting dynamic program grows
routes fire by fire, layer by layer (routes of 1, 2, ... fires), with the exact
continuous physics and earliest starts. A label is ``(fire set S, last fire j,
completion time t, cost c)`` where ``c`` is the sum of areas at start (``area``),
the sum of start times (``sum_start``) or ``t`` itself (``makespan``). Only
labels whose every fire starts strictly before its deadline exist (a route
with a missed fire scores as the route without it). Label ``(S, j, t, c)``
dominates ``(S, j, t', c')`` when ``t <= t'`` and ``c <= c'``: everything that
follows depends only on the completion time and the position ``j``, start
times are non-decreasing in ``t`` (the start is ``max(arrival, ignition)``),
and each later fire's area, start and completion are non-decreasing in its
start; so a dominated label cannot lead to a better completion of the same
route set. Dominance is applied exactly per ``(S, j)`` group with vectorised
sorting (numpy/pandas). The best label per set ``S`` gives the column
``(UAV, S, cost)``; the set is feasible for the UAV iff such a label exists.

Phase B (set packing, cvxpy + HiGHS), lexicographic in two MILPs:

1. maximise ``sum |S| x_{iS}`` subject to one column per UAV and each fire in
   at most one column (the empty route is implicit);
2. with ``sum |S| x_{iS} >= k*``, minimise ``sum c_{iS} x_{iS}`` (``area``,
   ``sum_start``) or ``z >= sum_S c_{iS} x_{iS}`` per UAV (``makespan``).

This is exact in continuous time: the columns are all feasible routes with
their optimal orders, so the MILP optimum is the problem's optimum.

Column generation (when the enumeration exceeds ``max_labels`` or its time
share). The LP relaxation of the set packing over *all* routes is bounded by
pricing with the same labelling, with duals, over ng-routes (a route may
revisit a fire only after leaving its neighbourhood memory; elementary routes
are a subset, so the LP over ng-routes is a relaxation). The bound reported is
the Lagrangian bound ``b^T y + sum_i min(0, min reduced cost of UAV i)``, valid
at every iteration, not only at convergence. The incumbent is the better of the
best start plan and the set-packing MILP over the elementary columns generated.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt
import scipy.sparse as sp

from instances import Instance, MissionState, Plan, Result, objectives
from instances.objectives import Objective

from . import backend, fireset
from .backend import Search
from .bp_phases import solve_phases
from .incumbent import Routes, plan_key
from .labelling import _columns, _Layers, _TooLarge, enumerate_routes
from .options import RoutesOptions
from .packing import _highs_packing
from .problem import Budget, Prepared
from .progress import OnBound, OnIncumbent, reports_progress
from .solvers import quiet

#: Above this many free fires ``mode="auto"`` goes straight to branch-and-price (the full
#: route enumeration of a 5x20 instance already exceeds the label cap).
ENUMERATE_MAX_FIRES = 16

#: Default cap on the number of labels kept over all UAVs before switching to
#: column generation.
MAX_LABELS = RoutesOptions.max_labels

#: The objectives branch-and-price knows by name (its pricing, its makespan handling).
BUILT_IN = ("area", "sum_start", "makespan")


@dataclass
class _Packed:
    """One packing phase: chosen columns (``None``: none), value, proven bound, proof, columns kept."""

    x: npt.NDArray[np.bool_] | None
    value: float
    bound: float
    proven: bool
    kept: int


@dataclass
class Packing:
    """The two-phase set packing's outcome (:func:`set_packing`).

    Attributes
    ----------
    chosen
        Indices of the chosen columns.
    count, count_ub, count_proven
        Free fires of the chosen columns, the proven bound on them, and
        whether it is attained.
    fig_lb, fig_proven
        The proven figure bound (locked fires included; ``None``: none) and
        whether the chosen columns attain it.
    timed_out
        Whether a phase ended on the budget.
    milp_s, kept_count, kept_figure
        Seconds in the MILPs, and columns kept by each phase's reduced-cost fixing.
    """

    chosen: list[int] = field(default_factory=list)
    count: int = 0
    count_ub: int = 0
    count_proven: bool = True
    fig_lb: float | None = None
    fig_proven: bool = True
    timed_out: bool = False
    milp_s: float = 0.0
    kept_count: int = 0
    kept_figure: int = 0


def set_packing(prep: Prepared, col_uav: npt.NDArray[np.int64], col_mask: fireset.Sets,
                col_cost: npt.NDArray[np.float64], budget: Budget, seed: int,
                reserve: float = 0.3, incumbent: list[int] | None = None) -> Packing:
    """Two-phase lexicographic set packing with LP reduced-cost fixing (exact).

    Each phase solves the LP relaxation, takes an incumbent (the best of the
    given one and a MILP over the columns of least reduced cost), removes
    every column whose reduced cost exceeds ``incumbent - LP`` (such a column
    cannot be in a solution better than the incumbent: the LP with it fixed
    to 1 is worse) and solves the MILP over the rest. Returns the chosen
    columns, the count bound and the figure bound with their proof flags.
    """
    N, nf, m = len(col_mask), prep.nf, prep.m
    out = Packing()
    if N == 0:
        return out
    t_in = time.perf_counter()
    cnt = np.zeros(N)
    cc, ff = fireset.members(col_mask, nf)
    np.add.at(cnt, cc, 1.0)
    rows = np.concatenate([ff, nf + col_uav])
    cols = np.concatenate([cc, np.arange(N)])
    inc_x = np.zeros(N, dtype=bool)
    if incumbent:
        inc_x[incumbent] = True

    def phase(cost: npt.NDArray[np.float64], extra_row: bool, k_min: float) -> _Packed:
        if extra_row:
            A = sp.csc_matrix((np.concatenate([np.ones(len(rows)), cnt]),
                               (np.concatenate([rows, np.full(N, nf + m)]),
                                np.concatenate([cols, np.arange(N)]))), shape=(nf + m + 1, N))
            lo = np.concatenate([np.full(nf + m, -np.inf), [k_min]])
            hi = np.concatenate([np.ones(nf + m), [np.inf]])
        else:
            A = sp.csc_matrix((np.ones(len(rows)), (rows, cols)), shape=(nf + m, N))
            lo, hi = np.full(nf + m, -np.inf), np.ones(nf + m)
        res = _Packed(None, math.inf, -math.inf, False, N)
        lp = _highs_packing(A, lo, hi, cost, False, budget.remaining() - reserve, seed)
        best_x = inc_x.copy() if (A[:nf + m] @ inc_x <= 1 + 1e-9).all() and (
            not extra_row or cnt @ inc_x >= k_min - 1e-9) and inc_x.any() else None
        best_v = float(cost @ best_x) if best_x is not None else math.inf
        if lp.rc is not None:
            rc = lp.rc
            res.bound = lp.value
            # small MILP over the most promising columns for an incumbent
            few = np.zeros(N, dtype=bool)
            few[np.argsort(rc, kind="stable")[: min(N, 40 * (nf + m))]] = True
            if best_x is not None:
                few |= best_x
            sub = _highs_packing(A, lo, hi, cost, True, min(budget.remaining() - reserve, 5.0),
                                 seed, keep=few)
            if sub.x is not None and sub.value < best_v:
                best_x, best_v = sub.x > 0.5, sub.value
            if best_x is None:
                keep = None
            else:
                gap = best_v - lp.value
                keep = (rc <= gap + 1e-7 * max(1.0, abs(best_v))) | best_x
                res.kept = int(keep.sum())
        else:
            keep = None
        if best_x is not None and lp.rc is not None and \
                best_v <= lp.value + 1e-9 * max(1.0, abs(best_v)):
            # the incumbent attains the LP bound: it is optimal, no MILP needed
            res.x, res.value, res.bound, res.proven = best_x, best_v, best_v, True
            return res
        full = _highs_packing(A, lo, hi, cost, True, budget.remaining() - reserve, seed, keep=keep,
                              start=best_x)
        if full.x is not None and full.value <= best_v:
            best_x, best_v = full.x > 0.5, full.value
        res.x, res.value = best_x, best_v
        # the fixing is exact only relative to the incumbent, so the MILP's bound over the
        # kept columns is a bound over all columns up to min(bound, incumbent)
        res.bound = max(res.bound, min(full.bound, best_v))
        res.proven = bool(full.optimal)
        return res

    p1 = phase(-cnt, False, 0.0)
    out.kept_count = p1.kept
    if p1.x is None:
        ub = int(math.floor(-p1.bound + 1e-6)) if math.isfinite(p1.bound) else nf
        out.count_ub, out.count_proven, out.fig_proven, out.timed_out = min(ub, nf), False, False, True
        out.milp_s = time.perf_counter() - t_in
        return out
    x1 = p1.x
    k1 = int(round(cnt[x1].sum()))
    ub = min(nf, int(math.floor(-p1.bound + 1e-6))) if math.isfinite(p1.bound) else nf
    out.chosen, out.count, out.count_ub = list(np.nonzero(x1)[0]), k1, max(k1, ub)
    out.count_proven = p1.proven or ub <= k1
    if not out.count_proven:
        out.timed_out = True
    inc_x[:] = x1
    additive = prep.obj.additive
    if incumbent and additive:  # keep the given plan if it is better
        given = np.zeros(N, dtype=bool)
        given[incumbent] = True
        if cnt[given].sum() >= k1 - 1e-9 and col_cost[given].sum() < col_cost[x1].sum():
            inc_x[:] = given
    if additive:
        res2 = phase(col_cost, True, float(k1))
    else:  # a maximum over the routes (the makespan): a dedicated model
        res2 = _makespan_packing(prep, rows, cols, cnt, col_uav, col_cost, k1, x1, budget, seed)
    out.kept_figure = res2.kept
    if res2.x is not None and cnt[res2.x].sum() >= k1 - 1e-9:
        out.chosen = list(np.nonzero(res2.x)[0])
        out.count = int(round(cnt[res2.x].sum()))
    out.fig_lb = prep.offset + res2.bound if math.isfinite(res2.bound) else None
    out.fig_proven = res2.proven
    if not res2.proven:
        out.timed_out = True
    out.milp_s = time.perf_counter() - t_in
    return out


def _makespan_packing(prep: Prepared, rows: npt.NDArray[np.int64], cols: npt.NDArray[np.int64],
                      cnt: npt.NDArray[np.float64], col_uav: npt.NDArray[np.int64],
                      col_cost: npt.NDArray[np.float64], k1: int, x1: npt.NDArray[np.bool_],
                      budget: Budget, seed: int) -> _Packed:
    """Min figure of a maximum (the makespan) at count >= k1: exact MILP ``min z, z >= cost_c x_c``.

    Columns whose completion exceeds the incumbent's makespan are dropped
    (they cannot be in a better solution); the rest go to one MILP with the
    extra variable ``z`` (columns ``N``) and rows ``z - c_c x_c >= 0`` per UAV.
    """
    nf, m, N = prep.nf, prep.m, len(cnt)
    inc = max([prep.base] + [float(col_cost[c]) for c in np.nonzero(x1)[0]])
    keep = (col_cost <= inc + 1e-9) | x1
    idx = np.nonzero(keep)[0]
    n = len(idx)
    pos = -np.ones(N, dtype=np.int64)
    pos[idx] = np.arange(n)
    sel = keep[cols]
    r = list(rows[sel])
    c = list(pos[cols[sel]])
    v = [1.0] * len(r)
    # count row
    r += [nf + m] * n
    c += list(range(n))
    v += list(cnt[idx])
    # z rows: z - cost x_c >= 0 for each UAV
    for i in range(m):
        mine = np.nonzero(col_uav[idx] == i)[0]
        r += [nf + m + 1 + i] * (len(mine) + 1)
        c += list(mine) + [n]
        v += list(-col_cost[idx][mine]) + [1.0]
    A = sp.csc_matrix((v, (r, c)), shape=(nf + 2 * m + 1, n + 1))
    lo = np.concatenate([np.full(nf + m, -np.inf), [float(k1)], np.zeros(m)])
    hi = np.concatenate([np.ones(nf + m), [np.inf], np.full(m, np.inf)])
    cost = np.zeros(n + 1)
    cost[n] = 1.0
    import highspy


    with quiet():
        h = highspy.Highs()
    for k, val in (("output_flag", False), ("mip_rel_gap", 0.0), ("mip_abs_gap", 1e-9),
                   ("presolve", "off"), ("threads", 1), ("random_seed", int(seed) % 2**31)):
        h.setOptionValue(k, val)
    if budget.limit is not None:
        h.setOptionValue("time_limit", max(0.05, budget.remaining() - 0.2))
    lp = highspy.HighsLp()
    lp.num_col_, lp.num_row_ = n + 1, A.shape[0]
    lp.col_cost_ = cost
    lp.col_lower_ = np.concatenate([np.zeros(n), [prep.base]])
    lp.col_upper_ = np.concatenate([np.ones(n), [np.inf]])
    lp.row_lower_, lp.row_upper_ = lo, hi
    lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    lp.a_matrix_.start_, lp.a_matrix_.index_, lp.a_matrix_.value_ = A.indptr, A.indices, A.data
    lp.integrality_ = [highspy.HighsVarType.kInteger] * n + [highspy.HighsVarType.kContinuous]
    h.passModel(lp)
    h.run()
    info = h.getInfo()
    has = int(info.primal_solution_status) == 2
    optimal = h.getModelStatus() == highspy.HighsModelStatus.kOptimal and has
    x = np.zeros(N, dtype=bool)
    val = inc
    if has and float(info.objective_function_value) <= inc:
        x[idx] = np.asarray(h.getSolution().col_value)[:n] > 0.5
        val = float(info.objective_function_value)
    else:
        x = x1.copy()
    b = float(info.mip_dual_bound)
    bound = min(val, b) if math.isfinite(b) else -math.inf
    if optimal:
        bound = val
    return _Packed(x, val, bound, bool(optimal), n)


class RoutesBackend:
    """``routes`` behind the :class:`exact.backend.ExactBackend` skeleton.

    Its models solve both phases each: the set packing's two MILPs over the
    enumerated columns, or branch-and-price's count and figure phases
    (:func:`exact.bp_phases.solve_phases`), so ``count_phase`` runs them and
    ``figure_phase`` has nothing left to do.
    """

    name = "routes"
    options_type = RoutesOptions

    def supports(self, objective: Objective) -> bool:
        """Every objective for the enumeration and packing (the labels are generic over the
        term and its combination); branch-and-price prices the built-in ``area`` and
        ``sum_start`` by name (:meth:`prepare` refuses the others there)."""
        return True

    def prepare(self, search: Search) -> None:
        """Enumerate every UAV's routes (labels), or choose branch-and-price."""
        prep, o = search.prep, search.options
        if o.mode == "cg" and prep.objective not in BUILT_IN:
            raise objectives.unsupported("routes (branch-and-price)", prep.obj)
        limit = search.budget.limit
        enum_budget = Budget(None if limit is None else 0.6 * limit, search.started)
        layers: list[_Layers] = []
        mode = "enumerate"
        if o.mode == "cg" or (o.mode == "auto" and prep.nf > ENUMERATE_MAX_FIRES):
            mode = "cg"
        else:
            try:
                total = 0
                cap = float(o.max_labels)
                for i in range(prep.m):
                    lay = enumerate_routes(prep, i, enum_budget, cap - total)
                    total += lay.n_labels()
                    layers.append(lay)
            except _TooLarge as exc:
                mode = "cg"
                search.info["enumeration_stopped"] = str(exc)
        if mode == "cg" and prep.objective not in BUILT_IN:
            raise objectives.unsupported("routes (branch-and-price, beyond the enumeration)",
                                         prep.obj)
        search.info["mode"] = mode
        search.info["enumerate_s"] = time.perf_counter() - search.started
        search.model = layers if mode == "enumerate" else None

    def incumbent(self, search: Search) -> Sequence[Routes | None]:
        return ()

    def count_phase(self, search: Search) -> None:
        """Both phases: the set packing over the columns, or branch-and-price."""
        if search.model is None:
            self._branch_and_price(search)
        else:
            self._packing(search, search.model)

    def figure_phase(self, search: Search) -> None:
        """Nothing left: :meth:`count_phase` ran both phases of the models."""

    def finish(self, search: Search) -> Result:
        return search.result("routes")

    @staticmethod
    def _packing(search: Search, layers: list[_Layers]) -> None:
        prep, info = search.prep, search.info
        info["labels"] = int(sum(lay.n_labels() for lay in layers))
        cu, cm, cc, cl, ci = [], [], [], [], []
        for i, lay in enumerate(layers):
            m_, c_, l_, x_ = _columns(lay)
            cu.append(np.full(len(m_), i, dtype=np.int64))
            cm.append(m_)
            cc.append(c_)
            cl.append(l_)
            ci.append(x_)
        col_uav, col_mask, col_cost = np.concatenate(cu), np.concatenate(cm), np.concatenate(cc)
        col_layer, col_idx = np.concatenate(cl), np.concatenate(ci)
        info["columns"] = int(len(col_mask))
        # the best start as the packing's incumbent: each of its routes is (dominated by) the
        # column of its UAV and fire set, so the reduced-cost fixing starts from it
        ls = search.inc.routes
        inc_cols: list[int] | None = []
        for i, r in enumerate(ls):
            if r and inc_cols is not None:
                hit = np.flatnonzero((col_uav == i) & fireset.equal(col_mask, fireset.of(r, prep.nf)))
                inc_cols = inc_cols + [int(hit[0])] if hit.size else None
        res = set_packing(prep, col_uav, col_mask, col_cost, search.budget, search.seed,
                          incumbent=inc_cols or None)
        info["milp_s"] = res.milp_s
        routes: Routes = [[] for _ in range(prep.m)]
        for c in res.chosen:
            i = int(col_uav[c])
            routes[i] = list(layers[i].sequence(int(col_layer[c]), int(col_idx[c])))
        key = plan_key(prep, routes)
        if not search.inc.key < key:  # the start is better only on a time limit
            search.inc.routes, search.inc.key = routes, key
        search.count_ub = prep.base_count + res.count_ub
        search.fig_lb = res.fig_lb
        search.count_proven = bool(res.count_proven)
        search.fig_proven = bool(res.fig_proven)
        search.timed_out = bool(res.timed_out)

    @staticmethod
    def _branch_and_price(search: Search) -> None:
        """Branch-and-price (:mod:`exact.branch_price`) for instances too large to enumerate."""
        prep, o, budget = search.prep, search.options, search.budget
        count_ub = search.count_ub - prep.base_count
        routes, cub, fig_lb, proven, reason = solve_phases(
            prep, search.inc.routes, budget, search.seed, count_ub, search.info,
            max_columns=int(o.max_columns), ng_size=int(o.ng_size), count_only=bool(o.count_only), beam=int(o.beam),
            pricing=str(o.pricing))
        search.inc.offer(routes)
        search.info["stop_reason"] = reason
        search.count_ub = prep.base_count + cub
        search.fig_lb = (prep.offset + fig_lb if fig_lb is not None and math.isfinite(fig_lb)
                         else None)
        search.count_proven = search.fig_proven = proven
        search.timed_out = reason.endswith("time_limit") or budget.expired(0.5)


@reports_progress
def solve(
    instance: Instance,
    *,
    objective: str = "area",
    time_limit: float | None = None,
    seed: int = 0,
    state: MissionState | None = None,
    observed: npt.NDArray[np.bool_] | None = None,
    start_plans: Sequence[Plan] | None = None,
    on_incumbent: OnIncumbent | None = None,
    on_bound: OnBound | None = None,
    **options: Any,
) -> Result:
    """Solve exactly by route enumeration and set packing (see the module docstring).

    Parameters
    ----------
    instance
        The instance.
    objective
        ``area`` (canonical), ``sum_start``, ``makespan`` or, for the
        enumeration and packing (not branch-and-price), a registered objective,
        lexicographic after the count of mitigated fires.
    time_limit
        Seconds (``None``: no limit). The enumeration gets up to 60 % of it;
        past that, or past ``max_labels``, the column-generation bound is
        used and the status is ``time_limit`` or ``feasible``.
    seed
        HiGHS random seed.
    state
        Supported: ready times and positions per UAV, done fires excluded,
        locked first tasks.
    observed
        Optional ``(m, n)`` mask; UAV ``i`` serves only fires it observes.
    start_plans
        Plans to start from (the registry passes every built-in heuristic's): the best
        of them is the first incumbent, so the result is never worse than any.
    on_incumbent, on_bound
        Called with every better plan and every bound (:mod:`exact.progress`).
    **options
        ``max_labels`` (int, default 1,500,000), ``force_cg`` (bool: skip the
        enumeration, for testing the bound), ``mode`` (``auto``, ``enumerate``
        or ``cg``), ``max_columns`` and ``ng_size`` (branch-and-price), ``count_only``
        (bool: branch-and-price stops once the count is proven, without its figure
        phase; the status is then ``feasible``, the count bound proven), ``beam``
        (int, default 0: labels per layer of a heuristic pricing run before the exact
        one in column generation), ``pricing`` (``compiled``: label setting with subset
        dominance, :mod:`exact.ng_pricing`; ``vectorised``: the numpy labelling of
        :mod:`exact.labelling`; ``auto``, the default: compiled in the count phase,
        vectorised in the figure phase, whose columns pack into better incumbents).

    Returns
    -------
    Result
        ``optimal`` when enumeration and both MILPs finished; ``bound`` as in
        :mod:`exact.bounds`; ``info`` has label and column counts and timings.
    """
    return backend.run(RoutesBackend(), instance, objective=objective, time_limit=time_limit,
                       seed=seed, state=state, observed=observed, start_plans=start_plans,
                       on_incumbent=on_incumbent, on_bound=on_bound, options=options,
                       plannable=lambda prep: prep.nf > 0)
