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

from . import fireset
from .labelling import _extend, _pareto, trace
from .problem import Budget, Prepared

FloatArray = npt.NDArray[np.float64]

#: Cells (grid points x fires x fires) a completion table's grid may span: 100 fires get
#: 1,000 grid points, 200 fires 500 and 500 fires 80 (a coarser grid: a weaker bound, still
#: valid). Only the feasible cells are stored.
MAX_CELLS = 20_000_000

#: Cells computed at a time while building a table (bounds its working memory).
CHUNK_CELLS = 2_000_000


class CompletionBound:
    """Least reduced cost of any continuation after a fire, on a time grid (:mod:`exact.branch_price`).

    ``H[g, j]`` bounds from below the reduced cost of every continuation
    (possibly empty, fires may repeat) of a route whose last fire ``j``
    completes at a time ``t >= g * delta``. Built once per UAV (the physics);
    :meth:`table` evaluates it for given per-fire reduced-cost offsets.
    """

    def __init__(self, prep: Prepared, i: int, allowed: npt.NDArray[np.bool_],
                 max_points: int = 1000, max_cells: int = MAX_CELLS,
                 earliest: FloatArray | None = None):
        nf = prep.nf
        dl = prep.deadline[i]
        horizon = float(np.max(np.where(allowed, dl, 0.0), initial=0.0))
        first = prep.earliest[i] if earliest is None else earliest
        starts0 = np.where(allowed, first, np.inf)
        tq_min = np.inf
        if allowed.any():
            tq_min = float(np.min(prep.quench(i, np.flatnonzero(allowed), starts0[allowed])))
        # the grid has G + 1 points of nf x nf successor cells: at most max_cells in all (a
        # coarser grid gives a weaker bound, still valid)
        points = max(4, min(max_points, max_cells // max(1, nf * nf)))
        delta = max(horizon / points, 1e-3)
        if math.isfinite(tq_min):
            delta = min(delta, 0.5 * tq_min)  # a completion index is then always > its start index
        self.delta = delta
        self.G = G = int(math.floor(horizon / delta)) + 1
        self.nf = nf
        # the feasible steps (grid point g, last fire j, next fire k), a block of grid rows at a
        # time: most cells are past a deadline, and only the feasible ones are kept
        travel = prep.travel[i][None, :, :]
        not_self = ~np.eye(nf, dtype=bool)[None, :, :]
        rows = max(1, CHUNK_CELLS // max(1, nf * nf))
        parts = []
        for g0 in range(0, G + 1, rows):
            g = np.arange(g0, min(G + 1, g0 + rows), dtype=float)[:, None, None] * delta
            ts = physics.start_times(g + travel, prep.t0[None, None, :])
            feas = physics.in_times(ts, dl[None, None, :]) & allowed[None, None, :] & not_self
            gi, ji, ki = np.nonzero(feas)
            parts.append((gi + g0, ji, ki, ts[gi, ji, ki]))
        gi, ji, ki = (np.concatenate([p[n] for p in parts]).astype(np.int64) for n in range(3))
        tsf = np.concatenate([p[3] for p in parts]).astype(np.float64)
        comp = tsf + prep.quench(i, ki, tsf)
        self.nxt = np.minimum(np.floor(comp / delta), G + 1).astype(np.int64)
        self.gi, self.ki = gi.astype(np.int64), ki.astype(np.int64)
        self.target = self.gi * nf + ji  # the (g, j) entry of H each step bounds
        # the figure of each step (the count phase uses none): area or start time
        self.fig = prep.area(ki, tsf) if prep.objective == "area" else tsf
        self.row_start = np.searchsorted(self.gi, np.arange(G + 2))  # steps are sorted by g
        self.step = max(1, int((self.nxt - self.gi).min(initial=G + 2)))

    @staticmethod
    def shared(prep: Prepared, allowed: npt.NDArray[np.bool_],
               cache: dict[bytes, CompletionBound], i: int) -> CompletionBound:
        """UAV ``i``'s bound from ``cache``, built once per group of UAVs with the same physics.

        UAVs of equal speed and quench rate (and so equal deadlines) share one
        table: it depends on the UAV only through its travel times between fires,
        deadlines and quench times. It is built over the fires any member may
        serve (more continuations: a lower minimum, still a bound for each), with
        the grid step set from the members' earliest starts.
        """
        inst = prep.instance
        k = b"".join((np.float64(inst.speed[i]).tobytes(), np.float64(inst.quench_rate[i]).tobytes(),
                      np.ascontiguousarray(prep.deadline[i]).tobytes()))
        if k not in cache:
            group = [j for j in range(prep.m) if inst.speed[j] == inst.speed[i]
                     and inst.quench_rate[j] == inst.quench_rate[i]
                     and np.array_equal(prep.deadline[j], prep.deadline[i])]
            cache[k] = CompletionBound(prep, i, np.asarray(allowed[group].any(axis=0)),
                                       earliest=np.min(prep.earliest[group], axis=0))
        return cache[k]

    def table(self, offset: FloatArray, count_only: bool = False) -> FloatArray:
        """``H`` (shape ``(G + 2, nf)``) for per-fire reduced-cost offsets ``offset``
        (with ``count_only``, steps cost their offset alone: the count phase).

        ``H[g, j] = min(0, min over feasible steps (g, j, k) of cost + H[next, k])``,
        filled from the last grid point down, ``step`` rows at a time: every
        successor index is at least ``step`` rows ahead of its start index, so a
        block only reads rows already filled.
        """
        H = np.zeros((self.G + 2) * self.nf)
        base = offset[self.ki] if count_only else self.fig + offset[self.ki]
        succ = self.nxt * self.nf + self.ki
        g = self.G
        while g >= 0:
            lo = max(0, g - self.step + 1)
            a, b = int(self.row_start[lo]), int(self.row_start[g + 1])
            if b > a:
                np.minimum.at(H, self.target[a:b], base[a:b] + H[succ[a:b]])
            g = lo - 1
        return H.reshape(self.G + 2, self.nf)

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
    mask = fireset.empty(1, prep.nf)
    last = np.full(1, -1, dtype=np.int64)
    t = np.full(1, float(prep.origin_t[i]))
    c = np.zeros(1)
    lasts: list[npt.NDArray[np.int64]] = [last]
    parents: list[npt.NDArray[np.int64]] = [np.full(1, -1, dtype=np.int64)]
    best: dict[bytes, tuple[float, int, int]] = {}
    total = 0
    while len(mask):
        li, k, tn, cn = _extend(prep, i, mask, last, t, c, cand, price, count_only)
        ok = cn <= threshold if cb is None or H is None else cn + cb.lookup(H, k, tn) <= threshold
        li, k, tn, cn = li[ok], k[ok], tn[ok], cn[ok]
        nm = fireset.add(mask[li], k)
        keep = _pareto(nm, k, tn, cn)
        total += len(keep)
        if total > cap or budget.expired(0.2):
            return None
        mask, last, t, c = nm[keep], k[keep], tn[keep], cn[keep]
        lasts.append(last)
        parents.append(li[keep])
        layer = len(lasts) - 1
        sel = np.flatnonzero(c <= threshold)
        if sel.size:
            order = sel[np.lexsort((c[sel], *fireset.keys(mask[sel])))]
            for x in order[fireset.changes(mask[order])]:
                mk = fireset.key(mask[x])
                if mk not in best or c[x] < best[mk][0]:
                    best[mk] = (float(c[x]), layer, int(x))
    return [(trace(lasts, parents, layer, x), rc) for rc, layer, x in best.values()]
