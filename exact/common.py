"""Shared machinery of the exact solvers: preprocessing, physics, bounds, budgets, results.

Every backend works on a :class:`Prepared` problem: the fires that can still be
planned (not done, not locked), per UAV the origin (position and time from
which its free route starts), travel times, deadlines, the observability mask
and the fires that UAV could possibly start before their deadline.

The lexicographic objective (most fires first, then the least figure) is
handled in two phases by every backend, and the bound each one reports has one
meaning (see :func:`bound_dict`):

* ``bound["mitigated"]``: a proven upper bound on the number of fires any plan
  mitigates;
* ``bound[objective]``: a proven lower bound on the figure of **every plan that
  mitigates at least** ``bound["min_count"]`` fires, where ``min_count`` is the
  count of the returned plan. When the count is proven (``count_proven``), this
  is a lower bound on the figure of the lexicographic optimum at its count;
  when it is not, it still bounds the optimum's figure from below, because the
  optimum mitigates at least as many fires as the returned plan.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from instances import (
    Instance,
    MissionState,
    Plan,
    Result,
    Status,
    check_objective,
    make_result,
    physics,
)

#: Margin (s) by which the MILP and CP-SAT models require a start before the
#: deadline (the continuous semantics is strict: ``start < deadline``). The
#: enumeration and route backends use the strict inequality itself.
DEADLINE_EPS = 1e-6

#: Relative tolerance under which a re-scored figure equal to a proven lower
#: bound is called optimal by the continuous models (``milp``).
REL_TOL = 1e-7

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]


class Budget:
    """Wall-clock budget measured from construction (``None`` = unlimited)."""

    def __init__(self, time_limit: float | None, started: float | None = None):
        if time_limit is not None and not (time_limit > 0 and math.isfinite(time_limit)):
            raise ValueError(f"time_limit must be a positive finite number, got {time_limit!r}")
        self.started = time.perf_counter() if started is None else started
        self.limit = time_limit

    def elapsed(self) -> float:
        """Seconds since the start."""
        return time.perf_counter() - self.started

    def remaining(self) -> float:
        """Seconds left (``inf`` when unlimited, never negative)."""
        if self.limit is None:
            return math.inf
        return max(0.0, self.limit - self.elapsed())

    def fraction(self, f: float) -> float | None:
        """``f`` times the remaining seconds (at least 0.05 s), ``None`` when unlimited."""
        if self.limit is None:
            return None
        return max(0.05, f * self.remaining())

    def expired(self, reserve: float = 0.0) -> bool:
        """Whether less than ``reserve`` seconds remain."""
        return self.remaining() <= reserve


@dataclass
class Prepared:
    """The static problem a backend solves, in *local* fire indices ``0..nf-1``.

    Attributes
    ----------
    instance, objective
        The instance and the objective name.
    free
        Global indices of the plannable fires (local index ``k`` is ``free[k]``).
    origin_t, origin_xy
        Per UAV, the time and position from which its free route starts (the
        state's ready time and position, or the locked fire's completion).
    travel0
        ``(m, nf)`` flight times from each origin to each free fire (s).
    travel
        ``(m, nf, nf)`` flight times between free fires (s).
    t0, radius, spread
        Per free fire: ignition time, initial radius, spread rate.
    deadline
        ``(m, nf)`` absolute deadlines (s).
    earliest
        ``(m, nf)`` earliest possible start, ``max(origin_t + travel0, t0)``.
    allowed
        ``(m, nf)``: observed by the UAV and startable strictly before the deadline.
    prefix
        Per UAV, the locked fire (global index) that must open its route, or ``()``.
    base_count, base_area, base_sum_start, base_makespan
        Contributions of the locked fires (the makespan value is a floor: the
        state's clock or the latest locked completion).
    """

    instance: Instance
    objective: str
    free: list[int]
    origin_t: FloatArray
    origin_xy: FloatArray
    travel0: FloatArray
    travel: FloatArray
    t0: FloatArray
    radius: FloatArray
    spread: FloatArray
    deadline: FloatArray
    earliest: FloatArray
    allowed: BoolArray
    prefix: list[tuple[int, ...]]
    base_count: int
    base_area: float
    base_sum_start: float
    base_makespan: float
    state: MissionState | None

    @property
    def m(self) -> int:
        """Number of UAVs."""
        return self.instance.n_uavs

    @property
    def nf(self) -> int:
        """Number of free fires."""
        return len(self.free)

    # ----------------------------------------------------------- physics
    def quench(self, i: int | npt.ArrayLike, k: int | npt.ArrayLike, ts: npt.ArrayLike) -> Any:
        """Quench time of free fire(s) ``k`` by UAV(s) ``i`` starting at ``ts`` (vectorised)."""
        k = np.asarray(k)
        r = physics.radius_at(self.radius[k], self.spread[k], self.t0[k], ts)
        return physics.quench_time_from_radius(r, self.instance.quench_rate[np.asarray(i)],
                                               self.spread[k])

    def area(self, k: int | npt.ArrayLike, ts: npt.ArrayLike) -> Any:
        """Area of free fire(s) ``k`` at start time ``ts`` (vectorised)."""
        k = np.asarray(k)
        r = physics.radius_at(self.radius[k], self.spread[k], self.t0[k], ts)
        return np.pi * r * r

    def quench_slope(self, i: int, k: int, ts: float) -> float:
        """Derivative of the quench time in the start time, ``rho / (1 - rho)``."""
        s = float(self.spread[k])
        if s == 0.0:
            return 0.0
        r = float(self.radius[k]) + s * max(ts - float(self.t0[k]), 0.0)
        rc = float(self.instance.critical_radius[i, self.free[k]])
        rho = r / rc
        return rho / (1.0 - rho)

    def area_slope(self, k: int, ts: float) -> float:
        """Derivative of the area at start in the start time, ``2 pi r s`` (for ``ts >= t0``)."""
        s = float(self.spread[k])
        r = float(self.radius[k]) + s * max(ts - float(self.t0[k]), 0.0)
        return 2.0 * math.pi * r * s

    # ----------------------------------------------------------- plans
    def to_plan(self, local_routes: Sequence[Sequence[int]]) -> Plan:
        """A :class:`Plan` from per-UAV routes of local indices, locked fires first."""
        return Plan([tuple(self.prefix[i]) + tuple(self.free[k] for k in r)
                     for i, r in enumerate(local_routes)])

    def empty_plan(self) -> Plan:
        """The plan with only the locked fires (always valid)."""
        return self.to_plan([()] * self.m)

    def figure_of(self, result_or_eval: Any) -> float:
        """The objective figure of an evaluation."""
        return float(getattr(result_or_eval, self.objective))

    def route_schedule(self, i: int, route: Sequence[int]) -> tuple[list[float], bool]:
        """True start times (earliest starts) of a local route, and whether all are mitigated.

        Stops at the first fire that cannot start strictly before its deadline.
        """
        t = float(self.origin_t[i])
        prev = -1
        starts: list[float] = []
        for k in route:
            fly = self.travel0[i, k] if prev < 0 else self.travel[i, prev, k]
            ts = max(t + float(fly), float(self.t0[k]))
            if not ts < self.deadline[i, k]:
                return starts, False
            starts.append(ts)
            t = ts + float(self.quench(i, k, ts))
            prev = k
        return starts, True


def prepare(
    instance: Instance,
    objective: str,
    state: MissionState | None = None,
    observed: npt.ArrayLike | None = None,
) -> Prepared:
    """Validate the arguments and build the :class:`Prepared` problem.

    Raises
    ------
    ValueError
        Unknown objective, or an observability mask of the wrong shape.
    """
    check_objective(objective)
    inst = instance
    m, n = inst.n_uavs, inst.n_fires
    if observed is None:
        mask = np.ones((m, n), dtype=bool)
    else:
        mask = np.asarray(observed, dtype=bool)
        if mask.shape != (m, n):
            raise ValueError(f"observed must have shape ({m}, {n}), got {mask.shape}")
    if state is not None:
        state.validate(inst)
    st = state or MissionState.initial(inst)
    origin_t = st.ready_times.astype(float).copy()
    origin_xy = st.positions.astype(float).copy()
    excluded = set(st.done)
    prefix: list[tuple[int, ...]] = []
    base_count, base_area, base_sum, base_mk = 0, 0.0, 0.0, float(st.time)
    for i, lock in enumerate(st.locked):
        if lock is None:
            prefix.append(())
            continue
        prefix.append((lock,))
        excluded.add(lock)
        fly = math.dist(origin_xy[i], inst.fire_xy[lock]) / inst.speed[i]
        ts = max(origin_t[i] + fly, float(inst.ignition_time[lock]))
        if ts < inst.deadlines[i, lock]:
            r = float(physics.radius_at(inst.radius[lock], inst.spread_rate[lock],
                                        inst.ignition_time[lock], ts))
            tq = float(physics.quench_time_from_radius(r, inst.quench_rate[i],
                                                       inst.spread_rate[lock]))
            base_count += 1
            base_area += math.pi * r * r
            base_sum += ts
            base_mk = max(base_mk, ts + tq)
            origin_t[i] = ts + tq
            origin_xy[i] = inst.fire_xy[lock]
    free = [j for j in range(n) if j not in excluded]
    fidx = np.array(free, dtype=int)
    fxy = inst.fire_xy[fidx] if free else np.zeros((0, 2))
    v = inst.speed
    d0 = np.linalg.norm(origin_xy[:, None, :] - fxy[None, :, :], axis=-1) if free else np.zeros((m, 0))
    travel0 = d0 / v[:, None]
    dff = inst.fire_fire_distance[np.ix_(fidx, fidx)] if free else np.zeros((0, 0))
    travel = dff[None, :, :] / v[:, None, None]
    t0 = inst.ignition_time[fidx].astype(float) if free else np.zeros(0)
    deadline = inst.deadlines[:, fidx] if free else np.zeros((m, 0))
    earliest = np.maximum(origin_t[:, None] + travel0, t0[None, :])
    allowed = mask[:, fidx] & (earliest < deadline) if free else np.zeros((m, 0), dtype=bool)
    return Prepared(
        instance=inst, objective=objective, free=free, origin_t=origin_t, origin_xy=origin_xy,
        travel0=travel0, travel=travel, t0=t0,
        radius=inst.radius[fidx].astype(float) if free else np.zeros(0),
        spread=inst.spread_rate[fidx].astype(float) if free else np.zeros(0),
        deadline=np.asarray(deadline, dtype=float), earliest=earliest,
        allowed=np.asarray(allowed, dtype=bool), prefix=prefix, base_count=base_count,
        base_area=base_area, base_sum_start=base_sum, base_makespan=base_mk, state=state,
    )


# ---------------------------------------------------------------- bounds
def trivial_count_bound(prep: Prepared) -> int:
    """Fires any UAV could start before its deadline, plus the locked ones."""
    return prep.base_count + int(prep.allowed.any(axis=0).sum())


def trivial_figure_bound(prep: Prepared, k: int) -> float:
    """A lower bound on the figure of every plan mitigating at least ``k`` fires.

    Each free fire's figure is at least its value at its earliest possible
    start (direct flight from an origin); a plan mitigating ``k`` fires has
    ``k - base_count`` free ones, so the sum (or, for the makespan, the
    order statistic) of the smallest per-fire values bounds it.
    """
    kk = max(0, k - prep.base_count)
    ok = prep.allowed
    if prep.objective == "area":
        base = prep.base_area
        vals = np.where(ok, prep.area(np.arange(prep.nf)[None, :], prep.earliest), np.inf).min(axis=0)
    elif prep.objective == "sum_start":
        base = prep.base_sum_start
        vals = np.where(ok, prep.earliest, np.inf).min(axis=0)
    else:
        base = prep.base_makespan
        comp = prep.earliest + np.where(
            ok, prep.quench(np.arange(prep.m)[:, None], np.arange(prep.nf)[None, :],
                            np.where(ok, prep.earliest, 0.0)), np.inf)
        vals = comp.min(axis=0)
        vals = np.sort(vals[np.isfinite(vals)])
        if kk == 0 or not vals.size:
            return base
        return max(base, float(vals[min(kk, vals.size) - 1]))
    vals = np.sort(vals[np.isfinite(vals)])
    return base + float(vals[:kk].sum())


def bound_dict(prep: Prepared, count_ub: int, fig_lb: float, min_count: int) -> dict[str, Any]:
    """The ``bound`` of a result (module docstring gives its meaning)."""
    return {
        "mitigated": int(count_ub),
        prep.objective: float(fig_lb),
        "min_count": int(min_count),
        "count_proven": bool(count_ub <= min_count),
    }


def finish(
    prep: Prepared,
    plan: Plan,
    method: str,
    *,
    started: float,
    count_ub: int,
    fig_lb: float | None,
    optimal_claim: bool,
    timed_out: bool,
    info: dict[str, Any] | None = None,
    rel_tol: float = REL_TOL,
    abs_tol: float = 1e-9,
) -> Result:
    """Score ``plan`` with the evaluator and attach an honest status and bound.

    The status is ``optimal`` only if ``optimal_claim`` holds **and** the
    re-scored plan attains the proven count and its figure is within
    ``rel_tol`` (relative) or ``abs_tol`` of the proven lower bound; otherwise
    ``time_limit`` if the budget ran out, else ``feasible``. The figure bound is
    never allowed above the plan's own figure (it would then not be a bound
    on a plan that exists), and never below the trivial bound.
    """
    res = make_result(prep.instance, plan, method, Status.FEASIBLE, started=started,
                      objective=prep.objective, state=prep.state)
    ev = res.evaluation
    k = int(ev.mitigated)
    fig = prep.figure_of(ev)
    count_ub = max(min(int(count_ub), trivial_count_bound(prep)), k)
    lb = trivial_figure_bound(prep, k)
    if fig_lb is not None and math.isfinite(fig_lb):
        lb = max(lb, float(fig_lb))
    clamped = lb > fig + max(abs_tol, 1e-9 * abs(fig))
    lb = min(lb, fig)  # the returned plan itself mitigates >= k fires, so L <= its figure
    gap_abs = fig - lb
    within = gap_abs <= max(abs_tol, rel_tol * abs(fig))
    if optimal_claim and count_ub == k and within:
        status = Status.OPTIMAL
    elif timed_out:
        status = Status.TIME_LIMIT
    else:
        status = Status.FEASIBLE
    inf = dict(info or {})
    if clamped:  # a model bound above a real plan: only possible through the MILP's eps margin
        inf["bound_clamped"] = True
    inf.setdefault("gap_abs", gap_abs)
    from instances.objectives import rel_gap  # the toolkit's one gap definition

    g_rel = rel_gap(fig, lb)  # (figure - bound) / bound; None when the bound is 0 < figure
    inf.setdefault("gap_rel", g_rel if math.isfinite(g_rel) else None)
    return Result(
        method=res.method, status=status, plan=res.plan, evaluation=ev, objective=prep.objective,
        bound=bound_dict(prep, count_ub, lb, k), runtime_s=time.perf_counter() - started,
        info=inf,
    )


# ---------------------------------------------------------------- heuristics
def greedy_routes(prep: Prepared) -> list[list[int]]:
    """A quick incumbent: fires by earliest deadline, each to the UAV that starts it first."""
    m = prep.m
    clock = prep.origin_t.copy()
    last = [-1] * m
    routes: list[list[int]] = [[] for _ in range(m)]
    eff = np.where(prep.allowed, prep.deadline, -np.inf).max(axis=0) if prep.nf else np.zeros(0)
    for k in sorted(range(prep.nf), key=lambda k: (eff[k], k)):
        best, best_ts = -1, math.inf
        for i in range(m):
            if not prep.allowed[i, k]:
                continue
            fly = prep.travel0[i, k] if last[i] < 0 else prep.travel[i, last[i], k]
            ts = max(clock[i] + fly, prep.t0[k])
            if ts < prep.deadline[i, k] and ts < best_ts:
                best, best_ts = i, ts
        if best >= 0:
            routes[best].append(k)
            clock[best] = best_ts + float(prep.quench(best, k, best_ts))
            last[best] = k
    return routes


def plan_key(prep: Prepared, local_routes: Sequence[Sequence[int]]) -> tuple[int, float]:
    """Lexicographic key ``(-count, figure)`` of local routes, by the evaluator."""
    from instances import evaluate

    ev = evaluate(prep.instance, prep.to_plan(local_routes), prep.state)
    return (-int(ev.mitigated), prep.figure_of(ev))


def keep_better(prep: Prepared, best: list[list[int]], best_key: tuple[int, float],
                routes: list[list[int]] | None) -> tuple[list[list[int]], tuple[int, float], bool]:
    """The better of an incumbent and candidate routes, by the evaluator's key.

    Returns ``(routes, key, improved)``; ``routes=None`` keeps the incumbent.
    """
    if routes is None:
        return best, best_key, False
    key = plan_key(prep, routes)
    if key < best_key:
        return routes, key, True
    return best, best_key, False


def local_routes(prep: Prepared, plan: Plan) -> list[list[int]] | None:
    """The free part of ``plan`` in local indices, missed fires dropped, or ``None``.

    A missed fire is skipped by the evaluator at no cost (no travel, no time),
    so dropping it leaves the schedule and every figure unchanged; the models
    only route fires they mitigate. Returns ``None`` when the plan does not fit
    the prepared problem: wrong number of routes, a route that does not open
    with the UAV's locked fire, a done fire, or a fire the UAV may not serve
    (unobserved). Such a plan is simply not used as an incumbent.
    """
    from instances import evaluate

    if plan.n_uavs != prep.m:
        return None
    try:
        ev = evaluate(prep.instance, plan, prep.state)
    except Exception:  # noqa: BLE001 - an invalid plan is just not a usable start
        return None
    local = {g: k for k, g in enumerate(prep.free)}
    out: list[list[int]] = []
    for i, r in enumerate(plan.routes):
        pre = tuple(prep.prefix[i])
        if tuple(r[: len(pre)]) != pre:
            return None
        route: list[int] = []
        for g in r[len(pre):]:
            if g not in local:
                return None
            if bool(ev.fire_missed[g]):
                continue
            if not prep.allowed[i, local[g]]:
                return None
            route.append(local[g])
        out.append(route)
    return out


def best_start(prep: Prepared, start_plans: Sequence[Plan] | None,
               *candidates: Sequence[Sequence[int]] | None) -> tuple[list[list[int]], tuple[int, float]]:
    """The lexicographically best of the given start plans and candidate local routes.

    ``start_plans`` are global :class:`Plan` objects (typically the registered
    heuristics' plans, passed by the registry as ``start_plans=...``);
    ``candidates`` are local routes the backend made itself (its greedy or
    local-search plan). Unusable plans (see :func:`local_routes`) are ignored;
    the empty plan is the fallback. Every candidate is scored by the evaluator
    (:func:`plan_key`), so an exact backend that starts from the returned
    routes and only ever replaces them by a better plan returns a plan that is
    never lexicographically worse than any start plan.
    """
    best: list[list[int]] = [[] for _ in range(prep.m)]
    key = plan_key(prep, best)
    pool: list[Sequence[Sequence[int]] | None] = list(candidates)
    for p in start_plans or ():
        pool.append(local_routes(prep, p))
    for routes in pool:
        if routes is None:
            continue
        best, key, _ = keep_better(prep, best, key, [list(r) for r in routes])
    return best, key


def check_start_plans(start_plans: Any) -> list[Plan]:
    """Validate the ``start_plans`` keyword: ``None`` or a sequence of :class:`Plan`."""
    if start_plans is None:
        return []
    plans = list(start_plans)
    for p in plans:
        if not isinstance(p, Plan):
            raise ValueError(f"start_plans must hold instances.Plan objects, got {type(p).__name__}")
    return plans


def check_common_args(seed: int, options: dict[str, Any], known: Sequence[str], method: str) -> None:
    """Reject unknown options with a ``ValueError`` naming them."""
    bad = [k for k in options if k not in known]
    if bad:
        raise ValueError(f"{method} does not take option(s) {', '.join(bad)}; "
                         f"known: {', '.join(known) or 'none'}")
    if not isinstance(seed, (int, np.integer)):
        raise ValueError(f"seed must be an integer, got {seed!r}")


# ---------------------------------------------------------------- MILP helpers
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
    limit when it is finite, and with :func:`solver_log` the search log
    (``log_search_progress``) sent to stderr through a callback, never to
    stdout.
    """
    import sys

    from ortools.sat.python import cp_model

    solver = cp_model.CpSolver()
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


def improve_routes(prep: Prepared, routes: Sequence[Sequence[int]],
                   time_limit: float | None = None) -> list[list[int]]:
    """Local search on an incumbent: insert unrouted fires, relocate and swap fires.

    First-improvement descent on the lexicographic key (count, then the figure
    of the free fires), moves kept only if every fire of the changed routes is
    still mitigated. Only a heuristic: the caller re-scores the result with
    :func:`plan_key` and never takes a bound from it. The ``makespan``
    objective is returned unchanged (its figure is not a sum over routes).

    Parameters
    ----------
    prep
        The prepared problem.
    routes
        Local routes (every fire mitigated; a route with a missed fire is
        kept as is).
    time_limit
        Seconds (``None``: until no move improves).
    """
    out = [list(r) for r in routes]
    if prep.objective == "makespan" or prep.nf == 0:
        return out
    stop = math.inf if time_limit is None else time.perf_counter() + max(0.0, time_limit)

    def cost(i: int, r: Sequence[int]) -> float | None:
        starts, ok = prep.route_schedule(i, r)
        if not ok:
            return None
        if prep.objective == "sum_start":
            return float(sum(starts))
        return float(np.sum(prep.area(np.asarray(r, dtype=int), np.asarray(starts)))) if r else 0.0

    costs = [cost(i, r) for i, r in enumerate(out)]
    if any(c is None for c in costs):
        return out
    cur: list[float] = [float(c) for c in costs if c is not None]
    improved = True
    while improved and time.perf_counter() < stop:
        improved = False
        routed = {k for r in out for k in r}
        # 1. insert an unrouted fire where it adds the least figure (the count rises)
        for k in range(prep.nf):
            if k in routed or time.perf_counter() > stop:
                continue
            best: tuple[float, int, int] | None = None
            for i in range(prep.m):
                if not prep.allowed[i, k]:
                    continue
                for p in range(len(out[i]) + 1):
                    c = cost(i, out[i][:p] + [k] + out[i][p:])
                    if c is not None and (best is None or c - cur[i] < best[0]):
                        best = (c - cur[i], i, p)
            if best is not None:
                _, i, p = best
                out[i].insert(p, k)
                cur[i] += best[0]
                routed.add(k)
                improved = True
        # 2. relocate a fire (within or across routes), first improvement
        for i in range(prep.m):
            for p in range(len(out[i])):
                if time.perf_counter() > stop or p >= len(out[i]):
                    break
                k = out[i][p]
                rest = out[i][:p] + out[i][p + 1:]
                c_rest = cost(i, rest)
                if c_rest is None:
                    continue
                done = False
                for i2 in range(prep.m):
                    if not prep.allowed[i2, k]:
                        continue
                    base2 = rest if i2 == i else out[i2]
                    for p2 in range(len(base2) + 1):
                        if i2 == i and p2 == p:
                            continue
                        cand = base2[:p2] + [k] + base2[p2:]
                        c2 = cost(i2, cand)
                        if c2 is None:
                            continue
                        old = cur[i] if i2 == i else cur[i] + cur[i2]
                        new = c2 if i2 == i else c_rest + c2
                        if new < old - 1e-9:
                            if i2 == i:
                                out[i], cur[i] = cand, c2
                            else:
                                out[i], cur[i], out[i2], cur[i2] = rest, c_rest, cand, c2
                            improved = done = True
                            break
                    if done:
                        break
        # 3. swap two fires of different routes in place
        for i in range(prep.m):
            for i2 in range(i + 1, prep.m):
                for p in range(len(out[i])):
                    for p2 in range(len(out[i2])):
                        if time.perf_counter() > stop:
                            break
                        a, b = out[i][p], out[i2][p2]
                        if not (prep.allowed[i, b] and prep.allowed[i2, a]):
                            continue
                        r1 = out[i][:p] + [b] + out[i][p + 1:]
                        r2 = out[i2][:p2] + [a] + out[i2][p2 + 1:]
                        c1, c2 = cost(i, r1), cost(i2, r2)
                        if c1 is not None and c2 is not None and c1 + c2 < cur[i] + cur[i2] - 1e-9:
                            out[i], out[i2], cur[i], cur[i2] = r1, r2, c1, c2
                            improved = True
    return out
