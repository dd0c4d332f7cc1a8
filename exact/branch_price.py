"""Branch-and-price for the route set-packing model: exact at the paper's scale.

The ``routes`` backend solves small instances by enumerating every route. At
5 UAVs x 25 fires the routes number in the millions, so this module proves
optimality the way modern branch-price-and-cut codes for routing do (root
column generation, reduced-cost route enumeration, a MIP over the survivors;
branching when the survivors are too many). For each phase of the
lexicographic objective (the count, then the figure at the proven count):

1. **Incumbent.** The best of the start plans (the registered heuristics'
   plans passed as ``start_plans``); after the root, a restricted-master MIP
   over the generated columns and the exact pair re-optimisation
   (:func:`exact.lns.pair_improve`).
2. **Root column generation** over ng-routes (:func:`exact.labelling._price`).
   For any duals ``y >= 0`` of the fire rows (``<= 1``) and ``sigma >= 0`` of
   the count row (``>= k``), every plan ``x`` satisfies

   ``cost(x) >= D + sum_i rc_i(r_i)``, ``D = sigma k - sum_k y_k``,

   where ``rc_i(r) = cost(r) + sum_{k in r} (y_k - sigma)`` is the reduced cost
   without the UAV's own dual and ``r_i`` is UAV ``i``'s route (the empty
   route has ``rc = 0``). With ``m_i = min(0, min_r rc_i(r))`` over ng-routes
   (a superset of the elementary routes), ``LB = D + sum_i m_i`` is a valid
   Lagrangian bound at every iteration; the generation stops early when it
   reaches the incumbent (**early termination on the dual bound**).
3. **Reduced-cost route enumeration** (reduced-cost fixing of labels). A plan
   cheaper than the incumbent ``UB`` has ``rc_i(r_i) < UB - D - sum_{i' != i}
   m_{i'} = (UB - LB) + m_i`` for every UAV, so only routes under that
   threshold can be in it. They are enumerated exactly (elementary, exact
   physics, the dominance of :mod:`exact.labelling`), and a label is dropped
   as soon as its reduced cost plus a **completion bound** exceeds the
   threshold. The completion bound ``H_i(j, g)`` is the least reduced cost of
   any continuation (fires may repeat) after completing fire ``j`` at a time
   ``>= g * delta``, computed by a backward dynamic program over a time grid:
   starts are taken from the rounded-down completion, so every real
   continuation costs at least ``H`` (the figure and the feasibility are
   monotone in the start time).
4. **MIP over the surviving columns** (HiGHS, the incumbent as start). Every
   plan better than ``UB`` is made of surviving columns, so the MIP's optimum
   (or ``UB`` when the MIP finds nothing better) is the global optimum and its
   bound a global bound.
5. **Branching.** When the survivors exceed ``max_columns``, the node is
   split on the fractional fire-UAV assignment closest to 1/2 of the LP
   (``fire j by UAV i`` / ``not by UAV i``: both children restrict the pricing
   through the UAV's allowed fires, so each child is the same problem on a
   smaller instance), depth first on the better bound, every node with the
   same three steps; a node whose bound reaches ``UB`` is pruned. The bound
   of the tree is the least bound of its open nodes.

The count phase is the same with the figure replaced by ``-|r|`` and ``UB``
by ``-(k + 1)`` (a plan better than the incumbent saves at least one more
fire); it is skipped when the incumbent saves every startable fire.
"""

from __future__ import annotations

import dataclasses
import functools
import logging
import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt
import scipy.sparse as sp

from .bounds import Bound, trivial_figure_bound
from .bp_master import Master
from .bp_pricing import CompletionBound, enumerate_rc
from .labelling import _ng_neighbours, _price, _route_cost
from .lns import pair_improve
from .ng_sets import forbid_cycles, is_ng_route
from .options import RoutesOptions
from .packing import _highs_packing
from .problem import Budget, Prepared

FloatArray = npt.NDArray[np.float64]

#: Progress log (``creds solve --log`` shows it on stderr).
LOG = logging.getLogger(__name__)

#: Default cap on the columns surviving the reduced-cost enumeration of one
#: node; above it the node is branched.
MAX_COLUMNS = RoutesOptions.max_columns

#: Surviving routes above which the root is priced again with ng-memory
#: :data:`NG_ESCALATE` before the full enumeration (a MIP over more routes is slow).
ESCALATE_COLUMNS = 15_000
NG_ESCALATE = 16
#: Rounds of dynamic ng-sets per node (:func:`exact.ng_sets.forbid_cycles`).
NG_ROUNDS = 20

#: Relative root gap above which the exact pair re-optimisation improves the incumbent
#: before the reduced-cost enumeration (whose size grows with the gap).
DEEP_GAP = 0.003


@dataclass
class NodeBound:
    """What a node's column generation proved (:meth:`Phase.column_generation`).

    Attributes
    ----------
    lb
        The best Lagrangian bound found (valid at any duals).
    y, sigma, m
        The duals at that bound (``y is None``: no pricing finished) and the
        per-UAV least reduced costs there.
    converged
        The bound reached the last master LP's value.
    lp_value, x
        The last master LP's value and column values.
    """

    lb: float = -math.inf
    y: FloatArray | None = None
    sigma: float = 0.0
    m: FloatArray | None = None
    converged: bool = False
    lp_value: float = math.nan
    x: FloatArray | None = None


@dataclass
class Node:
    """A branch-and-bound node: per UAV the fires it may serve, and fires that must be served."""

    allowed: npt.NDArray[np.bool_]
    bound: float = -math.inf
    depth: int = 0
    columns: list[tuple[int, tuple[int, ...]]] = field(default_factory=list)

    def admits(self, column: tuple[int, tuple[int, ...]]) -> bool:
        """Whether the node allows the column (every fire of the route to its UAV)."""
        i, r = column
        return all(self.allowed[i, k] for k in r)


# ----------------------------------------------------------------------------- one phase
@dataclass
class PhaseResult:
    """Outcome of one phase: best local routes, its cost, the proven bound and how it ended."""

    routes: list[list[int]]
    value: float
    bound: float
    proven: bool
    reason: str
    stats: dict[str, Any]


class Phase:
    """One lexicographic phase solved by branch-and-price (see the module docstring)."""

    def __init__(self, prep: Prepared, k_min: int | None, incumbent: list[list[int]],
                 budget: Budget, seed: int, ng_size: int = 8, max_columns: int = MAX_COLUMNS,
                 smoothing: float = 0.5, cb_cache: dict[bytes, CompletionBound] | None = None,
                 beam: int = 0, pricing: str = "auto"):
        self.prep, self.k_min, self.budget, self.seed = prep, k_min, budget, seed
        self.count_phase = k_min is None
        self.ng = _ng_neighbours(prep, ng_size)
        self.ng_size = ng_size
        self.max_columns = max_columns
        self.smoothing = smoothing
        self.columns_per_layer, self.columns_per_uav = 8, 20
        self.beam = beam  # labels per layer of the heuristic pricing (0: exact pricing only)
        self.pricing = pricing  # the exact pricing: auto, compiled (exact.ng_pricing) or vectorised
        self.known_costs: dict[tuple[int, tuple[int, ...]], float] = {}
        self.routes = [list(r) for r in incumbent]
        self.ub = self._cost(self.routes)
        self.stats: dict[str, Any] = {"nodes": 0, "cg_iterations": 0, "enumerated": [], "mip_s": 0.0}
        self._cb: dict[bytes, CompletionBound] = {} if cb_cache is None else cb_cache
        self._reported = -math.inf  # the best bound sent to on_bound (:meth:`_report_bound`)

    # -- helpers
    def _cost(self, routes: list[list[int]]) -> float:
        if self.count_phase:
            return -float(sum(len(r) for r in routes))
        return float(sum(_route_cost(self.prep, i, tuple(r)) for i, r in enumerate(routes) if r))

    def _tol(self) -> float:
        return 1e-9 * max(1.0, abs(self.ub))

    def _target(self) -> float:
        """Cost a plan must reach to beat the incumbent (count phase: one more fire)."""
        return self.ub - 1.0 + 1e-6 if self.count_phase else self.ub - self._tol()

    def _offer(self, routes: list[list[int]] | None) -> None:
        """Take ``routes`` as the incumbent if it is feasible for the phase and cheaper."""
        if routes is None:
            return
        for i, r in enumerate(routes):
            starts, ok = self.prep.route_schedule(i, r)
            if not ok or len(set(r)) != len(r):
                return
        if len({k for r in routes for k in r}) != sum(len(r) for r in routes):
            return
        n = sum(len(r) for r in routes)
        if not self.count_phase and n < (self.k_min or 0):
            return
        c = self._cost(routes)
        if c < self.ub - self._tol():
            self.routes, self.ub = [list(r) for r in routes], c

    def _price_offsets(self, y: FloatArray, sigma: float) -> FloatArray:
        """``price[k]`` such that a route's reduced cost is ``cost - sum price``."""
        return (1.0 - y) if self.count_phase else (sigma - y)

    # -- the node solve
    def column_generation(self, master: Master, node: Node, max_iter: int = 300) -> NodeBound:
        """Node column generation with dual smoothing; the best Lagrangian bound and its duals.

        Pricing runs at the smoothed duals ``alpha * best + (1 - alpha) * LP`` (Wentges),
        ``best`` being the duals of the best bound so far. The bound is valid at any duals,
        so each pricing gives a bound; when no column found there has a negative reduced
        cost at the LP duals (a mispricing), the next pricing uses the LP duals alone.
        The generation ends when the bound reaches the LP value (or the incumbent).
        """
        prep = self.prep
        best = NodeBound()
        sub = dataclasses.replace(prep, allowed=node.allowed)
        alpha = self.smoothing
        for _ in range(max_iter):
            if self.budget.expired(0.5):
                break
            lp = master.solve(self.budget.remaining())
            if lp is None:
                break
            self.stats["cg_iterations"] += 1
            best.lp_value = lp.value
            best.x = lp.x
            if self.beam and best.y is not None:
                # heuristic pricing (a beam of labels per layer): columns fast, no bound; the
                # exact pricing below runs first (a valid bound from the start) and then only
                # when the beam finds no improving column
                res = self._price_all(sub, node, lp.y, lp.sigma, beam=self.beam)
                if res is None:
                    return best
                new, known = res[2], res[3]
                p_lp = self._price_offsets(lp.y, lp.sigma)
                better = [c for c in new if c not in master.index and
                          known[c] - float(sum(p_lp[k] for k in c[1])) - lp.mu[c[0]]
                          < -1e-9 * max(1.0, abs(lp.value))]
                if better:
                    self.stats["heuristic_pricings"] = self.stats.get("heuristic_pricings", 0) + 1
                    master.add(better, known)
                    self.known_costs.update(known)
                    continue
            while True:
                if best.y is not None and alpha > 0:
                    y = alpha * best.y + (1 - alpha) * lp.y
                    sigma = alpha * best.sigma + (1 - alpha) * lp.sigma
                else:
                    y, sigma = lp.y, lp.sigma
                res = self._price_all(sub, node, y, sigma)
                if res is None:
                    return best
                lb, m_i, new, known = res
                if lb > best.lb:
                    best.lb, best.y, best.sigma, best.m = lb, y, sigma, m_i
                    if self.stats["nodes"] == 1:
                        self._report_bound(lb)
                LOG.info("%s node %d iteration %d: LP %.6g, bound %.6g, incumbent %.6g, %d columns",
                         "count" if self.count_phase else "figure", self.stats["nodes"],
                         self.stats["cg_iterations"], lp.value, best.lb, self.ub,
                         len(master.cols))
                # columns that improve the LP: negative reduced cost at the LP's own duals
                p_out = self._price_offsets(lp.y, lp.sigma)
                improving = [c for c in new if c not in master.index and
                             known[c] - float(sum(p_out[k] for k in c[1])) - lp.mu[c[0]]
                             < -1e-9 * max(1.0, abs(lp.value))]
                if improving or alpha == 0 or best.y is None:
                    break
                alpha = 0.0  # mispricing: price at the LP duals
            alpha = self.smoothing if improving else alpha
            if best.lb >= self._target():
                break  # early termination: the node cannot hold a better plan
            master.add(new, known)
            self.known_costs.update(known)
            if not improving or lp.value - best.lb <= 1e-9 * max(1.0, abs(lp.value)):
                best.converged = True
                break
        return best

    def _report_bound(self, lb: float) -> None:
        """Send a bound of the whole phase to the solve's ``on_bound`` when it improves.

        The root's Lagrangian bounds, then the tree's (the least bound of its open
        nodes, as subtrees close). In the count phase it is the count (the figure
        part is the trivial bound at the incumbent's count), in the figure phase the
        figure at the proven count. A run killed later keeps it.
        """
        prep = self.prep
        if prep.progress.on_bound is None or not lb > self._reported + self._tol():
            return  # nobody listens (no trivial figure bound to compute), or nothing new
        self._reported = lb
        inc = prep.base_count + sum(len(r) for r in self.routes)
        if self.count_phase:
            count = prep.base_count + max(0, int(math.floor(-lb + 1e-6)))
            b = Bound(max(count, inc), trivial_figure_bound(prep, inc), inc)
        else:
            b = Bound(inc, prep.offset + lb, inc)
        prep.progress.bound(b.as_dict(prep.objective))

    def _price_all(self, sub: Prepared, node: Node, y: FloatArray, sigma: float,
                   beam: int | None = None,
                   ) -> tuple[float, FloatArray, list[tuple[int, tuple[int, ...]]],
                              dict[tuple[int, tuple[int, ...]], float]] | None:
        """Price every UAV at duals ``(y, sigma)``: the Lagrangian bound, per-UAV minima, columns.

        With ``beam`` the pricing is heuristic (:func:`exact.labelling._price`): its bound and
        minima are not valid and must not be used as such.
        """
        prep = self.prep
        price = self._price_offsets(y, sigma)
        D = -float(y.sum()) + (0.0 if self.count_phase else sigma * float(self.k_min or 0))
        m_i = np.zeros(prep.m)
        new: list[tuple[int, tuple[int, ...]]] = []
        known: dict[tuple[int, tuple[int, ...]], float] = {}
        tables: dict[int, FloatArray] = {}  # one table per shared completion bound
        mode = None
        if beam is None and self._compiled():
            from . import ng_pricing  # imports numba: only when branch-and-price prices

            mode = ng_pricing.mode_of(prep, self.count_phase, True)
        for i in range(prep.m):
            cb = self._completion(i, node.allowed[i])
            if id(cb) not in tables:
                tables[id(cb)] = cb.table(-price, self.count_phase)
            H = tables[id(cb)]
            if mode is not None:
                pr = ng_pricing.price(sub, i, price, self.ng, self.budget, 2_000_000, mode, H,
                                      cb.delta, cb.G, self.columns_per_layer,
                                      self.columns_per_uav)
            else:
                pr = _price(sub, i, price, self.ng, self.budget, 2_000_000, self.count_phase,
                            functools.partial(cb.lookup, H), with_rc=True,
                            per_layer=self.columns_per_layer, max_routes=self.columns_per_uav,
                            beam=beam)
            if pr is None:
                return None
            m_i[i] = min(0.0, pr[0])
            for r, rc in pr[1]:
                new.append((i, r))
                known[(i, r)] = rc + float(sum(price[k] for k in r))
        return D + float(m_i.sum()), m_i, new, known

    def _completion(self, i: int, allowed: npt.NDArray[np.bool_]) -> CompletionBound:
        """The completion bound of UAV ``i``, built once over the root's allowed fires.

        A node only removes fires, so the root's bound (over more continuations)
        is still a lower bound at every node; one table per UAV keeps the memory
        flat however deep the tree grows.
        """
        return CompletionBound.shared(self.prep, self.prep.allowed, self._cb, i)

    def _enumerate(self, node: Node, cg: NodeBound, gap: float, cap: int
                   ) -> tuple[list[tuple[int, tuple[int, ...]]],
                              dict[tuple[int, tuple[int, ...]], float]] | None:
        """Every route with ``rc_i <= gap + m_i`` per UAV (``None`` past ``cap`` or the budget)."""
        prep = self.prep
        assert cg.y is not None and cg.m is not None, "a node bound from a finished pricing"
        price = self._price_offsets(cg.y, cg.sigma)
        cols: list[tuple[int, tuple[int, ...]]] = []
        known: dict[tuple[int, tuple[int, ...]], float] = {}
        tables: dict[int, FloatArray] = {}  # one table per shared completion bound
        for i in range(prep.m):
            thr = gap + float(cg.m[i]) + 1e-7 * max(1.0, abs(self.ub))
            cb = self._completion(i, node.allowed[i])
            if id(cb) not in tables:
                tables[id(cb)] = cb.table(-price, self.count_phase)
            H = tables[id(cb)]
            rc = enumerate_rc(prep, i, node.allowed[i], price, self.count_phase, thr, cb, H,
                              self.budget, cap - len(cols))
            if rc is None:
                return None
            for r, v in rc:
                cols.append((i, r))
                # the route's figure from its reduced cost (the labels carry it exactly up to
                # rounding; the plan returned is re-scored by the evaluator anyway)
                known[(i, r)] = v + float(sum(price[k] for k in r))
        return cols, known

    def _incumbent_columns(self, node: Node) -> list[tuple[int, tuple[int, ...]]] | None:
        """The incumbent's routes as columns, if the node admits all of them."""
        inc = [(i, tuple(r)) for i, r in enumerate(self.routes) if r]
        return inc if all(node.admits(c) for c in inc) else None

    def rc_heuristic(self, node: Node, cg: NodeBound) -> None:
        """Restricted enumeration: the routes of small reduced cost, then a short MIP.

        Optimal plans are made mostly of routes of small reduced cost, so a MIP over
        the routes within a fraction of the gap finds good plans fast; each better
        incumbent shrinks the gap, hence the exact enumeration that follows.
        """
        for frac in (0.05, 0.2):
            gap = self._target() - cg.lb
            if gap <= DEEP_GAP * max(1.0, abs(self.ub)) or self.budget.expired(1.0):
                return
            out = self._enumerate(node, cg, frac * gap, max(1000, self.max_columns // 8))
            if out is None:
                return
            cols, known = out
            inc = self._incumbent_columns(node)
            res = self._pack(list(dict.fromkeys(cols + (inc or []))), inc, known=known,
                             time_limit=min(20.0, 0.1 * self.budget.remaining()))
            if res is not None and res[0] is not None:
                self._offer(res[0])
            self.stats.setdefault("rc_heuristic_ub", []).append(self.ub)

    def enumerate_and_pack(self, node: Node, cg: NodeBound,
                           cap: int | None = None, leaf: bool = False) -> tuple[str, float]:
        """Reduced-cost enumeration then the MIP; returns (outcome, bound of the node).

        A ``leaf`` (every fire fixed to at most one UAV: nothing left to branch
        on) is enumerated up to :data:`MAX_COLUMNS` routes whatever
        ``max_columns`` says: its routes are few.
        """
        lb = cg.lb
        if self.count_phase:
            # the count LP is degenerate (integer costs, many routes tie at the threshold):
            # the enumeration would keep almost every route, so the count is branched
            return "too_many", lb
        t0 = time.perf_counter()
        limit = self.max_columns if cap is None else min(cap, self.max_columns)
        out = self._enumerate(node, cg, self._target() - lb, MAX_COLUMNS if leaf else limit)
        self.stats["enumerate_s"] = self.stats.get("enumerate_s", 0.0) + time.perf_counter() - t0
        if out is None:
            self.stats["enumerated"].append(None)
            return ("too_many" if not self.budget.expired(0.5) else "time"), lb
        cols, known = out
        self.stats["enumerated"].append(len(cols))
        LOG.info("node %d: %d routes within the reduced-cost gap %.6g; MIP over them",
                 self.stats["nodes"], len(cols), self._target() - lb)
        # the incumbent's routes (restricted to the node) as the MIP's start
        inc = self._incumbent_columns(node)
        cols = list(dict.fromkeys(cols + (inc or [])))
        if not cols:
            return "proven", self.ub
        res = self._pack(cols, inc, cutoff=self._target() + self._tol(), known=known)
        if res is None:
            return "time", lb
        routes, value, bound, optimal = res
        self._offer(routes)
        if optimal:
            return "proven", self.ub
        return "time", max(lb, min(bound, self.ub))

    def _pack(self, cols: list[tuple[int, tuple[int, ...]]],
              start: list[tuple[int, tuple[int, ...]]] | None, cutoff: float | None = None,
              known: dict[tuple[int, tuple[int, ...]], float] | None = None,
              time_limit: float | None = None
              ) -> tuple[list[list[int]] | None, float, float, bool] | None:
        """MIP over the columns: ``(routes or None, value, bound, optimal)``, ``None`` on a
        time-out without a proof. With a ``cutoff``, infeasibility proves that no plan of
        these columns is cheaper than the cutoff (``optimal`` with no routes)."""
        prep = self.prep
        nf, m, N = prep.nf, prep.m, len(cols)
        rows, cidx, vals = [], [], []
        cost = np.zeros(N)
        for n, (i, r) in enumerate(cols):
            for k in r:
                rows.append(k)
                cidx.append(n)
                vals.append(1.0)
            rows.append(nf + i)
            cidx.append(n)
            vals.append(1.0)
            if not self.count_phase:
                rows.append(nf + m)
                cidx.append(n)
                vals.append(float(len(r)))
            if self.count_phase:
                cost[n] = -float(len(r))
            elif known is not None and (i, r) in known:
                cost[n] = known[(i, r)]
            else:
                cost[n] = _route_cost(prep, i, r)
        n_rows = nf + m + (0 if self.count_phase else 1)
        A = sp.csc_matrix((vals, (rows, cidx)), shape=(n_rows, N))
        lo = np.full(n_rows, -np.inf)
        hi = np.ones(n_rows)
        if not self.count_phase:
            lo[-1], hi[-1] = float(self.k_min or 0), np.inf
        x0 = None
        if start is not None:
            pos = {c: n for n, c in enumerate(cols)}
            x0 = np.zeros(N, dtype=bool)
            for c in start:
                x0[pos[c]] = True
        t = time.perf_counter()
        # HiGHS's interrupt checks can be seconds apart on wide models (one root cut round
        # is one step), so a wide MIP stops early enough to return in time
        rem = self.budget.remaining()
        limit = rem - 0.3 - min(0.25 * rem, N * 1e-4)
        if time_limit is not None:
            limit = min(limit, time_limit)
        out = _highs_packing(A, lo, hi, cost, True, limit, self.seed,
                             start=x0, cutoff=None if x0 is not None else cutoff)
        self.stats["mip_s"] += time.perf_counter() - t
        if out.x is None:
            if out.infeasible:
                return None, math.inf, math.inf if cutoff is None else cutoff, True
            return None
        routes: list[list[int]] = [[] for _ in range(m)]
        for pos_ in np.flatnonzero(out.x > 0.5).tolist():
            ui, r = cols[pos_]
            routes[ui] = list(r)
        return routes, float(out.value), float(out.bound), bool(out.optimal)

    def heuristics(self, master: Master, deep: bool = False, lb: float = -math.inf) -> None:
        """Restricted-master MIP over the generated elementary columns; with ``deep``, also
        the exact pair re-optimisation (used when the gap is too wide to enumerate).

        In the count phase the pair moves come first and the MIP only if they leave a
        gap to ``lb``: the count MIP is degenerate (every plan of a count ties) and slow,
        while one exact pair move usually finds the fire the heuristics lost.
        """
        prep = self.prep

        def pairs() -> None:
            if not self.budget.expired(0.5):
                sub = Budget(max(0.3, min(0.2 * self.budget.remaining(), 10.0)))
                self._offer(pair_improve(prep, self.routes, sub))

        if self.count_phase:
            pairs()
            if lb >= self._target():
                return
        cols = [(i, r) for i, r in master.cols if len(set(r)) == len(r)]
        if cols and not self.budget.expired(0.5):
            inc = [(i, tuple(r)) for i, r in enumerate(self.routes) if r]
            known = dict(zip(master.cols, master.cost, strict=True))
            # a heuristic: a short time limit (its proof is not needed)
            res = self._pack(list(dict.fromkeys(cols + inc)), inc, known=known,
                             time_limit=min(30.0, 0.25 * self.budget.remaining()))
            if res is not None and res[0] is not None:
                self._offer(res[0])
        if deep and not self.count_phase:
            pairs()

    def _compiled(self) -> bool:
        """Whether this phase prices with :mod:`exact.ng_pricing` (``auto``: the count phase)."""
        return self.pricing == "compiled" or (self.pricing == "auto" and self.count_phase)

    def _branch_pair(self, master: Master, cg: NodeBound, node: Node) -> tuple[int, int] | None:
        x = cg.x
        if x is None:
            return None
        frac = np.zeros((self.prep.m, self.prep.nf))
        for n, v in enumerate(x[: len(master.cols)]):
            if v > 1e-9:
                i, r = master.cols[n]
                for k in set(r):
                    frac[i, k] += v
        score = np.where(node.allowed, np.abs(frac - 0.5), np.inf)
        score[(frac < 1e-6) | (frac > 1 - 1e-6)] = np.inf
        if not np.isfinite(score).any():
            return None
        flat = int(np.argmin(score))
        return flat // self.prep.nf, flat % self.prep.nf

    def run(self) -> PhaseResult:
        """Branch-and-price over the phase (depth first on the better child)."""
        prep = self.prep
        root = Node(prep.allowed.copy())
        stack = [root]
        open_bounds: list[float] = []
        reason = "proven"
        root_done = False
        while stack:
            if root_done:
                self._report_bound(min([self.ub] + [n.bound for n in stack]))
            if self.budget.expired(0.5):
                reason = "time_limit"
                break
            node = stack.pop()
            if node.bound >= self._target():
                continue
            self.stats["nodes"] += 1
            master = Master(prep, self.k_min)
            seed_cols: list[tuple[int, tuple[int, ...]]] = []
            for i in range(prep.m):
                seed_cols += [(i, (int(k),)) for k in np.flatnonzero(node.allowed[i])]
            seed_cols += [(i, tuple(r)) for i, r in enumerate(self.routes)
                          if r and all(node.allowed[i, k] for k in r)]
            seed_cols += node.columns  # the parent's columns this node admits
            node.columns = []
            master.add([c for c in seed_cols if is_ng_route(self.ng, c[1])], self.known_costs)
            cg = self.column_generation(master, node)
            for _ in range(NG_ROUNDS if self.count_phase else 0):
                # the LP uses routes that visit a fire twice: remember that fire along the
                # cycle (dynamic ng-sets) and solve the node again without those routes
                if cg.y is None or node.bound >= self._target() or \
                        cg.x is None or not forbid_cycles(self.ng, master.cols, cg.x):
                    break
                kept = [c for c in master.cols if is_ng_route(self.ng, c[1])]
                master = Master(prep, self.k_min)
                master.add(kept + [c for c in seed_cols if is_ng_route(self.ng, c[1])],
                           self.known_costs)
                self.stats["ng_rounds"] = self.stats.get("ng_rounds", 0) + 1
                cg2 = self.column_generation(master, node)
                if cg2.y is None:
                    break
                node.bound = max(node.bound, cg.lb)  # both bounds hold; cg2's duals go on
                cg = cg2
            if cg.y is None:
                # no LP bound: out of time, pricing over its label cap, or HiGHS failed on the
                # LP (every node LP is feasible, thanks to the artificial column). Either way
                # the node stays open: no proof is claimed for it
                reason = "time_limit" if self.budget.expired(0.5) else "no_lp_bound"
                open_bounds.append(node.bound)
                break
            node.bound = max(node.bound, cg.lb)
            self._offer(master.integral_plan(cg.x))
            if not root_done:
                self.stats["root_lb"] = cg.lb
                self.stats["root_converged"] = cg.converged
                if node.bound < self._target():
                    self.heuristics(master, lb=node.bound)
                # a wide root gap makes the enumeration large: improve the incumbent first
                if not self.count_phase and node.bound < self._target() and \
                        self.ub - node.bound > DEEP_GAP * max(1.0, abs(self.ub)):
                    self.heuristics(master, deep=True)
                    self.stats["root_ub_deep"] = self.ub
                if not self.count_phase and node.bound < self._target():
                    self.rc_heuristic(node, cg)
                root_done = True
                self.stats["root_ub"] = self.ub
            if node.bound >= self._target():
                continue
            escalate = node.depth == 0 and self.ng_size < NG_ESCALATE
            outcome, nb = self.enumerate_and_pack(node, cg, ESCALATE_COLUMNS if escalate else None)
            if outcome == "too_many" and escalate:
                # many routes under the threshold: the ng-route minima are loose, so price
                # again with a larger memory (tighter per-UAV minima, smaller thresholds)
                self.ng_size = NG_ESCALATE
                self.ng = self.ng | _ng_neighbours(prep, NG_ESCALATE)  # keeps the dynamic sets
                cg2 = self.column_generation(master, node)
                if cg2.y is not None:
                    cg = cg2
                    node.bound = max(node.bound, cg.lb)
                self.stats["ng_escalated"] = NG_ESCALATE
                if node.bound >= self._target():
                    continue
                outcome, nb = self.enumerate_and_pack(node, cg)
            if outcome == "too_many" and node.depth == 0:
                # a wide gap: improve the incumbent harder, then enumerate again
                self.heuristics(master, deep=True)
                self.stats["root_ub_deep"] = self.ub
                if node.bound >= self._target():
                    continue
                outcome, nb = self.enumerate_and_pack(node, cg)
            if outcome == "proven":
                continue
            if outcome == "time":
                reason = "time_limit"
                open_bounds.append(max(node.bound, nb))
                break
            pair = self._branch_pair(master, cg, node)
            if pair is None:
                # integral LP yet too many columns: split on the largest fire set's UAV arbitrarily
                pair = next(((i, k) for i in range(prep.m) for k in range(prep.nf)
                             if node.allowed[i, k] and node.allowed[:, k].sum() > 1), None)
                if pair is None:
                    outcome, nb = self.enumerate_and_pack(node, cg, leaf=True)
                    if outcome == "proven":
                        continue
                    reason = "time_limit" if outcome == "time" else "stalled"
                    open_bounds.append(max(node.bound, nb))
                    break
            i, k = pair
            yes = node.allowed.copy()
            yes[:, k] = False
            yes[i, k] = True
            no = node.allowed.copy()
            no[i, k] = False
            n_no = Node(no, node.bound, node.depth + 1)
            n_yes = Node(yes, node.bound, node.depth + 1)
            for child in (n_no, n_yes):
                child.columns = [c for c in master.cols if child.admits(c)]
            stack.append(n_no)
            stack.append(n_yes)
        open_bounds += [n.bound for n in stack]
        bound = min([self.ub] + open_bounds)
        proven = not open_bounds and reason == "proven"
        return PhaseResult(self.routes, self.ub, bound, proven, reason, self.stats)
