"""Time-expanded network relaxation with Lagrangian reduced-cost pruning (guides ``milp`` and ``cpsat``).

Per UAV ``i`` a node ``(i, b, t)`` means "fire ``b`` is started at a time
``>= t * D``" (``D`` the network resolution, seconds per tick). From the origin
an arc enters ``(i, b, floor(e_ib / D))``; from a node ``(i, a, t_a)`` an arc
enters ``(i, b, t_b)`` with

``s_a = max(t_a D, t0_a)``, ``st_b = max(s_a + g_ia(s_a) + tau_iab, t0_b)``,
``t_b = floor(st_b / D)``,

kept only when ``st_b < deadline_ib``. Its cost is the figure of ``b`` at
``st_b`` (area or start). A walk in this network is a *relaxed route*: fires
may repeat and every start is rounded down before the next transition.

**Validity.** Map a real route to the walk that follows the same fires from
the origin. By induction its ticks satisfy ``t_b D <= st_b <=`` the true start
of ``b`` (the transition is monotone in the start because the quench time
grows with it, and ``floor`` only lowers), so every arc it uses exists (a
truly startable fire is also startable in the relaxation) and every arc cost
is at most the fire's true figure. Hence the walk costs at most the plan's
figure, and a plan with figure ``<= cutoff`` maps to walks whose arcs all
survive the two prunings below.

**Pruning while building.** With ``base`` the sum of the ``k`` smallest
per-fire minimum costs (a plan mitigating at least ``k`` fires pays at least
``base``) and ``excess = cost - (the fire's minimum cost) >= 0``, a walk
prefix whose excess exceeds ``cutoff - base`` cannot be part of a plan within
the cutoff; the builder keeps, per node, the least excess of a prefix reaching
it and drops such arcs. Nodes are expanded in tick order, in batches of ``w``
ticks, ``w`` the least quench time in ticks: every arc advances at least ``w``
ticks (checked), so no node of a batch can still be reached from another.

**Lagrangian pruning.** Dualise "each fire at most once" (``lambda_b >= 0``)
and "at least ``k`` fires" (``mu >= 0``). For *any* such multipliers every
plan of count ``>= k`` satisfies

``figure >= mu k - sum_b lambda_b + sum_i rc(walk_i)``,
``rc(arc into b) = cost - (mu - lambda_b)``,

and ``rc(walk_i) >= sp_i``, the least reduced cost of a walk of UAV ``i``
(the empty walk included). The multipliers are taken from the duals of the
network's LP relaxation (HiGHS through scipy), but the bound itself is
recomputed here by dynamic programming over the acyclic network, so its
validity does not depend on the LP's numerics. With ``f`` and ``g`` the
least reduced costs of a walk up to and from a node, an arc ``u -> v`` of UAV
``i`` whose ``L - sp_i + f(u) + rc + g(v)`` exceeds the cutoff lies on no walk
of a plan within the cutoff and is removed (reduced-cost fixing).

**Levels.** A large network is not built whole (:func:`pruned_network`): a
coarse one is built and bounded first, and its multipliers and suffix bounds
(:class:`Guide`) prune a finer one while it is built (:func:`build_network`);
the finer levels may be built for guessed cutoffs, and the network records
the cutoff whose plans it holds. :func:`exact.network_plans.plan_windows` reads off the legs,
start windows and figure caps of the plans within a cutoff (used by ``milp``),
and :func:`exact.network_plans.walk_routes` a heuristic plan (used by ``cpsat``).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace

import numpy as np
import numpy.typing as npt

from instances import physics

from .network_memory import memory_multipliers, memory_paths, memory_seconds
from .problem import Prepared

IntArray = npt.NDArray[np.int64]
FloatArray = npt.NDArray[np.float64]

#: Relative and absolute margins of the pruning tests (float safety; the tests
#: only ever keep more arcs than exact arithmetic would).
REL_MARGIN = 1e-7
ABS_MARGIN = 1e-6


@dataclass(frozen=True)
class TimeNetwork:
    """A (pruned) time-expanded network; arc arrays are aligned.

    Attributes
    ----------
    resolution
        Seconds per tick ``D``.
    arc_uav, arc_tail, arc_head
        UAV, tail node (``-1``: the UAV's origin) and head node of each arc.
    arc_start
        Relaxed start ``st`` (s) of the head fire on that arc (``<=`` its true start).
    arc_cost
        Figure of the head fire at ``arc_start`` (``<=`` its true figure).
    node_uav, node_fire, node_tick
        Per node: UAV, local fire index and tick.
    built_arcs
        Arcs before the Lagrangian pruning.
    lagrangian_bound
        The bound ``L`` on the figure of every plan of count ``>= k`` (without
        the locked fires' contribution), or ``None`` if the LP was not solved.
    multipliers
        ``(lambda, mu)`` behind ``lagrangian_bound`` (reused by later prunings).
    cutoff
        The cutoff the network holds every plan within (``None``: the one it was
        built for; :func:`pruned_network` may build for a lower, guessed one).
    memory
        Whether its bound and prunings use the fire-remembering walks of
        :mod:`exact.network_memory` (no immediate return to the fire left).
    """

    resolution: float
    arc_uav: IntArray
    arc_tail: IntArray
    arc_head: IntArray
    arc_start: FloatArray
    arc_cost: FloatArray
    node_uav: IntArray
    node_fire: IntArray
    node_tick: IntArray
    built_arcs: int
    lagrangian_bound: float | None
    multipliers: tuple[FloatArray, float] | None = None
    cutoff: float | None = None
    memory: bool = False

    @property
    def n_arcs(self) -> int:
        """Number of arcs."""
        return int(self.arc_uav.size)

    def arc_fire(self) -> IntArray:
        """Local fire index entered by each arc."""
        return self.node_fire[self.arc_head]

    def arc_from_fire(self) -> IntArray:
        """Local fire index left by each arc (``-1`` from the origin)."""
        out = np.full(self.n_arcs, -1, dtype=np.int64)
        real = self.arc_tail >= 0
        out[real] = self.node_fire[self.arc_tail[real]]
        return out


def _suffix(guide: Guide, uav: int, fires: IntArray, ticks: IntArray, res: float) -> FloatArray:
    """:meth:`Guide.suffix_bound` for arrays of (fire, fine tick) of one UAV."""
    out = np.empty(fires.shape, dtype=float)
    for b in np.unique(fires).tolist():
        sel = fires == b
        out[sel] = guide.suffix_bound(uav, int(b), ticks[sel], res)
    return out


def _costs(prep: Prepared, fires: IntArray, starts: FloatArray) -> FloatArray:
    if prep.objective == "area":
        return np.asarray(prep.area(fires, starts), dtype=float)
    return np.asarray(starts, dtype=float)  # sum_start


@dataclass(frozen=True)
class Guide:
    """Lagrangian information of a coarser network that prunes a finer one while it is built.

    Attributes
    ----------
    resolution
        Seconds per tick ``D_c`` of the coarse network.
    lam, mu
        Its multipliers (reused by the fine network's reduced costs).
    bound
        ``L_c = mu k - sum lam + sum_i sp_i`` with those multipliers.
    sp
        Per UAV the least reduced cost of a coarse walk (the empty one included).
    ticks, gmin
        Per ``(uav, fire)``: the sorted ticks of the coarse nodes of that fire and
        the running minimum, over those ticks, of the least reduced cost of a
        coarse walk *after* the node (``g``).
    cutoff
        The cutoff the coarse network was built and pruned for; a guide is only
        valid for finer networks of cutoffs at most this one.
    """

    resolution: float
    lam: FloatArray
    mu: float
    bound: float
    sp: FloatArray
    ticks: dict[tuple[int, int], IntArray]
    gmin: dict[tuple[int, int], FloatArray]
    cutoff: float

    def suffix_bound(self, uav: int, fire: int, fine_ticks: IntArray, fine_res: float) -> FloatArray:
        """A lower bound on the reduced cost of the rest of a walk after fine nodes.

        A plan's coarse walk reaches ``fire`` at a coarse tick at most
        ``floor(st / D_c)``, ``st < (t + 1) D`` its fine relaxed start (the
        coarse transitions start from earlier times), and its coarse suffix
        costs at most its fine one; so the least ``g`` over the coarse nodes of
        the fire up to that tick is a lower bound (``inf``: no coarse node, no
        plan within the cutoff reaches the fine node).
        """
        key = (uav, fire)
        out = np.full(fine_ticks.shape, np.inf)
        if key not in self.ticks:
            return out
        top = np.floor((fine_ticks + 1) * fine_res / self.resolution + 1e-9).astype(np.int64)
        pos = np.searchsorted(self.ticks[key], top, side="right") - 1
        ok = pos >= 0
        out[ok] = self.gmin[key][pos[ok]]
        return out


def make_guide(net: TimeNetwork, prep: Prepared, cutoff: float, k_goal: int) -> Guide | None:
    """The :class:`Guide` of a network with multipliers, built and pruned for ``cutoff``."""
    if net.multipliers is None:
        return None
    lam, mu = net.multipliers
    L, sp_i, g = _paths(net, prep, lam, mu, k_goal, want_g=True)
    ticks: dict[tuple[int, int], IntArray] = {}
    gmin: dict[tuple[int, int], FloatArray] = {}
    order = np.lexsort((net.node_tick, net.node_fire, net.node_uav))
    u, f, t, gv = net.node_uav[order], net.node_fire[order], net.node_tick[order], g[order]
    cuts = np.flatnonzero(np.diff(u * (prep.nf + 1) + f)) + 1
    for lo, hi in zip(np.r_[0, cuts], np.r_[cuts, order.size], strict=True):
        if hi <= lo:
            continue
        key = (int(u[lo]), int(f[lo]))
        ticks[key] = t[lo:hi].copy()
        gmin[key] = np.minimum.accumulate(gv[lo:hi])
    return Guide(resolution=net.resolution, lam=lam, mu=float(mu), bound=L, sp=sp_i,
                 ticks=ticks, gmin=gmin, cutoff=cutoff)


def build_network(prep: Prepared, resolution: float, cutoff: float, k_goal: int,
                  max_arcs: int, time_limit: float | None = None,
                  guide: Guide | None = None) -> TimeNetwork | None:
    """Build the network pruned by the cutoff (see the module docstring).

    Parameters
    ----------
    prep
        The prepared problem (objective ``area`` or ``sum_start``).
    resolution
        Seconds per tick.
    cutoff
        Figure of an incumbent (free fires only, locked contribution excluded).
    k_goal
        Free fires every plan of interest mitigates.
    max_arcs
        Give up (return ``None``) beyond this many arcs.
    time_limit
        Give up (return ``None``) after this many seconds.
    guide
        Optional coarser network's Lagrangian information (:func:`make_guide`,
        built for a cutoff at least ``cutoff``): an arc is also dropped when
        ``L_c - sp_i + f + rc + G > cutoff``, ``f`` the least reduced cost of
        a fine prefix to its tail, ``rc`` its own and ``G`` the guide's lower
        bound on the rest of the walk (:meth:`Guide.suffix_bound`): by the
        argument of the module docstring every plan within the cutoff then
        satisfies the opposite inequality on its walk's arcs.

    Returns
    -------
    TimeNetwork or None
        ``None`` when too large or too slow, or when a transition does not
        advance the tick (the network would not be acyclic).
    """
    stop = math.inf if time_limit is None else time.perf_counter() + max(0.0, time_limit)
    if prep.objective not in ("area", "sum_start"):
        raise ValueError("the time network models the area and sum_start objectives")
    D = float(resolution)
    m, nf = prep.m, prep.nf
    fires = np.arange(nf)
    first_tick = np.floor(prep.earliest / D - 1e-9).astype(np.int64)
    first_cost = np.where(prep.allowed, _costs(prep, np.broadcast_to(fires, (m, nf)),
                                               physics.start_times(prep.earliest, prep.t0[None, :])), np.inf)
    cmin = first_cost.min(axis=0)  # least cost of each fire over every UAV and route
    finite = np.sort(cmin[np.isfinite(cmin)])
    if k_goal > finite.size:
        k_goal = finite.size
    slack = cutoff - float(finite[:k_goal].sum()) + ABS_MARGIN + REL_MARGIN * abs(cutoff)
    if guide is not None:
        if cutoff > guide.cutoff + ABS_MARGIN + REL_MARGIN * abs(cutoff):
            raise ValueError("a guide only prunes for cutoffs up to its own")
        # a walk of UAV i within the cutoff has reduced cost <= cutoff - L_c + sp_i
        room = cutoff - guide.bound + guide.sp + ABS_MARGIN + REL_MARGIN * abs(cutoff)
    else:
        room = np.full(m, np.inf)
    n_uav: list[IntArray] = []
    n_fire: list[IntArray] = []
    n_tick: list[IntArray] = []
    a_uav: list[IntArray] = []
    a_tail: list[IntArray] = []
    a_head: list[IntArray] = []
    a_start: list[FloatArray] = []
    a_cost: list[FloatArray] = []
    n_nodes = n_arcs = 0
    for i in range(m):
        ok_i = prep.allowed[i]
        if not ok_i.any():
            continue
        # every transition advances at least `w` ticks (quench time at the earliest start)
        s_min = physics.start_times(prep.earliest[i, ok_i] - D, prep.t0[ok_i])
        q_min = float(np.min(prep.quench(i, fires[ok_i], s_min)))
        w = int(math.floor(q_min / D - 1e-9))
        if w < 1:
            return None  # a transition within one tick: not acyclic at this resolution
        index: dict[tuple[int, int], int] = {}  # (fire, tick) -> node id (global)
        fire_l: list[int] = []
        tick_l: list[int] = []
        best_l: list[float] = []
        rcf_l: list[float] = []  # least reduced cost of a prefix reaching the node (guide)
        bs = fires[ok_i]
        ex0 = first_cost[i, bs] - cmin[bs]
        sel = ex0 <= slack
        if guide is not None:
            rc0 = first_cost[i, bs] - (guide.mu - guide.lam[bs])
            sel &= rc0 + _suffix(guide, i, bs, first_tick[i, bs], D) <= room[i]
        else:
            rc0 = np.zeros(bs.size)
        bs, ex0, rc0 = bs[sel], ex0[sel], rc0[sel]
        for b, ex, rf in zip(bs.tolist(), ex0.tolist(), rc0.tolist(), strict=True):
            index[(b, int(first_tick[i, b]))] = n_nodes + len(fire_l)
            fire_l.append(b)
            tick_l.append(int(first_tick[i, b]))
            best_l.append(ex)
            rcf_l.append(rf)
        a_uav.append(np.full(bs.size, i, dtype=np.int64))
        a_tail.append(np.full(bs.size, -1, dtype=np.int64))
        a_head.append(np.arange(n_nodes, n_nodes + bs.size, dtype=np.int64))
        a_start.append(physics.start_times(prep.earliest[i, bs], prep.t0[bs]))
        a_cost.append(first_cost[i, bs].astype(float))
        n_arcs += bs.size
        pending = list(range(len(fire_l)))
        while pending:
            ticks = np.asarray([tick_l[v] for v in pending])
            # nodes below min tick + w cannot be improved by any unexpanded node: a final batch
            now = ticks < ticks.min() + w
            batch = np.asarray(pending)[now]
            pending = [v for v, keep in zip(pending, now.tolist(), strict=True) if not keep]
            ta = ticks[now]
            a = np.asarray([fire_l[v] for v in batch])
            fu = np.asarray([best_l[v] for v in batch])
            ru = np.asarray([rcf_l[v] for v in batch])
            s0 = physics.start_times(ta * D, prep.t0[a])
            fin = s0 + np.asarray(prep.quench(i, a, s0), dtype=float)
            st = physics.start_times(fin[:, None] + prep.travel[i, a], prep.t0[None, :])
            ok = (ok_i[None, :] & physics.in_times(st, prep.deadline[i][None, :])
                  & (fires[None, :] != a[:, None]))
            rows, bcol = np.nonzero(ok)
            if not rows.size:
                continue
            stb = st[rows, bcol]
            cb = _costs(prep, bcol, stb)
            eb = fu[rows] + np.maximum(0.0, cb - cmin[bcol])  # a relaxed cost may undercut cmin
            keep = eb <= slack
            rows, bcol, stb, cb, eb = rows[keep], bcol[keep], stb[keep], cb[keep], eb[keep]
            tb = np.floor(stb / D - 1e-9).astype(np.int64)
            if guide is not None:
                rb = ru[rows] + cb - (guide.mu - guide.lam[bcol])
                keep = rb + _suffix(guide, i, bcol, tb, D) <= room[i]
                rows, bcol, stb, cb, eb, tb, rb = (rows[keep], bcol[keep], stb[keep], cb[keep],
                                                   eb[keep], tb[keep], rb[keep])
            else:
                rb = np.zeros(rows.size)
            if (tb - ta[rows] < w).any():
                return None  # float rounding broke the batch argument: do not trust the pruning
            heads = np.empty(rows.size, dtype=np.int64)
            for e, (b, t, x, rf) in enumerate(zip(bcol.tolist(), tb.tolist(), eb.tolist(),
                                                  rb.tolist(), strict=True)):
                v = index.get((b, t))
                if v is None:
                    v = index[(b, t)] = n_nodes + len(fire_l)
                    fire_l.append(b)
                    tick_l.append(t)
                    best_l.append(x)
                    rcf_l.append(rf)
                    pending.append(v - n_nodes)
                else:
                    if x < best_l[v - n_nodes]:
                        best_l[v - n_nodes] = x
                    if rf < rcf_l[v - n_nodes]:
                        rcf_l[v - n_nodes] = rf
                heads[e] = v
            a_uav.append(np.full(rows.size, i, dtype=np.int64))
            a_tail.append(n_nodes + batch[rows])
            a_head.append(heads)
            a_start.append(stb)
            a_cost.append(cb)
            n_arcs += rows.size
            if n_arcs > max_arcs or time.perf_counter() > stop:
                return None
        n_uav.append(np.full(len(fire_l), i, dtype=np.int64))
        n_fire.append(np.asarray(fire_l, dtype=np.int64))
        n_tick.append(np.asarray(tick_l, dtype=np.int64))
        n_nodes += len(fire_l)

    def ci(parts: list[IntArray]) -> IntArray:
        return np.concatenate(parts).astype(np.int64) if parts else np.zeros(0, dtype=np.int64)
    def cf(parts: list[FloatArray]) -> FloatArray:
        return np.concatenate(parts).astype(float) if parts else np.zeros(0)

    return TimeNetwork(
        resolution=D, arc_uav=ci(a_uav), arc_tail=ci(a_tail), arc_head=ci(a_head),
        arc_start=cf(a_start), arc_cost=cf(a_cost), node_uav=ci(n_uav), node_fire=ci(n_fire),
        node_tick=ci(n_tick), built_arcs=n_arcs, lagrangian_bound=None)


def _multipliers(net: TimeNetwork, prep: Prepared, k_goal: int,
                 time_limit: float | None, method: str = "highs") -> tuple[FloatArray, float] | None:
    """``(lambda, mu)`` from the duals of the network's LP relaxation (``None`` if it fails)."""
    import scipy.sparse as sp
    from scipy.optimize import linprog

    E, N, nf, m = net.n_arcs, int(net.node_uav.size), prep.nf, prep.m
    idx = np.arange(E)
    fire = net.arc_fire()
    real = net.arc_tail >= 0
    a_cover = sp.csr_matrix((np.ones(E), (fire, idx)), shape=(nf, E))
    a_count = sp.csr_matrix(-np.ones((1, E)))
    flow = (sp.csr_matrix((-np.ones(E), (net.arc_head, idx)), shape=(N, E))
            + sp.csr_matrix((np.ones(int(real.sum())), (net.arc_tail[real], idx[real])), shape=(N, E)))
    source = sp.csr_matrix((np.ones(int((~real).sum())), (net.arc_uav[~real], idx[~real])),
                           shape=(m, E))
    A = sp.vstack([a_cover, a_count, flow, source]).tocsr()
    b = np.r_[np.ones(nf), -float(k_goal), np.zeros(N), np.ones(m)]
    opts = {} if time_limit is None else {"time_limit": max(0.05, float(time_limit))}
    res = linprog(net.arc_cost, A_ub=A, b_ub=b, bounds=(0, 1), method=method, options=opts)
    if res.status != 0 or res.ineqlin is None:
        return None
    y = np.asarray(res.ineqlin.marginals, dtype=float)
    lam = np.maximum(0.0, -y[:nf])
    mu = max(0.0, -float(y[nf]))
    return lam, mu


def _reduced_paths(net: TimeNetwork, prep: Prepared, lam: FloatArray, mu: float,
                   k_goal: int, want_g: bool = False) -> tuple[float, FloatArray, FloatArray]:
    """Lagrangian bound ``L``, per-UAV least walk reduced cost ``sp_i`` and, per arc,
    the least reduced cost ``f(u) + rc + g(v)`` of a walk through it (module docstring);
    with ``want_g`` the per-node ``g`` (least reduced cost after the node) instead."""
    N = int(net.node_uav.size)
    fire = net.arc_fire()
    rc = net.arc_cost - (mu - lam[fire])
    real = net.arc_tail >= 0
    tail = np.maximum(net.arc_tail, 0)
    head_tick = net.node_tick[net.arc_head]
    tail_tick = np.where(real, net.node_tick[tail], -1)
    # ticks advance by >= w along every arc, so within a window of w ticks the heads
    # (forward) or the tails (backward) depend only on nodes of earlier windows
    w = int((head_tick[real] - tail_tick[real]).min()) if real.any() else 1
    if w < 1:
        raise ValueError("time network is not acyclic")
    win_head = head_tick // w
    win_tail = np.where(real, tail_tick // w, -1)
    f = np.full(N, np.inf)
    order = np.argsort(win_head, kind="stable")
    bounds = np.searchsorted(win_head[order], np.unique(win_head), side="right")
    lo = 0
    for hi in bounds:
        es = order[lo:hi]
        lo = hi
        fu = np.where(real[es], f[tail[es]], 0.0)
        np.minimum.at(f, net.arc_head[es], fu + rc[es])
    g = np.zeros(N)
    order = np.argsort(-win_tail, kind="stable")
    keyed = -win_tail[order]
    bounds = np.searchsorted(keyed, np.unique(keyed), side="right")
    lo = 0
    for hi in bounds:
        es = order[lo:hi]
        lo = hi
        es = es[real[es]]
        if es.size:
            np.minimum.at(g, tail[es], rc[es] + g[net.arc_head[es]])
    sp_i = np.zeros(prep.m)  # least reduced cost of a walk per UAV, the empty one (0) included
    src = ~real
    np.minimum.at(sp_i, net.arc_uav[src], rc[src] + g[net.arc_head[src]])
    L = mu * k_goal - float(lam.sum()) + float(sp_i.sum())
    if want_g:
        return L, sp_i, g
    through = np.where(real, f[tail], 0.0) + rc + g[net.arc_head]
    return L, sp_i, through


def _paths(net: TimeNetwork, prep: Prepared, lam: FloatArray, mu: float, k_goal: int,
           want_g: bool = False) -> tuple[float, FloatArray, FloatArray]:
    """:func:`_reduced_paths`, over the fire-remembering walks when ``net.memory``."""
    if net.memory:
        return memory_paths(net, lam, mu, prep.m, k_goal, want_g=want_g)
    return _reduced_paths(net, prep, lam, mu, k_goal, want_g=want_g)


def lagrangian_prune(net: TimeNetwork, prep: Prepared, cutoff: float, k_goal: int,
                     time_limit: float | None = None,
                     multipliers: tuple[FloatArray, float] | None = None,
                     memory: bool | None = None) -> TimeNetwork:
    """Remove the arcs that no plan within ``cutoff`` uses (module docstring).

    Returns the network unchanged (without a bound) when the LP fails or
    exceeds ``time_limit`` seconds. The multipliers of an already pruned
    network, or ``multipliers`` when given, are used instead of the LP's
    (any non-negative multipliers give a valid bound). ``memory``: use the fire-remembering
    walks of :mod:`exact.network_memory` (default: as the network does; the result keeps it).
    """
    net = net if memory is None else replace(net, memory=memory)
    mult = multipliers if multipliers is not None else net.multipliers
    if mult is None:
        mult = _multipliers(net, prep, k_goal, time_limit) if net.n_arcs else (np.zeros(prep.nf), 0.0)
    if mult is None:
        return net
    lam, mu = mult
    L, sp_i, through = _paths(net, prep, lam, mu, k_goal)
    keep = L - sp_i[net.arc_uav] + through <= cutoff + ABS_MARGIN + REL_MARGIN * abs(cutoff)
    # renumber the nodes still entered by a kept arc
    used = np.zeros(int(net.node_uav.size), dtype=bool)
    used[net.arc_head[keep]] = True
    new_id = np.cumsum(used) - 1
    tail = net.arc_tail[keep]
    keep_idx = np.flatnonzero(keep)
    ok_tail = (tail < 0) | used[np.maximum(tail, 0)]
    keep_idx = keep_idx[ok_tail]
    tail = net.arc_tail[keep_idx]
    return TimeNetwork(
        resolution=net.resolution, arc_uav=net.arc_uav[keep_idx],
        arc_tail=np.where(tail >= 0, new_id[np.maximum(tail, 0)], -1),
        arc_head=new_id[net.arc_head[keep_idx]], arc_start=net.arc_start[keep_idx],
        arc_cost=net.arc_cost[keep_idx], node_uav=net.node_uav[used],
        node_fire=net.node_fire[used], node_tick=net.node_tick[used],
        built_arcs=net.built_arcs, lagrangian_bound=L, multipliers=(lam, mu), memory=net.memory,
    )


#: Up to this many arcs the network is bounded by its own LP; beyond, it is built in levels.
DIRECT_LP_ARCS = 20_000

#: Resolutions (multiples of the fine one) tried for the first, coarsest level of the
#: hierarchical build (the first that can be built starts; every arc must advance a tick),
#: and the intermediate level between it and the fine network.
FIRST_LEVELS = (30.0, 20.0, 10.0)
MIDDLE_LEVEL = 5.0

#: Arcs a level of the hierarchical build may have before it is pruned (``max_arcs`` of
#: :func:`pruned_network` limits the pruned network; a guided build is pruned at once,
#: so it may be larger: about 1 s and 100 MB per million arcs).
BUILD_MAX_ARCS = 3_000_000


def _ascend(net: TimeNetwork, prep: Prepared, cutoff: float, k_goal: int,
            time_limit: float | None, first: bool = False) -> TimeNetwork:
    """``net`` pruned by remembering multipliers raised by subgradient (``first``: longer)."""
    if not net.memory or net.multipliers is None or not net.n_arcs:
        return net
    lam, mu, L = memory_multipliers(net, prep.m, k_goal, net.multipliers, cutoff,
                                    memory_seconds(time_limit, first), first=first)
    better = L > (net.lagrangian_bound if net.lagrangian_bound is not None else -math.inf) + 1e-9
    return lagrangian_prune(net, prep, cutoff, k_goal, multipliers=(lam, mu)) if better else net


def _bound_level(net: TimeNetwork, prep: Prepared, cutoff: float, k_goal: int,
                 guide: Guide | None, time_limit: float | None) -> TimeNetwork | None:
    """Prune a level by the guide's multipliers, then by those of its own LP (the better).

    With ``net.memory`` a level too large for the simplex skips its LP: :func:`_ascend` starts
    from the guide's multipliers (first level: ``lambda = 0``, ``mu`` the mean figure per fire).
    """
    best: TimeNetwork | None = None
    if guide is not None:
        best = lagrangian_prune(net, prep, cutoff, k_goal, multipliers=(guide.lam, guide.mu))
        net = best
    skip_lp = net.memory and net.n_arcs > DIRECT_LP_ARCS
    if skip_lp and best is None:
        start = (np.zeros(prep.nf), max(0.0, cutoff) / max(1, k_goal))
        best = lagrangian_prune(net, prep, cutoff, k_goal, multipliers=start)
    method = "highs" if net.n_arcs <= DIRECT_LP_ARCS else "highs-ipm"
    mult = (_multipliers(net, prep, k_goal, time_limit, method=method)
            if net.n_arcs and not skip_lp else None)
    if mult is not None:
        own = lagrangian_prune(net, prep, cutoff, k_goal, multipliers=mult)
        if best is None or (own.lagrangian_bound or -math.inf) > (best.lagrangian_bound or -math.inf):
            best = own
    return None if best is None else _ascend(best, prep, cutoff, k_goal, time_limit, skip_lp)


def pruned_network(prep: Prepared, resolution: float, cutoff: float, k_goal: int,
                   max_arcs: int, time_limit: float | None = None,
                   margins: tuple[float, float] | None = None,
                   cache: dict[str, TimeNetwork] | None = None,
                   memory: bool = False) -> TimeNetwork | None:
    """Build, bound and prune the network for every plan within ``cutoff``.

    A network of at most :data:`DIRECT_LP_ARCS` arcs (after the excess pruning)
    is bounded by its own LP. A larger one is never built whole: its LP would be
    slow (HiGHS needs ~13 s on 9e4 arcs) and at 5x20 it has over a million arcs.
    Instead a coarse network (:data:`FIRST_LEVELS` times the resolution) is
    built and bounded by its LP; its multipliers and suffix bounds
    (:class:`Guide`) prune the next, finer level (:data:`MIDDLE_LEVEL` times
    the resolution) *while it is built*, which is bounded by the LP of its
    surviving arcs in turn, and guides the fine network. Each level keeps every
    plan within its cutoff (the guide's argument, :func:`build_network`), so
    each LP bounds those plans, and the others exceed the cutoff.

    With ``margins = (m1, m2)`` the finer levels are built for *guessed*
    cutoffs, ``min(cutoff, L (1 + m))`` with ``L`` the previous level's
    bound: a level's LP is typically a few per cent below the optimum at 30x the
    resolution and about one per cent at 5x, so the fine network only has to
    hold plans near the optimum. The result's ``cutoff`` says which plans it
    holds; if none of them exists, every plan exceeds that cutoff (a proven
    bound) and the caller retries with larger margins. On the fine network the
    LP of the surviving arcs is re-solved while it is small and helps. ``None``
    when a level cannot be built (see :func:`build_network`), exceeds
    ``max_arcs`` after pruning, or no LP could be solved in time.

    ``cache`` (a dict the caller keeps between calls for the same problem and
    ``k_goal``) holds the bounded coarse level: a later call for a cutoff at
    most the one it was built for prunes it instead of building it again (its
    LP is the slowest step).

    With ``memory`` every level is bounded and pruned with the fire-remembering
    walks of :mod:`exact.network_memory`, their multipliers raised by
    subgradient ascent (:func:`_ascend`).
    """
    stop = math.inf if time_limit is None else time.perf_counter() + max(0.0, time_limit)

    def left() -> float | None:
        return None if time_limit is None else max(0.05, stop - time.perf_counter())

    def guess(net: TimeNetwork, cut: float, m: float | None) -> float:
        L = net.lagrangian_bound
        if m is None or L is None:
            return cut
        return min(cut, L + m * max(abs(L), 1.0))

    raw = build_network(prep, resolution, cutoff, k_goal, min(max_arcs, DIRECT_LP_ARCS),
                        time_limit=left())
    net: TimeNetwork | None
    cut = cutoff
    if raw is not None:
        net = lagrangian_prune(raw, prep, cutoff, k_goal, left(), memory=memory)
        if net.lagrangian_bound is None:
            return None
        net = _ascend(net, prep, cutoff, k_goal, left())
        built = raw.n_arcs
    else:
        held = cache.get("coarse") if cache is not None else None
        if (held is not None and held.cutoff is not None
                and cutoff <= held.cutoff and held.resolution > resolution):
            coarse = held
            net = lagrangian_prune(held, prep, cutoff, k_goal) if cutoff < held.cutoff else held
        else:
            coarse = None
            for f in FIRST_LEVELS:
                coarse = build_network(prep, f * resolution, cutoff, k_goal, BUILD_MAX_ARCS,
                                       time_limit=left())
                if coarse is not None or time.perf_counter() > stop:
                    break
            if coarse is None:
                return None
            net = _bound_level(replace(coarse, memory=memory), prep, cutoff, k_goal, None, left())
            if net is None:
                return None
            if cache is not None:
                cache["coarse"] = replace(net, cutoff=cutoff)
        steps = [(MIDDLE_LEVEL * resolution, None if margins is None else margins[0])]
        if net.resolution <= MIDDLE_LEVEL * resolution:
            steps = []
        steps.append((resolution, None if margins is None else margins[-1]))
        for d, m in steps:
            new_cut = guess(net, cut, m)
            if new_cut < cut:  # the plans within the lower cutoff keep their walks
                net = lagrangian_prune(net, prep, new_cut, k_goal)
                cut = new_cut
            guide = make_guide(net, prep, cut, k_goal)
            if guide is None:
                return None
            lvl = build_network(prep, d, cut, k_goal, BUILD_MAX_ARCS, time_limit=left(),
                                guide=guide)
            if lvl is None or time.perf_counter() > stop:
                return None
            built = lvl.n_arcs
            lvl = replace(lvl, memory=memory)
            if d == resolution:
                net = lagrangian_prune(lvl, prep, cut, k_goal, multipliers=(guide.lam, guide.mu))
                net = _ascend(net, prep, cut, k_goal, left())
            else:
                net = _bound_level(lvl, prep, cut, k_goal, guide, left())
            if net is None or time.perf_counter() > stop:
                return None
        if net.n_arcs > max_arcs:
            return None
    for _ in range(3):  # re-solve the LP on the surviving arcs while it is small and helps
        if net.n_arcs > DIRECT_LP_ARCS or time.perf_counter() > stop:
            break
        sub = _multipliers(net, prep, k_goal, left()) if net.n_arcs else None
        if sub is None:
            break
        better = lagrangian_prune(net, prep, cut, k_goal, multipliers=sub)
        if better.lagrangian_bound is None or better.lagrangian_bound <= (net.lagrangian_bound or -math.inf) + 1e-9:
            break
        net = better
    return replace(net, built_arcs=built, cutoff=cut)
