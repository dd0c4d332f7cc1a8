"""Fire-remembering Lagrangian bounds on the time network: walks that never go straight back to the fire they left.

The network of :mod:`exact.time_network` lets a relaxed walk repeat fires; the
cheapest repeats are immediate 2-cycles ``a -> b -> a`` (a fire close to
another, re-entered at a later tick). Here each node *remembers the fire it
was entered from*: a walk may leave node ``(i, b, t)``, entered from fire
``a``, to any fire but ``a``. The remembering network is never built: as in
the 2-cycle elimination of q-routes, a dynamic program keeps per node its
best value, the fire that value came from (the predecessor going forward, the
successor going backward) and the best value coming from any *other* fire,
which is all an arc needs (:func:`memory_paths`).

**Validity.** A plan's canonical walks (:mod:`exact.time_network`) enter every
fire at most once, so they have no 2-cycle and are walks of the remembering
network, at the same relaxed costs. Every bound and pruning test of the plain
network therefore holds with these least reduced costs, which are never below
the plain ones: the Lagrangian bound ``L`` is at least the plain one at the
same multipliers, and more arcs are removed.

At the plain network's LP duals the least remembering walks are usually those
of the plain network already (they need no 2-cycle); the gain comes from
multipliers fitted to the remembering network, found by projected subgradient
ascent on ``L`` (:func:`memory_multipliers`). Any non-negative multipliers
give a valid bound, so the ascent may stop at any iteration.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterator
from typing import Any

import numpy as np
import numpy.typing as npt

IntArray = npt.NDArray[np.int64]
FloatArray = npt.NDArray[np.float64]

#: Subgradient iterations per level of a levelled build and the share of the time left they
#: may take (:func:`memory_multipliers`, :func:`memory_seconds`); the ``first`` ascent of a
#: level, which replaces its LP, gets more.
MEMORY_ITERATIONS = 60
MEMORY_SHARE = 0.15
FIRST_ITERATIONS = 150
FIRST_SHARE = 0.4

#: the label of "the walk stops here" in the backward pass (never a fire, never the origin's -1)
_STOP = -3
#: the label of an empty slot (never equal to any other label)
_NONE = -2


def _windows(key: IntArray) -> Iterator[IntArray]:
    """Arc indices grouped by ``key``, in increasing key order."""
    order = np.argsort(key, kind="stable")
    k = key[order]
    lo = 0
    for hi in np.searchsorted(k, np.unique(k), side="right").tolist():
        yield order[lo:hi]
        lo = hi


def _best_two(n: int, idx: IntArray, val: FloatArray, lab: IntArray,
              arc: IntArray) -> tuple[FloatArray, IntArray, IntArray, FloatArray, IntArray]:
    """Per target ``0..n-1``: the least value, its label and arc, the least value of another label and its arc."""
    b1 = np.full(n, np.inf)
    l1 = np.full(n, _NONE, dtype=np.int64)
    e1 = np.full(n, -1, dtype=np.int64)
    b2 = np.full(n, np.inf)
    e2 = np.full(n, -1, dtype=np.int64)
    o = np.lexsort((val, idx))
    i_s, v_s, l_s, a_s = idx[o], val[o], lab[o], arc[o]
    first = np.r_[True, i_s[1:] != i_s[:-1]]
    b1[i_s[first]], l1[i_s[first]], e1[i_s[first]] = v_s[first], l_s[first], a_s[first]
    other = l_s != l1[i_s]
    i_o, v_o, a_o = i_s[other], v_s[other], a_s[other]
    if i_o.size:
        f2 = np.r_[True, i_o[1:] != i_o[:-1]]
        b2[i_o[f2]], e2[i_o[f2]] = v_o[f2], a_o[f2]
    return b1, l1, e1, b2, e2


class _Structure:
    """What the passes over one network share, whatever the multipliers: arcs grouped in windows."""

    def __init__(self, net: Any):
        self.net = net
        self.fire = net.arc_fire()
        self.real = net.arc_tail >= 0
        self.tail = np.maximum(net.arc_tail, 0)
        self.head = net.arc_head
        self.came = np.where(self.real, net.node_fire[self.tail], -1)  # fire left (-1: origin)
        head_tick = net.node_tick[self.head]
        tail_tick = np.where(self.real, net.node_tick[self.tail], -1)
        # ticks advance by >= w along every arc (exact.time_network): windows of w ticks
        w = int((head_tick[self.real] - tail_tick[self.real]).min()) if self.real.any() else 1
        if w < 1:
            raise ValueError("time network is not acyclic")
        # forward: every arc into a node lies in the window of the node's tick
        self.fwd = [(es, *np.unique(self.head[es], return_inverse=True))
                    for es in _windows(head_tick // w)]
        self.bwd = []
        for es in _windows(-np.where(self.real, tail_tick // w, -1)):
            es = es[self.real[es]]
            if es.size:
                self.bwd.append((es, *np.unique(self.tail[es], return_inverse=True)))


class _Passes:
    """The forward and backward remembering passes of one network at one set of multipliers."""

    def __init__(self, st: _Structure, lam: FloatArray, mu: float, forward: bool = True):
        net = st.net
        n_nodes = int(net.node_uav.size)
        self.fire, self.real, self.tail, self.head, self.came = (st.fire, st.real, st.tail,
                                                                 st.head, st.came)
        self.rc = net.arc_cost - (mu - lam[self.fire])
        if forward:
            self.f1 = np.full(n_nodes, np.inf)
            self.p1 = np.full(n_nodes, _NONE, dtype=np.int64)
            self.f2 = np.full(n_nodes, np.inf)
            for es, uh, inv in st.fwd:
                pre = np.where(self.real[es], self.prefix(self.tail[es], self.fire[es]), 0.0)
                b1, l1, _, b2, _ = _best_two(uh.size, inv, pre + self.rc[es], self.came[es], es)
                self.f1[uh], self.p1[uh], self.f2[uh] = b1, l1, b2
        self.g1 = np.zeros(n_nodes)
        self.s1 = np.full(n_nodes, _STOP, dtype=np.int64)
        self.g2 = np.full(n_nodes, np.inf)
        self.a1 = np.full(n_nodes, -1, dtype=np.int64)
        self.a2 = np.full(n_nodes, -1, dtype=np.int64)
        for es, uu, inv in st.bwd:
            val = self.rc[es] + self.suffix(self.head[es], self.came[es])
            n = uu.size
            stop = np.arange(n)  # stopping at the node: value 0
            b1, l1, e1, b2, e2 = _best_two(
                n, np.r_[inv, stop], np.r_[val, np.zeros(n)],
                np.r_[self.fire[es], np.full(n, _STOP)], np.r_[es, np.full(n, -1)])
            self.g1[uu], self.s1[uu], self.a1[uu], self.g2[uu], self.a2[uu] = b1, l1, e1, b2, e2

    def prefix(self, nodes: IntArray, to_fire: IntArray) -> FloatArray:
        """Least reduced cost of a walk to ``nodes`` not entered from ``to_fire``."""
        return np.where(self.p1[nodes] != to_fire, self.f1[nodes], self.f2[nodes])

    def suffix(self, nodes: IntArray, from_fire: IntArray) -> FloatArray:
        """Least reduced cost of the rest of a walk after ``nodes`` not going on to ``from_fire``."""
        return np.where(self.s1[nodes] != from_fire, self.g1[nodes], self.g2[nodes])

    def next_arc(self, node: int, came: int) -> int:
        """The arc a least walk takes after ``node`` entered from fire ``came`` (``-1``: it stops)."""
        return int(self.a1[node] if self.s1[node] != came else self.a2[node])


def memory_paths(net: Any, lam: FloatArray, mu: float, m: int, k_goal: int,
                 want_g: bool = False) -> tuple[float, FloatArray, FloatArray]:
    """``exact.time_network._reduced_paths`` over the remembering network.

    Returns the Lagrangian bound ``L``, per UAV the least reduced cost ``sp_i``
    of a walk (the empty one included) and per arc the least reduced cost of a
    walk through it (with ``want_g``: per node the least reduced cost of a walk
    after it, from whichever fire it was entered).
    """
    p = _Passes(_Structure(net), lam, mu, forward=not want_g)
    src = ~p.real
    sp = np.zeros(m)
    np.minimum.at(sp, net.arc_uav[src], p.rc[src] + p.g1[p.head[src]])
    L = mu * k_goal - float(lam.sum()) + float(sp.sum())
    if want_g:
        return L, sp, p.g1
    pre = np.where(p.real, p.prefix(p.tail, p.fire), 0.0)
    return L, sp, pre + p.rc + p.suffix(p.head, p.came)


def _least_walks(st: _Structure, lam: FloatArray, mu: float,
                 m: int) -> tuple[FloatArray, FloatArray, int]:
    """Per UAV the least reduced cost of a remembering walk; how often they enter each fire; their arcs."""
    net = st.net
    p = _Passes(st, lam, mu, forward=False)
    src = np.flatnonzero(~p.real)
    val = p.rc[src] + p.g1[p.head[src]]
    sp = np.zeros(m)
    counts = np.zeros(lam.size)
    arcs = 0
    for i in range(m):
        mine = np.flatnonzero(net.arc_uav[src] == i)
        if not mine.size or val[mine].min() >= 0.0:
            continue
        j = int(mine[np.argmin(val[mine])])
        sp[i] = float(val[j])
        e = int(src[j])
        while e >= 0:
            counts[p.fire[e]] += 1.0
            arcs += 1
            e = p.next_arc(int(p.head[e]), int(p.came[e]))
    return sp, counts, arcs


def memory_multipliers(net: Any, m: int, k_goal: int, start: tuple[FloatArray, float],
                       target: float, time_limit: float,
                       first: bool = False) -> tuple[FloatArray, float, float]:
    """Multipliers raising the remembering bound, by projected subgradient ascent.

    Starts from ``start`` (e.g. the plain network's LP duals); a step is the
    Polyak step towards ``target`` (a cutoff: the bound is only of use below
    it), halved after 10 iterations without a better bound. Returns the best
    ``(lambda, mu, L)`` seen (at least the start's bound): any non-negative
    multipliers give a valid bound, so the ascent stops at ``iterations`` or
    ``time_limit`` seconds without harm.
    """
    stop = time.perf_counter() + max(0.0, time_limit)
    lam, mu = np.maximum(0.0, np.asarray(start[0], dtype=float)), max(0.0, float(start[1]))
    best = (lam.copy(), mu, -math.inf)
    theta, stale = 1.0, 0
    st = _Structure(net)
    for _ in range(FIRST_ITERATIONS if first else MEMORY_ITERATIONS):
        sp, counts, arcs = _least_walks(st, lam, mu, m)
        L = mu * k_goal - float(lam.sum()) + float(sp.sum())
        if L > best[2] + 1e-9 * max(1.0, abs(L)):
            best, stale = (lam.copy(), mu, L), 0
        else:
            stale += 1
            if stale >= 10:
                theta, stale = 0.5 * theta, 0
        if L >= target or time.perf_counter() > stop:
            break
        d_lam = counts - 1.0
        d_lam[(lam <= 0.0) & (d_lam < 0.0)] = 0.0
        d_mu = float(k_goal - arcs)
        if mu <= 0.0 and d_mu < 0.0:
            d_mu = 0.0
        norm = float(d_lam @ d_lam) + d_mu * d_mu
        if norm == 0.0:
            break  # the least walks form a plan of count k_goal: L is their cost
        step = theta * (target - L) / norm
        lam = np.maximum(0.0, lam + step * d_lam)
        mu = max(0.0, mu + step * d_mu)
    return best


def memory_seconds(time_limit: float | None, first: bool = False) -> float:
    """Seconds the ascent of one level may take, of ``time_limit`` left (``None``: no limit)."""
    if time_limit is None:
        return 60.0 if first else 10.0
    return (FIRST_SHARE if first else MEMORY_SHARE) * time_limit
