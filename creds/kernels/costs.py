"""Path schedules and marginal insertion costs of the planners' built-in costs (:data:`KINDS`).

The rules are documented in :mod:`creds.costs` and ``docs/planner.md``
("Costs"): every start follows the timing rule (:func:`instances.physics.start_time`,
kept only if :func:`instances.physics.in_time` before the deadline), every radius
the radius rule, every quench time the physics, all compiled from
:mod:`instances.physics` itself (:mod:`creds.kernels.physics`). An additive
objective of :mod:`instances.objectives` has a built-in cost (its per-fire
term summed along the path) when its term is compiled here
(:data:`COMPILED_OBJECTIVES`).
"""

from __future__ import annotations

import math

import numpy as np

from instances import objectives

from .physics import _in_time, _quench, _radius, _start
from .problem import KProblem
from .registry import BoolArray, FloatArray, IntArray, kernel

SQRT_PI = math.sqrt(math.pi)
#: Kind codes of the built-in path costs; the cost of an objective of
#: :data:`COMPILED_OBJECTIVES` has kind ``OBJECTIVE + objective.code``.
DPMC, BASELINE, SLACK, OBJECTIVE = 0, 1, 2, 3
#: The objectives whose per-fire term is compiled (:func:`_objective_term`).
COMPILED_OBJECTIVES = (objectives.AREA, objectives.SUM_START)
_AREA = objectives.AREA.code
#: Built-in path costs with a compiled kernel: name -> kind code.
KINDS = {"dpmc": DPMC, "baseline": BASELINE, "slack": SLACK,
         **{o.name: OBJECTIVE + o.code for o in COMPILED_OBJECTIVES}}
#: Safety margin (s) of the feasibility test of :func:`insertion`: a start must exceed
#: the latest feasible start by this much to be skipped, far above any rounding.
_SLACK_MARGIN = 1e-6
#: Halvings of the latest-start bisection (intervals of hours end below 1e-9 s).
_BISECT = 56
#: Candidates x path length above which the latest starts are computed (also by
#: :mod:`creds.exchange`'s move tables): below it the bound saves less than it costs.
PRUNE_WORK = 160


def objective_kind(objective: objectives.Objective) -> int:
    """The kind code of ``objective``'s path cost, or -1 if its term is not compiled."""
    return OBJECTIVE + objective.code if objective in COMPILED_OBJECTIVES else -1


@kernel
def _objective_term(code: int, ts: float, area: float, c: float) -> float:
    """The per-fire term of a compiled objective (``instances.objectives``): area or start."""
    return area if code == _AREA else ts


@kernel
def _terms(kind: int, ts: float, c: float, c_prev: float, r: float, rc: float
           ) -> tuple[float, float]:
    """The per-task terms of a built-in cost (``creds.costs``: DPMC, Baseline,
    DeadlineSlackCost and the costs of the compiled objectives)."""
    if kind == DPMC:
        return rc - r, ts
    if kind == BASELINE:
        return c - c_prev, 0.0
    if kind == SLACK:
        return rc - r, 0.0
    return _objective_term(kind - OBJECTIVE, ts, np.pi * r * r, c), 0.0


@kernel
def _combine(kind: int, a0: float, a1: float) -> float:
    if kind == DPMC:
        return SQRT_PI * a0 * a1
    if kind == SLACK:
        return SQRT_PI * a0
    return a0


@kernel
def path_schedule(P: KProblem, i: int, path: IntArray, L: int, before: FloatArray,
                  prefix: FloatArray, start: FloatArray, comp: FloatArray) -> tuple[float, bool]:
    """Schedule ``path[:L]`` for UAV ``i``; fill ``before``, ``prefix``, ``start``, ``comp``.

    Returns ``(cost, feasible)``; an infeasible path costs ``inf`` (its
    infeasible tasks get radius ``r0`` and no quench, to keep the numbers
    finite).
    """
    kind = P.kind
    v = P.v[i]
    q = P.q[i]
    t = P.origin_time[i]
    acc0 = P.base[i, 0]
    acc1 = P.base[i, 1]
    before[0] = t
    prefix[0, 0] = acc0
    prefix[1, 0] = acc1
    prev = -1
    feasible = True
    for k in range(L):
        j = path[k]
        d = P.d0[i, j] if prev < 0 else P.dist[prev, j]
        ts = _start(t + d / v, P.ign[j])
        if not _in_time(ts, P.dl[i, j]):
            feasible = False
            r = P.r0[j]
            tq = 0.0
        else:
            sj = P.s[j]
            r = _radius(P.r0[j], sj, P.ign[j], ts)
            tq = _quench(r, P.crit[i, j], P.coef[i, j], q, sj)
        c = ts + tq
        e0, e1 = _terms(kind, ts, c, t, r, P.rc[i, j])
        acc0 += e0
        acc1 += e1
        prefix[0, k + 1] = acc0
        prefix[1, k + 1] = acc1
        start[k] = ts
        comp[k] = c
        t = c
        prev = j
        before[k + 1] = t
    if not feasible:
        return math.inf, False
    return _combine(kind, acc0, acc1), True


@kernel
def insertion(P: KProblem, i: int, path: IntArray, L: int, before: FloatArray,
              prefix: FloatArray, scost: float, skip: BoolArray, C: FloatArray,
              eta: IntArray) -> None:
    """Marginal cost ``C[k]`` and best position ``eta[k]`` of every candidate ``P.cand[i, k]``.

    ``C[k] = min_eta S(path (+)_eta j) - S(path)`` (``inf`` where no position
    keeps the path feasible; ties to the earliest position), with the
    same operations, in the same order, as :func:`path_schedule` of the
    extended path. Candidates with ``skip[j]`` (already in the path) get
    ``inf``.
    """
    kind = P.kind
    v = P.v[i]
    q = P.q[i]
    dli = P.dl[i]
    criti = P.crit[i]
    coefi = P.coef[i]
    rci = P.rc[i]
    # the path's tasks, and the travel time between consecutive ones, read once
    p_ign = np.empty(L)
    p_dl = np.empty(L)
    p_s = np.empty(L)
    p_r0 = np.empty(L)
    p_crit = np.empty(L)
    p_coef = np.empty(L)
    p_rc = np.empty(L)
    p_tt = np.empty(L)
    p_start = np.empty(L)
    for kk in range(L):
        jj = path[kk]
        p_ign[kk] = P.ign[jj]
        p_dl[kk] = dli[jj]
        p_s[kk] = P.s[jj]
        p_r0[kk] = P.r0[jj]
        p_crit[kk] = criti[jj]
        p_coef[kk] = coefi[jj]
        p_rc[kk] = rci[jj]
        p_tt[kk] = P.dist[path[kk - 1], jj] / v if kk > 0 else P.d0[i, jj] / v
    # latest[kk]: the path's tasks kk.. stay feasible iff task kk starts before latest[kk]
    # (an upper estimate: completion times grow with the start, so the bound is found by
    # bisection, from the last task back). A candidate whose insertion makes the next
    # task start later than that (by a margin far above rounding) is skipped
    # unpropagated. Computed only where it saves work (many candidates, long paths).
    latest = np.full(L + 1, math.inf)
    # nowait[kk]: no task from kk on waited for its ignition, so a delay of task kk's start
    # delays the path's completion at least as much (used by the baseline's bound below)
    nowait = np.empty(L + 1, dtype=np.bool_)
    nowait[L] = True
    for kk in range(L):
        p_start[kk] = _start(before[kk] + p_tt[kk], p_ign[kk])
    for kk in range(L - 1, -1, -1):
        nowait[kk] = nowait[kk + 1] and not before[kk] + p_tt[kk] < p_ign[kk]
    if L >= 2 and P.ncand[i] * L > PRUNE_WORK:
        latest[L - 1] = p_dl[L - 1]
        for kk in range(L - 2, -1, -1):
            target = latest[kk + 1] - p_tt[kk + 1]  # completion of kk must be before this
            lo = p_start[kk]
            hi = p_dl[kk]
            s2 = p_s[kk]
            for _ in range(_BISECT):
                mid = 0.5 * (lo + hi)
                r2 = _radius(p_r0[kk], s2, p_ign[kk], mid)
                if mid + _quench(r2, p_crit[kk], p_coef[kk], q, s2) < target:
                    lo = mid
                else:
                    hi = mid
            latest[kk] = hi
    for k in range(P.ncand[i]):
        j = P.cand[i, k]
        best = math.inf
        beta = 0
        if skip[j]:
            C[k] = math.inf
            eta[k] = 0
            continue
        dlj = dli[j]
        ignj = P.ign[j]
        sj = P.s[j]
        r0j = P.r0[j]
        critj = criti[j]
        coefj = coefi[j]
        rcj = rci[j]
        distj = P.dist[j]
        # positions in the order L (append: no suffix to propagate), 0, 1, ..., L - 1; the
        # earliest of equal totals wins, as in increasing order
        for ee in range(L + 1):
            e = L if ee == 0 else ee - 1
            t = before[e]
            if not _in_time(t, dlj):
                if e == L:
                    continue
                break  # the UAV is free only after the deadline here and at every later position
            d = P.d0[i, j] if e == 0 else distj[path[e - 1]]
            ts = _start(t + d / v, ignj)
            if not _in_time(ts, dlj):
                continue
            r = _radius(r0j, sj, ignj, ts)
            c = ts + _quench(r, critj, coefj, q, sj)
            e0, e1 = _terms(kind, ts, c, t, r, rcj)
            if e < L:
                first = c + distj[path[e]] / v
                if first > latest[e] + _SLACK_MARGIN:
                    continue  # the suffix cannot stay feasible (see latest above)
                if kind == BASELINE and nowait[e] and best < math.inf:
                    # baseline: the path's completion is delayed at least as much as task e's
                    # start, so the total is at least scost + delay; skip it if that cannot
                    # reach the best (by a margin far above rounding)
                    st = _start(first, p_ign[e])
                    if scost + (st - p_start[e]) > best + 1e-9 * (1.0 + abs(best)):
                        continue
            acc0 = prefix[0, e] + e0
            acc1 = prefix[1, e] + e1
            ok = True
            for kk in range(e, L):
                ign2 = p_ign[kk]
                ts2 = _start(c + (distj[path[kk]] / v if kk == e else p_tt[kk]), ign2)
                if not _in_time(ts2, p_dl[kk]):
                    ok = False
                    break
                s2 = p_s[kk]
                r2 = _radius(p_r0[kk], s2, ign2, ts2)
                c2 = ts2 + _quench(r2, p_crit[kk], p_coef[kk], q, s2)
                e0, e1 = _terms(kind, ts2, c2, c, r2, p_rc[kk])
                acc0 += e0
                acc1 += e1
                c = c2
            if not ok:
                continue
            total = _combine(kind, acc0, acc1)
            if total < best or (total == best and e < beta):
                best = total
                beta = e
        C[k] = best - scost
        eta[k] = beta
