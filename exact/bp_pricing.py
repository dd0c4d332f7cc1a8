"""Branch-and-price's pricing tables: the completion bound on a time grid and the reduced-cost route enumeration.

:class:`CompletionBound` bounds from below the reduced cost of every
continuation of a route after its last fire (bounded pricing,
:mod:`exact.branch_price`); :func:`enumerate_rc` lists every elementary route
of a UAV within a reduced-cost threshold, best order per fire set (the node's
exact enumeration before its MIP).
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from instances import physics

from .labelling import _extend, _pareto, trace
from .problem import Budget, Prepared

FloatArray = npt.NDArray[np.float64]


class CompletionBound:
    """Least reduced cost of any continuation after a fire, on a time grid (:mod:`exact.branch_price`).

    ``H[g, j]`` bounds from below the reduced cost of every continuation
    (possibly empty, fires may repeat) of a route whose last fire ``j``
    completes at a time ``t >= g * delta``. Built once per UAV (the physics);
    :meth:`table` evaluates it for given per-fire reduced-cost offsets.
    """

    def __init__(self, prep: Prepared, i: int, allowed: npt.NDArray[np.bool_],
                 max_points: int = 1000):
        nf = prep.nf
        dl = prep.deadline[i]
        horizon = float(np.max(np.where(allowed, dl, 0.0), initial=0.0))
        starts0 = np.where(allowed, prep.earliest[i], np.inf)
        tq_min = np.inf
        if allowed.any():
            tq_min = float(np.min(prep.quench(i, np.flatnonzero(allowed), starts0[allowed])))
        delta = max(horizon / max_points, 1e-3)
        if math.isfinite(tq_min):
            delta = min(delta, 0.5 * tq_min)  # a completion index is then always > its start index
        self.delta = delta
        self.G = G = int(math.floor(horizon / delta)) + 1
        g = np.arange(G + 1, dtype=float)[:, None, None] * delta
        ts = physics.start_times(g + prep.travel[i][None, :, :], prep.t0[None, None, :])
        feas = physics.in_times(ts, dl[None, None, :]) & allowed[None, None, :]
        feas &= ~np.eye(nf, dtype=bool)[None, :, :]
        kk = np.broadcast_to(np.arange(nf)[None, None, :], ts.shape)
        tss = np.where(feas, ts, 0.0)
        comp = tss + prep.quench(i, kk, tss)
        self.nxt = np.where(feas, np.minimum(np.floor(comp / delta), G + 1), G + 1).astype(np.int64)
        # the figure of each step (the count phase uses none): area or start time
        self.fig = np.where(feas, prep.area(kk, tss), 0.0) if prep.objective == "area" else tss
        self.feas = feas
        ahead = np.where(feas, self.nxt - np.arange(G + 1)[:, None, None], G + 2)
        self.step = max(1, int(ahead.min(initial=G + 2)))

    def table(self, offset: FloatArray, count_only: bool = False) -> FloatArray:
        """``H`` (shape ``(G + 2, nf)``) for per-fire reduced-cost offsets ``offset``
        (with ``count_only``, steps cost their offset alone: the count phase).

        Rows are filled from the last grid point down, ``step`` rows at a time:
        every successor index is at least ``step`` rows ahead of its start
        index, so a block only reads rows already filled.
        """
        nf = len(offset)
        H = np.zeros((self.G + 2, nf))
        cols = np.arange(nf)[None, None, :]
        base = (np.broadcast_to(offset[None, None, :], self.fig.shape) if count_only
                else self.fig + offset[None, None, :])
        g = self.G
        while g >= 0:
            lo = max(0, g - self.step + 1)
            cand = base[lo:g + 1] + H[self.nxt[lo:g + 1], cols]
            cand = np.where(self.feas[lo:g + 1], cand, np.inf)
            H[lo:g + 1] = np.minimum(0.0, cand.min(axis=2))
            g = lo - 1
        return H

    def lookup(self, H: FloatArray, last: npt.NDArray[np.int64], t: FloatArray) -> FloatArray:
        """``H`` at the labels' last fires and completion times (0 past the grid)."""
        g = np.minimum(np.floor(t / self.delta), self.G + 1).astype(np.int64)
        return np.asarray(H[g, last])


def enumerate_rc(prep: Prepared, i: int, allowed: npt.NDArray[np.bool_], price: FloatArray,
                 count_only: bool, threshold: float, cb: CompletionBound | None,
                 H: FloatArray | None, budget: Budget, cap: int
                 ) -> list[tuple[tuple[int, ...], float]] | None:
    """Every elementary route of UAV ``i`` with reduced cost ``<= threshold``, best order per set.

    Returns ``[(route, reduced cost)]`` (one per fire set), or ``None`` when
    more than ``cap`` labels survive or the budget runs out.
    """
    cand = np.flatnonzero(allowed).astype(np.int64)
    mask = np.zeros(1, dtype=np.int64)
    last = np.full(1, -1, dtype=np.int64)
    t = np.full(1, float(prep.origin_t[i]))
    c = np.zeros(1)
    lasts: list[npt.NDArray[np.int64]] = [last]
    parents: list[npt.NDArray[np.int64]] = [np.full(1, -1, dtype=np.int64)]
    best: dict[int, tuple[float, int, int]] = {}
    total = 0
    while len(mask):
        li, k, tn, cn = _extend(prep, i, mask, last, t, c, cand, price, count_only)
        ok = cn <= threshold if cb is None or H is None else cn + cb.lookup(H, k, tn) <= threshold
        li, k, tn, cn = li[ok], k[ok], tn[ok], cn[ok]
        nm = mask[li] | (np.int64(1) << k)
        keep = _pareto([nm, k], tn, cn)
        total += len(keep)
        if total > cap or budget.expired(0.2):
            return None
        mask, last, t, c = nm[keep], k[keep], tn[keep], cn[keep]
        lasts.append(last)
        parents.append(li[keep])
        layer = len(lasts) - 1
        sel = np.flatnonzero(c <= threshold)
        if sel.size:
            order = sel[np.lexsort((c[sel], mask[sel]))]
            first = np.ones(len(order), dtype=bool)
            first[1:] = mask[order][1:] != mask[order][:-1]
            for x in order[first]:
                mk = int(mask[x])
                if mk not in best or c[x] < best[mk][0]:
                    best[mk] = (float(c[x]), layer, int(x))
    return [(trace(lasts, parents, layer, x), rc) for rc, layer, x in best.values()]
