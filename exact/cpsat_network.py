"""CP-SAT on the time-expanded network alone: binary walk flows for the count and for the figure.

An integer set of walks of the network (:mod:`exact.time_network`) that enter
every fire at most once is a set of routes; every plan within the network's
cutoff has its canonical walks there at costs no higher than its true
figures. So the most fires such walks enter bounds every plan's count
(:func:`network_count`, on the unpruned network), and their least cost bounds
the figure of every plan within the cutoff (:func:`network_ip`).
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass
from typing import Any

from .driver import Solve
from .incumbent import Routes
from .problem import Prepared
from .solvers import cpsat_solver
from .time_network import TimeNetwork, build_network


@dataclass(frozen=True)
class NetworkCount:
    """The count phase on the unpruned network: its CP-SAT status, arcs, count bound and routes."""

    status: str
    arcs: int
    bound: float
    routes: Routes | None


def _walks(net: TimeNetwork, solver: Any, z: list[Any], m: int) -> Routes:
    """The routes of a walk-flow solution (each UAV's walk from its origin)."""
    fire_to = net.arc_fire()
    nxt: dict[int, int] = {}
    first: dict[int, int] = {}
    for e in range(net.n_arcs):
        if solver.boolean_value(z[e]):
            if net.arc_tail[e] >= 0:
                nxt[int(net.arc_tail[e])] = e
            else:
                first[int(net.arc_uav[e])] = e
    routes: Routes = [[] for _ in range(m)]
    for i, e0 in first.items():
        seen: set[int] = set()
        cur: int | None = e0
        while cur is not None and int(fire_to[cur]) not in seen:
            routes[i].append(int(fire_to[cur]))
            seen.add(int(fire_to[cur]))
            cur = nxt.get(int(net.arc_head[cur]))
    return routes


def walk_flow_model(net: Any) -> tuple[Any, list[Any], Any]:
    """CP-SAT model of binary walk flows on ``net``: ``(model, arc literals, arc_fire())``.

    At most one walk leaves each UAV's origin, a node is left at most as often
    as it is entered, and each fire is entered at most once (so the walks are
    routes).
    """
    from ortools.sat.python import cp_model

    md = cp_model.CpModel()
    E = net.n_arcs
    z = [md.new_bool_var(f"z{e}") for e in range(E)]
    fire_to = net.arc_fire()
    ins: dict[int, list[int]] = {}
    outs: dict[int, list[int]] = {}
    per_fire: dict[int, list[int]] = {}
    per_origin: dict[int, list[int]] = {}
    for e in range(E):
        ins.setdefault(int(net.arc_head[e]), []).append(e)
        per_fire.setdefault(int(fire_to[e]), []).append(e)
        if net.arc_tail[e] >= 0:
            outs.setdefault(int(net.arc_tail[e]), []).append(e)
        else:
            per_origin.setdefault(int(net.arc_uav[e]), []).append(e)
    for es in per_origin.values():
        md.add(sum(z[e] for e in es) <= 1)
    for v, es in outs.items():
        md.add(sum(z[e] for e in es) <= sum(z[e] for e in ins.get(v, [])))
    for es in per_fire.values():
        md.add(sum(z[e] for e in es) <= 1)
    return md, z, fire_to


def network_ip(net: TimeNetwork, prep: Prepared, k_goal: int, cut: float, unit: float,
                time_limit: float, seed: int, workers: int,
                hint: list[list[int]] | None,
                nogoods: list[list[tuple[int, int, int]]] | None = None,
                first_solution: bool = False) -> Solve:
    """CP-SAT on the pruned network alone: a binary flow of walks, each fire at most once.

    An integer solution is a set of walks (one per UAV, from its origin) that
    enter every fire at most once, i.e. routes; every plan within the cutoff
    has its canonical walks in the network (:mod:`exact.time_network`), whose
    relaxed costs are at most its true figures, and the costs are rounded down
    to ``unit``: so the optimum times ``unit`` is a lower bound on every plan of
    count ``>= k_goal`` within ``cut``, and INFEASIBLE proves none exists.
    The walks' routes are re-timed by the caller with the exact physics. The
    model has no big-M and its LP is the network's (about one per cent below
    the optimum at 5x20), which the circuit model's is not.

    ``nogoods``: leg sets ``(uav, from, to)`` (``from = -1``: the origin) of
    earlier solutions whose routes re-timed to no better than the incumbent;
    a solution using all legs of one is excluded. Such a solution's plan is an
    earlier one with fires appended at route ends, whose figure is at least
    that earlier plan's (the appended fires add their figures, the rest is
    timed alike), so no plan better than the incumbent is lost; the
    optimum of the remaining model still bounds every such plan.
    """
    from ortools.sat.python import cp_model

    md, z, fire_to = walk_flow_model(net)
    E = net.n_arcs
    md.add(sum(z) >= k_goal)
    fire_from = net.arc_from_fire()
    by_leg: dict[tuple[int, int, int], list[int]] = {}
    for e in range(E):
        by_leg.setdefault((int(net.arc_uav[e]), int(fire_from[e]), int(fire_to[e])), []).append(e)
    for legs in nogoods or []:
        if all(leg in by_leg for leg in legs):
            md.add(sum(z[e] for leg in legs for e in by_leg[leg]) <= len(legs) - 1)
    cost = [int(math.floor(float(c) / unit - 1e-9)) for c in net.arc_cost]
    obj = sum(c * x for c, x in zip(cost, z, strict=True))
    md.add(obj <= int(math.floor(cut / unit)))
    md.minimize(obj)
    if hint:
        arc_of = {(int(net.arc_uav[e]), int(net.arc_tail[e]), int(fire_to[e])): e for e in range(E)}
        used: set[int] = set()
        for i, r in enumerate(hint):
            node = -1
            for j in r:
                e2 = arc_of.get((i, node, j))
                if e2 is None:
                    break
                used.add(e2)
                node = int(net.arc_head[e2])
        for e in range(E):
            md.add_hint(z[e], e in used)
    solver = cpsat_solver(workers, seed, time_limit)
    # below an incumbent, any solution is likely a better plan: stop at the first one
    solver.parameters.stop_after_first_solution = bool(first_solution)
    solver.parameters.linearization_level = 2
    st = solver.solve(md)
    bound = math.inf if st == cp_model.INFEASIBLE else unit * float(solver.best_objective_bound)
    routes = _walks(net, solver, z, prep.m) if st in (cp_model.OPTIMAL, cp_model.FEASIBLE) else None
    return Solve(solver.status_name(st), routes, st == cp_model.OPTIMAL, bound)


def network_count(prep: Prepared, resolution: float, max_arcs: int, time_limit: float,
                   seed: int, workers: int) -> NetworkCount | None:
    """The count phase on the unpruned time-expanded network: most fires over walks.

    Built without a cutoff (no pruning), the network holds the canonical walks
    of *every* plan (:mod:`exact.time_network`); an integer set of walks
    entering each fire at most once is a set of routes, so the most arcs such
    a set can use is an upper bound on the count of every plan (``bound``), and
    its routes, re-timed by the caller, are a candidate. ``None`` when the
    network is too large or cannot be built at this resolution.
    """
    from ortools.sat.python import cp_model

    stop = time.perf_counter() + max(0.0, time_limit)
    # the arc costs are irrelevant to the count: build with the area's, whatever the objective
    net = build_network(dataclasses.replace(prep, objective="area"), resolution, math.inf, 0,
                        max_arcs, time_limit=0.5 * time_limit)
    if net is None:
        return None
    md, z, fire_to = walk_flow_model(net)
    E = net.n_arcs
    md.maximize(sum(z))
    solver = cpsat_solver(workers, seed, stop - time.perf_counter())
    st = solver.solve(md)
    routes = _walks(net, solver, z, prep.m) if st in (cp_model.OPTIMAL, cp_model.FEASIBLE) else None
    return NetworkCount(solver.status_name(st), E, float(solver.best_objective_bound), routes)
