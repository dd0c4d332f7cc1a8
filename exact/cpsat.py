"""OR-Tools CP-SAT model: one circuit per UAV, integer time, tangent envelopes, verification loop.

Time is integer at resolution ``h`` seconds per tick (option ``resolution``,
default :data:`RESOLUTION` = 0.01 s); areas are integers in units of
:data:`AREA_UNIT` m^2. Per UAV ``i`` one ``add_circuit`` runs over node 0 (its
origin) and its candidate fires; the self-loop of fire ``k`` means "not served
by ``i``", the self-loop of node 0 means "empty route". Per served fire:
integer start ``S`` (ticks), quench ``Q`` (ticks), area ``A`` (units).

The model is built as a *relaxation* of the continuous problem under the map
``S = floor(t / h)``: starts lie in ``[floor(e/h), ceil(D/h) - 1]`` (strict
deadline ``t < D``); an arc ``a -> b`` enforces ``S_b >= S_a + Q_a +
floor(tau_ab / h)``; and each tangent ``g(t) >= c + beta t`` of the convex
quench time (or of the area) becomes the integer row
``K V - floor(K beta) S >= floor(K c' - K) + 1`` with ``c'`` the intercept
in ticks (units), which every integer image ``V = floor(value / unit)`` of a
continuous solution satisfies (``K`` = :data:`SCALE`). Hence CP-SAT's
``best_objective_bound`` is a proven bound of the continuous problem (scaled
by ``h`` or the area unit), and its routes are re-timed with the exact
physics by the evaluator.

Lexicographic objective in two phases (count, then figure at count >= k),
each with a verification loop: the routes are re-timed exactly; where the
model under-estimated, tangents at the true and the model start times are
added; a truly missed route prefix gets a no-good; the model is rebuilt and
solved again. A plan is reported ``optimal`` when the count is proven and the
re-scored figure is within ``tolerance`` (relative, default 1e-3) of the
proven bound; ``info["tolerance"]`` is the absolute gap actually certified
(re-scored figure minus proven bound), which the discretisation makes
positive but small.

In the figure phase (``area``, ``sum_start``) the time-expanded network of
:mod:`exact.time_network` comes first: built (in levels, for guessed
cutoffs, when large) for the plans within the incumbent, pruned to a guessed
cutoff, and solved *alone* by CP-SAT (:func:`_network_ip`: a binary walk
flow, each fire at most once, no big-M); its routes are re-timed, re-timed
plans no better than the incumbent are excluded by no-goods, and a guess
nothing lies within is a proven bound. Only when that does not conclude do
the circuits run, restricted to and tied with the network's arcs.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from instances import Instance, MissionState, Plan, Result

from .common import (
    Budget,
    Prepared,
    best_start,
    check_common_args,
    check_start_plans,
    cpsat_solver,
    finish,
    greedy_routes,
    improve_routes,
    keep_better,
    local_routes,
    prepare,
    trivial_count_bound,
)
from .time_network import TimeNetwork, build_network, lagrangian_prune, pruned_network, walk_routes
from .warm_start import warm_start_routes

RESOLUTION = 0.01  # s per tick
AREA_UNIT = 0.01  # m^2 per area unit
SCALE = 1 << 20  # tangent coefficient scale K
LINEARIZATION: int | None = None  # CP-SAT linearization_level (None: the solver's default)
NETWORK_RESOLUTION = 0.1  # s per tick of the time-expanded network (exact.time_network)
NETWORK_MAX_ARCS = 150_000  # beyond, the network is not used
NETWORK_GUESS = 0.002  # first guessed cutoff: the Lagrangian bound plus this relative margin
#: guessed cutoffs of the middle and fine levels of a large network, relative to the bound of
#: the level before (exact.time_network.pruned_network)
NETWORK_MARGINS = (0.08, 0.03)
#: a figure-phase CP-SAT solve over a network gets this share of the remaining time (at
#: least NETWORK_SOLVE_MIN_S) while it may still find a better plan (see solve)
NETWORK_SOLVE_SHARE = 0.3
NETWORK_SOLVE_MIN_S = 3.0


def _tangent_row(c: float, beta: float) -> tuple[int, int]:
    """``(kb, rhs)`` with ``K V - kb S >= rhs`` valid for ``V >= floor(c + beta S)``, ``S >= 0``."""
    kb = int(math.floor(SCALE * beta))
    rhs = int(math.floor(SCALE * c - SCALE)) + 1
    return kb, rhs


#: CP-SAT's integer variables are 64-bit and its tangent rows multiply them by ``SCALE``
#: (2^20): a deadline beyond this many ticks, or areas beyond this many area units, cannot
#: be modelled (2^40 ticks of 0.01 s are 348 years; 2^40 units of 0.01 m^2 are 11,000 km^2).
MAX_TICKS = 2**40
MAX_AREA_UNITS = 2**40


def _check_ticks(instance: Instance, prep: Prepared, h: float) -> None:
    """Refuse (``ValueError``, one line) an instance the model's integers cannot hold.

    A fire that does not spread has no deadline (``inf``); a deadline beyond
    :data:`MAX_TICKS` ticks of ``h`` seconds, or a fire whose area at its
    critical radius (the largest it can have when a UAV starts on it) exceeds
    :data:`MAX_AREA_UNITS` area units, overflows CP-SAT's 64-bit integers. Each
    would fail while the model is built; other methods (``routes``, ``milp``)
    take such instances.
    """
    dl = np.where(prep.allowed, prep.deadline, 0.0)
    free = np.asarray(prep.free, dtype=int)
    rc = np.where(prep.allowed, instance.critical_radius[:, free], 0.0)
    area_units = math.pi * rc**2 / AREA_UNIT
    if (np.all(np.isfinite(dl)) and float(dl.max(initial=0.0)) / h <= MAX_TICKS
            and float(area_units.max(initial=0.0)) <= MAX_AREA_UNITS):
        return
    bad_t = ~np.isfinite(dl) | (dl / h > MAX_TICKS)
    i, k = (np.argwhere(bad_t) if bad_t.any() else np.argwhere(area_units > MAX_AREA_UNITS))[0]
    fire = instance.fire_ids[prep.free[int(k)]]
    d = float(dl[i, k])
    if not math.isfinite(d):
        what = "has no deadline (it does not spread)"
    elif bad_t.any():
        what = f"has its deadline at {d:.3g} s, beyond {MAX_TICKS:.3g} ticks of {h:g} s"
    else:
        what = (f"may reach {float(area_units[i, k]) * AREA_UNIT:.3g} m^2 before its deadline, "
                f"beyond {MAX_AREA_UNITS * AREA_UNIT:.3g} m^2")
    raise ValueError(f"cpsat: fire {fire!r} {what}: CP-SAT's integers cannot hold it; "
                     "use --method routes or milp")


class _Model:
    def __init__(self, prep: Prepared, h: float):
        self.prep, self.h = prep, h
        m, nf = prep.m, prep.nf
        self.pairs = [(i, k) for i in range(m) for k in range(nf) if prep.allowed[i, k]]
        self.lo = {p: int(math.floor(prep.earliest[p] / h)) for p in self.pairs}
        self.hi = {p: int(math.ceil(prep.deadline[p] / h)) - 1 for p in self.pairs}
        self.fire_arcs: list[tuple[int, int, int]] = []
        e = prep.earliest
        for i in range(m):
            ks = [k for k in range(nf) if prep.allowed[i, k]]
            for a in ks:
                ca = e[i, a] + float(prep.quench(i, a, e[i, a]))
                for b in ks:
                    if a != b and max(ca + prep.travel[i, a, b], prep.t0[b]) < prep.deadline[i, b]:
                        self.fire_arcs.append((i, a, b))
        self.q_points: dict[tuple[int, int], set[int]] = {p: set() for p in self.pairs}
        self.a_points: dict[int, set[int]] = {k: set() for k in range(nf)}
        self.nogoods: list[tuple[int, tuple[int, ...]]] = []
        for p in self.pairs:
            lo, hi = self.lo[p], self.hi[p]
            for f in (0.0, 0.1, 0.2, 0.35, 0.5, 0.65, 0.8, 0.9, 0.95, 0.99):
                self.q_points[p].add(int(lo + f * (hi - lo)))
        for k in range(nf):
            ps = [p for p in self.pairs if p[1] == k]
            if ps:
                lo = min(self.lo[p] for p in ps)
                hi = max(self.hi[p] for p in ps)
                for f in np.linspace(0.0, 1.0, 9):
                    self.a_points[k].add(int(lo + f * (hi - lo)))

    def _q_tangent(self, p: tuple[int, int], tick: int) -> tuple[float, float]:
        """Tangent of the quench time (in ticks) at the start ``tick * h``: ``Q >= c + beta S``."""
        i, k = p
        t = tick * self.h
        g = float(self.prep.quench(i, k, t))
        beta = self.prep.quench_slope(i, k, t)
        return (g - beta * t) / self.h, beta

    def _a_tangent(self, k: int, tick: int) -> tuple[float, float]:
        t = max(tick * self.h, float(self.prep.t0[k]))
        a = float(self.prep.area(k, t))
        d = self.prep.area_slope(k, t)
        return (a - d * t) / AREA_UNIT, d * self.h / AREA_UNIT

    def build(self, phase: int, k_min: int, cutoff: float | None = None,
              net: TimeNetwork | None = None) -> tuple[Any, dict[str, Any]]:
        from ortools.sat.python import cp_model

        prep, h = self.prep, self.h
        net_arcs: set[tuple[int, int, int]] | None = None
        if net is not None:  # circuit arcs restricted to those with a surviving network arc
            net_arcs = set(zip(net.arc_uav.tolist(), net.arc_from_fire().tolist(),
                               net.arc_fire().tolist(), strict=True))
        md = cp_model.CpModel()
        S: dict[Any, Any] = {}
        Q: dict[Any, Any] = {}
        A: dict[Any, Any] = {}
        visit: dict[Any, Any] = {}
        arc_lit: dict[Any, Any] = {}
        qcaps: dict[tuple[int, int], int] = {}
        for p in self.pairs:
            S[p] = md.new_int_var(self.lo[p], self.hi[p], f"S{p}")
            vals = [c + b * self.hi[p] for c, b in (self._q_tangent(p, t) for t in self.q_points[p])]
            qcap = max(0, int(math.ceil(max(vals + [0.0])))) + 1
            Q[p] = md.new_int_var(0, qcap, f"Q{p}")
            qcaps[p] = qcap
            visit[p] = md.new_bool_var(f"v{p}")
        for i in range(prep.m):
            ks = [k for k in range(prep.nf) if (i, k) in visit]
            if not ks:
                continue
            arcs: list[tuple[int, int, Any]] = [(0, 0, md.new_bool_var(f"e{i}"))]
            for k in ks:
                lit_out = md.new_bool_var(f"x{i},{k}")
                arc_lit[(i, k, -2)] = lit_out
                arcs += [(k + 1, 0, lit_out), (k + 1, k + 1, visit[(i, k)].Not())]
                if net_arcs is None or (i, -1, k) in net_arcs:
                    lit_in = md.new_bool_var(f"o{i},{k}")
                    arc_lit[(i, -1, k)] = lit_in
                    arcs.append((0, k + 1, lit_in))
            for (ii, a, b) in self.fire_arcs:
                if ii != i or (net_arcs is not None and (i, a, b) not in net_arcs):
                    continue
                lit = md.new_bool_var(f"x{i},{a},{b}")
                arc_lit[(i, a, b)] = lit
                arcs.append((a + 1, b + 1, lit))
                md.add(S[(i, b)] >= S[(i, a)] + Q[(i, a)] + int(math.floor(prep.travel[i, a, b] / h))
                       ).only_enforce_if(lit)
            md.add_circuit(arcs)
        # S_b >= lo_b + sum_a (earliest completion of a + tau_ab - lo_b) x_ab: no enforcement
        # literal needed (one arc enters a served fire), and it strengthens the LP relaxation
        into: dict[tuple[int, int], list[tuple[Any, int]]] = {}
        for (i, a, b), lit in arc_lit.items():
            if a >= 0 and b >= 0:
                ea = float(prep.earliest[i, a])
                lb = max(ea + float(prep.quench(i, a, ea)) + float(prep.travel[i, a, b]),
                         float(prep.t0[b]))
                gain = int(math.floor(lb / h)) - self.lo[(i, b)]
                if gain > 0:
                    into.setdefault((i, b), []).append((lit, gain))
        for p, lits in into.items():
            md.add(S[p] >= self.lo[p] + sum(g * lit for lit, g in lits))
        for p in self.pairs:
            for t in self.q_points[p]:
                qc, qb = self._q_tangent(p, t)
                kb, rhs = _tangent_row(qc, qb)
                md.add(SCALE * Q[p] - kb * S[p] >= rhs).only_enforce_if(visit[p])
        for k in range(prep.nf):
            ps = [p for p in self.pairs if p[1] == k]
            if ps:
                md.add(sum(visit[p] for p in ps) <= 1)
        for i, seq in self.nogoods:
            path = [-1] + list(seq)
            path_lits: list[Any] = [arc_lit.get((i, a, b))
                                    for a, b in zip(path[:-1], path[1:], strict=True)]
            if all(x is not None for x in path_lits):
                md.add_bool_or([x.Not() for x in path_lits])
        net_cost: dict[tuple[int, int], Any] = {}
        if net is not None:
            net_cost = self._link_network(md, net, arc_lit, S)
        nvis = sum(visit.values())
        if phase == 1:
            md.maximize(nvis)
        else:
            md.add(nvis >= k_min)
            terms: list[Any] = []
            if prep.objective == "area":
                for p in self.pairs:
                    k = p[1]
                    top = max(c + b * self.hi[p] for c, b in (self._a_tangent(k, t) for t in self.a_points[k]))
                    Av = md.new_int_var(0, int(math.ceil(max(top, 0.0))) + 1, f"A{p}")
                    # perspective form: SS = S if served else 0, and the tangent row
                    # K A - kb SS - rhs v >= 0 needs no enforcement literal (tighter LP)
                    ss = md.new_int_var(0, self.hi[p], f"SA{p}")
                    md.add(ss == S[p]).only_enforce_if(visit[p])
                    md.add(ss == 0).only_enforce_if(visit[p].Not())
                    for t in self.a_points[k]:
                        ac, ab = self._a_tangent(k, t)
                        kb, rhs = _tangent_row(ac, ab)
                        md.add(SCALE * Av - kb * ss - rhs * visit[p] >= 0)
                    if p in net_cost:  # the network's arc costs bound the area too
                        md.add(Av >= net_cost[p])
                    A[p] = Av
                    terms.append(Av)
                if cutoff is not None:  # the incumbent's true area, in units (the image is below)
                    md.add(sum(terms) <= int(math.floor(cutoff / AREA_UNIT)))
                md.minimize(sum(terms))
            elif prep.objective == "sum_start":
                for p in self.pairs:
                    sv = md.new_int_var(0, self.hi[p], f"SS{p}")
                    md.add(sv == S[p]).only_enforce_if(visit[p])
                    md.add(sv == 0).only_enforce_if(visit[p].Not())
                    if p in net_cost:
                        md.add(sv >= net_cost[p])
                    terms.append(sv)
                if cutoff is not None:  # the incumbent's true sum of starts, in ticks
                    md.add(sum(terms) <= int(math.floor(cutoff / h)))
                md.minimize(sum(terms))
            else:
                cap = max([self.hi[p] + qcaps[p] for p in self.pairs] + [0])
                floor_t = int(math.floor(prep.base_makespan / h))
                z = md.new_int_var(min(floor_t, cap), max(cap, floor_t), "z")
                md.add(z >= floor_t)
                for p in self.pairs:
                    md.add(z >= S[p] + Q[p]).only_enforce_if(visit[p])
                md.minimize(z)
        return md, {"S": S, "arc": arc_lit}

    def _link_network(self, md: Any, net: TimeNetwork, arc_lit: dict[Any, Any],
                      S: dict[Any, Any]) -> dict[tuple[int, int], Any]:
        """Network arc literals tied to the circuit arcs; per pair the cost expression.

        Each circuit arc is the sum of its network arcs, a node is left at most
        as often as it is entered, and the start and the figure of a fire are at
        least those of the network arc entering it (module docstring of
        :mod:`exact.time_network`: the plan's relaxed walk satisfies all of it).
        """
        h = self.h
        fire_to, fire_from = net.arc_fire(), net.arc_from_fire()
        z: list[Any] = []
        groups: dict[tuple[int, int, int], list[Any]] = {}
        for e in range(net.n_arcs):
            key = (int(net.arc_uav[e]), int(fire_from[e]), int(fire_to[e]))
            if key[1] < 0:
                lit = arc_lit[key]  # one network arc per origin arc: the same literal
            else:
                lit = md.new_bool_var(f"z{e}")
                groups.setdefault(key, []).append(lit)
            z.append(lit)
        for key, lits in groups.items():
            md.add(sum(lits) == arc_lit[key])
        ins: dict[int, list[int]] = {}
        outs: dict[int, list[int]] = {}
        for e in range(net.n_arcs):
            ins.setdefault(int(net.arc_head[e]), []).append(e)
            if net.arc_tail[e] >= 0:
                outs.setdefault(int(net.arc_tail[e]), []).append(e)
        for v, es in outs.items():
            md.add(sum(z[e] for e in es) <= sum(z[e] for e in ins.get(v, [])))
        per_pair: dict[tuple[int, int], list[int]] = {}
        for e in range(net.n_arcs):
            per_pair.setdefault((int(net.arc_uav[e]), int(fire_to[e])), []).append(e)
        unit = AREA_UNIT if self.prep.objective == "area" else h
        cost: dict[tuple[int, int], Any] = {}
        for p, es in per_pair.items():
            md.add(S[p] >= sum(int(math.floor(net.arc_start[e] / h - 1e-9)) * z[e] for e in es))
            cost[p] = sum(int(math.floor(net.arc_cost[e] / unit - 1e-9)) * z[e] for e in es)
        return cost

    def solve(self, phase: int, k_min: int, time_limit: float, seed: int, workers: int,
              hint: list[list[int]] | None, cutoff: float | None = None,
              linearization: int | None = None, net: TimeNetwork | None = None) -> dict[str, Any]:
        from ortools.sat.python import cp_model

        md, v = self.build(phase, k_min, cutoff, net)
        if hint:
            for i, r in enumerate(hint):
                path = [-1] + list(r) + [-2]
                used = set(zip(path[:-1], path[1:], strict=True))
                for (ii, a, b), lit in v["arc"].items():
                    if ii == i:
                        md.add_hint(lit, (a, b) in used)
        solver = cpsat_solver(workers, seed, time_limit)
        if linearization is not None:
            solver.parameters.linearization_level = int(linearization)
        st = solver.solve(md)
        res: dict[str, Any] = {"status": solver.status_name(st), "routes": None,
                               "proven": st == cp_model.OPTIMAL,
                               "bound": float(solver.best_objective_bound),
                               "wall": solver.wall_time}
        if st in (cp_model.OPTIMAL, cp_model.FEASIBLE):
            succ = {}
            for (i, a, b), lit in v["arc"].items():
                if solver.boolean_value(lit):
                    succ[(i, a)] = b
            routes: list[list[int]] = [[] for _ in range(self.prep.m)]
            for i in range(self.prep.m):
                cur, seen = succ.get((i, -1), -2), set()
                while cur >= 0 and cur not in seen:
                    routes[i].append(cur)
                    seen.add(cur)
                    cur = succ.get((i, cur), -2)
            res["routes"] = routes
            res["S"] = {p: solver.value(var) for p, var in v["S"].items()}
        if st == cp_model.INFEASIBLE:
            res["bound"] = math.inf if phase == 2 else -math.inf
        return res

    def refine(self, routes: list[list[int]], S: dict[tuple[int, int], int] | None) -> bool:
        prep, h, added = self.prep, self.h, False
        for i, r in enumerate(routes):
            starts, ok = prep.route_schedule(i, r)
            for k, ts in zip(r, starts, strict=False):
                ticks = {int(math.floor(ts / h))}
                if S is not None and (i, k) in S:
                    ticks.add(S[(i, k)])
                for tk in ticks:
                    tk = min(max(tk, self.lo[(i, k)]), self.hi[(i, k)])
                    if tk not in self.q_points[(i, k)]:
                        self.q_points[(i, k)].add(tk)
                        added = True
                    if tk not in self.a_points[k]:
                        self.a_points[k].add(tk)
                        added = True
            if not ok:
                ng = (i, tuple(r[: len(starts) + 1]))
                if ng not in self.nogoods:
                    self.nogoods.append(ng)
                    added = True
        return added


def _walk_flow_model(net: Any) -> tuple[Any, list[Any], Any]:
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


def _network_ip(net: TimeNetwork, prep: Prepared, k_goal: int, cut: float, unit: float,
                time_limit: float, seed: int, workers: int,
                hint: list[list[int]] | None,
                nogoods: list[list[tuple[int, int, int]]] | None = None,
                first_solution: bool = False) -> dict[str, Any]:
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

    md, z, fire_to = _walk_flow_model(net)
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
    out: dict[str, Any] = {"status": solver.status_name(st), "routes": None,
                           "proven": st == cp_model.OPTIMAL,
                           "bound": unit * float(solver.best_objective_bound)}
    if st == cp_model.INFEASIBLE:
        out["bound"] = math.inf
    if st in (cp_model.OPTIMAL, cp_model.FEASIBLE):
        nxt: dict[int, int] = {}
        first: dict[int, int] = {}
        for e in range(E):
            if solver.boolean_value(z[e]):
                if net.arc_tail[e] >= 0:
                    nxt[int(net.arc_tail[e])] = e
                else:
                    first[int(net.arc_uav[e])] = e
        routes: list[list[int]] = [[] for _ in range(prep.m)]
        for i, e in first.items():
            seen: set[int] = set()
            while e is not None and int(fire_to[e]) not in seen:
                routes[i].append(int(fire_to[e]))
                seen.add(int(fire_to[e]))
                e = nxt.get(int(net.arc_head[e]))  # type: ignore[assignment]
        out["routes"] = routes
    return out


def _network_count(prep: Prepared, resolution: float, max_arcs: int, time_limit: float,
                   seed: int, workers: int) -> dict[str, Any] | None:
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
    md, z, fire_to = _walk_flow_model(net)
    E = net.n_arcs
    md.maximize(sum(z))
    solver = cpsat_solver(workers, seed, stop - time.perf_counter())
    st = solver.solve(md)
    out: dict[str, Any] = {"status": solver.status_name(st), "routes": None, "arcs": E,
                           "bound": float(solver.best_objective_bound)}
    if st in (cp_model.OPTIMAL, cp_model.FEASIBLE):
        nxt: dict[int, int] = {}
        first: dict[int, int] = {}
        for e in range(E):
            if solver.boolean_value(z[e]):
                if net.arc_tail[e] >= 0:
                    nxt[int(net.arc_tail[e])] = e
                else:
                    first[int(net.arc_uav[e])] = e
        routes: list[list[int]] = [[] for _ in range(prep.m)]
        for i, e0 in first.items():
            cur: int | None = e0
            while cur is not None:
                routes[i].append(int(fire_to[cur]))
                cur = nxt.get(int(net.arc_head[cur]))
        out["routes"] = routes
    return out


def solve(
    instance: Instance,
    *,
    objective: str = "area",
    time_limit: float | None = None,
    seed: int = 0,
    state: MissionState | None = None,
    observed: npt.NDArray[np.bool_] | None = None,
    start_plans: Sequence[Plan] | None = None,
    **options: Any,
) -> Result:
    """Solve with CP-SAT (see the module docstring).

    Parameters
    ----------
    instance
        The instance.
    objective
        ``area`` (canonical), ``sum_start`` or ``makespan``, lexicographic after
        the count of mitigated fires.
    time_limit
        Seconds for all phases and rounds (``None``: no limit).
    seed
        CP-SAT random seed.
    state
        Supported: ready times and positions per UAV, done fires excluded,
        locked first tasks (fixed before modelling).
    observed
        Optional ``(m, n)`` mask; ``x_ij = 0`` where False.
    start_plans
        Plans (e.g. the heuristics') of which the lexicographically best,
        re-scored, is the first incumbent: the returned plan is never worse
        than any of them. Only their plans are used, never a bound.
    **options
        ``resolution`` (s per tick, default 0.01), ``tolerance`` (relative
        gap under which the plan is called optimal, default 1e-3),
        ``workers`` (CP-SAT threads, default 2; with a time limit the plan found can
        then depend on timing, use 1 for run-to-run determinism),
        ``max_rounds`` (default 30), ``warm_start`` (bool, default False: the
        ``routes`` plan, given a quarter of the time limit, as incumbent, hint
        and cutoff; its bound is not used), ``linearization_level`` (CP-SAT's,
        default the solver's own), ``network`` (bool, default True: the
        time-expanded network of :mod:`exact.time_network` in the figure
        phase, for ``area`` and ``sum_start``, and unpruned in the count
        phase), ``network_resolution`` (s per
        tick, default :data:`NETWORK_RESOLUTION`), ``network_max_arcs``
        (default :data:`NETWORK_MAX_ARCS`; beyond, it is rebuilt at 5, then
        10 times the resolution, and dropped if still too large, which
        ``info["network"]`` says), ``network_guess`` (first guessed
        cutoff above the Lagrangian bound, relative, default
        :data:`NETWORK_GUESS`; doubled after every infeasible guess),
        ``network_margins`` (pair, default :data:`NETWORK_MARGINS`: the guessed
        cutoffs of the finer levels of a large network,
        :func:`exact.time_network.pruned_network`; doubled when no plan
        lies within the network's cutoff, which is then rebuilt from the kept
        coarse level).

    Returns
    -------
    Result
        ``info["tolerance"]``: the certified absolute gap between the
        re-scored figure and the proven bound. ``info["network"]``: arcs
        built and kept, the Lagrangian bound, the last cutoff.
        ``info["time_s"]``: seconds spent on the incumbent, the count phase,
        the network and the CP-SAT figure phase.
    """
    started = time.perf_counter()
    check_common_args(seed, options, ("resolution", "tolerance", "workers", "max_rounds",
                                            "warm_start", "linearization_level", "network",
                                            "network_resolution", "network_max_arcs",
                                            "network_guess", "network_margins"), "cpsat")
    plans = check_start_plans(start_plans)
    budget = Budget(time_limit, started)
    prep = prepare(instance, objective, state, observed)
    h = float(options.get("resolution", RESOLUTION))
    tol = float(options.get("tolerance", 1e-3))
    workers = int(options.get("workers", 2))
    max_rounds = int(options.get("max_rounds", 30))
    lin = options.get("linearization_level", LINEARIZATION)
    net_res = float(options.get("network_resolution", NETWORK_RESOLUTION))
    net_max = int(options.get("network_max_arcs", NETWORK_MAX_ARCS))
    if not (h > 0 and math.isfinite(h)):
        raise ValueError(f"resolution must be positive, got {h!r}")
    if not (net_res > 0 and math.isfinite(net_res)):
        raise ValueError(f"network_resolution must be positive, got {net_res!r}")
    if not (float(options.get("network_guess", NETWORK_GUESS)) > 0):
        raise ValueError("network_guess must be positive")
    info: dict[str, Any] = {"resolution_s": h, "area_unit_m2": AREA_UNIT, "rounds": [0, 0]}
    if prep.nf == 0 or not prep.allowed.any():
        res = finish(prep, prep.empty_plan(), "cpsat", started=started, count_ub=prep.base_count,
                     fig_lb=None, optimal_claim=True, timed_out=False, info=info)
        res.info["tolerance"] = 0.0
        return res
    _check_ticks(instance, prep, h)
    model = _Model(prep, h)
    t_start = time.perf_counter()
    greedy = greedy_routes(prep)
    times = info["time_s"] = {"incumbent": 0.0, "count": 0.0, "network": 0.0, "figure": 0.0}
    ws = None
    if options.get("warm_start", False):
        # the routes backend's plan (not its bound): hint and area cutoff of the figure phase
        ws = warm_start_routes(prep, budget.fraction(0.25), seed, observed)
    best, best_key = best_start(prep, plans, greedy, ws,
                                improve_routes(prep, greedy, budget.fraction(0.05)))
    times["incumbent"] = time.perf_counter() - t_start
    t_start = time.perf_counter()
    count_ub = trivial_count_bound(prep)
    use_net_count = bool(options.get("network", True))
    fig_proven = timed_out = stalled = False
    count_proven = -best_key[0] >= count_ub  # the incumbent mitigates every startable fire
    if not count_proven and use_net_count and not budget.expired(0.5):
        # the unpruned network's most fires over walks: a count bound (and a candidate)
        nc = _network_count(prep, net_res, net_max, 0.3 * budget.remaining(), seed, workers)
        if nc is not None:
            info["count_network"] = {"arcs": nc["arcs"], "status": nc["status"]}
            if math.isfinite(nc["bound"]):
                count_ub = min(count_ub, prep.base_count + int(math.floor(nc["bound"] + 1e-9)))
            if nc["routes"] is not None:
                cand = local_routes(prep, prep.to_plan(nc["routes"]))
                best, best_key, _ = keep_better(prep, best, best_key, cand)
            count_proven = -best_key[0] >= count_ub
    for _ in range(0 if count_proven else max_rounds):
        if budget.expired(0.2):
            timed_out = True
            break
        info["rounds"][0] += 1
        r = model.solve(1, 0, budget.remaining() - 0.2, seed, workers, best, None, lin)
        if math.isfinite(r["bound"]):
            count_ub = min(count_ub, prep.base_count + int(math.floor(r["bound"] + 1e-9)))
        best, best_key, _ = keep_better(prep, best, best_key, r["routes"])
        if -best_key[0] >= count_ub:
            count_proven = True
            break
        if r["routes"] is None or not r["proven"]:
            timed_out = True
            break
        if not model.refine(r["routes"], r.get("S")):
            stalled = True
            break
    times["count"] = time.perf_counter() - t_start
    t_start = time.perf_counter()
    fig_lb: float | None = None
    k_goal = -best_key[0] - prep.base_count
    scale = {"area": AREA_UNIT, "sum_start": h, "makespan": h}[objective]
    base = {"area": prep.base_area, "sum_start": prep.base_sum_start, "makespan": 0.0}[objective]
    model.refine(best, None)
    use_net = bool(options.get("network", True)) and objective in ("area", "sum_start")
    # every plan within the network's cutoff (at most the incumbent), with its Lagrangian
    # bound; then pruned to the guess
    net_all: TimeNetwork | None = None
    net: TimeNetwork | None = None
    net_cut: float | None = None
    guess = float(options.get("network_guess", NETWORK_GUESS))  # margin of the guessed cutoff
    margins = tuple(float(x) for x in options.get("network_margins", NETWORK_MARGINS))
    net_cache: dict[float, dict[str, TimeNetwork]] = {}  # coarse levels, kept across rebuilds
    uncapped = False
    ip_cut: float | None = None  # the cutoff at which the network-only model handed over
    ip_nogoods: list[list[tuple[int, int, int]]] = []
    ip_full = False  # the next network-only solve searches on past its first solution

    def raise_lb(value: float) -> None:
        nonlocal fig_lb
        fig_lb = max(fig_lb if fig_lb is not None else -math.inf, value)

    for _ in range(max_rounds):
        if budget.expired(0.2):
            timed_out = True
            break
        info["rounds"][1] += 1
        incumbent = best_key[1] - base  # figure of the free fires
        cut = incumbent if objective in ("area", "sum_start") else None
        if use_net and cut is not None and net_all is None:
            t_net = time.perf_counter()
            for res_try in (net_res, 5.0 * net_res, 10.0 * net_res):  # coarser when too large
                net_all = pruned_network(prep, res_try, incumbent, k_goal, net_max,
                                         time_limit=budget.remaining() * 0.5,
                                         margins=(margins[0], margins[1]),
                                         cache=net_cache.setdefault(res_try, {}))
                if net_all is not None or budget.expired(0.2):
                    break
            if net_all is None or net_all.lagrangian_bound is None:
                # no network from here on: never solve with one pruned for another cutoff
                use_net, net_all, net, net_cut = False, None, None, None
                info["network"] = {"used": False, "resolution_s": net_res,
                                   "reason": "too large, too slow or not acyclic"}
            else:
                L = net_all.lagrangian_bound
                held = incumbent if net_all.cutoff is None else net_all.cutoff
                info["network"] = {"used": True, "resolution_s": net_all.resolution,
                                   "arcs_built": net_all.built_arcs, "arcs_kept": net_all.n_arcs,
                                   "lagrangian_bound": base + L, "holds_within": base + held,
                                   "builds": info.get("network", {}).get("builds", 0) + 1}
                # a bound on every plan within the network's cutoff (the others exceed it)
                raise_lb(base + min(L, held))
                net_cut = None
            times["network"] += time.perf_counter() - t_net
        if fig_lb is not None and best_key[1] - fig_lb <= tol * abs(best_key[1]) + 1e-9:
            fig_proven = True
            break
        if cut is not None and net_all is not None and net_all.lagrangian_bound is not None:
            # a guessed cutoff: if no plan lies within it, it is a proven bound, else the
            # optimum lies within it (every plan below the cutoff stays in the network)
            L = net_all.lagrangian_bound
            held = incumbent if net_all.cutoff is None else net_all.cutoff
            cut = min(incumbent, held, L + guess * max(abs(L), 1.0))
            if cut != net_cut:
                t_net = time.perf_counter()
                net, net_cut = lagrangian_prune(net_all, prep, cut, k_goal), cut
                info["network"]["arcs_kept"] = net.n_arcs
                info["network"]["cutoff"] = base + cut
                # a Lagrangian heuristic: the network's least reduced-cost walks, repaired
                # (repeats and missed fires dropped) and improved by the local search
                walks = walk_routes(net, prep, k_goal)
                if walks is not None:
                    cand = local_routes(prep, prep.to_plan(walks))
                    if cand is not None:
                        cand = improve_routes(prep, cand, budget.fraction(0.03))
                        best, best_key, took = keep_better(prep, best, best_key, cand)
                        if took:
                            info["network"]["walk_incumbent"] = best_key[1]
                times["network"] += time.perf_counter() - t_net
        ip_next = ""
        while net_all is not None and net is not None and cut is not None and cut != ip_cut:
            # first the network alone (tight LP, no big-M); the circuits if it does not close
            t_ip = time.perf_counter()
            left = budget.remaining() - 0.2
            if left < 0.5:
                break
            early = cut < incumbent and not ip_full
            ip = _network_ip(net, prep, k_goal, cut, scale, max(0.05, NETWORK_SOLVE_SHARE * left),
                             seed, workers, best, ip_nogoods, first_solution=early)
            ip_full = False
            times["network_ip"] = times.get("network_ip", 0.0) + time.perf_counter() - t_ip
            info["network"]["ip"] = info["network"].get("ip", []) + [ip["status"]]
            # plans excluded by a no-good are no better than the incumbent (see _network_ip)
            held_ip = min(cut, best_key[1] - base) if ip_nogoods else cut
            if ip["status"] == "INFEASIBLE":
                raise_lb(base + held_ip)
                if held_ip >= best_key[1] - base:
                    fig_lb = best_key[1]
                    ip_next = "proven"
                    break
                if net_all.cutoff is not None and cut >= net_all.cutoff:
                    margins = tuple(2.0 * x for x in margins)
                    net_all, net, net_cut = None, None, None
                guess *= 2.0
                ip_next = "next"
                break
            if math.isfinite(ip["bound"]):
                raise_lb(base + min(ip["bound"], held_ip))
            cand = local_routes(prep, prep.to_plan(ip["routes"])) if ip["routes"] else None
            best, best_key, improved = keep_better(prep, best, best_key, cand)
            if fig_lb is not None and best_key[1] - fig_lb <= tol * abs(best_key[1]) + 1e-9:
                ip_next = "proven"
                break
            if improved:
                ip_next = "next"  # re-prune the network to the new incumbent first
                break
            if early and ip["routes"] and not ip["proven"]:
                ip_full = True  # stopped at a first solution that did not help: search on
                continue
            if not ip["proven"] or not ip["routes"]:
                ip_cut = cut  # the circuits take over at this cutoff
                break
            # its plan is no better than the incumbent: exclude it, look for the next one
            ip_nogoods.append([(i, ([-1] + r)[q], j) for i, r in enumerate(ip["routes"])
                               for q, j in enumerate(r)])
        if ip_next == "proven":
            fig_proven = True
            break
        if ip_next == "next":
            continue
        # with a network, a solve is capped so that a better plan it finds re-prunes the
        # network (to the new incumbent) before the proof is attempted; an uncapped solve
        # follows a capped one that found nothing better
        left = budget.remaining() - 0.2
        capped = net_all is not None and not uncapped and left > 2.0 * NETWORK_SOLVE_MIN_S
        tl = max(NETWORK_SOLVE_MIN_S, NETWORK_SOLVE_SHARE * left) if capped else left
        r = model.solve(2, k_goal, tl, seed, workers, best, cut, lin,
                        net if net_all is not None else None)
        uncapped = False
        if r["status"] == "INFEASIBLE" and cut is not None:
            # no plan's image lies within the cutoff: every plan's figure exceeds it
            raise_lb(base + cut)
            if cut >= incumbent:
                fig_lb = best_key[1]
                fig_proven = True
                break
            if net_all is not None and net_all.cutoff is not None and cut >= net_all.cutoff:
                # nothing within the network's own guessed cutoff: rebuild it for more plans
                margins = tuple(2.0 * x for x in margins)
                net_all, net, net_cut = None, None, None
            guess *= 2.0
            continue
        if math.isfinite(r["bound"]):
            # CP-SAT bounds the plans within the cutoff; the others exceed the cutoff
            raise_lb(base + min(scale * r["bound"], cut if cut is not None else math.inf))
        best, best_key, improved = keep_better(prep, best, best_key, r["routes"])
        if fig_lb is not None and best_key[1] - fig_lb <= tol * abs(best_key[1]) + 1e-9:
            fig_proven = True
            break
        if not r["proven"] and capped and not budget.expired(0.5):
            uncapped = not improved  # better plan: re-prune and retry; none: no cap next
            continue
        if r["routes"] is None or not r["proven"]:
            timed_out = True
            break
        if not model.refine(r["routes"], r.get("S")):
            stalled = True
            break
    info["stalled"] = stalled
    times["figure"] = time.perf_counter() - t_start - times["network"]
    res = finish(prep, prep.to_plan(best), "cpsat", started=started, count_ub=count_ub,
                 fig_lb=fig_lb, optimal_claim=count_proven and fig_proven, timed_out=timed_out,
                 info=info, rel_tol=tol)
    res.info["tolerance"] = float(res.info["gap_abs"])
    return res
