"""Path costs ``S_i(mu_i)`` and vectorised marginal (insertion) costs ``C_ij``.

A path cost is *additive in terms*: every task of a path contributes a small
tuple of numbers (its *terms*), the terms are summed along the path, and a
``combine`` function turns the sums into the score ``S_i``:

* :class:`DPMC` (the paper's Deadline-Prioritized Mitigation Cost, eq.
  ``eq_DPMC_obj``): terms ``(sqrt(a_c_ij) - sqrt(a_j(ts)), ts)``, combined as
  the *product* of the two sums (temporal deadline cost times start time cost);
* :class:`Baseline` (the paper's baseline, eq. ``eq_comp_obj``): the sum of
  execution times (travel, any wait for a pop-up ignition, quench), i.e. the
  completion time of the path;
* :class:`ObjectiveCost`: an additive objective of :mod:`instances.objectives`
  along the path, built from the objective's per-fire term (:func:`objective_cost`;
  :class:`AreaCost` and :class:`SumStartCost` for the evaluator's ``area`` and
  ``sum_start``; ``sum_start`` is also DPMC's start-time factor alone). An
  objective that is not a sum of per-fire terms (``makespan``) has no path cost;
* :class:`DeadlineSlackCost` (``slack``): DPMC's deadline-slack factor alone
  (an ablation).

A path in which some task does not start strictly before its deadline has
infinite cost. The marginal cost of task ``j`` is the best insertion over all
positions of the path (eq. ``eq_local_reward``), and the position is kept.

Times in the terms are relative to the planning clock (``state.time``, 0 for a
fresh plan), so replanning mid-mission scores the remaining mission. The
physics is the evaluator's (``instances.physics`` / ``docs/design.md``): the
timing rule (:func:`instances.physics.start_time`: on arrival after the previous
completion and the travel, never before the ignition; :func:`instances.physics.in_time`),
the radius ``r0 + s (ts - t0)`` (:func:`instances.physics.radius_scalar`) and the
quench time ``(r_c / s)(-ln(1 - rho) - rho)``. A start counts as feasible only
if it is at least :data:`FEAS_TOL` seconds before the deadline, so that
floating-point differences with the evaluator can never turn a task the
planner believes feasible into a missed one.

:func:`schedule` and :func:`insertion_costs` run compiled kernels
(:mod:`creds.kernels`) for the built-in costs; a custom :class:`PathCost`
runs the same rules in Python (its own ``terms`` and ``combine``), with
insertion costs by explicit re-scheduling of every position.
"""

from __future__ import annotations

import math
import weakref
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from instances import Instance, MissionState, objectives, physics

from . import kernels

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

SQRT_PI = kernels.SQRT_PI
#: A start must precede the deadline by at least this much (s) to count as feasible.
FEAS_TOL = 1e-7
#: Deadline slack (m) used for fires that do not spread (no deadline).
_NO_DEADLINE_SLACK = 1e6


# ----------------------------------------------------------------------------- costs
class PathCost:
    """Interface of a path cost: per-task additive terms and how to combine their sums.

    Subclasses set :attr:`name` and :attr:`n_terms` and implement
    :meth:`terms` and :meth:`combine`. ``combine`` of all-zero sums must be 0
    (the empty path costs nothing).
    """

    name: str = "abstract"
    n_terms: int = 1
    #: the compiled kernel's code (:data:`creds.kernels.KINDS`); -1: run in Python
    kind: int = -1

    def terms(
        self,
        ts: FloatArray,
        c: FloatArray,
        c_prev: FloatArray,
        r: FloatArray,
        rc: FloatArray | float,
    ) -> list[FloatArray]:
        """Per-task terms.

        Parameters
        ----------
        ts, c, c_prev
            Start, completion, and the previous task's completion (or the
            UAV's ready time), relative to the planning clock (s).
        r
            Fire radius at the start of mitigation (m).
        rc
            Critical radius of the fire for this UAV (m); for a fire that does
            not spread (no deadline) ``r0 + 1e6``, so that its slack is finite.

        Works on numpy arrays and on Python floats alike.
        """
        raise NotImplementedError

    def combine(self, sums: Sequence[FloatArray]) -> FloatArray:
        """The path score from the summed terms."""
        raise NotImplementedError

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"


class DPMC(PathCost):
    """Deadline-Prioritized Mitigation Cost: ``(sum (sqrt(a_c) - sqrt(a(ts)))) * (sum ts)``."""

    name = "dpmc"
    n_terms = 2
    kind = kernels.DPMC

    def terms(self, ts, c, c_prev, r, rc):  # type: ignore[no-untyped-def]
        # sqrt(a_c) - sqrt(a) = sqrt(pi) (r_c - r); the sqrt(pi) is applied in combine
        return [rc - r, ts]

    def combine(self, sums):  # type: ignore[no-untyped-def]
        return SQRT_PI * sums[0] * sums[1]


class Baseline(PathCost):
    """The paper's baseline: sum of execution times (travel + wait + quench) along the path."""

    name = "baseline"
    n_terms = 1
    kind = kernels.BASELINE

    def terms(self, ts, c, c_prev, r, rc):  # type: ignore[no-untyped-def]
        return [c - c_prev]

    def combine(self, sums):  # type: ignore[no-untyped-def]
        return sums[0]


class DeadlineSlackCost(PathCost):
    """DPMC's first factor alone: ``sqrt(pi) sum (r_c - r)``, the summed deadline slack (ablation)."""

    name = "slack"
    n_terms = 1
    kind = kernels.SLACK

    def terms(self, ts, c, c_prev, r, rc):  # type: ignore[no-untyped-def]
        return [rc - r]

    def combine(self, sums):  # type: ignore[no-untyped-def]
        return SQRT_PI * sums[0]


class ObjectiveCost(PathCost):
    """An additive objective's figure along the path: the sum of its per-fire terms.

    Built from an :class:`instances.objectives.Objective` (or its name): a
    task's term is the objective's ``term(ts, pi r^2, c)`` (start, area at the
    start, completion; times relative to the planning clock). The objectives
    of :data:`creds.kernels.COMPILED_OBJECTIVES` (``area``, ``sum_start``) run
    in the compiled kernels, any other additive one in Python.

    Raises
    ------
    ValueError
        For an objective that is not a sum of per-fire terms (``makespan``):
        :func:`instances.objectives.unsupported`.
    """

    n_terms = 1

    def __init__(self, objective: str | objectives.Objective) -> None:
        obj = objectives.get(objective)
        if not obj.additive:
            raise objectives.unsupported("a path cost (a sum along the path)", obj)
        self.objective = obj
        self.name = obj.name
        self.kind = kernels.objective_kind(obj)

    def terms(self, ts, c, c_prev, r, rc):  # type: ignore[no-untyped-def]
        return [self.objective.term(ts, np.pi * r * r, c)]

    def combine(self, sums):  # type: ignore[no-untyped-def]
        return sums[0]

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name!r})"


class AreaCost(ObjectiveCost):
    """Sum of fire areas at the start of mitigation (the evaluator's ``area``)."""

    def __init__(self) -> None:
        super().__init__(objectives.AREA)

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"


class SumStartCost(ObjectiveCost):
    """Sum of start times (the evaluator's ``sum_start``, relative to the clock)."""

    def __init__(self) -> None:
        super().__init__(objectives.SUM_START)

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"


_BUILTIN = (DPMC, Baseline, DeadlineSlackCost, ObjectiveCost, AreaCost, SumStartCost)

COSTS: dict[str, type[PathCost]] = {
    "dpmc": DPMC,
    "baseline": Baseline,
    "area": AreaCost,
    "sum_start": SumStartCost,
    "slack": DeadlineSlackCost,
}


def objective_cost(objective: str | objectives.Objective) -> PathCost:
    """The path cost of an objective (:class:`ObjectiveCost`; the built-in classes for theirs).

    Raises
    ------
    ValueError
        For an unknown objective, or one that is not additive along a path
        (:func:`instances.objectives.unsupported`).
    """
    obj = objectives.get(objective)
    if obj == objectives.AREA:
        return AreaCost()
    if obj == objectives.SUM_START:
        return SumStartCost()
    return ObjectiveCost(obj)


def get_cost(cost: str | PathCost) -> PathCost:
    """A cost object from a name in :data:`COSTS` or of an objective, or a :class:`PathCost` instance.

    Raises
    ------
    ValueError
        For an unknown name, or an objective with no path cost (:func:`objective_cost`).
    """
    if isinstance(cost, PathCost):
        return cost
    if cost in COSTS:
        return COSTS[cost]()
    if cost in objectives.names():
        return objective_cost(cost)
    raise ValueError(f"unknown cost {cost!r}; choose one of {', '.join(COSTS)}")


# ----------------------------------------------------------------------------- context
def kernel_kind(cost: PathCost) -> int:
    """The compiled kernel's code for ``cost``, or -1 (a custom cost: Python path)."""
    return cost.kind if type(cost) in _BUILTIN else -1


@dataclass
class Problem:
    """Static data of one planning call, shared by every UAV's cost evaluation.

    Built by :func:`build_problem` from an instance, an optional mid-mission
    state and an optional observation mask. All times here are *relative to
    the planning clock* ``t_now`` (so a fresh plan has ``t_now = 0``).

    Attributes
    ----------
    t_now
        Planning clock (s, absolute).
    r0, s, ign
        Per-fire initial radius, spread rate and ignition time (relative).
    dist
        ``(n, n)`` fire-to-fire distances.
    plannable
        ``(n,)`` fires that may be assigned (not done, not locked by a UAV).
    agents
        One :class:`AgentView` per UAV.
    kp
        The same data as compiled-kernel arrays (:class:`creds.kernels.KProblem`).
    """

    instance: Instance
    t_now: float
    r0: FloatArray
    s: FloatArray
    ign: FloatArray
    dist: FloatArray
    plannable: npt.NDArray[np.bool_]
    agents: list[AgentView] = field(default_factory=list)
    kp: Any = None
    kind: int = -1

    @property
    def n_uavs(self) -> int:
        """Number of UAVs."""
        return len(self.agents)

    @property
    def n_fires(self) -> int:
        """Number of fires."""
        return len(self.r0)


@dataclass
class AgentView:
    """What UAV ``i`` needs to cost its paths (times relative to the planning clock).

    ``origin_*`` describe where and when the UAV is free to start its
    plannable path: its state position and ready time, or, with a locked
    current task, that task's completion (if the locked task is feasible; the
    evaluator skips a missed one, so then the origin is unchanged).
    ``base`` holds the cost terms of the locked task (zeros without one).
    ``candidates`` are the fires UAV ``i`` may bid on: observed, plannable and
    reachable before their deadline when flown to directly (a necessary
    condition, by the triangle inequality).
    """

    i: int
    speed: float
    quench_rate: float
    origin_time: float
    origin_dist: FloatArray
    deadline: FloatArray  # deadline minus FEAS_TOL
    crit: FloatArray  # critical radius (physics); inf where the fire does not spread
    rc: FloatArray  # critical radius; r0 + 1e6 where the fire does not spread (DPMC slack)
    base: FloatArray
    locked: int | None
    locked_feasible: bool
    candidates: IntArray


#: id(instance) -> (weak reference, arrays); keyed by identity (instances compare by content,
#: which is slow), an entry leaves when its instance is collected.
_STATIC: dict[int, tuple[weakref.ref[Instance], dict[str, FloatArray]]] = {}


def _static_arrays(instance: Instance) -> dict[str, FloatArray]:
    """The planning data that depends on the instance alone, kernel-ready (cached per instance).

    ``r0``, ``s``, ``v``, ``q``, ``dist`` (fire to fire), ``crit`` (critical
    radii), ``coef`` (``rc / s``, 0 where a fire does not spread) and ``rc``
    (the critical radius, or a radius beyond reach where the fire does not
    spread), each contiguous, writable float64 (the kernels' types) and never
    written: a mission replans on the same instance some twenty times.
    """
    key = id(instance)
    hit = _STATIC.get(key)
    if hit is not None and hit[0]() is instance:
        return hit[1]
    r0 = instance.radius
    s = instance.spread_rate
    spreading = s > 0
    crit = instance.critical_radius
    with np.errstate(divide="ignore", invalid="ignore"):
        coef = np.where(spreading, crit / np.where(spreading, s, 1.0), 0.0)  # rc / s
    rc = np.where(spreading, crit, r0 + _NO_DEADLINE_SLACK)
    raw = {"r0": r0, "s": s, "v": instance.speed, "q": instance.quench_rate,
           "dist": instance.fire_fire_distance, "crit": crit, "coef": coef, "rc": rc}
    got = {k: np.require(a, dtype=np.float64, requirements=("C", "W")) for k, a in raw.items()}
    _STATIC[key] = (weakref.ref(instance, lambda _ref: _STATIC.pop(key, None)), got)
    return got


def build_problem(
    instance: Instance,
    cost: PathCost,
    state: MissionState | None = None,
    observed: npt.ArrayLike | None = None,
) -> Problem:
    """Precompute everything the cost evaluations need for one planning call.

    Raises
    ------
    ValueError
        If ``observed`` does not have shape ``(m, n)``.
    """
    m, n = instance.n_uavs, instance.n_fires
    kernels.prepare(m * n, count=True)  # plain Python kernels for small work, else numba's
    st = state if state is not None else MissionState.initial(instance)
    if state is not None:
        st.validate(instance)
    if observed is None:
        obs = None
    else:
        obs = np.asarray(observed, dtype=bool)
        if obs.shape != (m, n):
            raise ValueError(f"observed must have shape ({m}, {n}), got {obs.shape}")
    t_now = float(st.time)
    plannable = np.ones(n, dtype=bool)
    if st.done:
        plannable[list(st.done)] = False
    for j in st.locked:
        if j is not None:
            plannable[j] = False
    static = _static_arrays(instance)
    r0, s, crit, coef, rc = static["r0"], static["s"], static["crit"], static["coef"], static["rc"]
    ign = instance.ignition_time - t_now
    dl = (instance.deadlines - t_now) - FEAS_TOL
    pos = st.positions
    d0 = np.hypot(instance.fire_xy[None, :, 0] - pos[:, 0, None],
                  instance.fire_xy[None, :, 1] - pos[:, 1, None])
    v, q = static["v"], static["q"]
    origin_time = st.ready_times - t_now
    base = np.zeros((m, 2))
    kind = kernel_kind(cost)
    locked_ok = [False] * m
    dist = static["dist"]
    for i, lock in enumerate(st.locked):
        if lock is None:
            continue
        ts = physics.start_time(float(origin_time[i]) + float(d0[i, lock]) / float(v[i]),
                                float(ign[lock]))
        if physics.in_time(ts, float(dl[i, lock])):
            locked_ok[i] = True
            sj = float(s[lock])
            r = physics.radius_scalar(float(r0[lock]), sj, float(ign[lock]), ts)
            c = ts + physics.quench_time_coef(r, float(crit[i, lock]), float(coef[i, lock]),
                                              float(q[i]), sj)
            base[i, :cost.n_terms] = [float(x) for x in cost.terms(
                ts, c, float(origin_time[i]), r, float(rc[i, lock]))]  # type: ignore[arg-type]
            origin_time[i] = c
            d0[i] = dist[lock]
    direct = physics.start_times(origin_time[:, None] + d0 / v[:, None], ign[None, :])
    ok = plannable[None, :] & physics.in_times(direct, dl)
    if obs is not None:
        ok &= obs
    counts = ok.sum(axis=1)
    kmax = int(counts.max()) if m else 0
    cand = np.zeros((m, max(kmax, 1)), dtype=np.int64)
    cands = []
    for i in range(m):
        ci = np.flatnonzero(ok[i]).astype(np.int64)
        cand[i, :len(ci)] = ci
        cands.append(ci)
    kp = kernels.as_kproblem(dist=dist, ign=ign, r0=r0, s=s, d0=d0, dl=dl, crit=crit, coef=coef,
                             rc=rc,
                             v=v, q=q, origin_time=origin_time, base=base, cand=cand,
                             ncand=counts, kind=max(kind, 0))
    prob = Problem(instance=instance, t_now=t_now, r0=r0, s=s, ign=ign,
                   dist=dist, plannable=plannable, kp=kp, kind=kind)
    for i in range(m):
        lock = st.locked[i]
        prob.agents.append(AgentView(
            i=i, speed=float(v[i]), quench_rate=float(q[i]),
            origin_time=float(kp.origin_time[i]), origin_dist=kp.d0[i], deadline=kp.dl[i],
            crit=kp.crit[i], rc=kp.rc[i], base=kp.base[i, :cost.n_terms].copy(), locked=lock,
            locked_feasible=locked_ok[i], candidates=cands[i]))
    return prob


# ----------------------------------------------------------------------------- schedules
@dataclass
class PathSchedule:
    """The schedule of a (plannable) path and its prefix data for insertions.

    ``start`` and ``completion`` are absolute times (as the evaluator's);
    ``before[k]`` is the relative time at which the UAV is free before the
    ``k``-th task (``before[0]`` is the origin time); ``prefix[:, k]`` the
    summed terms of the first ``k`` tasks plus the base terms; ``cost`` the
    path score (``inf`` if not ``feasible``).
    """

    path: tuple[int, ...]
    start: FloatArray
    completion: FloatArray
    before: FloatArray
    prefix: FloatArray
    cost: float
    feasible: bool


def schedule(prob: Problem, agent: AgentView, cost: PathCost, path: Sequence[int]) -> PathSchedule:
    """Schedule ``path`` (not including a locked task) for ``agent`` and score it."""
    path = tuple(int(j) for j in path)
    L = len(path)
    if kernel_kind(cost) < 0:
        return _schedule_python(prob, agent, cost, path)
    kp = _kp_for(prob, cost)
    arr = np.array(path, dtype=np.int64)
    before = np.empty(L + 1)
    prefix = np.empty((2, L + 1))
    start = np.empty(L)
    comp = np.empty(L)
    total, feasible = kernels.path_schedule(kp, agent.i, arr, L, before, prefix, start, comp)
    tn = prob.t_now
    return PathSchedule(path=path, start=start + tn, completion=comp + tn, before=before,
                        prefix=prefix[:cost.n_terms], cost=float(total), feasible=bool(feasible))


def _kp_for(prob: Problem, cost: PathCost) -> Any:
    """The problem's kernel arrays with ``cost``'s kind (a problem may be costed several ways)."""
    kind = kernel_kind(cost)
    return prob.kp if prob.kp.kind == kind else prob.kp._replace(kind=kind)


def _schedule_python(prob: Problem, agent: AgentView, cost: PathCost,
                     path: tuple[int, ...]) -> PathSchedule:
    """:func:`schedule` for a custom cost: the kernel's rules, with ``cost.terms``/``combine``."""
    L = len(path)
    nt = cost.n_terms
    acc = [float(x) for x in agent.base]
    prefix = [list(acc)]
    start, comp, before = [0.0] * L, [0.0] * L, [agent.origin_time]
    t = agent.origin_time
    prev = -1
    feasible = True
    kp = prob.kp
    i = agent.i
    for k, j in enumerate(path):
        d = kp.d0[i, j] if prev < 0 else kp.dist[prev, j]
        ts = physics.start_time(t + float(d) / agent.speed, float(kp.ign[j]))
        if not physics.in_time(ts, float(kp.dl[i, j])):
            feasible = False
            r, tq = float(kp.r0[j]), 0.0
        else:
            sj = float(kp.s[j])
            r = physics.radius_scalar(float(kp.r0[j]), sj, float(kp.ign[j]), ts)
            tq = physics.quench_time_coef(r, float(kp.crit[i, j]), float(kp.coef[i, j]),
                                          agent.quench_rate, sj)
        c = ts + tq
        terms = cost.terms(ts, c, t, r, float(kp.rc[i, j]))  # type: ignore[arg-type]
        for q in range(nt):
            acc[q] += float(terms[q])
        prefix.append(list(acc))
        start[k], comp[k] = ts, c
        t, prev = c, j
        before.append(t)
    total = float(cost.combine(acc)) if feasible else math.inf  # type: ignore[arg-type]
    tn = prob.t_now
    return PathSchedule(path=path, start=np.array(start) + tn, completion=np.array(comp) + tn,
                        before=np.array(before), prefix=np.array(prefix).T.reshape(nt, L + 1),
                        cost=total, feasible=feasible)


def insertion_costs(
    prob: Problem,
    agent: AgentView,
    cost: PathCost,
    sched: PathSchedule,
    cand: IntArray | None = None,
) -> tuple[FloatArray, IntArray]:
    """Marginal cost and best position of inserting each candidate into a path.

    Parameters
    ----------
    sched
        The current (feasible) path's :func:`schedule`.
    cand
        Fire indices to evaluate (default: ``agent.candidates``); a task
        already in the path gets ``inf``.

    Returns
    -------
    C, eta
        ``C[k] = min_eta S(path (+)_eta cand[k]) - S(path)`` (``inf`` when no
        position keeps the path feasible) and the minimising ``eta`` (number of
        path tasks before the inserted one; ties go to the earliest position).

    Raises
    ------
    ValueError
        If ``cand`` holds a fire that is not a candidate of the UAV.
    """
    K = len(agent.candidates)
    L = len(sched.path)
    if kernel_kind(cost) < 0:
        C, eta = _insertion_python(prob, agent, cost, sched)
    else:
        kp = _kp_for(prob, cost)
        skip = np.zeros(prob.n_fires, dtype=np.bool_)
        skip[list(sched.path)] = True
        prefix = np.zeros((2, L + 1))
        prefix[:cost.n_terms] = sched.prefix
        C = np.empty(max(K, 1))
        eta = np.zeros(max(K, 1), dtype=np.int64)
        kernels.insertion(kp, agent.i, np.array(sched.path, dtype=np.int64), L,
                          np.ascontiguousarray(sched.before, dtype=float), prefix,
                          float(sched.cost), skip, C, eta)
        C, eta = C[:K], eta[:K]
    if cand is None or np.array_equal(cand, agent.candidates):
        return C, eta
    pos = {int(j): k for k, j in enumerate(agent.candidates)}
    missing = [int(j) for j in cand if int(j) not in pos]
    if missing:
        raise ValueError(f"fires {missing} are not candidates of UAV {agent.i}")
    k = np.array([pos[int(j)] for j in cand], dtype=np.int64)
    return C[k], eta[k]


def _insertion_python(prob: Problem, agent: AgentView, cost: PathCost,
                      sched: PathSchedule) -> tuple[FloatArray, IntArray]:
    """Insertion costs for a custom cost: every position re-scheduled explicitly."""
    path = list(sched.path)
    C = np.full(len(agent.candidates), np.inf)
    eta = np.zeros(len(agent.candidates), dtype=np.int64)
    for k, j in enumerate(agent.candidates):
        if int(j) in sched.path:
            continue
        for e in range(len(path) + 1):
            c = schedule(prob, agent, cost, path[:e] + [int(j)] + path[e:]).cost
            if c < C[k]:
                C[k], eta[k] = c, e
        C[k] -= sched.cost
    return C, eta


def insertion_costs_batch(
    prob: Problem,
    cost: PathCost,
    items: Sequence[tuple[AgentView, PathSchedule, IntArray | None]],
) -> list[tuple[FloatArray, IntArray]]:
    """:func:`insertion_costs` for several UAVs: each item is ``(agent, schedule, candidates or None)``."""
    return [insertion_costs(prob, a, cost, sc, cand) for a, sc, cand in items]
