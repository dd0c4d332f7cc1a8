"""One CREDS iteration in one call, and the iterations up to a cap (:func:`creds.planner.plan_creds`).

An iteration is the bundle phase (:mod:`creds.kernels.reds`), the conflict
count, the consensus round (:mod:`creds.kernels.consensus`), the release and
the team's statistics.
"""

from __future__ import annotations

import numpy as np

from .consensus import cbba_round, paper_round
from .problem import KProblem, KState
from .reds import bundle_phase, conflicts, release_all
from .registry import BoolArray, FloatArray, IntArray, kernel


@kernel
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


@kernel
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


@kernel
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
