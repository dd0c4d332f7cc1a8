"""Pair insertions: an unassigned fire taken by the exact re-optimisation of two linked routes.

The ``pair_insert`` move (:mod:`creds.exchange.moves`) of two linked UAVs
``i`` and ``k``: the exact ``pair`` programme (:func:`creds.exchange.pair_dp.best_split`:
every split and every order) over their fires and one unassigned fire ``u``
one of them observes, when they hold fewer than ``pair_exact`` fires
together. If no split of those fires is feasible, each of their fires ``a``
in turn is left out and handed to its best receiver ``w``, a third UAV
linked to the one holding ``a`` (best position in ``w``'s path, read off its
move table), the pair re-optimised over the rest with ``u``. One more fire
saved either way; per ``u`` the plain insertion if feasible, else the
hand-over of least total figure.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from instances.physics import in_time, quench_time_coef, radius_scalar, start_time

from . import pair_dp
from .jit import kernel, tiny_problem, warm_up
from .scoring import Route, Scorer

#: A pair insertion: (gain, fires it moves, claimed fire, new paths, links it runs over).
Insertion = tuple[float, tuple[int, ...], int, dict[int, list[int]], list[list[int]]]


def _receiver(routes: list[Route], adj: npt.NDArray[np.bool_], h: int, pair: tuple[int, int],
              a: int) -> tuple[float, int]:
    """The best receiver of fire ``a`` among the UAVs linked to ``h`` outside ``pair``:
    (insertion cost, UAV), ``(inf, -1)`` if none can take it."""
    best, bw = np.inf, -1
    for w in np.flatnonzero(adj[h]).tolist():
        if w not in pair and routes[w].ins[a] < best:
            best, bw = float(routes[w].ins[a]), w
    return best, bw


#: Exact pair programmes of a plan by (UAV, UAV, fires): the best (figure, paths) or ``None``
#: if no split of the fires is feasible.
Programmes = dict[tuple[int, int, tuple[int, ...]], tuple[float, list[int], list[int]] | None]


def _programme(ev: Scorer, i: int, k: int, Pi: list[int], Pk: list[int], bound: float,
               cache: Programmes) -> tuple[float, list[int], list[int]] | None:
    """The best split of the fires ``Pi + Pk`` between ``i`` and ``k`` if its figure is below
    ``bound`` (:func:`creds.exchange.pair_dp.best_split`), through ``cache``: a programme that
    finds a split below its bound finds the best one, and one without a bound that finds
    none proves the fires infeasible, so both are kept."""
    key = (i, k, tuple(sorted(Pi + Pk)))
    if key in cache:
        hit = cache[key]
        return hit if hit is not None and hit[0] < bound else None
    if bound == np.inf and not split_feasible(ev.K, ev.cand_mask, ev.t0_arr, i, k,
                                              np.array(Pi + Pk, dtype=np.int64)):
        cache[key] = None
        return None
    res = pair_dp.best_split(ev, i, k, Pi, Pk, bound, 0.0)
    if res is None:
        if bound == np.inf:
            cache[key] = None
        return None
    _g, ni, nk = res
    out = (ev.figure(i, ni) + ev.figure(k, nk), ni, nk)
    cache[key] = out
    return out


@kernel
def split_feasible(K, cm, t0s, i, k, fa):  # type: ignore[no-untyped-def]
    """Whether UAVs ``i`` and ``k`` can split the fires ``fa`` between them, every fire started
    in time (the feasibility of :func:`creds.exchange.pair_dp.best_split`, exact).

    A label-setting programme per UAV over (subset, last fire) with one label, the earliest
    start of the last fire: a fire's quench time grows with its start, so a later start is
    never needed for feasibility. The fires UAV ``i`` can do form a family closed under
    subsets; the split exists iff some subset ``i`` can do leaves a set ``k`` can do.
    """
    D, d0, dl, crit, coef, qm, ign, r0, sp, v = K
    f = len(fa)
    full = (1 << f) - 1
    ok = np.zeros((2, 1 << f), dtype=np.bool_)
    T = np.empty((1 << f, f))
    for side in range(2):
        u = i if side == 0 else k
        vu = v[u]
        T.fill(np.inf)
        ok[side, 0] = True
        for b in range(f):
            fb = fa[b]
            if cm[u, fb]:
                ts = start_time(t0s[u] + d0[u, fb] / vu, ign[fb])
                if in_time(ts, dl[u, fb]):
                    T[1 << b, b] = ts
        for mask in range(1, full + 1):
            for last in range(f):
                ts = T[mask, last]
                if ts == np.inf:
                    continue
                if not ok[side, mask]:
                    ok[side, mask] = True
                    if side == 1 and ok[0, full ^ mask]:
                        return True  # a split found
                fl = fa[last]
                t = ts + quench_time_coef(radius_scalar(r0[fl], sp[fl], ign[fl], ts), crit[u, fl],
                                          coef[u, fl], qm[u, fl], sp[fl])
                for b in range(f):
                    if (mask >> b) & 1:
                        continue
                    fb = fa[b]
                    if not cm[u, fb]:
                        continue
                    t2 = start_time(t + D[fl, fb] / vu, ign[fb])
                    m2 = mask | (1 << b)
                    if in_time(t2, dl[u, fb]) and t2 < T[m2, b]:
                        T[m2, b] = t2
    return bool(ok[0, full])  # k doing nothing (the only mask it reaches without a label)


def insert_moves(ev: Scorer, routes: list[Route], adj: npt.NDArray[np.bool_], i: int, k: int,
                 unassigned: list[int], pair_exact: int, cache: Programmes) -> list[Insertion]:
    """The best pair insertion of the linked UAVs ``i < k`` (none or one: any two of them use
    both UAVs, so at most one could be executed in a round).

    The unassigned fires one of them observes are tried in order of the lesser of their
    lower bounds on the two UAVs (``Scorer.lo``); each programme is bounded by the best
    total found so far, so later ones stop early.
    """
    ri, rk = routes[i], routes[k]
    Pi, Pk = ri.path, rk.path
    if len(Pi) + len(Pk) + 1 > pair_exact:
        return []
    cur = ev.figure(i, Pi) + ev.figure(k, Pk)
    us = sorted((min(ev.lo[i, u], ev.lo[k, u]), u) for u in unassigned
                if ev.cand_mask[i, u] or ev.cand_mask[k, u])
    hand = sorted((c, a, h, w) for h, P in ((i, Pi), (k, Pk)) for a in P
                  for c, w in (_receiver(routes, adj, h, (i, k), a),) if w >= 0)
    bound = np.inf  # least total figure of the changed routes found so far
    best: Insertion | None = None
    for lo, u in us:
        if not lo < np.inf:
            break
        res = _programme(ev, i, k, Pi, Pk + [u], bound, cache)
        if res is not None:
            tot, ni, nk = res
            if tot < bound:
                bound = tot
                best = (cur - tot, tuple(sorted(Pi + Pk + [u])), u, {i: ni, k: nk}, [[i, k]])
            continue
        for c, a, h, w in hand:
            if not c < bound:
                break  # the rest cost more to hand over than the best total found
            res = _programme(ev, i, k, [x for x in Pi if x != a],
                             [x for x in Pk if x != a] + [u], bound - c, cache)
            if res is None:
                continue
            tot, ni, nk = res
            tot += c
            if tot < bound:
                rw = routes[w]
                e = int(rw.eta[a])
                bound = tot
                best = (cur - tot, tuple(sorted(Pi + Pk + [u])), u,
                        {i: ni, k: nk, w: rw.path[:e] + [a] + rw.path[e:]}, [[i, k], [h, w]])
    return [] if best is None else [best]


@warm_up
def _warm() -> None:
    K, cm = tiny_problem()
    split_feasible(K, cm, np.zeros(2), 0, 1, np.arange(3, dtype=np.int64))
