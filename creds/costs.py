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
* :class:`AreaCost` and :class:`SumStartCost`: the evaluator's ``area`` and
  ``sum_start`` figures along the path (extras for ablations).

A path in which some task does not start strictly before its deadline has
infinite cost. The marginal cost of task ``j`` is the best insertion over all
positions of the path (eq. ``eq_local_reward``), and the position is kept.

Times in the terms are relative to the planning clock (``state.time``, 0 for a
fresh plan), so replanning mid-mission scores the remaining mission. The
physics is the evaluator's (``instances.physics`` / ``docs/design.md``): start =
max(previous completion + travel, ignition), radius ``r0 + s (ts - t0)``,
quench time ``(r_c / s)(-ln(1 - rho) - rho)``. A start counts as feasible only
if it is at least :data:`FEAS_TOL` seconds before the deadline, so that
floating-point differences with the evaluator can never turn a task the
planner believes feasible into a missed one.

:func:`insertion_costs` evaluates every candidate at every position in one
numpy pass per path position: ``O(L)`` array operations on ``(L + 1, K)``
arrays for a path of length ``L`` and ``K`` candidates.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from instances import Instance, MissionState

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

SQRT_PI = math.sqrt(math.pi)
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

    def terms(self, ts, c, c_prev, r, rc):  # type: ignore[no-untyped-def]
        # sqrt(a_c) - sqrt(a) = sqrt(pi) (r_c - r); the sqrt(pi) is applied in combine
        return [rc - r, ts]

    def combine(self, sums):  # type: ignore[no-untyped-def]
        return SQRT_PI * sums[0] * sums[1]


class Baseline(PathCost):
    """The paper's baseline: sum of execution times (travel + wait + quench) along the path."""

    name = "baseline"
    n_terms = 1

    def terms(self, ts, c, c_prev, r, rc):  # type: ignore[no-untyped-def]
        return [c - c_prev]

    def combine(self, sums):  # type: ignore[no-untyped-def]
        return sums[0]


class AreaCost(PathCost):
    """Sum of fire areas at the start of mitigation (the evaluator's ``area``)."""

    name = "area"
    n_terms = 1

    def terms(self, ts, c, c_prev, r, rc):  # type: ignore[no-untyped-def]
        return [np.pi * r * r]

    def combine(self, sums):  # type: ignore[no-untyped-def]
        return sums[0]


class SumStartCost(PathCost):
    """Sum of start times (the evaluator's ``sum_start``, relative to the clock)."""

    name = "sum_start"
    n_terms = 1

    def terms(self, ts, c, c_prev, r, rc):  # type: ignore[no-untyped-def]
        return [ts]

    def combine(self, sums):  # type: ignore[no-untyped-def]
        return sums[0]


COSTS: dict[str, type[PathCost]] = {
    "dpmc": DPMC,
    "baseline": Baseline,
    "area": AreaCost,
    "sum_start": SumStartCost,
}


def get_cost(cost: str | PathCost) -> PathCost:
    """A cost object from a name in :data:`COSTS` or a :class:`PathCost` instance."""
    if isinstance(cost, PathCost):
        return cost
    if cost not in COSTS:
        raise ValueError(f"unknown cost {cost!r}; choose one of {', '.join(COSTS)}")
    return COSTS[cost]()


# ----------------------------------------------------------------------------- context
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
    a0
        ``r0 - s * ign``: the radius at relative time ``t`` is ``a0 + s t``.
    dist
        ``(n, n)`` fire-to-fire distances.
    plannable
        ``(n,)`` fires that may be assigned (not done, not locked by a UAV).
    agents
        One :class:`AgentView` per UAV.
    """

    instance: Instance
    t_now: float
    r0: FloatArray
    s: FloatArray
    ign: FloatArray
    a0: FloatArray
    dist: FloatArray
    plannable: npt.NDArray[np.bool_]
    agents: list[AgentView] = field(default_factory=list)
    mats: dict[str, FloatArray] = field(default_factory=dict, repr=False)
    cand_matrix: IntArray = field(default_factory=lambda: np.zeros((0, 0), dtype=np.int64),
                                  repr=False)
    cand_count: IntArray = field(default_factory=lambda: np.zeros(0, dtype=np.int64), repr=False)
    any_still: bool = False
    lists: dict[str, list[Any]] = field(default_factory=dict, repr=False)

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
    rc: FloatArray  # critical radius; r0 + 1e6 where the fire does not spread
    inv_rc: FloatArray  # 1/rc, 0 where the fire does not spread
    tq_coef: FloatArray  # rc/s, 0 where the fire does not spread
    still_coef: FloatArray  # pi/q where the fire does not spread, else 0
    base: FloatArray
    locked: int | None
    locked_feasible: bool
    candidates: IntArray
    lists: dict[str, list[float]] = field(default_factory=dict, repr=False)


def _quench_scalar(r: float, inv_rc: float, tq_coef: float, still_coef: float) -> float:
    """Quench time from radius ``r < r_c`` (docs/design.md closed form; ``pi r^2 / q`` if no spread)."""
    rho = r * inv_rc
    return tq_coef * (-math.log1p(-rho) - rho) + still_coef * r * r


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
    st = state if state is not None else MissionState.initial(instance)
    if state is not None:
        st.validate(instance)
    if observed is None:
        obs = np.ones((m, n), dtype=bool)
    else:
        obs = np.asarray(observed, dtype=bool)
        if obs.shape != (m, n):
            raise ValueError(f"observed must have shape ({m}, {n}), got {obs.shape}")
    t_now = float(st.time)
    plannable = np.ones(n, dtype=bool)
    plannable[list(st.done)] = False
    for j in st.locked:
        if j is not None:
            plannable[j] = False
    r0 = np.asarray(instance.radius, dtype=float)
    s = np.asarray(instance.spread_rate, dtype=float)
    ign = np.asarray(instance.ignition_time, dtype=float) - t_now
    spreading = s > 0
    prob = Problem(instance=instance, t_now=t_now, r0=r0, s=s, ign=ign, a0=r0 - s * ign,
                   dist=np.asarray(instance.fire_fire_distance), plannable=plannable)
    for i in range(m):
        v = float(instance.speed[i])
        q = float(instance.quench_rate[i])
        rc = np.asarray(instance.critical_radius[i], dtype=float)
        inv_rc = np.where(spreading, 1.0 / np.where(spreading, rc, 1.0), 0.0)
        tq_coef = np.where(spreading, rc / np.where(spreading, s, 1.0), 0.0)
        rc = np.where(spreading, rc, r0 + _NO_DEADLINE_SLACK)
        still_coef = np.where(spreading, 0.0, np.pi / q)
        dl = np.asarray(instance.deadlines[i], dtype=float) - t_now - FEAS_TOL
        pos = st.positions[i]
        origin_dist = np.hypot(instance.fire_xy[:, 0] - pos[0], instance.fire_xy[:, 1] - pos[1])
        origin_time = float(st.ready_times[i]) - t_now
        base = np.zeros(cost.n_terms)
        lock = st.locked[i]
        lock_ok = False
        if lock is not None:
            ts = max(origin_time + float(origin_dist[lock]) / v, float(ign[lock]))
            if ts < dl[lock]:
                lock_ok = True
                r = float(r0[lock] + s[lock] * (ts - ign[lock]))
                tq = _quench_scalar(r, float(inv_rc[lock]), float(tq_coef[lock]),
                                    float(still_coef[lock]))
                c = ts + tq
                base = np.array([float(x) for x in cost.terms(
                    ts, c, origin_time, r, float(rc[lock]))])  # type: ignore[arg-type]
                origin_time = c
                origin_dist = np.asarray(instance.fire_fire_distance[lock], dtype=float)
        direct = np.maximum(origin_time + origin_dist / v, ign)
        cand = np.flatnonzero(obs[i] & plannable & (direct < dl)).astype(np.int64)
        prob.agents.append(AgentView(
            i=i, speed=v, quench_rate=q, origin_time=origin_time, origin_dist=origin_dist,
            deadline=dl, rc=rc, inv_rc=inv_rc, tq_coef=tq_coef, still_coef=still_coef,
            base=base, locked=lock, locked_feasible=lock_ok, candidates=cand))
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
    before_list: list[float] = field(default_factory=list, repr=False)
    prefix_lists: list[list[float]] = field(default_factory=list, repr=False)


def schedule(prob: Problem, agent: AgentView, cost: PathCost, path: Sequence[int]) -> PathSchedule:
    """Schedule ``path`` (not including a locked task) for ``agent`` and score it."""
    path = tuple(int(j) for j in path)
    L = len(path)
    start = [0.0] * L
    comp = [0.0] * L
    before = [0.0] * (L + 1)
    nt = cost.n_terms
    acc = [float(x) for x in agent.base]
    prefix = [list(acc)]
    t = agent.origin_time
    before[0] = t
    prev = -1
    feasible = True
    v = agent.speed
    lists = prob.lists
    if not lists:
        lists.update(D=prob.dist.tolist(), ign=prob.ign.tolist(), a0=prob.a0.tolist(),
                     s=prob.s.tolist(), r0=prob.r0.tolist())
    al = agent.lists
    if not al:
        al.update(d0=agent.origin_dist.tolist(), dl=agent.deadline.tolist(),
                  inv_rc=agent.inv_rc.tolist(), tq=agent.tq_coef.tolist(),
                  still=agent.still_coef.tolist(), rc=agent.rc.tolist())
    D, ign, a0, sp = lists["D"], lists["ign"], lists["a0"], lists["s"]
    d0, dl, inv_rc, tq_coef, still, rc = (al["d0"], al["dl"], al["inv_rc"], al["tq"],
                                          al["still"], al["rc"])
    for k, j in enumerate(path):
        d = d0[j] if prev < 0 else D[prev][j]
        ts = max(t + d / v, ign[j])
        if not ts < dl[j]:
            feasible = False  # the whole path scores inf; keep the arithmetic finite
            r, tq = lists["r0"][j], 0.0
        else:
            r = a0[j] + sp[j] * ts
            tq = _quench_scalar(r, inv_rc[j], tq_coef[j], still[j])
        c = ts + tq
        terms = cost.terms(ts, c, t, r, rc[j])  # type: ignore[arg-type]
        for q in range(nt):
            acc[q] += float(terms[q])
        prefix.append(list(acc))
        start[k], comp[k] = ts, c
        t, prev = c, j
        before[k + 1] = t
    total = float(cost.combine(acc)) if feasible else math.inf  # type: ignore[arg-type]
    tn = prob.t_now
    prefix_t = [[row[q] for row in prefix] for q in range(nt)]
    return PathSchedule(path=path, start=np.array(start) + tn, completion=np.array(comp) + tn,
                        before=np.array(before), prefix=np.array(prefix_t).reshape(nt, L + 1),
                        cost=total, feasible=feasible, before_list=before,
                        prefix_lists=prefix_t)


def _stack(prob: Problem) -> None:
    """Stack the agents' arrays into matrices for batched evaluation (done once per problem).

    Per-fire matrices are ``(m, n)``; per-candidate ones ``(m, Kmax)``, each
    row holding that UAV's candidates padded with never-feasible entries.
    """
    ag = prob.agents
    m = len(ag)
    mats: dict[str, FloatArray] = {
        "dl": np.array([a.deadline for a in ag]).reshape(m, -1),
        "inv_rc": np.array([a.inv_rc for a in ag]).reshape(m, -1),
        "tq": np.array([a.tq_coef for a in ag]).reshape(m, -1),
        "still": np.array([a.still_coef for a in ag]).reshape(m, -1),
        "rc": np.array([a.rc for a in ag]).reshape(m, -1),
        "inv_v": np.array([1.0 / a.speed for a in ag]),
    }
    kmax = max((len(a.candidates) for a in ag), default=0)
    cand = np.zeros((m, kmax), dtype=np.int64)
    cmask = np.zeros((m, kmax), dtype=bool)
    t0 = np.zeros((m, kmax))
    for i, a in enumerate(ag):
        k = len(a.candidates)
        cand[i, :k] = a.candidates
        cmask[i, :k] = True
        t0[i, :k] = a.origin_dist[a.candidates] / a.speed
    ii = np.arange(m)[:, None]
    # per-task matrices with one extra inert "fire" n for padding paths: no travel to or
    # from it, never late, no quench, no cost terms
    n = prob.n_fires
    dist_ext = np.zeros((n + 1, n + 1))
    dist_ext[:n, :n] = prob.dist

    def ext(a: FloatArray, pad: float) -> FloatArray:
        return np.concatenate([a, np.full(a.shape[:-1] + (1,), pad)], axis=-1)

    mats.update({
        "dist_ext": dist_ext, "p_ign": ext(prob.ign, -np.inf), "p_a0": ext(prob.a0, 0.0),
        "p_s": ext(prob.s, 0.0), "p_dl": ext(mats["dl"], np.inf),
        "p_inv_rc": ext(mats["inv_rc"], 0.0), "p_tq": ext(mats["tq"], 0.0),
        "p_still": ext(mats["still"], 0.0), "p_rc": ext(mats["rc"], 0.0),
    })
    mats.update({
        "c_ign": prob.ign[cand], "c_dl": np.where(cmask, mats["dl"][ii, cand], -np.inf),
        "c_a0": prob.a0[cand], "c_s": prob.s[cand], "c_inv_rc": mats["inv_rc"][ii, cand],
        "c_ntq": -mats["tq"][ii, cand], "c_rc": mats["rc"][ii, cand], "c_t0": t0,
        "c_still": mats["still"][ii, cand],
    })
    prob.mats = mats
    prob.cand_matrix = cand
    prob.cand_count = cmask.sum(axis=1)
    prob.any_still = bool(mats["c_still"][cmask].any())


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
        already in the path gets a meaningless value, so callers mask those.

    Returns
    -------
    C, eta
        ``C[k] = min_eta S(path (+)_eta cand[k]) - S(path)`` (``inf`` when no
        position keeps the path feasible) and the minimising ``eta`` (number of
        path tasks before the inserted one; ties go to the earliest position).
    """
    return insertion_costs_batch(prob, cost, [(agent, sched, cand)])[0]


def insertion_costs_batch(
    prob: Problem,
    cost: PathCost,
    items: Sequence[tuple[AgentView, PathSchedule, IntArray | None]],
) -> list[tuple[FloatArray, IntArray]]:
    """:func:`insertion_costs` for several UAVs at once, in the same numpy passes.

    Each item is ``(agent, schedule, candidates or None)``; the result has one
    ``(C, eta)`` per item.

    Notes
    -----
    Work arrays are ``(A, L + 1, K)``: UAV, insertion position ``eta``
    ("candidate inserted after the first ``eta`` tasks"), candidate; ``L`` and
    ``K`` are the largest path length and candidate count of the batch, shorter
    paths padded at their end with inert tasks (no travel, no quench, weight
    0) and missing candidates with never-feasible ones. The candidate's own
    start, radius and quench time are computed for all rows at once; then the
    path's tasks ``k = 0..L-1`` are propagated in turn, only over the rows
    ``eta <= k`` whose suffix they belong to (the others keep the prefix sums
    of the current schedule). An infeasible start turns the quench time into
    ``nan``, which makes every later comparison false, so such rows stay
    infeasible without masking.
    """
    if not prob.mats:
        _stack(prob)
    mats = prob.mats
    for it in items:
        if it[2] is not None and not np.array_equal(it[2], it[0].candidates):
            return [_insertion_subset(prob, cost, it) for it in items]
    A = len(items)
    idx = np.array([it[0].i for it in items], dtype=np.int64)
    Ks = prob.cand_count[idx]
    K = int(Ks.max()) if A else 0
    Ls = [len(it[1].path) for it in items]
    L = max(Ls)
    if K == 0:
        return [(np.empty(0), np.empty(0, dtype=np.int64)) for _ in items]
    nt = cost.n_terms
    ai = idx[:, None]
    whole = A == prob.n_uavs and bool(np.all(idx == np.arange(A)))
    sel = slice(None) if whole else idx

    def cm(name: str) -> FloatArray:
        return mats[name][sel, :K][:, None, :]

    Cand = prob.cand_matrix[sel, :K]
    La = np.array(Ls)
    pmask = np.arange(L)[None, :] < La[:, None]
    rowmask = np.arange(L + 1)[None, :] <= La[:, None]
    scheds = [it[1] for it in items]
    nf = prob.n_fires  # the inert padding task
    P = np.array([list(sc.path) + [nf] * (L - len(sc.path)) for sc in scheds],
                 dtype=np.int64).reshape(A, L)
    before = np.array([sc.before_list + [0.0] * (L - len(sc.path)) for sc in scheds])
    prefix = np.array([[row + [0.0] * (L - len(sc.path)) for row in sc.prefix_lists]
                       for sc in scheds]).transpose(1, 0, 2)
    scost = np.array([sc.cost for sc in scheds])
    inv_v = mats["inv_v"][ai][:, :, None]  # (A, 1, 1)
    ign_c, dl_c, a0_c, s_c = cm("c_ign"), cm("c_dl"), cm("c_a0"), cm("c_s")
    inv_rc_c, ntq_c, rc_c, t0_c = cm("c_inv_rc"), cm("c_ntq"), cm("c_rc"), cm("c_t0")
    any_still = prob.any_still
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        if L:
            tpath = mats["dist_ext"][P[:, :, None], Cand[:, None, :]] * inv_v  # (A, L, K)
            tprev = np.concatenate([t0_c, tpath], axis=1)
        else:
            tprev = t0_c
        bef = before[:, :, None]
        ts = np.maximum(bef + tprev, ign_c)
        feas = (ts < dl_c) & rowmask[:, :, None]
        r = a0_c + s_c * ts
        rho = r * inv_rc_c
        cur = ts + ntq_c * (np.log1p(-rho) + rho)
        if any_still:
            cur += cm("c_still") * r * r
        terms = cost.terms(ts, cur, bef, r, rc_c)
        acc = [prefix[t][:, :, None] + terms[t] for t in range(nt)]
        if L:
            # per path-task parameters (A, L); padding tasks are inert
            ign_p = mats["p_ign"][P]
            dl_p = mats["p_dl"][ai, P]
            a0_p = mats["p_a0"][P]
            s_p = mats["p_s"][P]
            inv_rc_p = mats["p_inv_rc"][ai, P]
            tq_p = mats["p_tq"][ai, P]
            still_p = mats["p_still"][ai, P]
            rc_p = mats["p_rc"][ai, P]
            tpp = np.zeros((A, L))
            if L > 1:
                tpp[:, 1:] = mats["dist_ext"][P[:, :-1], P[:, 1:]] * inv_v[:, :, 0]
            popup = np.asarray((ign_p > 0).any(axis=0)).tolist()
            still_any = np.asarray((still_p != 0).any(axis=0)).tolist()
            full = np.asarray(pmask.all(axis=0)).tolist()
            w_p = pmask.astype(float)
        for k in range(L):
            rows = k + 1  # rows eta <= k have task k in the (shifted) suffix
            c_prev = cur[:, :rows]
            tsk = np.empty((A, rows, K))
            if k:
                np.add(c_prev[:, :k], tpp[:, k, None, None], out=tsk[:, :k])
            np.add(c_prev[:, k], tpath[:, k], out=tsk[:, k])
            if popup[k]:  # a pop-up fire not yet ignited: wait for it
                np.maximum(tsk, ign_p[:, k, None, None], out=tsk)
            feas[:, :rows] &= tsk < dl_p[:, k, None, None]
            rk = a0_p[:, k, None, None] + s_p[:, k, None, None] * tsk
            rho = rk * inv_rc_p[:, k, None, None]
            ck = tsk - tq_p[:, k, None, None] * (np.log1p(-rho) + rho)
            if still_any[k]:
                ck += still_p[:, k, None, None] * rk * rk
            tk = cost.terms(tsk, ck, c_prev, rk, rc_p[:, k, None, None])
            if full[k]:
                for t in range(nt):
                    acc[t][:, :rows] += tk[t]
            else:
                wk = w_p[:, k, None, None]
                for t in range(nt):
                    acc[t][:, :rows] += tk[t] * wk
            cur[:, :rows] = ck
        total = cost.combine(acc)
    total = np.where(feas, total, np.inf)
    eta = np.argmin(total, axis=1)  # (A, K)
    best = np.take_along_axis(total, eta[:, None, :], axis=1)[:, 0, :]
    C = best - scost[:, None]  # inf stays inf: the schedules' costs are finite
    return [(C[a, :Ks[a]], eta[a, :Ks[a]].astype(np.int64)) for a in range(A)]


def _insertion_subset(prob: Problem, cost: PathCost,
                      item: tuple[AgentView, PathSchedule, IntArray | None]
                      ) -> tuple[FloatArray, IntArray]:
    """Insertion costs for an explicit candidate subset (via a problem restricted to it)."""
    agent, sched, cand = item
    assert cand is not None
    cand = np.asarray(cand, dtype=np.int64)
    pos = {int(j): k for k, j in enumerate(agent.candidates)}
    missing = [int(j) for j in cand if int(j) not in pos]
    if missing:
        raise ValueError(f"fires {missing} are not candidates of UAV {agent.i}")
    C, eta = insertion_costs_batch(prob, cost, [(agent, sched, None)])[0]
    k = np.array([pos[int(j)] for j in cand], dtype=np.int64)
    return C[k], eta[k]
