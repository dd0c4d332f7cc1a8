"""Compiled kernels of the planners' hot loops (numba, cached on disk).

What is compiled here, and where its rules are documented:

* the physics: :func:`instances.physics.quench_time_coef` and
  :func:`instances.physics.radius_scalar` themselves are compiled (``njit`` of
  the very functions), so the planner's radii and quench times are the
  evaluator's bit for bit;
* path schedules and marginal insertion costs (:mod:`creds.costs`,
  ``docs/planner.md``, "Costs") for the built-in costs (:data:`KINDS`);
* REDS' bundle step and release (:mod:`creds.reds`, Algorithm 1);
* the consensus rounds (:mod:`creds.consensus`): the paper's rules
  (Algorithm 2) and CBBA's rule table with timestamps;
* the mission's motion and sensing (:mod:`creds.mission`): positions along
  straight segments and the first time a UAV comes within sensing range.

Every kernel works on the arrays of a :class:`KProblem` (static data of one
planning call, times relative to the planning clock) and, for the planner, a
:class:`KState` (the team's bundles, paths, schedules and cached marginal
costs).

Two paths, the same bits. Every kernel is a plain Python function first
(registered by ``@_kernel``). A process starts with those bound to the
module's names and numba not imported; :func:`prepare` (called by
:func:`creds.costs.build_problem` and, before its clock starts, by
:func:`creds.planner.plan_creds`) loads numba once the process's planning
calls reach :data:`PYTHON_WORK` UAV-fire pairs, and binds the compiled
kernels from then on (:class:`mode` and ``CREDS_KERNELS`` choose a path
explicitly; missions always load numba, :func:`warm_up`). So a small plan
(``creds solve lib:paper-example``) never imports numba, and the first
command on a machine compiles nothing. The results are identical: the
kernels do only IEEE arithmetic in a fixed order, comparisons, and the C
library's ``log1p``/``sqrt``/``exp``, which CPython's :mod:`math` calls too
(never numpy's SIMD functions, whose last bit differs); numba compiles
without fast-math. ``tests/creds/test_python_path.py`` runs the small golden
cases through both paths.

Compiled kernels use ``cache=True``: the first use on a machine compiles them
(15-35 s for the planner's) and writes the machine code next to this file (or
to ``NUMBA_CACHE_DIR``); every later process loads it from there (some 0.5 s
with numba's import). :func:`warm_up` names the kernels a module calls; they
are loaded with numba, so a planning call never pays for it.

The Python modules keep the interfaces (:func:`creds.costs.schedule`,
:func:`creds.costs.insertion_costs`, :func:`creds.consensus.consensus_round`,
:func:`creds.planner.plan_creds`); ``tests/creds/test_kernels.py`` compares
the kernels with the reference formulas and with brute force, and
``tests/test_golden.py`` holds plans, iterations and figures to those
recorded before the kernels existed.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from typing import Any, NamedTuple, TypeVar

import numpy as np
import numpy.typing as npt

from instances import physics

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
BoolArray = npt.NDArray[np.bool_]

#: Built-in path costs with a compiled kernel: name -> kind code.
KINDS = {"dpmc": 0, "baseline": 1, "area": 2, "sum_start": 3, "slack": 4}
SQRT_PI = math.sqrt(math.pi)
NONE = -1
#: Safety margin (s) of the feasibility test of :func:`insertion`: a start must exceed
#: the latest feasible start by this much to be skipped, far above any rounding.
_SLACK_MARGIN = 1e-6
#: Halvings of the latest-start bisection (intervals of hours end below 1e-9 s).
_BISECT = 56
#: Candidates x path length above which the latest starts are computed.
_PRUNE_WORK = 160

_F = TypeVar("_F", bound=Callable[..., Any])
#: Every kernel's plain Python function, by the name the kernels call it (definition order).
_PY: dict[str, Callable[..., Any]] = {}


def _kernel(fn: _F, name: str | None = None) -> _F:
    """Register ``fn`` as a kernel: plain Python until numba is loaded (see :func:`prepare`)."""
    _PY[name or fn.__name__] = fn
    return fn


_quench = _kernel(physics.quench_time_coef, "_quench")
_radius = _kernel(physics.radius_scalar, "_radius")


# Functional NamedTuples: with real types, not the strings of postponed annotations, which
# typing would compile one by one at import (20 ms of every process).
KProblem = NamedTuple("KProblem", [  # noqa: UP014 (see above)
    ("dist", FloatArray), ("ign", FloatArray), ("r0", FloatArray), ("s", FloatArray),
    ("d0", FloatArray), ("dl", FloatArray), ("crit", FloatArray), ("coef", FloatArray),
    ("rc", FloatArray), ("v", FloatArray), ("q", FloatArray), ("origin_time", FloatArray),
    ("base", FloatArray), ("cand", IntArray), ("ncand", IntArray), ("kind", int),
])
KProblem.__doc__ = """Static arrays of one planning call (relative times), for the kernels.

Per fire: ``dist`` (n, n), ``ign``, ``r0``, ``s``. Per UAV and fire:
``d0`` (distance from the UAV's origin), ``dl`` (deadline minus
``FEAS_TOL``), ``crit`` (critical radius, physics), ``coef`` (``crit / s``,
0 where the fire does not spread), ``rc`` (the slack
radius of the DPMC term: ``crit``, or ``r0 + 1e6`` for a fire that does
not spread). Per UAV: ``v``, ``q``, ``origin_time``, ``base`` (the
locked task's terms, ``(m, 2)``). Candidates: ``cand`` ``(m, K)`` padded,
``ncand``. ``kind``: a code of :data:`KINDS`.
"""


KState = NamedTuple("KState", [  # noqa: UP014 (see above)
    ("bundle", IntArray), ("blen", IntArray), ("path", IntArray), ("plen", IntArray),
    ("inb", BoolArray), ("before", FloatArray), ("prefix", FloatArray), ("start", FloatArray),
    ("comp", FloatArray), ("scost", FloatArray), ("C", FloatArray), ("eta", IntArray),
    ("cvalid", BoolArray), ("blocked", BoolArray),
])
KState.__doc__ = """The team's planning state: one row per UAV.

``bundle``/``blen`` (order of addition), ``path``/``plen`` (order of
execution), ``inb`` (fire in the bundle), the current path's schedule
(``before`` (m, n + 1), ``prefix`` (m, 2, n + 1), ``start``/``comp``
relative, ``scost``), the cached marginal costs ``C``/``eta`` (m, K) and
whether they are current (``cvalid``), and ``blocked`` (the last bid
attempt found no valid task).
"""


def new_state(m: int, n: int, kmax: int) -> KState:
    """An empty :class:`KState` (no bundles; schedules to be filled by :func:`reset_schedules`)."""
    return KState(
        bundle=np.zeros((m, n), dtype=np.int64), blen=np.zeros(m, dtype=np.int64),
        path=np.zeros((m, n), dtype=np.int64), plen=np.zeros(m, dtype=np.int64),
        inb=np.zeros((m, n), dtype=np.bool_), before=np.zeros((m, n + 1)),
        prefix=np.zeros((m, 2, n + 1)), start=np.zeros((m, n)), comp=np.zeros((m, n)),
        scost=np.zeros(m), C=np.full((m, max(kmax, 1)), np.inf),
        eta=np.zeros((m, max(kmax, 1)), dtype=np.int64), cvalid=np.zeros(m, dtype=np.bool_),
        blocked=np.zeros(m, dtype=np.bool_),
    )


# ----------------------------------------------------------------------------- costs
@_kernel
def _terms(kind: int, ts: float, c: float, c_prev: float, r: float, rc: float
           ) -> tuple[float, float]:
    """The per-task terms of a built-in cost (``creds.costs``: DPMC, Baseline, AreaCost,
    SumStartCost, DeadlineSlackCost)."""
    if kind == 0:
        return rc - r, ts
    if kind == 1:
        return c - c_prev, 0.0
    if kind == 2:
        return np.pi * r * r, 0.0
    if kind == 4:
        return rc - r, 0.0
    return ts, 0.0


@_kernel
def _combine(kind: int, a0: float, a1: float) -> float:
    if kind == 0:
        return SQRT_PI * a0 * a1
    if kind == 4:
        return SQRT_PI * a0
    return a0


@_kernel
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
        ts = t + d / v
        if ts < P.ign[j]:
            ts = P.ign[j]
        if not ts < P.dl[i, j]:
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


@_kernel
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
        arrive = before[kk] + p_tt[kk]
        p_start[kk] = p_ign[kk] if arrive < p_ign[kk] else arrive
    for kk in range(L - 1, -1, -1):
        nowait[kk] = nowait[kk + 1] and not before[kk] + p_tt[kk] < p_ign[kk]
    if L >= 2 and P.ncand[i] * L > _PRUNE_WORK:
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
            if not t < dlj:
                if e == L:
                    continue
                break  # the UAV is free only after the deadline here and at every later position
            d = P.d0[i, j] if e == 0 else distj[path[e - 1]]
            ts = t + d / v
            if ts < ignj:
                ts = ignj
            if not ts < dlj:
                continue
            r = _radius(r0j, sj, ignj, ts)
            c = ts + _quench(r, critj, coefj, q, sj)
            e0, e1 = _terms(kind, ts, c, t, r, rcj)
            if e < L:
                first = c + distj[path[e]] / v
                if first > latest[e] + _SLACK_MARGIN:
                    continue  # the suffix cannot stay feasible (see latest above)
                if kind == 1 and nowait[e] and best < math.inf:
                    # baseline: the path's completion is delayed at least as much as task e's
                    # start, so the total is at least scost + delay; skip it if that cannot
                    # reach the best (by a margin far above rounding)
                    st = first if first > p_ign[e] else p_ign[e]
                    if scost + (st - p_start[e]) > best + 1e-9 * (1.0 + abs(best)):
                        continue
            acc0 = prefix[0, e] + e0
            acc1 = prefix[1, e] + e1
            ok = True
            for kk in range(e, L):
                ts2 = c + (distj[path[kk]] / v if kk == e else p_tt[kk])
                ign2 = p_ign[kk]
                if ts2 < ign2:
                    ts2 = ign2
                if not ts2 < p_dl[kk]:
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


# ----------------------------------------------------------------------------- REDS
@_kernel
def refresh(P: KProblem, S: KState, i: int) -> None:
    """Re-schedule UAV ``i``'s path; its marginal costs become stale."""
    cost, _ = path_schedule(P, i, S.path[i], S.plen[i], S.before[i], S.prefix[i],
                            S.start[i], S.comp[i])
    S.scost[i] = cost
    S.cvalid[i] = False
    S.blocked[i] = False


@_kernel
def reset_schedules(P: KProblem, S: KState) -> None:
    """Schedule every UAV's (empty) path."""
    for i in range(S.plen.shape[0]):
        refresh(P, S, i)


@_kernel
def _ensure_costs(P: KProblem, S: KState, i: int) -> None:
    """UAV ``i``'s marginal costs ``C``/``eta`` for its current path (recomputed if stale)."""
    if not S.cvalid[i]:
        insertion(P, i, S.path[i], S.plen[i], S.before[i], S.prefix[i], S.scost[i], S.inb[i],
                  S.C[i], S.eta[i])
        S.cvalid[i] = True


@_kernel
def _insert(P: KProblem, S: KState, i: int, k: int) -> int:
    """Insert UAV ``i``'s candidate ``k`` at its best path position ``eta``; returns the fire."""
    j = P.cand[i, k]
    e = S.eta[i, k]
    L = S.plen[i]
    for kk in range(L, e, -1):
        S.path[i, kk] = S.path[i, kk - 1]
    S.path[i, e] = j
    S.plen[i] = L + 1
    S.inb[i, j] = True
    refresh(P, S, i)
    return j


@_kernel
def add_one(P: KProblem, S: KState, i: int, Y: FloatArray, Z: IntArray) -> int:
    """REDS' bid of UAV ``i``: add its best valid task; return it, or -1 (then ``blocked``).

    Valid: ``C_ij`` beats the known winning bid ``y_ij`` (equal bids go to the
    lower UAV index). The best is the lowest ``C_ij``, ties to the lowest
    fire index. The task goes to the bundle's end and to its best path
    position; ``y_ij = C_ij``, ``z_ij = i``.
    """
    _ensure_costs(P, S, i)
    best = math.inf
    bk = -1
    for k in range(P.ncand[i]):
        j = P.cand[i, k]
        if S.inb[i, j]:
            continue
        c = S.C[i, k]
        y = Y[i, j]
        if (c < y or (c == y and i < Z[i, j])) and c < best:
            best = c
            bk = k
    if bk < 0:
        S.blocked[i] = True
        return -1
    j = P.cand[i, bk]
    S.bundle[i, S.blen[i]] = j
    S.blen[i] += 1
    Y[i, j] = best
    Z[i, j] = i
    _insert(P, S, i, bk)
    return j


@_kernel
def bundle_phase(P: KProblem, S: KState, Y: FloatArray, Z: IntArray, changed_rows: BoolArray,
                 single: bool, max_bundle: int) -> int:
    """Every UAV's bundle step (one task, or until none is valid); return the tasks added.

    A UAV is skipped when its bundle is full (``max_bundle >= 0``), it has no
    candidate, or its last attempt failed and neither its path nor its
    beliefs row changed since.
    """
    added = 0
    for i in range(S.blen.shape[0]):
        if P.ncand[i] == 0:
            continue
        if max_bundle >= 0 and S.blen[i] >= max_bundle:
            continue
        if S.blocked[i] and S.cvalid[i] and not changed_rows[i]:
            continue
        while True:
            if add_one(P, S, i, Y, Z) < 0:
                break
            added += 1
            if single or (max_bundle >= 0 and S.blen[i] >= max_bundle):
                break
    return added


@_kernel
def conflicts(S: KState, n: int) -> int:
    """Fires in more than one bundle."""
    count = np.zeros(n, dtype=np.int64)
    for i in range(S.blen.shape[0]):
        for p in range(S.blen[i]):
            count[S.bundle[i, p]] += 1
    out = 0
    for j in range(n):
        if count[j] > 1:
            out += 1
    return out


@_kernel
def release(P: KProblem, S: KState, i: int, Y: FloatArray, Z: IntArray,
            changed_rows: BoolArray) -> int:
    """Drop UAV ``i``'s first lost task and every task added after it; return how many.

    A task is lost when ``i``'s winners row no longer names ``i``; the bids of
    the later tasks that ``i`` still claims are reset.
    """
    if not changed_rows[i]:
        return 0
    cut = -1
    for p in range(S.blen[i]):
        if Z[i, S.bundle[i, p]] != i:
            cut = p
            break
    if cut < 0:
        return 0
    nb = S.blen[i]
    for p in range(cut + 1, nb):
        j = S.bundle[i, p]
        if Z[i, j] == i:
            Y[i, j] = math.inf
            Z[i, j] = NONE
    for p in range(cut, nb):
        S.inb[i, S.bundle[i, p]] = False
    S.blen[i] = cut
    w = 0
    for p in range(S.plen[i]):
        j = S.path[i, p]
        if S.inb[i, j]:
            S.path[i, w] = j
            w += 1
    S.plen[i] = w
    refresh(P, S, i)
    return nb - cut


@_kernel
def release_all(P: KProblem, S: KState, Y: FloatArray, Z: IntArray,
                changed_rows: BoolArray) -> int:
    """:func:`release` for every UAV; the total dropped."""
    out = 0
    for i in range(S.blen.shape[0]):
        out += release(P, S, i, Y, Z, changed_rows)
    return out


@_kernel
def greedy(P: KProblem, S: KState) -> int:
    """Centralized sequential greedy insertion (:mod:`creds.greedy`); return the steps.

    At each step every UAV's marginal costs (recomputed only where its path
    changed) are scanned, and the cheapest (UAV, fire, position) among fires
    not yet assigned is committed; ties go to the lower UAV index, then the
    lower fire index. Stops when no insertion keeps a path feasible.
    """
    m = S.blen.shape[0]
    n = S.inb.shape[1]
    assigned = np.zeros(n, dtype=np.bool_)
    for i in range(m):
        for p in range(S.plen[i]):
            assigned[S.path[i, p]] = True
    steps = 0
    while True:
        best = math.inf
        bi = -1
        bk = -1
        for i in range(m):
            if P.ncand[i] == 0:
                continue
            _ensure_costs(P, S, i)
            for k in range(P.ncand[i]):
                if assigned[P.cand[i, k]]:
                    continue
                c = S.C[i, k]
                if c < best:
                    best = c
                    bi = i
                    bk = k
        if bi < 0:
            return steps
        assigned[_insert(P, S, bi, bk)] = True
        steps += 1


# ----------------------------------------------------------------------------- consensus
@_kernel
def _count_changed(Y: FloatArray, Z: IntArray, Ys: FloatArray, Zs: IntArray,
                   changed_rows: BoolArray) -> int:
    """(UAV, task) entries whose winner or bid differs from the round's start; per-row flags."""
    m, n = Y.shape
    total = 0
    for i in range(m):
        row = 0
        for j in range(n):
            if Z[i, j] != Zs[i, j] or Y[i, j] != Ys[i, j]:
                row += 1
        changed_rows[i] = row > 0
        total += row
    return total


@_kernel
def paper_round(Y: FloatArray, Z: IntArray, Ys: FloatArray, Zs: IntArray, indptr: IntArray,
                indices: IntArray, changed_rows: BoolArray) -> int:
    """One synchronous round of the paper's rules (Algorithm 2), in place.

    Every UAV sends the row it held at the start of the round (copied into
    ``Ys``, ``Zs``) to its neighbours (``indices[indptr[k]:indptr[k + 1]]``
    for sender ``k``); receivers apply the senders' messages in increasing
    sender order. Rule, for each task: adopt the sender's own claim if the
    receiver believed the sender, believed nobody, or the bid is better
    (equal bids: lower UAV index); else, if the receiver believed the sender
    and the sender no longer claims it, reset. Returns the number of
    (UAV, task) entries whose winner or bid changed; sets ``changed_rows``.
    """
    m, n = Y.shape
    Ys[:, :] = Y
    Zs[:, :] = Z
    for k in range(m):
        for p in range(indptr[k], indptr[k + 1]):
            r = indices[p]
            for j in range(n):
                zk = Zs[k, j]
                zr = Z[r, j]
                claim = zk == k
                mine = zr == k
                if claim:
                    yk = Ys[k, j]
                    yr = Y[r, j]
                    if mine or zr == NONE or yk < yr or (yk == yr and k < zr):
                        Y[r, j] = yk
                        Z[r, j] = zk
                elif mine:
                    Y[r, j] = math.inf
                    Z[r, j] = NONE
    return _count_changed(Y, Z, Ys, Zs, changed_rows)


@_kernel
def cbba_round(Y: FloatArray, Z: IntArray, S: FloatArray, Ys: FloatArray, Zs: IntArray,
               Ss: FloatArray, indptr: IntArray, indices: IntArray, rnd: float,
               changed_rows: BoolArray) -> int:
    """One synchronous round of CBBA's rule table with timestamps, in place.

    Table 1 of Choi, Brunet and How (2009), min-bid form (``creds.consensus``).
    ``S[i, k]`` is the round of the latest information UAV ``i`` holds that
    originated from ``k``; its last column (index ``m``) stands for "no
    winner" and stays ``-inf``. Every UAV sends the rows it held at the start
    of the round (copied into ``Ys``, ``Zs``, ``Ss``; its own timestamp set
    to ``rnd``); receivers apply the senders in increasing order: per task,
    update (adopt the sender's bid and winner), reset (no winner) or leave;
    then ``S[i] = max(S[i], S_k)`` and ``S[i, k] = rnd``. Returns the number
    of (UAV, task) entries whose winner or bid changed; sets ``changed_rows``.
    """
    m, n = Y.shape
    Ys[:, :] = Y
    Zs[:, :] = Z
    Ss[:, :] = S
    for k in range(m):
        Ss[k, k] = rnd
    for k in range(m):
        for p in range(indptr[k], indptr[k + 1]):
            i = indices[p]
            for j in range(n):
                zk = Zs[k, j]
                zi = Z[i, j]
                yk = Ys[k, j]
                yi = Y[i, j]
                ck = m if zk == NONE else zk
                ci = m if zi == NONE else zi
                s_k_zk = Ss[k, ck]
                s_i_zk = S[i, ck]
                newer_zk = s_k_zk > s_i_zk
                newer_zi = Ss[k, ci] > S[i, ci]
                beat = yk < yi or (yk == yi and math.isfinite(yk) and zk < zi)
                upd = False
                rst = False
                zi_other = zi != i and zi != k and zi != NONE
                if zk == k:  # 1. the sender claims the task itself
                    if zi == i:
                        upd = beat
                    elif zi == k or zi == NONE:
                        upd = True
                    else:
                        upd = newer_zi or beat
                elif zk == i:  # 2. the sender thinks the receiver won
                    if zi == k:
                        rst = True
                    elif zi_other:
                        rst = newer_zi
                elif zk != NONE:  # 3. the sender thinks a third UAV won
                    if zi == i:
                        upd = newer_zk and beat
                    elif zi == k:
                        upd = newer_zk
                        rst = not newer_zk
                    elif zi_other:
                        if zi == zk:
                            upd = newer_zk
                        else:
                            upd = (newer_zk and newer_zi) or (newer_zk and beat)
                            rst = (not upd) and newer_zi and s_i_zk > s_k_zk
                    else:
                        upd = newer_zk
                else:  # 4. the sender knows no winner
                    if zi == k:
                        upd = True
                    elif zi_other:
                        upd = newer_zi
                if upd:
                    Y[i, j] = yk
                    Z[i, j] = zk
                elif rst:
                    Y[i, j] = math.inf
                    Z[i, j] = NONE
            for c in range(m):
                if Ss[k, c] > S[i, c]:
                    S[i, c] = Ss[k, c]
            S[i, k] = rnd
    return _count_changed(Y, Z, Ys, Zs, changed_rows)


@_kernel
def team_stats(S: KState, Z: IntArray, prevZ: IntArray, comp: IntArray, n: int
               ) -> tuple[int, bool, bool]:
    """``(assigned, agree, changed)`` after a round; ``prevZ`` becomes ``Z``.

    ``assigned``: fires in some bundle; ``agree``: in every connected
    component (labels ``comp``) all UAVs hold the same winners; ``changed``:
    some winner differs from ``prevZ``.
    """
    m = Z.shape[0]
    owned = np.zeros(n, dtype=np.bool_)
    for i in range(m):
        for p in range(S.blen[i]):
            owned[S.bundle[i, p]] = True
    assigned = 0
    for j in range(n):
        if owned[j]:
            assigned += 1
    agree = True
    first = np.full(m, -1, dtype=np.int64)
    for i in range(m):
        c = comp[i]
        if first[c] < 0:
            first[c] = i
            continue
        f = first[c]
        for j in range(n):
            if Z[i, j] != Z[f, j]:
                agree = False
                break
    changed = False
    for i in range(m):
        for j in range(n):
            if Z[i, j] != prevZ[i, j]:
                changed = True
            prevZ[i, j] = Z[i, j]
    return assigned, agree, changed


@_kernel
def iteration(P: KProblem, S: KState, Y: FloatArray, Z: IntArray, rows: BoolArray, single: bool,
              max_bundle: int, paper: bool, quiet: bool, Ys: FloatArray, Zs: IntArray,
              St: FloatArray, Ss: FloatArray, indptr: IntArray, indices: IntArray, rnd: float,
              prevZ: IntArray, comp: IntArray, n: int, out: IntArray) -> bool:
    """One CREDS iteration (:func:`creds.planner.plan_creds`' loop body) in one call.

    The bundle phase, the conflict count, the consensus round (the paper's
    rules or CBBA's; skipped, with nothing changed, when ``paper`` and the
    previous round was ``quiet`` and nothing was added: its outcome is that
    of the previous one), the release and the team statistics, in that
    order. ``out`` receives ``(added, conflicts, messages_changed, released,
    assigned, agree, changed, skipped)``; returns the new ``quiet``.
    """
    added = bundle_phase(P, S, Y, Z, rows, single, max_bundle)
    conf = conflicts(S, n)
    skipped = paper and added == 0 and quiet
    if skipped:
        msg_changed = 0
        released = 0
    else:
        if paper:
            msg_changed = paper_round(Y, Z, Ys, Zs, indptr, indices, rows)
        else:
            msg_changed = cbba_round(Y, Z, St, Ys, Zs, Ss, indptr, indices, rnd, rows)
        released = release_all(P, S, Y, Z, rows)
    assigned, agree, changed = team_stats(S, Z, prevZ, comp, n)
    out[0] = added
    out[1] = conf
    out[2] = msg_changed
    out[3] = released
    out[4] = assigned
    out[5] = 1 if agree else 0
    out[6] = 1 if changed else 0
    out[7] = 1 if skipped else 0
    return msg_changed == 0 and released == 0


@_kernel
def rounds(P: KProblem, S: KState, Y: FloatArray, Z: IntArray, rows: BoolArray, single: bool,
           max_bundle: int, paper: bool, quiet: bool, Ys: FloatArray, Zs: IntArray,
           St: FloatArray, Ss: FloatArray, indptr: IntArray, indices: IntArray,
           prevZ: IntArray, comp: IntArray, n: int, it: int, stable: int, w1: int, cap: int,
           rec: IntArray) -> tuple[int, int, bool]:
    """:func:`iteration` after iteration until ``w1`` stable ones in a row or iteration ``cap``.

    The loop of :func:`creds.planner.plan_creds` before its cap, when no time
    limit is to be checked between iterations: iteration ``it + 1, ...``
    (CBBA's timestamps are the iteration numbers), a stable one being agreed
    with unchanged winners. Row ``r`` of ``rec`` receives the statistics of
    the ``r``-th iteration run here. Returns ``(it, stable, quiet)`` after
    the last one.
    """
    start = it
    while True:
        it += 1
        quiet = iteration(P, S, Y, Z, rows, single, max_bundle, paper, quiet, Ys, Zs, St, Ss,
                          indptr, indices, float(it), prevZ, comp, n, rec[it - start - 1])
        if rec[it - start - 1, 5] == 1 and rec[it - start - 1, 6] == 0:
            stable += 1
        else:
            stable = 0
        if stable >= w1 or it >= cap:
            return it, stable, quiet


# ----------------------------------------------------------------------------- missions
@_kernel
def segment_positions(p0: FloatArray, p1: FloatArray, s0: FloatArray, s1: FloatArray, t: float,
                      out: FloatArray) -> None:
    """Positions at ``t`` of UAVs flying straight from ``p0`` (at ``s0``) to ``p1`` (at ``s1``).

    A UAV whose segment has no duration (or none ends: ``s1 = inf``) is at
    ``p0``; the fraction flown is clipped to ``[0, 1]``.
    """
    for i in range(p0.shape[0]):
        span = s1[i] - s0[i]
        f = 0.0
        if math.isfinite(s1[i]) and span > 0:
            f = (t - s0[i]) / span
            f = min(max(f, 0.0), 1.0)
        out[i, 0] = p0[i, 0] + (p1[i, 0] - p0[i, 0]) * f
        out[i, 1] = p0[i, 1] + (p1[i, 1] - p0[i, 1]) * f


@_kernel
def open_unknown(known: BoolArray, status: npt.NDArray[np.int8], cand: BoolArray) -> int:
    """``cand[i, j]``: fire ``j`` is not out (``status != 2``) and UAV ``i`` does not know it; the count."""
    count = 0
    for i in range(known.shape[0]):
        for j in range(known.shape[1]):
            c = status[j] != 2 and not known[i, j]
            cand[i, j] = c
            if c:
                count += 1
    return count


@_kernel
def detection_times(pos: FloatArray, p0: FloatArray, p1: FloatArray, s0: FloatArray,
                    s1: FloatArray, fxy: FloatArray, rsen: FloatArray, t0: FloatArray,
                    cand: BoolArray, t: float, times: FloatArray) -> float:
    """Earliest time ``>= t`` at which each UAV senses each candidate fire; the minimum.

    UAV ``i`` at ``pos[i]`` at ``t`` flies with constant velocity ``w_i`` until
    ``s1[i]``; it senses fire ``j`` (centre ``fxy[j]``, ignition ``t0[j]``)
    when within its sensing radius ``rsen[i]``: the first root ``s >= 0`` of
    ``|pos + s w - c|^2 = rsen^2`` (or ``s = 0`` if already inside), no
    earlier than the ignition and no later than the segment's end.
    ``times[i, j]`` is ``inf`` where that never happens or ``cand[i, j]`` is
    False.
    """
    m = pos.shape[0]
    n = fxy.shape[0]
    tau = math.inf
    for i in range(m):
        span = s1[i] - s0[i]
        w0 = 0.0
        w1 = 0.0
        if math.isfinite(s1[i]) and span > 0:
            w0 = (p1[i, 0] - p0[i, 0]) / span
            w1 = (p1[i, 1] - p0[i, 1]) / span
        ww = w0 * w0 + w1 * w1
        r2 = rsen[i] * rsen[i]
        still = ww <= 0
        end = s1[i] - t
        for j in range(n):
            if not cand[i, j]:
                times[i, j] = math.inf
                continue
            a0 = pos[i, 0] - fxy[j, 0]
            a1 = pos[i, 1] - fxy[j, 1]
            aa = a0 * a0 + a1 * a1
            aw = a0 * w0 + a1 * w1
            if still:
                inside = aa <= r2
                s_in = -math.inf if inside else math.inf
                s_out = math.inf if inside else -math.inf
            else:
                disc = aw * aw - ww * (aa - r2)
                sq = math.sqrt(max(disc, 0.0))
                if disc < 0:
                    s_in = math.inf
                else:
                    s_in = (-aw - sq) / ww
                s_out = (-aw + sq) / ww
            s_first = max(max(s_in, 0.0), t0[j] - t)
            s_end = min(s_out, end)
            if s_first <= s_end:
                tt = t + s_first
                times[i, j] = tt
                if tt < tau:
                    tau = tt
            else:
                times[i, j] = math.inf
    return tau


@_kernel
def search_heat(pos: FloatArray, idx: IntArray, known: BoolArray, status: npt.NDArray[np.int8],
                t0: FloatArray, fxy: FloatArray, r0: FloatArray, spread: FloatArray,
                r_start: FloatArray, t: float, ambient: float, rise: float, length: float,
                threshold: float, margin: float, temp: FloatArray, exact: BoolArray,
                blind: BoolArray, cj: IntArray, radii: FloatArray,
                arg: FloatArray) -> tuple[int, int]:
    """What the OMS needs to know of the heat felt by the searching UAVs ``idx`` at ``t``.

    The temperature model is :class:`creds.oms.TemperatureField`'s. The fires
    that emit heat are those ignited (``t0[j] <= t``) and not out
    (``status[j] != 2``): their indices go to ``cj[:ncj]``, in index order,
    and their radii to ``radii[:ncj]``: the radius now
    (:func:`instances.physics.radius_scalar`), or ``r_start[j]`` while being
    quenched (``status[j] == 1``). Such a fire heats UAV ``i`` unless ``i``
    knows it. For row ``k`` (UAV ``idx[k]`` at ``pos[idx[k]]``):

    * ``blind[k]``: every fire that is not out is known to the UAV (ignited
      or not), so it can detect nothing new;
    * ``arg[k * ncj + c]`` (a C-ordered ``(k, ncj)`` block at the start of
      ``arg``): the exponent ``-max(dist - radius, 0) / length`` of fire
      ``cj[c]``'s heat term, ``-inf`` where the UAV knows it (a term of 0):
      ``rise * numpy.exp(arg)`` is the reference's masked heat matrix
      (:meth:`creds.oms.TemperatureField.heat`) bit for bit;
    * ``temp[k]``: the temperature, summed here with the C library's ``exp``;
    * ``exact[k]``: ``temp[k]`` is within ``margin`` of ``threshold`` or
      above it, so the caller must compute the reference from ``arg`` (numpy's
      ``exp``, whose last bit may differ from the C library's, and its pairwise
      sum). Below that, the UAV is cold with either and only that fact is
      used (:func:`creds.oms.oms_step`).

    Returns ``(rows with exact set, ncj)``.
    """
    n = fxy.shape[0]
    ncj = 0
    for j in range(n):
        if status[j] != 2 and t0[j] <= t:
            cj[ncj] = j
            radii[ncj] = r_start[j] if status[j] == 1 else _radius(r0[j], spread[j], t0[j], t)
            ncj += 1
    n_exact = 0
    for k in range(idx.shape[0]):
        i = idx[k]
        x = pos[i, 0]
        y = pos[i, 1]
        sees = False
        for j in range(n):
            if status[j] != 2 and not known[i, j]:
                sees = True
                break
        s = 0.0
        row = k * ncj
        for c in range(ncj):
            j = cj[c]
            if known[i, j]:
                arg[row + c] = -math.inf
                continue
            dx = x - fxy[j, 0]
            dy = y - fxy[j, 1]
            gap = max(math.sqrt(dx * dx + dy * dy) - radii[c], 0.0)
            a = -gap / length
            arg[row + c] = a
            s += rise * math.exp(a)
        blind[k] = not sees
        temp[k] = ambient + s
        exact[k] = temp[k] >= threshold - margin
        if exact[k]:
            n_exact += 1
    return n_exact, ncj


@_kernel
def oms_levels(temp: FloatArray, uavs: IntArray, last_temp: FloatArray,
               prev_level: npt.NDArray[np.int8], remaining: FloatArray, threshold: float,
               level: npt.NDArray[np.int8], need: BoolArray) -> npt.NDArray[np.int64]:
    """The OMS level of each searching UAV, and which Lévy searchers need a new flight.

    :func:`creds.oms.oms_step`'s rule: at or above ``threshold`` a UAV
    exploits, with DDB (2) if the temperature rose since its last step
    (``temp > last_temp``, the last one known) and Brownian search (1)
    otherwise; below it flies Lévy (0), and needs a new flight when the
    current one is used up (``remaining <= 1e-9``) or it was not flying Lévy.
    Returns the counts of rows per level, then of rows needing a flight.
    """
    counts = np.zeros(4, dtype=np.int64)
    for k in range(uavs.shape[0]):
        u = uavs[k]
        need[k] = False
        if temp[k] >= threshold:
            last = last_temp[u]
            lv = 2 if (math.isfinite(last) and temp[k] > last) else 1
        else:
            lv = 0
            if remaining[u] <= 1e-9 or prev_level[u] != 0:
                need[k] = True
                counts[3] += 1
        level[k] = lv
        counts[lv] += 1
    return counts


@_kernel
def oms_finish(pos: FloatArray, new: FloatArray, step: FloatArray, uavs: IntArray,
               level: npt.NDArray[np.int8], temp: FloatArray, heading: FloatArray,
               remaining: FloatArray, state_level: npt.NDArray[np.int8], last_temp: FloatArray,
               width: float, height: float) -> None:
    """End an OMS step: Lévy searchers fly on along their flight, every UAV stays in the area.

    A Lévy row flies ``d = min(step, remaining)`` along its heading (its
    remaining length shrinks by ``d``); rows of the other levels already
    hold their new position in ``new``. Every position is clipped to
    ``[0, width] x [0, height]``, and the UAVs' levels and last temperatures
    are recorded (:func:`creds.oms.oms_step`).
    """
    for k in range(uavs.shape[0]):
        u = uavs[k]
        if level[k] == 0:
            d = min(step[k], remaining[u])
            new[k, 0] = pos[k, 0] + heading[u, 0] * d
            new[k, 1] = pos[k, 1] + heading[u, 1] * d
            remaining[u] -= d
        new[k, 0] = min(max(new[k, 0], 0.0), width)
        new[k, 1] = min(max(new[k, 1], 0.0), height)
        state_level[u] = level[k]
        last_temp[u] = temp[k]


@_kernel
def _room(x: float, y: float, hx: float, hy: float, width: float, height: float) -> float:
    tx = (width - x) / hx if hx > 0 else (-x / hx if hx < 0 else math.inf)
    ty = (height - y) / hy if hy > 0 else (-y / hy if hy < 0 else math.inf)
    return max(min(tx, ty), 0.0)


@_kernel
def boundary_room(pos: FloatArray, heading: FloatArray, width: float, height: float,
                  out: FloatArray) -> None:
    """:func:`creds.oms.distance_to_boundary`: from ``pos`` along unit ``heading`` to the border."""
    for k in range(pos.shape[0]):
        out[k] = _room(pos[k, 0], pos[k, 1], heading[k, 0], heading[k, 1], width, height)


@_kernel
def _reflect(x: float, y: float, hx: float, hy: float, levy_min: float, width: float,
             height: float) -> tuple[float, float, float]:
    """A Lévy heading off a near wall, and its room to the border (:func:`creds.oms.new_flights`).

    With less than ``levy_min`` of room along ``(hx, hy)``, each component
    that points into a wall closer than ``levy_min`` is reversed. Returns the
    heading and the distance along it to the border.
    """
    room = _room(x, y, hx, hy, width, height)
    if room < levy_min:
        if x < levy_min and hx < 0:
            hx = -hx
        if x > width - levy_min and hx > 0:
            hx = -hx
        if y < levy_min and hy < 0:
            hy = -hy
        if y > height - levy_min and hy > 0:
            hy = -hy
        room = _room(x, y, hx, hy, width, height)
    return hx, hy, room


@_kernel
def flights_finish(pos: FloatArray, head: FloatArray, length: FloatArray, uavs: IntArray,
                   levy_min: float, width: float, height: float, heading: FloatArray,
                   remaining: FloatArray, level: npt.NDArray[np.int8]) -> None:
    """Record new Lévy flights (:func:`creds.oms.new_flights`) of heading ``head`` and length ``length``.

    Headings are reflected off near walls (:func:`_reflect`); the flight is
    cut where it would leave the area.
    """
    for k in range(uavs.shape[0]):
        hx, hy, room = _reflect(pos[k, 0], pos[k, 1], head[k, 0], head[k, 1], levy_min, width,
                                height)
        u = uavs[k]
        heading[u, 0] = hx
        heading[u, 1] = hy
        remaining[u] = min(length[k], room)
        level[u] = 0


@_kernel
def levy_chain(x: float, y: float, hx: FloatArray, hy: FloatArray, length: FloatArray,
               levy_min: float, width: float, height: float, out: FloatArray) -> None:
    """Waypoints of consecutive Lévy flights from ``(x, y)`` (:func:`creds.oms.levy_walk`).

    Flight ``k`` has heading ``(hx[k], hy[k])``, reflected off near walls
    (:func:`_reflect`), and length ``length[k]``, cut at the border. ``out``
    ``(len + 1, 2)`` receives the start and each flight's end.
    """
    out[0, 0] = x
    out[0, 1] = y
    for k in range(length.shape[0]):
        ax, ay, room = _reflect(x, y, hx[k], hy[k], levy_min, width, height)
        d = min(length[k], room)
        x = min(max(x + ax * d, 0.0), width)
        y = min(max(y + ay * d, 0.0), height)
        out[k + 1, 0] = x
        out[k + 1, 1] = y


@_kernel
def stepping(mode: npt.NDArray[np.int8], s1: FloatArray, t: float, search: int,
             idx: IntArray) -> int:
    """UAVs in mode ``search`` whose segment has ended by ``t`` go to ``idx[:k]``; returns ``k``."""
    k = 0
    for i in range(mode.shape[0]):
        if mode[i] == search and s1[i] <= t:
            idx[k] = i
            k += 1
    return k


@_kernel
def next_times(status: npt.NDArray[np.int8], lost_at: FloatArray, s1: FloatArray,
               active: int) -> tuple[float, float]:
    """``(t_loss, t_seg)``: the earliest loss time of a fire in status ``active``, the earliest segment end."""
    t_loss = math.inf
    for j in range(status.shape[0]):
        if status[j] == active and lost_at[j] < t_loss:
            t_loss = lost_at[j]
    t_seg = math.inf
    for i in range(s1.shape[0]):
        if s1[i] < t_seg:
            t_seg = s1[i]
    return t_loss, t_seg


@_kernel
def ended(s1: FloatArray, t: float, idx: IntArray) -> int:
    """UAVs whose segment has ended by ``t`` go to ``idx[:k]``; returns ``k``."""
    k = 0
    for i in range(s1.shape[0]):
        if s1[i] <= t:
            idx[k] = i
            k += 1
    return k


@_kernel
def set_segments(idx: IntArray, frm: FloatArray, to: FloatArray, t: float, t_end: float,
                 code: int, p0: FloatArray, p1: FloatArray, s0: FloatArray, s1: FloatArray,
                 mode: npt.NDArray[np.int8]) -> None:
    """UAV ``idx[k]`` flies from ``frm[k]`` at ``t`` to ``to[k]`` at ``t_end``, in mode ``code``."""
    for k in range(idx.shape[0]):
        i = idx[k]
        p0[i, 0] = frm[k, 0]
        p0[i, 1] = frm[k, 1]
        p1[i, 0] = to[k, 0]
        p1[i, 1] = to[k, 1]
        s0[i] = t
        s1[i] = t_end
        mode[i] = code


@_kernel
def field_gradient(pos: FloatArray, centres: FloatArray, radii: FloatArray, heat: FloatArray,
                   length: float, out: FloatArray) -> None:
    """:meth:`creds.oms.TemperatureField.gradient` from its masked heat matrix ``heat``.

    Row ``k``: ``sum_c coef[k, c] (pos[k] - centres[c])`` with ``coef =
    -heat / (length * dist)`` outside the fire (``dist > radius``), else 0;
    summed in fire order, as numpy's ``einsum`` does (``tests/creds/test_kernels.py``).
    """
    for k in range(pos.shape[0]):
        g0 = 0.0
        g1 = 0.0
        for c in range(centres.shape[0]):
            dx = pos[k, 0] - centres[c, 0]
            dy = pos[k, 1] - centres[c, 1]
            dist = math.sqrt(dx * dx + dy * dy)
            coef = 0.0
            if dist > radii[c]:
                coef = -heat[k, c] / (length * (dist if dist > 0 else 1.0))
            g0 += coef * dx
            g1 += coef * dy
        out[k, 0] = g0
        out[k, 1] = g1


# ----------------------------------------------------------------------------- warm-up
def _tiny_problem() -> KProblem:
    n, m = 2, 2
    f = np.ones((m, n))
    return KProblem(dist=np.ones((n, n)), ign=np.zeros(n), r0=np.ones(n), s=np.full(n, 0.05),
                    d0=f * 10.0, dl=f * 1e4, crit=f * 50.0, coef=f * 1000.0, rc=f * 50.0,
                    v=np.ones(m) * 10.0,
                    q=np.ones(m) * 20.0, origin_time=np.zeros(m), base=np.zeros((m, 2)),
                    cand=np.array([[0, 1], [0, 1]], dtype=np.int64),
                    ncand=np.array([2, 2], dtype=np.int64), kind=0)


#: Kernel groups of :func:`warm_up`, each loaded by the module that calls them.
GROUPS = ("planner", "greedy", "costs", "consensus", "mission")
#: Groups whose callers always want the compiled kernels: asking for them loads numba in
#: ``auto`` mode. A mission steps its motion, sensing and OMS kernels thousands of times
#: even on a small instance; :mod:`creds.greedy` and :mod:`creds.cbba` start their
#: ``runtime_s`` clock before :func:`creds.costs.build_problem` would load numba, so they
#: load it at their import, as before (only ``creds``/``baseline`` plans, whose clock
#: starts after :func:`prepare`, take the plain Python path).
_COMPILED_GROUPS = frozenset({"mission", "greedy", "consensus"})
#: UAV-fire pairs (``n_uavs * n_fires``, summed over a process's planning calls, this
#: one included) from which numba is loaded (``auto`` mode; :func:`prepare`). Below it
#: the kernels run as plain Python: CREDS plans the paper's 2 x 6 example in about 1 ms
#: that way (5 x 12 in 4 ms, 5 x 25 in 13 ms), where loading numba and the kernels costs
#: 0.5-1 s per process (compiling them, the first time on a machine, 15-20 s). Summed,
#: so that a process planning many small instances (a campaign) times all but its first
#: few plans with the compiled kernels; a 5 x 25 plan (the paper's size, ``runtime_s``
#: target 3 ms) is always compiled.
PYTHON_WORK = 64
MODES = ("auto", "python", "numba")
#: The environment variable that sets the process's initial mode (default ``auto``).
MODE_ENV = "CREDS_KERNELS"

_JIT: dict[str, Any] = {}  # name -> numba dispatcher, once built (:func:`_build`)
_wanted: set[str] = set()  # warm-up groups asked for so far
_warmed: set[str] = set()  # warm-up groups loaded in compiled form
_mode = "auto"
_bound = "python"  # what the module's kernel names are bound to now
_work_done = 0  # UAV-fire pairs of the planning calls so far (prepare(count=True))


def _build() -> dict[str, Any]:
    """Import numba and wrap every kernel (``njit(cache=True)``); nothing is compiled yet.

    Each dispatcher compiles a copy of the plain function whose globals name the other
    dispatchers (numba resolves a kernel's callees when it compiles it), so the compiled
    kernels never depend on what this module's names are bound to. The copy has the
    same code, file, name and line, so numba's on-disk cache (keyed by them and the
    source file's stamp) is the one the decorated functions used.
    """
    if _JIT:
        return _JIT
    import types

    from numba import njit

    jit_globals = dict(globals())
    built: dict[str, Any] = {}
    for name, fn in _PY.items():
        if fn.__module__ != __name__:  # the physics, compiled from its own module
            built[name] = njit(cache=True)(fn)
            continue
        copy = types.FunctionType(fn.__code__, jit_globals, fn.__name__, fn.__defaults__,
                                  fn.__closure__)
        copy.__qualname__ = fn.__qualname__
        copy.__doc__ = fn.__doc__
        copy.__module__ = fn.__module__
        copy.__annotations__ = fn.__annotations__
        built[name] = njit(cache=True)(copy)
    jit_globals.update(built)
    _JIT.update(built)
    return _JIT


def _bind(kind: str) -> None:
    """Bind the module's kernel names to the plain functions or the compiled ones."""
    global _bound
    table = _build() if kind == "numba" else _PY
    globals().update(table)
    _bound = kind
    if kind == "numba" and _wanted - _warmed:
        _load(*sorted(_wanted - _warmed))


def active() -> str:
    """``"numba"`` when the kernel names call the compiled kernels now, else ``"python"``."""
    return _bound


def current_mode() -> str:
    """The process's mode: ``"auto"``, ``"python"`` or ``"numba"`` (see :class:`mode`)."""
    return _mode


class mode:  # noqa: N801 - used like a function: kernels.mode("python")
    """Set the process's kernel mode; as a context manager, restore the previous one on exit.

    * ``"auto"`` (the default, or :data:`MODE_ENV`): plain Python until the planning
      calls' UAV-fire pairs reach :data:`PYTHON_WORK` (:func:`prepare`) or a compiled
      group is asked for (:func:`warm_up`); from then on, the compiled kernels;
    * ``"python"``: the plain Python functions, numba never imported (slow on large
      instances; the same results bit for bit: the kernels do only IEEE arithmetic and
      the C library's ``log1p``/``exp``/``sqrt``, which CPython's :mod:`math` calls too);
    * ``"numba"``: the compiled kernels now (numba imported, the kernels loaded from its
      cache or compiled).
    """

    def __init__(self, name: str) -> None:
        if name not in MODES:
            raise ValueError(f"unknown kernel mode {name!r}; choose one of {', '.join(MODES)}")
        self._previous = (_mode, _bound)
        _set_mode(name)

    def __enter__(self) -> mode:
        return self

    def __exit__(self, *exc: object) -> None:
        global _mode
        prev_mode, prev_bound = self._previous
        _mode = prev_mode
        if prev_bound != _bound:
            _bind(prev_bound)


def _set_mode(name: str) -> None:
    global _mode
    _mode = name
    if name == "numba":
        _bind("numba")
    elif name == "python":
        _bind("python")


def prepare(work: int, *, count: bool = False) -> str:
    """Choose the kernels for a planning call of ``work`` UAV-fire pairs; return which.

    In ``auto`` mode, numba and the kernels are loaded (once per process; every later
    call uses them) when the pairs planned so far plus ``work`` reach
    :data:`PYTHON_WORK`; below that the plain Python functions run. ``count``: the
    call is made now (:func:`creds.costs.build_problem`); without it only the choice is
    made, as :func:`creds.planner.plan_creds` does before its clock starts.
    """
    global _work_done
    if _mode == "auto" and _bound == "python" and _work_done + work >= PYTHON_WORK:
        _bind("numba")
    if count:
        _work_done += work
    return _bound


def warm_up(*groups: str) -> None:
    """Load (or, the first time on a machine, compile) kernels, with the types their callers use.

    Loading one kernel from numba's cache costs some 10 ms, so each module
    asks only for what it calls, at its import, and no call it makes pays for
    it: ``planner`` (:func:`creds.planner.plan_creds`: :func:`reset_schedules`
    and :func:`rounds`, whose iterations hold the bundle phase, the consensus
    rounds and the release), ``greedy``, ``costs`` (:func:`path_schedule`,
    :func:`insertion`), ``consensus`` (the rounds on their own, for
    :func:`creds.consensus.consensus_round`) and ``mission`` (motion, sensing
    and the OMS steps). No argument: every group.

    While the plain Python kernels are bound (``auto`` mode before any large call,
    or ``python`` mode) the groups are remembered and loaded when numba is
    (:func:`prepare`); in ``auto`` mode a group of :data:`_COMPILED_GROUPS`
    (``mission``, ``greedy``, ``consensus``) loads numba now.
    """
    want = set(groups or GROUPS)
    unknown = want - set(GROUPS)
    if unknown:
        raise ValueError(f"unknown kernel groups {sorted(unknown)}; choose from {GROUPS}")
    _wanted.update(want)
    if _bound == "python":
        if _mode == "auto" and want & _COMPILED_GROUPS:
            _bind("numba")  # loads every group asked for so far
        return
    _load(*sorted(want))


def _load(*groups: str) -> None:
    """Run the compiled kernels of ``groups`` once on a tiny problem (load or compile them)."""
    want = set(groups)
    _warmed.update(want)
    P = _tiny_problem()
    m, n = P.d0.shape
    S = new_state(m, n, 2)
    Y = np.full((m, n), np.inf)
    Z = np.full((m, n), NONE, dtype=np.int64)
    rows = np.ones(m, dtype=np.bool_)
    indptr = np.array([0, 1, 2], dtype=np.int64)
    indices = np.array([1, 0], dtype=np.int64)
    St = np.zeros((m, m + 1))
    if "planner" in want:
        reset_schedules(P, S)
        rec = np.zeros((3, 8), dtype=np.int64)
        rounds(P, S, Y, Z, rows, True, -1, True, False, Y.copy(), Z.copy(), St, St.copy(),
               indptr, indices, Z.copy(), np.zeros(m, dtype=np.int64), n, 0, 0, 1, 3, rec)
    if "greedy" in want:
        S2 = new_state(m, n, 2)
        reset_schedules(P, S2)
        greedy(P, S2)
    if "consensus" in want:
        paper_round(Y, Z, Y.copy(), Z.copy(), indptr, indices, rows)
        cbba_round(Y, Z, St, Y.copy(), Z.copy(), St.copy(), indptr, indices, 1.0, rows)
    if "costs" in want:
        C = np.zeros(2)
        eta = np.zeros(2, dtype=np.int64)
        S3 = new_state(m, n, 2)
        reset_schedules(P, S3)
        insertion(P, 0, S3.path[0], 0, S3.before[0], S3.prefix[0], 0.0, S3.inb[0], C, eta)
        L = 0
        path_schedule(P, 0, np.zeros(L, dtype=np.int64), L, np.zeros(L + 1), np.zeros((2, L + 1)),
                      np.zeros(L), np.zeros(L))
    if "mission" in want:
        _warm_mission(m, n)


def _warm_mission(m: int, n: int) -> None:
    xy = np.zeros((m, 2))
    span = np.zeros(m)
    segment_positions(xy, xy, span, span, 0.0, xy.copy())
    detection_times(xy, xy, xy, span, span, xy, span, span, np.ones((m, m), dtype=np.bool_),
                    0.0, np.zeros((m, m)))
    open_unknown(np.zeros((m, n), dtype=np.bool_), np.zeros(n, dtype=np.int8),
                 np.zeros((m, n), dtype=np.bool_))
    uav_rows = np.zeros(1, dtype=np.int64)
    flags = np.zeros(1, dtype=np.bool_)
    one = np.zeros(1)
    search_heat(xy, uav_rows, np.zeros((m, n), dtype=np.bool_), np.zeros(n, dtype=np.int8),
                span[:n], xy[:n], span[:n], span[:n], span[:n], 0.0, 300.0, 600.0, 100.0, 310.0,
                1e-6, one, flags, flags.copy(), np.zeros(n, dtype=np.int64), np.zeros(n),
                np.zeros(n))
    lev = np.zeros(1, dtype=np.int8)
    oms_levels(one, uav_rows, one, lev, one, 310.0, lev.copy(), flags)
    oms_finish(xy[:1], xy[:1].copy(), one, uav_rows, lev, one, xy[:1].copy(), one, lev.copy(),
               one, 1.0, 1.0)
    field_gradient(xy[:1], xy[:1], one, np.zeros((1, 1)), 100.0, xy[:1].copy())
    room = np.zeros(1)
    boundary_room(xy[:1], xy[:1].copy(), 1.0, 1.0, room)
    flights_finish(xy[:1], xy[:1].copy(), one, uav_rows, 20.0, 1.0, 1.0, xy.copy(), span.copy(),
                   lev.copy())
    levy_chain(0.0, 0.0, one, one, one, 20.0, 1.0, 1.0, np.zeros((2, 2)))
    mode = np.zeros(m, dtype=np.int8)
    stepping(mode, span, 0.0, 1, np.zeros(m, dtype=np.int64))
    set_segments(uav_rows, xy[:1], xy[:1], 0.0, 1.0, 1, xy.copy(), xy.copy(), span.copy(),
                 span.copy(), mode)
    next_times(np.zeros(n, dtype=np.int8), span[:n], span, 0)
    ended(span, 0.0, np.zeros(m, dtype=np.int64))


def as_kproblem(**arrays: Any) -> KProblem:
    """A :class:`KProblem` with every array contiguous, writable and of the kernel's dtype."""
    out: dict[str, Any] = {}
    for name in KProblem._fields:
        val = arrays[name]
        if name == "kind":
            out[name] = int(val)
            continue
        dt = np.int64 if name in ("cand", "ncand") else np.float64
        if (type(val) is np.ndarray and val.dtype == dt and val.flags.c_contiguous
                and val.flags.writeable):
            out[name] = val  # already the kernel's type (np.require's checks cost more)
        else:
            # writable, like the warm-up's arrays: a read-only array (an instance's frozen
            # data) is another type to numba and would compile a second specialization
            out[name] = np.require(val, dtype=dt, requirements=("C", "W"))
    return KProblem(**out)


def __getattr__(attr: str) -> Any:
    # ``jit_quench``, ``jit_radius``: the compiled physics, for modules that compile kernels
    # of their own calling it (:mod:`creds.exchange`); imports numba, binds nothing
    if attr in ("jit_quench", "jit_radius"):
        return _build()["_" + attr[4:]]
    raise AttributeError(f"module {__name__!r} has no attribute {attr!r}")


_start_mode = os.environ.get(MODE_ENV, "auto").strip().lower() or "auto"
if _start_mode not in MODES:
    raise ValueError(f"{MODE_ENV}={_start_mode!r}: choose one of {', '.join(MODES)}")
_set_mode(_start_mode)
