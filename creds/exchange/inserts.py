"""Pair insertions: one more fire saved by the exact re-optimisation of two linked routes.

The ``pair_insert`` move (:mod:`creds.exchange.moves`) of two linked UAVs
``i`` and ``k`` re-optimises their routes exactly with the ``pair`` programme
(:func:`creds.exchange.pair_dp.best_split`: every split and every order;
for a pair too large for it, :func:`creds.exchange.pair_dp.tail_split` over
the last ``pair_exact - 1`` fires of the two routes together and the fire
added, their first fires kept) so that the team saves one more fire, in one
of three ways:

* *plain*: the pair takes an unassigned fire ``u`` one of them observes;
* *hand-over*: the pair takes ``u`` and leaves out one of its fires ``a``,
  which goes to its best receiver ``w``, a third UAV linked to the one that
  held ``a`` (best position in ``w``'s path, read off its move table);
* *pull*: the pair takes a fire ``c`` of a third UAV ``w`` linked to the
  one that gets it, and ``w`` takes an unassigned fire ``u`` in its place
  (``w``'s path without ``c`` and with ``u`` at its best position).

The hand-over is tried where the plain insertion is infeasible or no better
than the best found so far, for pairs small enough for the ``pair``
programme; each programme is bounded by the best move found so far.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from .pair_dp import Splits, tail_splits
from .scoring import Route, Scorer

#: Fires of the tails programme of a pair insertion too large for the ``pair`` programme
#: (the tails and the fire added; at most ``pair_exact``).
INSERT_TAILS = 9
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


class _Best:
    """The best pair insertion found so far (by gain; ties to the first found)."""

    def __init__(self) -> None:
        self.gain = -np.inf
        self.move: Insertion | None = None

    def cap(self, offset: float) -> float:
        """The bound on the pair's figure for a move whose gain is ``offset`` less it."""
        return offset - self.gain

    def offer(self, gain: float, move: Insertion) -> None:
        if gain > self.gain:
            self.gain, self.move = gain, move


def _pair(ev: Scorer, i: int, k: int, ri: Route, rk: Route, extra: int, drop: int, cap: float,
          splits: Splits, pair_exact: int) -> tuple[float, list[int], list[int]] | None:
    """The best re-optimisation of the pair's fires with ``extra`` added (and ``drop`` left out,
    if not ``-1``) below ``cap``: the ``pair`` programme if they are few enough, else the best
    of the tails of ``pair_exact - 1`` fires together with ``extra`` (no ``drop``)."""
    Pi, Pk = ri.path, rk.path
    if len(Pi) + len(Pk) + 1 - (drop >= 0) <= pair_exact:
        return splits.best(ev, i, k, [x for x in Pi if x != drop],
                           [x for x in Pk if x != drop] + [extra], cap, check=True)
    if drop >= 0:
        return None
    T = min(pair_exact, INSERT_TAILS) - 1
    best: tuple[float, list[int], list[int]] | None = None
    for p, q in tail_splits(len(Pi), len(Pk), T):
        res = splits.tails(ev, i, k, ri, rk, p, q, cap, (extra,), check=True)
        if res is not None:
            cap = res[0]
            best = res
    return best


def insert_moves(ev: Scorer, routes: list[Route], adj: npt.NDArray[np.bool_], i: int, k: int,
                 unassigned: list[int], pair_exact: int, splits: Splits) -> list[Insertion]:
    """The best pair insertion of the linked UAVs ``i < k`` (none or one: any two of them use
    both UAVs, so at most one could be executed in a round).

    The unassigned fires are tried in order of the lesser of their lower bounds on the two
    UAVs (``Scorer.lo``), the pulls in order of the third UAV and its fire.
    """
    if pair_exact < 2:
        return []
    ri, rk = routes[i], routes[k]
    Pi, Pk = ri.path, rk.path
    small = len(Pi) + len(Pk) + 1 <= pair_exact
    cur = ev.figure(i, Pi) + ev.figure(k, Pk)
    best = _Best()
    us = sorted((min(ev.lo[i, u], ev.lo[k, u]), u) for u in unassigned
                if ev.cand_mask[i, u] or ev.cand_mask[k, u])
    hand = sorted((c, a, h, w) for h, P in ((i, Pi), (k, Pk)) for a in P
                  for c, w in (_receiver(routes, adj, h, (i, k), a),) if w >= 0) if small else []
    for lo, u in us:
        if not lo < np.inf:
            break
        res = _pair(ev, i, k, ri, rk, u, -1, best.cap(cur), splits, pair_exact)
        if res is not None:
            tot, ni, nk = res
            best.offer(cur - tot, (cur - tot, tuple(sorted(Pi + Pk + [u])), u, {i: ni, k: nk},
                                   [[i, k]]))
            continue
        for c, a, h, w in hand:
            if not cur - c > best.gain:
                break  # the rest cost more to hand over than the best move found gains
            res = _pair(ev, i, k, ri, rk, u, a, best.cap(cur - c), splits, pair_exact)
            if res is None:
                continue
            tot, ni, nk = res
            rw = routes[w]
            e = int(rw.eta[a])
            best.offer(cur - tot - c, (cur - tot - c, tuple(sorted(Pi + Pk + [u])), u,
                                       {i: ni, k: nk, w: rw.path[:e] + [a] + rw.path[e:]},
                                       [[i, k], [h, w]]))
    for w in range(len(routes)):
        if w in (i, k) or not (adj[w, i] or adj[w, k]) or not unassigned:
            continue
        rw = routes[w]
        for s, c in enumerate(rw.path):
            if not (ev.cand_mask[i, c] or ev.cand_mask[k, c]):
                continue
            row = rw.ins_minus[s, unassigned]
            x = int(np.argmin(row))
            if not row[x] < np.inf:
                continue  # w cannot take an unassigned fire in place of c
            u = unassigned[x]
            off = cur + float(rw.rem[s]) - float(row[x])  # the gain is this less the pair's
            res = _pair(ev, i, k, ri, rk, c, -1, best.cap(off), splits, pair_exact)
            if res is None:
                continue
            tot, ni, nk = res
            got = i if c in ni else k
            if not adj[w, got]:
                continue  # c would go to a UAV w is not linked to
            e = int(rw.eta_minus[s, u])
            rest = rw.path[:s] + rw.path[s + 1:]
            best.offer(off - tot, (off - tot, tuple(sorted(Pi + Pk + [c, u])), u,
                                   {i: ni, k: nk, w: rest[:e] + [u] + rest[e:]}, [[i, k], [w, got]]))
    return [] if best.move is None else [best.move]
