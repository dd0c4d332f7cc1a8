"""CP-SAT's circuit model: one circuit per UAV, integer time, tangent envelopes, and its refinement.

Time is integer at resolution ``h`` seconds per tick; areas are integers in
units of :data:`AREA_UNIT` m^2. The model is a relaxation of the continuous
problem under the map ``S = floor(t / h)`` (:mod:`exact.cpsat` gives the
argument); :meth:`CircuitModel.refine` adds tangents at the true and model
start times of a solution and no-goods on its truly missed route prefixes.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from instances import Instance, physics

from .driver import Phase, Solve
from .incumbent import Routes
from .problem import Prepared
from .solvers import cpsat_solver
from .time_network import TimeNetwork

AREA_UNIT = 0.01  # m^2 per area unit
SCALE = 1 << 20  # tangent coefficient scale K


def tangent_row(c: float, beta: float) -> tuple[int, int]:
    """``(kb, rhs)`` with ``K V - kb S >= rhs`` valid for ``V >= floor(c + beta S)``, ``S >= 0``."""
    kb = int(math.floor(SCALE * beta))
    rhs = int(math.floor(SCALE * c - SCALE)) + 1
    return kb, rhs


#: CP-SAT's integer variables are 64-bit and its tangent rows multiply them by ``SCALE``
#: (2^20): a deadline beyond this many ticks, or areas beyond this many area units, cannot
#: be modelled (2^40 ticks of 0.01 s are 348 years; 2^40 units of 0.01 m^2 are 11,000 km^2).
MAX_TICKS = 2**40
MAX_AREA_UNITS = 2**40


def check_ticks(instance: Instance, prep: Prepared, h: float) -> None:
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


class CircuitModel:
    """The circuit model's pairs, arcs, tangent points and no-goods (they grow by :meth:`refine`)."""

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
                    if a != b and physics.in_time(physics.start_time(
                            float(ca + prep.travel[i, a, b]), float(prep.t0[b])),
                            float(prep.deadline[i, b])):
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
        t = physics.start_time(tick * self.h, float(self.prep.t0[k]))
        a = float(self.prep.area(k, t))
        d = self.prep.area_slope(k, t)
        return (a - d * t) / AREA_UNIT, d * self.h / AREA_UNIT

    def build(self, phase: Phase, k_min: int, cutoff: float | None = None,
              net: TimeNetwork | None = None) -> tuple[Any, dict[str, Any]]:
        """The CP-SAT model of ``phase`` (the figure at count ``>= k_min``, under ``cutoff``)."""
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
                lb = physics.start_time(ea + float(prep.quench(i, a, ea))
                                        + float(prep.travel[i, a, b]), float(prep.t0[b]))
                gain = int(math.floor(lb / h)) - self.lo[(i, b)]
                if gain > 0:
                    into.setdefault((i, b), []).append((lit, gain))
        for p, lits in into.items():
            md.add(S[p] >= self.lo[p] + sum(g * lit for lit, g in lits))
        for p in self.pairs:
            for t in self.q_points[p]:
                qc, qb = self._q_tangent(p, t)
                kb, rhs = tangent_row(qc, qb)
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
        if phase is Phase.COUNT:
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
                        kb, rhs = tangent_row(ac, ab)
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
                floor_t = int(math.floor(prep.base / h))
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

    def solve(self, phase: Phase, k_min: int, time_limit: float, seed: int, workers: int,
              hint: Routes | None, cutoff: float | None = None,
              linearization: int | None = None, net: TimeNetwork | None = None) -> Solve:
        """Build and solve ``phase``'s model; its routes, proof and bound (in ticks or units)."""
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
        bound = float(solver.best_objective_bound)
        if st == cp_model.INFEASIBLE:
            bound = math.inf if phase is Phase.FIGURE else -math.inf
        routes: Routes | None = None
        starts: dict[tuple[int, int], int] | None = None
        if st in (cp_model.OPTIMAL, cp_model.FEASIBLE):
            succ = {}
            for (i, a, b), lit in v["arc"].items():
                if solver.boolean_value(lit):
                    succ[(i, a)] = b
            routes = [[] for _ in range(self.prep.m)]
            for i in range(self.prep.m):
                cur, seen = succ.get((i, -1), -2), set()
                while cur >= 0 and cur not in seen:
                    routes[i].append(cur)
                    seen.add(cur)
                    cur = succ.get((i, cur), -2)
            starts = {p: solver.value(var) for p, var in v["S"].items()}
        return Solve(solver.status_name(st), routes, st == cp_model.OPTIMAL, bound, starts)

    def refine(self, routes: Routes, S: dict[tuple[int, int], int] | None) -> bool:
        """Tangents at the true and model start ticks of ``routes``, no-goods on missed prefixes;
        whether anything was added."""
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
