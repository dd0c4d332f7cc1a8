"""The exchange's path-score kernels and move-table kernels (numba, compiled on first use).

Every kernel scores a UAV's path with the arrays ``K`` of
:class:`creds.exchange.scoring.Scorer` (distances, per UAV and fire the
distance from the origin, the deadline minus ``FEAS_TOL``, the critical
radius, ``r_c / s`` and the quench rate; per fire the ignition, initial
radius and spread rate; per UAV the speed), with the rules of
:mod:`instances.physics` compiled from those very functions: the timing rule
(``start_time``, ``in_time``), the radius (``radius_scalar``) and the quench
time (``quench_time_coef``). The figure of a path is the sum of its tasks'
terms, the area at the start (``area``) or the start time (``sum_start``),
in the arithmetic of :func:`creds.costs.schedule` (bit for bit:
``tests/creds/test_exchange_kernels.py``).

* :func:`path_figure`, :func:`capped_figure`: the figure of flying a sequence
  from a prefix state;
* :func:`move_tables`: a path's removal savings and insertion tables (every
  fire into the path and into the path without each of its tasks);
* :func:`reorder_gain`, :func:`cross_gain`, :func:`chain_gain`: the best
  re-order of one path, exchange of two paths' tails, move of 2-3
  consecutive fires to another path.

The kernels are registered with :func:`creds.exchange.jit.kernel` and
called through this module (``kernels.path_figure(...)``).
"""

from __future__ import annotations

import math

import numpy as np

from creds.kernels.costs import PRUNE_WORK
from instances.physics import in_time, quench_time_coef, radius_scalar, start_time

from .jit import kernel, tiny_problem, warm_up

#: Candidates x path length from which :func:`move_tables` computes the latest feasible start
#: of every task: the threshold of :func:`creds.kernels.insertion`, ``creds.kernels.PRUNE_WORK``.
#: It changes the work, never a table.


@kernel
def path_figure(K, u, t, last, acc, seq, L, area):  # type: ignore[no-untyped-def]
    """Figure after flying ``seq[:L]`` from ``last`` (free at ``t``, figure ``acc``); inf if
    a task starts too late."""
    return capped_figure(K, u, t, last, acc, seq, L, area, np.inf)


@kernel
def capped_figure(K, u, t, last, acc, seq, L, area, cap):  # type: ignore[no-untyped-def]
    """:func:`path_figure`, also ``inf`` as soon as an area figure exceeds ``cap`` (area terms are
    non-negative: the figure can only grow); the last task's quench time is not computed (never
    read)."""
    D, d0, dl, crit, coef, qm, ign, r0, sp, v = K
    vu = v[u]
    for x in range(L):
        j = seq[x]
        d = d0[u, j] if last < 0 else D[last, j]
        ts = start_time(t + d / vu, ign[j])
        if not in_time(ts, dl[u, j]):
            return np.inf
        r = radius_scalar(r0[j], sp[j], ign[j], ts)
        if area:
            acc += math.pi * r * r
            if acc > cap:
                return np.inf
        else:
            acc += ts
        if x + 1 < L:
            t = ts + quench_time_coef(r, crit[u, j], coef[u, j], qm[u, j], sp[j])
        last = j
    return acc


@kernel
def _above(x, best):  # type: ignore[no-untyped-def]
    """A figure above which ``x - figure`` cannot exceed ``best`` (with a rounding margin)."""
    return (x - best) + 1e-9 * (abs(x) + abs(best))


@kernel
def move_tables(K, cm, u, path, t0, base, area,  # type: ignore[no-untyped-def]
                ins, eta, rem, bef, accs):
    """Insertion tables of one path (what :func:`creds.costs.insertion_costs` computes on it
    and on every path-minus-one-task), in one compiled pass.

    Row 0 is the path, row ``1 + p`` the path without ``path[p]``: ``ins[row, j]``
    is the least figure increase of inserting fire ``j`` (``inf`` if no position
    keeps the path feasible, if ``UAV u`` may not take ``j`` (``cm``) or ``j``
    is already in the row's path) and ``eta[row, j]`` its position (ties to the
    earliest). ``rem[p]`` is the figure saved by removing ``path[p]``; ``bef``
    and ``accs`` the free time and figure before each position of the path.
    """
    D, d0, dl, crit, coef, qm, ign, r0, sp, v = K
    vu = v[u]
    L = len(path)
    n = ins.shape[1]
    inpath = np.zeros(n, dtype=np.bool_)
    pos = np.full(n, -1, dtype=np.int64)  # position of a fire in the path
    for x in range(L):
        inpath[path[x]] = True
        pos[path[x]] = x
    # flight times of UAV u from every path fire to every fire (TR), from every fire to every
    # path fire (TC) and from the origin (T0), divided once per call: the same numbers as
    # dividing in the loops (every flight of the tables starts or ends at a path fire)
    TR = np.empty((L, n))
    TC = np.empty((n, L))
    T0 = np.empty(n)
    for b in range(n):
        T0[b] = d0[u, b] / vu
        for x in range(L):
            TR[x, b] = D[path[x], b] / vu
            TC[b, x] = D[b, path[x]] / vu
    sub = np.empty(L + 1, dtype=np.int64)
    tb = np.empty(L + 1)
    ab = np.empty(L + 1)
    sts = np.empty(L + 1)  # start of each task of the row's path
    waited = np.zeros(L + 1, dtype=np.bool_)  # it waited for its ignition
    # over the tasks from position e up to the next one that waited (where a delay may be
    # absorbed): sum of s r and s^2 (an area delayed by d grows by pi (2 s r d + s^2 d^2)),
    # number of tasks, least slack to the deadline
    sA = np.zeros(L + 2)
    sB = np.zeros(L + 2)
    sN = np.zeros(L + 2)
    slk = np.full(L + 2, np.inf)
    lat = np.full(L + 1, np.inf)
    # the positions of one insertion, ordered by their lower bound: bound, position, figure and
    # free time after the inserted fire
    plb = np.empty(L + 1)
    pe = np.empty(L + 1, dtype=np.int64)
    pacc = np.empty(L + 1)
    pt = np.empty(L + 1)
    fig_full = 0.0
    for row in range(L + 1):
        Ls = 0
        for x in range(L):
            if row == 0 or x != row - 1:
                sub[Ls] = path[x]
                Ls += 1
        # prefix states of the row's path
        t, acc, last = t0, base, -1
        tb[0] = t
        ab[0] = acc
        for x in range(Ls):
            j = sub[x]
            arrival = t + (T0[j] if last < 0 else TC[last, pos[j]])
            ts = start_time(arrival, ign[j])
            waited[x] = ts > arrival  # it waited for its ignition
            if not in_time(ts, dl[u, j]):
                acc = np.inf
            r = radius_scalar(r0[j], sp[j], ign[j], ts)
            t = ts + quench_time_coef(r, crit[u, j], coef[u, j], qm[u, j], sp[j])
            if area:
                acc += math.pi * r * r
            else:
                acc += ts
            last = j
            tb[x + 1] = t
            ab[x + 1] = acc
            sts[x] = ts
        for x in range(Ls - 1, -1, -1):
            j = sub[x]
            r = radius_scalar(r0[j], sp[j], ign[j], sts[x])
            nxt = x + 1 < Ls and not waited[x + 1]
            sA[x] = sp[j] * r + (sA[x + 1] if nxt else 0.0)
            sB[x] = sp[j] * sp[j] + (sB[x + 1] if nxt else 0.0)
            sN[x] = 1.0 + (sN[x + 1] if nxt else 0.0)
            sl = dl[u, j] - sts[x]
            if nxt and slk[x + 1] < sl:
                sl = slk[x + 1]
            slk[x] = sl
        # lat[x]: the row's tasks x.. stay feasible iff task x starts before lat[x] (an upper
        # estimate by bisection, as creds.kernels.insertion does): an insertion that makes
        # the next task start later than that is infeasible and not propagated
        # (computed only where it saves work, as in the shared kernel)
        lat[:] = np.inf
        top = -1
        if Ls >= 2 and n * Ls > PRUNE_WORK:
            lat[Ls - 1] = dl[u, sub[Ls - 1]]
            top = Ls - 2
        for x in range(top, -1, -1):
            j = sub[x]
            target = lat[x + 1] - TC[j, pos[sub[x + 1]]]
            lo = sts[x]
            hi = dl[u, j]
            for _ in range(40):  # hi stays an upper bound: fewer steps only prune less
                mid = 0.5 * (lo + hi)
                rm = radius_scalar(r0[j], sp[j], ign[j], mid)
                if mid + quench_time_coef(rm, crit[u, j], coef[u, j], qm[u, j], sp[j]) < target:
                    lo = mid
                else:
                    hi = mid
            lat[x] = hi
        fig = ab[Ls]
        if row == 0:
            fig_full = fig
            bef[:L + 1] = tb[:L + 1]
            accs[:L + 1] = ab[:L + 1]
        else:
            rem[row - 1] = fig_full - fig if fig < np.inf else -np.inf
        for j in range(n):
            ins[row, j] = np.inf
            eta[row, j] = 0
            if not cm[u, j] or fig == np.inf:
                continue
            if inpath[j] and not (row > 0 and j == path[row - 1]):
                continue
            # first a lower bound of every position (best-independent); then the positions in
            # increasing order of their bound, each evaluated in full only while its bound can
            # still beat (or, earlier, tie) the best so far: the same best position (ties to the
            # earliest) as in position order, found with fewer full evaluations
            npos = 0
            for e in range(Ls + 1):
                # sub[:e] + [j] + sub[e:], evaluated from the state before position e
                t = tb[e]
                acc = ab[e]
                last = sub[e - 1] if e > 0 else -1
                # the inserted fire first
                ts = start_time(t + (T0[j] if last < 0 else TR[pos[last], j]), ign[j])
                if not in_time(ts, dl[u, j]):
                    continue
                r = radius_scalar(r0[j], sp[j], ign[j], ts)
                if area:
                    acc += math.pi * r * r
                else:
                    acc += ts
                lb = acc + (ab[Ls] - ab[e])  # the rest of the path only gets later
                t = ts  # at the end of the path: its free time is never read (no quench)
                if e < Ls:
                    # the next task is delayed by dd, and so is every task after it up to one
                    # that waited for its ignition: prune on its deadline slack and on the
                    # least growth of their areas (both exact bounds, with a rounding margin);
                    # first without the inserted fire's quench time (an earlier next start,
                    # rounding is monotone: what it prunes, the true start prunes too), so
                    # that a pruned position costs no quench
                    nx = sub[e]
                    tf = TC[j, pos[nx]]
                    ns = ts + tf
                    if ns > lat[e] + 1e-6:
                        continue
                    if start_time(ns, ign[nx]) - sts[e] > slk[e] + 1e-9:
                        continue
                    t = ts + quench_time_coef(r, crit[u, j], coef[u, j], qm[u, j], sp[j])
                    ns = t + tf
                    if ns > lat[e] + 1e-6:
                        continue
                    dd = start_time(ns, ign[nx]) - sts[e]
                    if dd > 0.0:
                        if dd > slk[e] + 1e-9:
                            continue
                        if area:
                            grow = math.pi * dd * (2.0 * sA[e] + dd * sB[e])
                        else:
                            grow = dd * sN[e]
                        lg = acc + (ab[Ls] - ab[e]) + grow * (1.0 - 1e-12)
                        if lg > lb:
                            lb = lg
                # insert position e into the order by (bound, position)
                y = npos
                while y > 0 and plb[y - 1] > lb:
                    plb[y] = plb[y - 1]
                    pe[y] = pe[y - 1]
                    pacc[y] = pacc[y - 1]
                    pt[y] = pt[y - 1]
                    y -= 1
                plb[y] = lb
                pe[y] = e
                pacc[y] = acc
                pt[y] = t
                npos += 1
            best = np.inf
            be = 0
            for y in range(npos):
                e = pe[y]
                if plb[y] > best:
                    break  # every later bound is at least as large
                if plb[y] == best and e > be:
                    continue
                acc = pacc[y]
                t = pt[y]
                last = j
                ok = True
                for x in range(e, Ls):
                    jj = sub[x]
                    ts = start_time(t + (T0[jj] if last < 0 else TC[last, pos[jj]]), ign[jj])
                    if not in_time(ts, dl[u, jj]):
                        ok = False
                        break
                    r = radius_scalar(r0[jj], sp[jj], ign[jj], ts)
                    if area:
                        acc += math.pi * r * r
                    else:
                        acc += ts
                    if acc > best or (acc == best and e > be):
                        ok = False
                        break
                    if x + 1 < Ls:  # the last task's free time is never read
                        t = ts + quench_time_coef(r, crit[u, jj], coef[u, jj], qm[u, jj], sp[jj])
                    last = jj
                if ok and (acc < best or (acc == best and e < be)):
                    best = acc
                    be = e
            if best < np.inf:
                ins[row, j] = best - fig
                eta[row, j] = be
    return fig_full


@kernel
def reorder_gain(K, u, path, L, before, accs, area, out):  # type: ignore[no-untyped-def]
    """Best 2-opt reversal or or-opt (segment of 2-3 tasks elsewhere) of one path, into ``out``."""
    fig = accs[L]
    best = 0.0
    buf = np.empty(max(L, 1), dtype=np.int64)
    for p in range(L - 1):
        last = path[p - 1] if p > 0 else -1
        for q in range(p + 1, L):
            n = 0
            for x in range(q, p - 1, -1):
                buf[n] = path[x]
                n += 1
            for x in range(q + 1, L):
                buf[n] = path[x]
                n += 1
            g = fig - capped_figure(K, u, before[p], last, accs[p], buf, n, area, _above(fig, best))
            if g > best:
                best = g
                out[:p] = path[:p]
                out[p:L] = buf[:n]
    new = np.empty(max(L, 1), dtype=np.int64)
    for c in (2, 3):
        for p in range(L - c + 1):
            for e in range(L - c + 1):
                if e == p:
                    continue
                # new = rest[:e] + seg + rest[e:], rest = path without path[p:p + c]
                n = 0
                r = 0  # index into rest
                for x in range(L - c + 1):
                    if x == e:
                        for y in range(c):
                            new[n] = path[p + y]
                            n += 1
                    if x < L - c:
                        new[n] = path[r if r < p else r + c]
                        n += 1
                        r += 1
                f0 = min(e, p)
                last = path[f0 - 1] if f0 > 0 else -1
                g = fig - capped_figure(K, u, before[f0], last, accs[f0], new[f0:], L - f0,
                                        area, _above(fig, best))
                if g > best:
                    best = g
                    out[:L] = new[:L]
    return best


@kernel
def cross_gain(K, cm, i, k, Pi, bi, ai, Pk, bk, ak, area, eps):  # type: ignore[no-untyped-def]
    """Best exchange of route tails: ``Pi[:p] + Pk[q:]`` and ``Pk[:q] + Pi[p:]``; (gain, p, q)."""
    Li, Lk = len(Pi), len(Pk)
    fi, fk = ai[Li], ak[Lk]
    ok_k = np.ones(Li + 1, dtype=np.bool_)  # UAV k observes all of Pi[p:]
    for p in range(Li - 1, -1, -1):
        ok_k[p] = ok_k[p + 1] and cm[k, Pi[p]]
    ok_i = np.ones(Lk + 1, dtype=np.bool_)
    for q in range(Lk - 1, -1, -1):
        ok_i[q] = ok_i[q + 1] and cm[i, Pk[q]]
    best, bp, bq = eps, -1, -1
    for p in range(Li + 1):
        if not ok_k[p]:
            continue
        for q in range(Lk + 1):
            if not ok_i[q] or (p == Li and q == Lk):
                continue
            nk = path_figure(K, k, bk[q], Pk[q - 1] if q > 0 else -1, ak[q], Pi[p:], Li - p, area)
            if nk == np.inf:
                continue
            ni = capped_figure(K, i, bi[p], Pi[p - 1] if p > 0 else -1, ai[p], Pk[q:], Lk - q,
                               area, _above(fi + fk - nk, best))
            g = fi + fk - nk - ni
            if g > best:
                best, bp, bq = g, p, q
    return best, bp, bq


@kernel
def chain_gain(K, cm, a, b, Pa, ba, aa, Pb, bb, ab, area, eps):  # type: ignore[no-untyped-def]
    """Best move of 2-3 consecutive fires of ``Pa`` into ``Pb``; (gain, c, p, e)."""
    La, Lb = len(Pa), len(Pb)
    fa, fb = aa[La], ab[Lb]
    best, bc, bp, be = eps, 0, -1, -1
    buf = np.empty(Lb + 3, dtype=np.int64)
    for c in (2, 3):
        for p in range(La - c + 1):
            ok = True
            for y in range(c):
                if not cm[b, Pa[p + y]]:
                    ok = False
            if not ok:
                continue
            saved = fa - capped_figure(K, a, ba[p], Pa[p - 1] if p > 0 else -1, aa[p],
                                       Pa[p + c:], La - p - c, area, _above(fa, best))
            if not saved > best:
                continue
            for e in range(Lb + 1):
                n = 0
                for y in range(c):
                    buf[n] = Pa[p + y]
                    n += 1
                for x in range(e, Lb):
                    buf[n] = Pb[x]
                    n += 1
                g = saved - (capped_figure(K, b, bb[e], Pb[e - 1] if e > 0 else -1, ab[e], buf,
                                           n, area, _above(saved + fb, best)) - fb)
                if g > best:
                    best, bc, bp, be = g, c, p, e
    return best, bc, bp, be



@warm_up
def _warm() -> None:
    K, cm = tiny_problem()
    path = np.arange(3, dtype=np.int64)
    states = np.zeros(4)
    path_figure(K, 0, 0.0, -1, 0.0, path, 3, True)
    move_tables(K, cm, 0, path, 0.0, 0.0, True, np.empty((4, 3)),
                np.empty((4, 3), dtype=np.int64), np.empty(3), np.empty(4), np.empty(4))
    reorder_gain(K, 0, path, 3, states, states, True, np.empty(3, dtype=np.int64))
    cross_gain(K, cm, 0, 1, path, states, states, path, states, states, True, 0.0)
    chain_gain(K, cm, 0, 1, path, states, states, path, states, states, True, 0.0)
