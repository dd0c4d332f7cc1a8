"""Exact re-optimisation of UAV pairs: a large-neighbourhood search for incumbents with exact sub-solves.

Not a local search of its own: each step solves the two-UAV subproblem over
their fires and the unserved ones exactly, with the label DP of
:mod:`exact.labelling` that branch-and-price prices with. It is exact-side
(branch-and-price's incumbent heuristic, bounded by the caller's budget), not a
copy of the heuristics' moves (:mod:`creds.exchange`), which exchange fires
between linked UAVs by decentralised moves.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .incumbent import plan_key
from .labelling import _columns, _TooLarge, enumerate_routes
from .problem import Budget, Prepared


def _best_on(prep: Prepared, i: int, fires: list[int], budget: Budget) -> dict[int, tuple[float, tuple[int, ...]]]:
    """Best route per subset (local bitmask over ``fires``) for UAV ``i``, by the label DP."""
    sub = dataclasses.replace(prep, allowed=prep.allowed.copy())
    keep = np.zeros(prep.nf, dtype=bool)
    keep[fires] = True
    sub.allowed[i] &= keep
    lay = enumerate_routes(sub, i, budget, 2_000_000)
    masks, costs, layers, idxs = _columns(lay)
    pos = {k: b for b, k in enumerate(fires)}
    out: dict[int, tuple[float, tuple[int, ...]]] = {0: (prep.obj.identity, ())}
    for c, L, x in zip(costs, layers, idxs, strict=True):
        seq = lay.sequence(int(L), int(x))
        out[sum(1 << pos[k] for k in seq)] = (float(c), seq)
    return out


def pair_improve(prep: Prepared, routes: list[list[int]], budget: Budget,
                 max_union: int = 14) -> list[list[int]]:
    """Exact re-optimisation of UAV pairs (large-neighbourhood search for the incumbent).

    For each pair of UAVs, every route of both over the union of their fires
    and the unserved fires is enumerated by the label DP, and the best
    disjoint pair of routes (count first, then the figure) replaces theirs.
    Repeats until no pair improves. Never makes the plan worse.
    """
    routes = [list(r) for r in routes]
    key = plan_key(prep, routes)
    improved = True
    while improved and not budget.expired(0.05):
        improved = False
        for a in range(prep.m):
            for b in range(a + 1, prep.m):
                if budget.expired(0.05):
                    return routes
                served = {k for r in routes for k in r}
                free = [k for k in range(prep.nf) if k not in served and
                        (prep.allowed[a, k] or prep.allowed[b, k])]
                own = set(routes[a]) | set(routes[b])
                if len(own) > max_union:
                    continue
                if len(own) + len(free) > max_union:
                    # the unserved fires closest to the pair's fires (or origins) that fit
                    near = sorted(free, key=lambda k: min(
                        [float(prep.travel[0, j, k]) for j in own]
                        + [float(prep.travel0[a, k]), float(prep.travel0[b, k])]))
                    free = near[: max_union - len(own)]
                union = sorted(own | set(free))
                try:
                    ra = _best_on(prep, a, union, budget)
                    rb = _best_on(prep, b, union, budget)
                except _TooLarge:  # out of time (or labels): keep what was found
                    return routes
                u = len(union)
                full = (1 << u) - 1
                # best route of b within each subset (subset-min over masks)
                size = 1 << u
                bc = [(0, math.inf, 0)] * size  # (-count, cost, mask)
                for mk, (c, _) in rb.items():
                    cand = (-bin(mk).count("1"), c, mk)
                    if cand < bc[mk]:
                        bc[mk] = cand
                for bit in range(u):
                    for mk in range(size):
                        if mk >> bit & 1:
                            o = bc[mk ^ (1 << bit)]
                            if o < bc[mk]:
                                bc[mk] = o
                best = None
                obj = prep.obj
                for mk, (c, _) in ra.items():
                    nb, cb, mb = bc[full ^ mk]
                    if not math.isfinite(cb):
                        nb, cb, mb = 0, obj.identity, 0
                    tot = obj.join(c, cb)
                    cand2 = (-bin(mk).count("1") + nb, tot, mk, mb)
                    if best is None or cand2[:2] < best[:2]:
                        best = cand2
                if best is None:
                    continue
                new = [list(r) for r in routes]
                new[a] = list(ra[best[2]][1])
                new[b] = list(rb[best[3]][1]) if best[3] in rb else []
                nk = plan_key(prep, new)
                if nk < key and (key[0] > nk[0] or key[1] - nk[1] > 1e-9 * max(1.0, abs(key[1]))):
                    routes, key, improved = new, nk, True
    return routes


