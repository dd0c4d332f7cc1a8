"""CBBA's path times and marginal gains of the time-discounted reward (:mod:`creds.cbba`).

UAV ``i``'s path is scheduled on the arrays of a
:class:`~creds.kernels.problem.KProblem` with the rules of every schedule
(:mod:`creds.kernels.physics`: the timing rule, the radius rule, the quench
time); a fire started at ``ts`` (relative to the planning clock) is worth
``exp(k ts)``, ``k = ln(discount) / 60``.
"""

from __future__ import annotations

import math

import numpy as np

from .physics import _in_time, _quench, _radius, _start
from .problem import KProblem
from .registry import BoolArray, FloatArray, IntArray, kernel


@kernel
def cbba_times(P: KProblem, i: int, path: IntArray, L: int, before: FloatArray,
               starts: FloatArray) -> bool:
    """Free time before each task of ``path[:L]`` (``before[:L + 1]``) and start times; feasible?

    Stops at the first task not started in time (returns False).
    """
    v = P.v[i]
    q = P.q[i]
    t = P.origin_time[i]
    before[0] = t
    prev = -1
    for x in range(L):
        j = path[x]
        d = P.d0[i, j] if prev < 0 else P.dist[prev, j]
        ts = _start(t + d / v, P.ign[j])
        if not _in_time(ts, P.dl[i, j]):
            return False
        sj = P.s[j]
        t = ts + _quench(_radius(P.r0[j], sj, P.ign[j], ts), P.crit[i, j], P.coef[i, j], q, sj)
        starts[x] = ts
        before[x + 1] = t
        prev = j
    return True


@kernel
def cbba_gains(P: KProblem, i: int, path: IntArray, L: int, before: FloatArray,
               starts: FloatArray, k: float, skip: BoolArray, gain: FloatArray,
               pos: IntArray) -> None:
    """Best marginal gain ``gain[c]`` and position ``pos[c]`` of every candidate ``P.cand[i, c]``.

    Over the insertions that keep every start of the path in time (the
    earliest position of equal gains); ``pos[c] = -1`` where there is none or
    the fire is in the path (``skip``). A later task whose start is not
    delayed leaves the rest of the path unchanged.
    """
    v = P.v[i]
    q = P.q[i]
    tail = np.zeros(L + 1)  # score of the suffix from position e on, as it is now
    for e in range(L - 1, -1, -1):
        tail[e] = tail[e + 1] + math.exp(k * starts[e])
    for c in range(P.ncand[i]):
        j = P.cand[i, c]
        gain[c] = -math.inf
        pos[c] = -1
        if skip[j]:
            continue
        best = -math.inf
        best_e = -1
        for e in range(L + 1):
            d = P.d0[i, j] if e == 0 else P.dist[path[e - 1], j]
            ts = _start(before[e] + d / v, P.ign[j])
            if not _in_time(ts, P.dl[i, j]):
                continue
            sj = P.s[j]
            t = ts + _quench(_radius(P.r0[j], sj, P.ign[j], ts), P.crit[i, j], P.coef[i, j], q, sj)
            g = math.exp(k * ts) - tail[e]
            prev = j
            ok = True
            for x in range(e, L):
                jj = path[x]
                tx = _start(t + P.dist[prev, jj] / v, P.ign[jj])
                if not _in_time(tx, P.dl[i, jj]):
                    ok = False
                    break
                if tx == starts[x]:  # not delayed: the rest of the path is unchanged
                    g += tail[x]
                    break
                sx = P.s[jj]
                g += math.exp(k * tx)
                t = tx + _quench(_radius(P.r0[jj], sx, P.ign[jj], tx), P.crit[i, jj],
                                 P.coef[i, jj], q, sx)
                prev = jj
            if ok and g > best:
                best = g
                best_e = e
        if best_e >= 0:
            gain[c] = best
            pos[c] = best_e
