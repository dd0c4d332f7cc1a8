"""REDS' bundle step and release (Algorithm 1), and the centralized greedy insertion.

UAV ``i``'s bundle and path live in row ``i`` of a
:class:`~creds.kernels.problem.KState`; a UAV's marginal costs are cached and
recomputed (:func:`creds.kernels.costs.insertion`) only when its path
changed. :mod:`creds.planner` documents the rules (bids, validity, release).
"""

from __future__ import annotations

import math

import numpy as np

from .costs import insertion, path_schedule
from .problem import KProblem, KState
from .registry import NONE, BoolArray, FloatArray, IntArray, kernel


@kernel
def refresh(P: KProblem, S: KState, i: int) -> None:
    """Re-schedule UAV ``i``'s path; its marginal costs become stale."""
    cost, _ = path_schedule(P, i, S.path[i], S.plen[i], S.before[i], S.prefix[i],
                            S.start[i], S.comp[i])
    S.scost[i] = cost
    S.cvalid[i] = False
    S.blocked[i] = False


@kernel
def reset_schedules(P: KProblem, S: KState) -> None:
    """Schedule every UAV's (empty) path."""
    for i in range(S.plen.shape[0]):
        refresh(P, S, i)


@kernel
def _ensure_costs(P: KProblem, S: KState, i: int) -> None:
    """UAV ``i``'s marginal costs ``C``/``eta`` for its current path (recomputed if stale)."""
    if not S.cvalid[i]:
        insertion(P, i, S.path[i], S.plen[i], S.before[i], S.prefix[i], S.scost[i], S.inb[i],
                  S.C[i], S.eta[i])
        S.cvalid[i] = True


@kernel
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


@kernel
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


@kernel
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


@kernel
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


@kernel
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


@kernel
def release_all(P: KProblem, S: KState, Y: FloatArray, Z: IntArray,
                changed_rows: BoolArray) -> int:
    """:func:`release` for every UAV; the total dropped."""
    out = 0
    for i in range(S.blen.shape[0]):
        out += release(P, S, i, Y, Z, changed_rows)
    return out


@kernel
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
