"""Label setting over the routes of one UAV: extension, dominance, enumeration, pricing.

A label is ``(fire set or ng-memory S, last fire j, completion t, cost c)``;
it is extended by one fire at a time with the exact continuous physics and
earliest starts, and only fires started strictly before their deadline are
added. ``(S, j, t, c)`` dominates ``(S, j, t', c')`` when ``t <= t'`` and
``c <= c'`` (FIFO: every later start, area and completion is non-decreasing in
``t``). The same primitives serve the full enumeration of ``routes``, the
ng-route pricing of column generation and the reduced-cost-bounded
enumeration of :mod:`exact.branch_price`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
import pandas as pd

from instances import physics

from . import fireset
from .fireset import Sets
from .problem import Budget, Prepared


class _TooLarge(Exception):
    pass


@dataclass
class _Layers:
    """Labels of one UAV, one array set per route length (layer)."""

    mask: list[Sets]
    last: list[npt.NDArray[np.int64]]
    t: list[npt.NDArray[np.float64]]
    c: list[npt.NDArray[np.float64]]
    parent: list[npt.NDArray[np.int64]]

    def n_labels(self) -> int:
        return int(sum(len(a) for a in self.mask))

    def sequence(self, layer: int, idx: int) -> tuple[int, ...]:
        seq = []
        while layer > 0:
            seq.append(int(self.last[layer][idx]))
            idx = int(self.parent[layer][idx])
            layer -= 1
        return tuple(reversed(seq))


def _pareto(sets: Sets, last: npt.NDArray[np.int64], t: npt.NDArray[np.float64],
            c: npt.NDArray[np.float64]) -> npt.NDArray[np.int64]:
    """Indices of the labels not dominated on ``(t, c)`` within equal ``(set, last)`` groups."""
    if len(t) == 0:
        return np.zeros(0, dtype=np.int64)
    keys: list[npt.NDArray[Any]] = [*fireset.keys(sets), last]
    if sets.shape[1] == 1 and int(last.max()) < 64 and int(sets.min()) >= 0 and \
            int(sets.max()) < 2**56:
        keys = [(sets[:, 0] << 6) | last]  # one composite key: a cheaper sort
    order = np.lexsort((c, t, *reversed(keys)))
    ks = [k[order] for k in keys]
    new_group = np.ones(len(order), dtype=bool)
    diff = np.zeros(len(order) - 1, dtype=bool)
    for k in ks:
        diff |= k[1:] != k[:-1]
    new_group[1:] = diff
    gid = np.cumsum(new_group) - 1
    cs = c[order]
    cm = pd.Series(cs).groupby(gid).cummin().to_numpy()
    prev = np.empty_like(cm)
    prev[0] = np.inf
    prev[1:] = cm[:-1]
    prev[new_group] = np.inf
    keep = cs < prev
    return np.asarray(order[keep], dtype=np.int64)


def _extend(prep: Prepared, i: int, mask: Sets, last: npt.NDArray[np.int64],
            t: npt.NDArray[np.float64], c: npt.NDArray[np.float64], cand: npt.NDArray[np.int64],
            price: npt.NDArray[np.float64] | None = None,
            count_only: bool = False) -> tuple[npt.NDArray[Any], ...]:
    """All feasible one-fire extensions of the labels (vectorised over labels x candidates).

    Returns ``(parent, k, t_new, c_new)``. With ``price`` (per free fire), the
    cost increment is the figure increment minus ``price[k]`` (pricing); with
    ``count_only`` the figure increment is zero (pricing of the count phase).
    """
    L, K = len(mask), len(cand)
    if L == 0 or K == 0:
        e = np.zeros(0)
        return e.astype(np.int64), e.astype(np.int64), e, e
    has_last = last >= 0
    fly = np.where(has_last[:, None], prep.travel[i][np.where(has_last, last, 0)][:, cand],
                   prep.travel0[i, cand][None, :])
    ts = physics.start_times(t[:, None] + fly, prep.t0[cand][None, :])
    ok = ~fireset.has(mask, cand) & physics.in_times(ts, prep.deadline[i, cand][None, :])
    li, ci = np.nonzero(ok)
    k = cand[ci]
    tsv = ts[li, ci]
    r = physics.radius_at(prep.radius[k], prep.spread[k], prep.t0[k], tsv)
    tq = physics.quench_time_from_radius(r, prep.instance.quench_rate[i], prep.spread[k])
    tn = tsv + tq
    obj = prep.obj
    if count_only:
        cn = c[li] + np.zeros(len(k)) - (0.0 if price is None else price[k])
    elif obj.additive:
        cn = c[li] + obj.terms(tsv, np.pi * r * r, tn) - (0.0 if price is None else price[k])
    elif price is None:  # a maximum: the route's figure is its largest term so far
        cn = np.maximum(c[li], obj.terms(tsv, np.pi * r * r, tn))
    else:  # priced maximum (the count phase's completion pricing)
        cn = c[li] + (tn - t[li]) - price[k]
    return li.astype(np.int64), k.astype(np.int64), tn, cn


def enumerate_routes(prep: Prepared, i: int, budget: Budget, label_cap: float) -> _Layers:
    """All non-dominated labels of UAV ``i`` (raises :class:`_TooLarge` past the caps)."""
    cand = np.nonzero(prep.allowed[i])[0].astype(np.int64)
    c0 = prep.obj.identity
    lay = _Layers([fireset.empty(1, prep.nf)], [np.full(1, -1, dtype=np.int64)],
                  [np.full(1, float(prep.origin_t[i]))], [np.full(1, c0)],
                  [np.full(1, -1, dtype=np.int64)])
    total = 1
    while len(lay.mask[-1]):
        mask, last, t, c = lay.mask[-1], lay.last[-1], lay.t[-1], lay.c[-1]
        parts = []
        chunk = max(1, int(2_000_000 // max(1, len(cand))))
        for s in range(0, len(mask), chunk):
            sl = slice(s, s + chunk)
            li, k, tn, cn = _extend(prep, i, mask[sl], last[sl], t[sl], c[sl], cand)
            parts.append((li + s, k, tn, cn))
            if budget.expired():
                raise _TooLarge("time")
            if sum(len(p[0]) for p in parts) > 4 * label_cap:
                raise _TooLarge("labels")
        li = np.concatenate([p[0] for p in parts])
        k = np.concatenate([p[1] for p in parts])
        tn = np.concatenate([p[2] for p in parts])
        cn = np.concatenate([p[3] for p in parts])
        nm = fireset.add(mask[li], k)
        keep = _pareto(nm, k, tn, cn)
        total += len(keep)
        if total > label_cap:
            raise _TooLarge("labels")
        lay.mask.append(nm[keep])
        lay.last.append(k[keep])
        lay.t.append(tn[keep])
        lay.c.append(cn[keep])
        lay.parent.append(li[keep])
    return lay


def _columns(lay: _Layers) -> tuple[Sets, npt.NDArray[np.float64],
                                     npt.NDArray[np.int64], npt.NDArray[np.int64]]:
    """Best label per fire set: ``(sets, cost, layer, index)``, empty set excluded."""
    masks, costs, layers, idxs = [], [], [], []
    for L in range(1, len(lay.mask)):
        if not len(lay.mask[L]):
            continue
        m, c = lay.mask[L], lay.c[L]
        order = np.lexsort((c, *fireset.keys(m)))
        sel = order[fireset.changes(m[order])]
        masks.append(m[sel])
        costs.append(c[sel])
        layers.append(np.full(len(sel), L, dtype=np.int64))
        idxs.append(sel.astype(np.int64))
    if not masks:
        z = np.zeros(0)
        return (np.zeros((0, lay.mask[0].shape[1]), dtype=np.int64), z, z.astype(np.int64),
                z.astype(np.int64))
    return (np.concatenate(masks), np.concatenate(costs), np.concatenate(layers),
            np.concatenate(idxs))


# ---------------------------------------------------------------- column generation
def _ng_neighbours(prep: Prepared, size: int) -> Sets:
    """Per free fire, the set of its ``size`` nearest fires (itself included), one row each."""
    nf = prep.nf
    d = prep.travel[0] * prep.instance.speed[0]
    return np.stack([fireset.of([*np.argsort(d[k], kind="stable")[:size], k], nf)
                     for k in range(nf)]) if nf else fireset.empty(0, nf)


def trace(lasts: list[npt.NDArray[np.int64]], parents: list[npt.NDArray[np.int64]], layer: int,
          idx: int) -> tuple[int, ...]:
    """The route (fires in order) of label ``idx`` of ``layer``, from per-layer last fires
    and parent indices."""
    seq = []
    while layer > 0:
        seq.append(int(lasts[layer][idx]))
        idx = int(parents[layer][idx])
        layer -= 1
    return tuple(reversed(seq))


def _price(prep: Prepared, i: int, price: npt.NDArray[np.float64], ng: Sets,
           budget: Budget, cap: int, count_only: bool,
           completion: Callable[[npt.NDArray[np.int64], npt.NDArray[np.float64]],
                                npt.NDArray[np.float64]] | None = None,
           with_rc: bool = False, per_layer: int = 8, max_routes: int = 20,
           beam: int | None = None) -> tuple[float, list[Any]] | None:
    """Min reduced cost (without the UAV's own dual) over ng-routes of UAV ``i``.

    Labels ``(memory, last, t, rc)``; ``memory`` is the ng-memory bitmask. A
    label may be extended by ``k`` unless ``k`` is in its memory; the new
    memory is ``(memory & ng[k]) | {k}``. Returns the minimum reduced cost
    and the elementary routes of negative reduced cost found (columns), or
    ``None`` when the caps are hit (no valid minimum).

    ``completion(last, t)``, when given, is a lower bound on the reduced cost of
    every continuation of a label (e.g.
    :class:`exact.branch_price.CompletionBound`); a label whose reduced cost
    plus that bound exceeds the least reduced cost found so far cannot lead to
    a smaller one and is dropped (bounded pricing; the minimum stays exact).
    With ``with_rc`` the routes come as ``(route, reduced cost)`` pairs; at most
    ``per_layer`` routes per route length and ``max_routes`` in all are returned.

    With ``beam``, only the ``beam`` labels of least reduced cost (plus completion
    bound) survive each layer: a heuristic pricing that finds columns fast; its
    minimum is then not a bound.
    """
    cand = np.nonzero(prep.allowed[i])[0].astype(np.int64)
    mem = fireset.empty(1, prep.nf)
    last = np.full(1, -1, dtype=np.int64)
    t = np.full(1, float(prep.origin_t[i]))
    c = np.zeros(1)
    lasts: list[npt.NDArray[np.int64]] = [last]
    parents: list[npt.NDArray[np.int64]] = [np.full(1, -1, dtype=np.int64)]
    best = 0.0
    found: dict[tuple[int, ...], float] = {}
    total = 0
    while len(mem):
        li, k, tn, cn = _extend(prep, i, mem, last, t, c, cand, price, count_only)
        if completion is not None and len(k):
            ok = cn + completion(k, tn) <= best + 1e-9
            li, k, tn, cn = li[ok], k[ok], tn[ok], cn[ok]
        nm = fireset.add(mem[li] & ng[k], k)  # the new memory: (memory & ng[k]) | {k}
        keep = _pareto(nm, k, tn, cn)
        if beam is not None and len(keep) > beam:
            score = cn[keep] + (0.0 if completion is None else completion(k[keep], tn[keep]))
            keep = keep[np.argpartition(score, beam)[:beam]]
        total += len(keep)
        if total > cap or budget.expired(0.2):
            return None
        mem, last, t, c = nm[keep], k[keep], tn[keep], cn[keep]
        lasts.append(last)
        parents.append(li[keep])
        if len(c):
            best = min(best, float(c.min()))
            for idx in np.argsort(c)[:per_layer]:
                if not c[idx] < -1e-9:
                    break
                seq = trace(lasts, parents, len(lasts) - 1, int(idx))
                # ng-routes may repeat a fire: they are columns of the relaxed LP too (a fire row
                # counts its visits), which makes the generation converge to the ng-route LP bound
                found[seq] = float(c[idx])
    routes = sorted(found, key=lambda s: found[s])[:max_routes]
    if with_rc:
        return best, [(r, found[r]) for r in routes]  # type: ignore[list-item]
    return best, routes


def _route_cost(prep: Prepared, i: int, r: tuple[int, ...]) -> float:
    """The figure of UAV ``i``'s route ``r`` (its mitigated prefix), joined as the objective does."""
    starts, _ = prep.route_schedule(i, r)
    if not starts:
        return 0.0
    terms = [prep.term(i, k, s)[0] for k, s in zip(r, starts, strict=False)]
    if prep.obj.additive:
        return float(sum(terms))
    return float(max(terms))


