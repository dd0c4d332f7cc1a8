"""Compiled ng-route pricing: label setting in time order with subset dominance (numba).

The same minimum as :func:`exact.labelling._price` (the vectorised labelling,
layer by layer), found faster on large instances:

* labels are processed in order of completion time (a binary heap), so every
  label that could dominate a popped one has been processed before it;
* a label ``(S, j, t, c)`` is dropped when a processed label ``(S', j, t', c')``
  at the same last fire has ``S' ⊆ S``, ``t' <= t`` and ``c' <= c`` (the ng
  dominance: whatever extends the dropped label extends the other at no more
  cost), across route lengths; the vectorised labelling compares equal
  memories of equal lengths only;
* the completion bound ``H`` (:class:`exact.bp_pricing.CompletionBound`) prunes
  labels that cannot reach below the least reduced cost found so far.

The kernel is resumable: it stops after a number of pops (so that the caller
can check its clock) or when its label storage is full (the caller grows it),
and continues from the state it left in its arrays. The physics is the
evaluator's own functions (:mod:`instances.physics`), compiled: the same bits
as :func:`exact.problem.Prepared.route_schedule`.

Modes (``mode``): ``0`` the count phase (a fire costs ``-price``), ``1`` area
at start, ``2`` start time, ``3`` completion time (additive terms), ``4`` the
priced maximum (``c + (t_new - t) - price``, the makespan's completion pricing).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt
from numba import njit

from instances import physics

from . import fireset
from .problem import Budget, Prepared

# the evaluator's rules themselves, compiled (as the planners' kernels compile them)
_quench = njit(cache=True)(physics.quench_time_coef)
_radius = njit(cache=True)(physics.radius_scalar)
_start = njit(cache=True)(physics.start_time)
_in_time = njit(cache=True)(physics.in_time)

#: The built-in objectives the kernel prices (objective code -> mode); others use the
#: vectorised labelling.
MODES = {0: 1, 1: 2}
MAKESPAN_CODE = 2

#: Labels are processed least bound first (reduced cost plus completion bound) when a
#: completion bound is given, else in time order.
BEST_FIRST = True

#: Labels that may still lead to a reduced cost of ``KEEP`` times the least one found so far
#: are kept (and extended): more columns than the minimum alone, the minimum exact.
KEEP = 1.0

#: Pops between two looks at the clock.
POPS = 20_000

# state slots (int64 array ``st``): labels stored, heap size, pops done
_N, _HEAP, _POPS = 0, 1, 2


@njit(cache=True)
def _subset(a: Any, b: Any, W: int) -> bool:  # pragma: no cover - compiled
    for w in range(W):
        if a[w] & ~b[w]:
            return False
    return True


@njit(cache=True)
def _dominated(mem: Any, j: int, t: float, c: float, head: Any, nxt: Any, L_mem: Any,
               L_t: Any, L_c: Any, W: int) -> bool:  # pragma: no cover - compiled
    p = head[j]
    while p >= 0:
        if L_c[p] <= c and L_t[p] <= t and _subset(L_mem[p], mem, W):
            return True
        p = nxt[p]
    return False


@njit(cache=True)
def _heap_push(hk: Any, hv: Any, n: int, key: float, val: int) -> int:  # pragma: no cover
    x = n
    hk[x] = key
    hv[x] = val
    while x > 0:
        p = (x - 1) >> 1
        if hk[p] <= hk[x]:
            break
        hk[p], hk[x] = hk[x], hk[p]
        hv[p], hv[x] = hv[x], hv[p]
        x = p
    return n + 1


@njit(cache=True)
def _heap_pop(hk: Any, hv: Any, n: int) -> int:  # pragma: no cover - compiled
    top = hv[0]
    n -= 1
    hk[0] = hk[n]
    hv[0] = hv[n]
    x = 0
    while True:
        a = 2 * x + 1
        if a >= n:
            break
        b = a + 1
        m = b if b < n and hk[b] < hk[a] else a
        if hk[x] <= hk[m]:
            break
        hk[m], hk[x] = hk[x], hk[m]
        hv[m], hv[x] = hv[x], hv[m]
        x = m
    return top


@njit(cache=True)
def _run(st: Any, best: Any, L_mem: Any, L_last: Any, L_parent: Any, L_t: Any, L_c: Any,
         hk: Any, hv: Any, head: Any, nxt: Any, cand: Any, travel: Any,
         travel0: Any, t0: Any, dl: Any, r0: Any, spread: Any, rc: Any, coef: Any, q: float,
         price: Any, ng: Any, mode: int, H: Any, use_h: bool, delta: float, G: int,
         max_pops: int, best_first: bool, keep: float) -> int:  # pragma: no cover - compiled
    """Label setting from the state in the arrays; 0 done, 1 paused (pops), 2 storage full."""
    W = L_mem.shape[1]
    cap = L_t.shape[0]
    n, hn, pops = st[_N], st[_HEAP], 0
    mem = np.empty(W, dtype=np.int64)
    status = 0
    while hn > 0:
        if pops >= max_pops:
            status = 1
            break
        # room for every extension of the next label
        if n + cand.shape[0] > cap:
            status = 2
            break
        if best_first and hk[0] > keep * best[0] + 1e-9:
            hn = 0  # no label left can lead below the least reduced cost found
            break
        x = _heap_pop(hk, hv, hn)
        hn -= 1
        pops += 1
        j = L_last[x]
        t = L_t[x]
        c = L_c[x]
        if j >= 0:
            if _dominated(L_mem[x], j, t, c, head, nxt, L_mem, L_t, L_c, W):
                continue
            nxt[x] = head[j]
            head[j] = x
        for a in range(cand.shape[0]):
            k = cand[a]
            w, b = k >> 6, np.int64(1) << (k & 63)
            if L_mem[x, w] & b:
                continue
            fly = travel0[k] if j < 0 else travel[j, k]
            ts = _start(t + fly, t0[k])
            if not _in_time(ts, dl[k]):
                continue
            r = _radius(r0[k], spread[k], t0[k], ts)
            tn = ts + _quench(r, rc[k], coef[k], q, spread[k])
            if mode == 0:
                cn = c - price[k]
            elif mode == 1:
                cn = c + math.pi * r * r - price[k]
            elif mode == 2:
                cn = c + ts - price[k]
            elif mode == 3:
                cn = c + tn - price[k]
            else:
                cn = c + (tn - t) - price[k]
            key = tn
            if use_h:
                g = int(math.floor(tn / delta))
                if g > G + 1:
                    g = G + 1
                if cn + H[g, k] > keep * best[0] + 1e-9:
                    continue
                if best_first:
                    key = cn + H[g, k]
            for v in range(W):
                mem[v] = L_mem[x, v] & ng[k, v]
            mem[w] |= b
            if _dominated(mem, k, tn, cn, head, nxt, L_mem, L_t, L_c, W):
                continue
            L_mem[n] = mem
            L_last[n] = k
            L_parent[n] = x
            L_t[n] = tn
            L_c[n] = cn
            nxt[n] = -1
            hn = _heap_push(hk, hv, hn, key, n)
            n += 1
            if cn < best[0]:
                best[0] = cn
    st[_N], st[_HEAP], st[_POPS] = n, hn, st[_POPS] + pops
    return status


def _grow(arrays: list[npt.NDArray[Any]], size: int) -> list[npt.NDArray[Any]]:
    out = []
    for a in arrays:
        b = np.empty((size, *a.shape[1:]), dtype=a.dtype)
        b[:len(a)] = a
        out.append(b)
    return out


def mode_of(prep: Prepared, count_only: bool, priced: bool) -> int | None:
    """The kernel's mode for this pricing, or ``None`` when it cannot price it."""
    if count_only:
        return 0
    code = prep.obj.code
    if prep.obj.additive:
        return MODES.get(code)
    return 4 if priced and code == MAKESPAN_CODE else None


def price(prep: Prepared, i: int, prices: npt.NDArray[np.float64], ng: fireset.Sets,
          budget: Budget, cap: int, mode: int, H: npt.NDArray[np.float64] | None,
          delta: float, G: int, per_layer: int, max_routes: int,
          stats: dict[str, int] | None = None) -> tuple[float, list[tuple[tuple[int, ...], float]]] | None:
    """Min reduced cost over ng-routes of UAV ``i`` and the best elementary-or-not routes.

    The contract of :func:`exact.labelling._price` with ``with_rc``: ``(minimum,
    [(route, reduced cost)])`` with at most ``per_layer`` routes per length and
    ``max_routes`` in all, or ``None`` when more than ``cap`` labels are stored or
    the budget runs out.
    """
    nf = prep.nf
    W = fireset.words(nf)
    cand = np.flatnonzero(prep.allowed[i]).astype(np.int64)
    inst = prep.instance
    q = float(inst.quench_rate[i])
    spread = np.ascontiguousarray(prep.spread, dtype=np.float64)
    rc = np.asarray(physics.critical_radius(q, spread), dtype=np.float64)
    coef = np.where(spread > 0, rc / np.where(spread > 0, spread, 1.0), np.inf)
    size = min(1 << 14, cap + len(cand))
    L_mem = np.zeros((size, W), dtype=np.int64)
    L_last = np.full(size, -1, dtype=np.int64)
    L_parent = np.full(size, -1, dtype=np.int64)
    L_t = np.zeros(size)
    L_c = np.zeros(size)
    hk = np.zeros(size)
    hv = np.zeros(size, dtype=np.int64)
    nxt = np.full(size, -1, dtype=np.int64)
    head = np.full(nf, -1, dtype=np.int64)
    L_t[0] = float(prep.origin_t[i])
    hk[0], hv[0] = (-math.inf if BEST_FIRST and H is not None else L_t[0]), 0
    st = np.array([1, 1, 0], dtype=np.int64)
    best = np.zeros(1)
    use_h = H is not None
    Hm = np.zeros((1, 1)) if H is None else np.ascontiguousarray(H, dtype=np.float64)
    travel = np.ascontiguousarray(prep.travel[i], dtype=np.float64)
    travel0 = np.ascontiguousarray(prep.travel0[i], dtype=np.float64)
    dl = np.ascontiguousarray(prep.deadline[i], dtype=np.float64)
    t0 = np.ascontiguousarray(prep.t0, dtype=np.float64)
    r0 = np.ascontiguousarray(prep.radius, dtype=np.float64)
    prices = np.ascontiguousarray(prices, dtype=np.float64)
    ng = np.ascontiguousarray(ng, dtype=np.int64)
    while True:
        status = _run(st, best, L_mem, L_last, L_parent, L_t, L_c, hk, hv, head, nxt,
                      cand, travel, travel0, t0, dl, r0, spread, rc, coef, q, prices, ng, mode,
                      Hm, use_h, float(delta), int(G), POPS, BEST_FIRST and use_h, KEEP)
        if status == 0:
            break
        if budget.expired(0.2):
            return None
        if status == 2:
            if size >= cap + len(cand):
                return None  # more than ``cap`` labels: no valid minimum
            size = min(2 * size, cap + len(cand))
            L_mem, L_last, L_parent, L_t, L_c, hk, hv, nxt = _grow(
                [L_mem, L_last, L_parent, L_t, L_c, hk, hv, nxt], size)
    n = int(st[_N])
    if stats is not None:
        stats["labels"] = stats.get("labels", 0) + n
        stats["pops"] = stats.get("pops", 0) + int(st[_POPS])
    return float(best[0]), _routes(L_last[:n], L_parent[:n], L_c[:n], per_layer, max_routes)


def _routes(last: npt.NDArray[np.int64], parent: npt.NDArray[np.int64],
            c: npt.NDArray[np.float64], per_layer: int, max_routes: int
            ) -> list[tuple[tuple[int, ...], float]]:
    """The labels of negative reduced cost, least first, as routes: ``per_layer`` per length.

    A label's ancestors are its route's prefixes (their reduced costs are the
    ancestors' own); those of negative reduced cost are taken too, so that the
    columns span several lengths (the restricted master's heuristics pack them).
    """
    neg = np.flatnonzero(c < -1e-9)
    if not neg.size:
        return []
    neg = neg[np.argsort(c[neg], kind="stable")]
    out: dict[tuple[int, ...], float] = {}
    per_len: dict[int, int] = {}
    for x in neg[: 4 * max_routes]:
        seq = _trace(last, parent, int(x))
        y = int(x)
        for n in range(len(seq), 0, -1):
            pre = seq[:n]
            if c[y] < -1e-9 and pre not in out and per_len.get(n, 0) < per_layer:
                per_len[n] = per_len.get(n, 0) + 1
                out[pre] = float(c[y])
                if len(out) >= max_routes:
                    return list(out.items())
            y = int(parent[y])
    return list(out.items())


def _trace(last: npt.NDArray[np.int64], parent: npt.NDArray[np.int64], x: int) -> tuple[int, ...]:
    seq = []
    while x > 0:
        seq.append(int(last[x]))
        x = int(parent[x])
    return tuple(reversed(seq))


__all__ = ["MODES", "POPS", "mode_of", "price"]
