"""What a pruned time-expanded network says about the plans within its cutoff: their windows and a heuristic plan.

:func:`plan_windows` reads off the legs, start lower bounds and figure caps of
every plan within a cutoff (``milp`` restricts its model to them);
:func:`walk_routes` takes each UAV's least reduced-cost walk as a plan
(``cpsat``'s Lagrangian heuristic). Both read a network built and pruned by
:mod:`exact.time_network`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .problem import Prepared
from .time_network import ABS_MARGIN, REL_MARGIN, TimeNetwork, _reduced_paths


@dataclass(frozen=True)
class PlanWindows:
    """What every plan within a cutoff must satisfy, read off a pruned network.

    Attributes
    ----------
    arcs
        ``(uav, from_fire, to_fire)`` (``from_fire = -1``: the origin) with a
        surviving network arc: a plan within the cutoff only uses these legs.
    earliest
        ``(uav, fire) -> s``: the least relaxed start of a surviving arc into
        the pair, a lower bound on the fire's true start (pairs absent here are
        served by no plan within the cutoff).
    max_cost
        ``(uav, fire) -> c``: an upper bound on the fire's true figure (area or
        start) in a plan within the cutoff.
    """

    arcs: frozenset[tuple[int, int, int]]
    earliest: dict[tuple[int, int], float]
    max_cost: dict[tuple[int, int], float]


def plan_windows(net: TimeNetwork, prep: Prepared, cutoff: float, k_goal: int) -> PlanWindows:
    """Legs, start lower bounds and figure caps of every plan within ``cutoff``.

    Requires a network with multipliers (:func:`~exact.time_network.lagrangian_prune` or
    :func:`~exact.time_network.pruned_network`) built and pruned for at least ``cutoff``.

    **Validity.** Take a plan of count ``>= k_goal`` and figure ``<= cutoff``,
    and the canonical walks ``W_i`` of its routes (:mod:`exact.time_network`); they
    survive every pruning. If ``W_i`` enters fire ``j`` by arc ``e``, the
    plan's figure is at least the sum of the relaxed arc costs of all walks,
    with that of ``e`` replaced by the true figure ``c_j`` of ``j`` (every
    relaxed cost is at most the true one). Dualising as in :mod:`exact.time_network`,

    ``cutoff >= figure >= L - sp_i + through(e) + (c_j - cost(e))``,

    ``through(e)`` the least reduced cost of a walk through ``e`` and ``sp_i``
    the least of UAV ``i``; so ``c_j <= cost(e) + cutoff - L + sp_i -
    through(e)``, and ``max_cost`` is the largest of these over the arcs into
    the pair. ``earliest`` holds because the true start of ``j`` is at least
    the relaxed start of ``e``, and ``arcs`` because every leg of the plan is
    the projection of an arc of its walk.
    """
    if net.multipliers is None:
        raise ValueError("plan_windows needs a network with Lagrangian multipliers")
    lam, mu = net.multipliers
    if net.n_arcs == 0:
        return PlanWindows(frozenset(), {}, {})
    L, sp_i, through = _reduced_paths(net, prep, lam, mu, k_goal)
    margin = ABS_MARGIN + REL_MARGIN * abs(cutoff)
    cap = net.arc_cost + cutoff - L + sp_i[net.arc_uav] - through + margin
    fire_to, fire_from = net.arc_fire(), net.arc_from_fire()
    earliest: dict[tuple[int, int], float] = {}
    max_cost: dict[tuple[int, int], float] = {}
    for i, b, st, c in zip(net.arc_uav.tolist(), fire_to.tolist(),
                              net.arc_start.tolist(), cap.tolist(), strict=True):
        p = (i, b)
        if p not in earliest or st < earliest[p]:
            earliest[p] = st
        if p not in max_cost or c > max_cost[p]:
            max_cost[p] = c
    arcs = frozenset(zip(net.arc_uav.tolist(), fire_from.tolist(), fire_to.tolist(), strict=True))
    return PlanWindows(arcs, earliest, max_cost)


def walk_routes(net: TimeNetwork, prep: Prepared, k_goal: int) -> list[list[int]] | None:
    """A heuristic plan from the network: per UAV its least reduced-cost walk.

    Walks may repeat a fire or share one with another UAV's walk; a fire is
    kept at its first occurrence only (UAVs in order). Only a candidate: the
    caller re-scores it with the evaluator and takes no bound from it.
    ``None`` without multipliers.
    """
    if net.multipliers is None or net.n_arcs == 0:
        return None
    lam, mu = net.multipliers
    N = int(net.node_uav.size)
    rc = net.arc_cost - (mu - lam[net.arc_fire()])
    real = net.arc_tail >= 0
    tail = np.maximum(net.arc_tail, 0)
    order = np.argsort(net.node_tick[net.arc_head], kind="stable")
    f = np.full(N, np.inf)
    pred = np.full(N, -1, dtype=np.int64)
    # arcs in head-tick order: every tail has a smaller tick than its heads, so it is final
    for e in order.tolist():
        val = (f[tail[e]] if real[e] else 0.0) + rc[e]
        h = int(net.arc_head[e])
        if val < f[h]:
            f[h], pred[h] = val, e
    routes: list[list[int]] = [[] for _ in range(prep.m)]
    taken: set[int] = set()
    for i in range(prep.m):
        nodes = np.flatnonzero(net.node_uav == i)
        if not nodes.size:
            continue
        v = int(nodes[np.argmin(f[nodes])])
        if not f[v] < 0:
            continue
        seq: list[int] = []
        while v >= 0:
            e = int(pred[v])
            seq.append(int(net.node_fire[v]))
            v = int(net.arc_tail[e]) if e >= 0 else -1
        for j in reversed(seq):
            if j not in taken:
                routes[i].append(j)
                taken.add(j)
    return routes
