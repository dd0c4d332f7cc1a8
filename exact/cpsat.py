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
the circuits run, restricted to and tied with the network's arcs. With
``cutoff`` the cutoff is the incumbent's figure less the tolerance: a proof
that nothing lies within it certifies the best start plan.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from instances import Instance, MissionState, Plan, Result
from instances.objectives import OBJECTIVES, Objective

from . import backend
from .backend import Search
from .cpsat_model import AREA_UNIT, SCALE, CircuitModel, check_ticks, tangent_row
from .cpsat_network import network_count, network_ip
from .driver import CountSolve, NetworkGuide, Phase, count_rounds
from .incumbent import Routes
from .network_plans import walk_routes
from .options import (
    LINEARIZATION,
    NETWORK_GUESS,
    NETWORK_MAX_ARCS,
    NETWORK_RESOLUTION,
    RESOLUTION,
    CpsatOptions,
)
from .progress import OnBound, OnIncumbent, reports_progress
from .time_network import TimeNetwork
from .warm_start import warm_start_incumbent

__all__ = ["AREA_UNIT", "LINEARIZATION", "NETWORK_GUESS", "NETWORK_MARGINS", "NETWORK_MAX_ARCS",
           "NETWORK_RESOLUTION", "RESOLUTION", "SCALE", "CircuitModel", "solve", "tangent_row"]

#: cpsat's default guessed cutoffs of the finer levels of a large network (``network_margins``)
NETWORK_MARGINS: tuple[float, float] = CpsatOptions.network_margins
#: a figure-phase CP-SAT solve over a network gets this share of the remaining time (at
#: least NETWORK_SOLVE_MIN_S) while it may still find a better plan (see solve)
NETWORK_SOLVE_SHARE = 0.3
NETWORK_SOLVE_MIN_S = 3.0
#: the share of the time left a network build may take: at the paper's size nothing proves
#: without the network (the circuits' LP is that of big-M sequencing)
NETWORK_BUILD_SHARE = 0.85
#: seconds kept back from every CP-SAT solve for re-scoring and the result
RESERVE_S = 0.2


class _FigureSearch:
    """The figure phase of ``cpsat`` (module docstring), one step per method.

    Each round: (re)build the network when it is missing (:meth:`network`),
    guess a cutoff and prune the network to it, with the Lagrangian walks as
    candidates (:meth:`guess`), solve the network alone under it
    (:meth:`network_only`), and when that does not conclude, the circuits
    tied to the network (:meth:`circuits`).
    """

    def __init__(self, search: Search, model: CircuitModel):
        self.s, self.model = search, model
        o: CpsatOptions = search.options
        self.o = o
        obj = search.prep.objective
        self.scale = AREA_UNIT if obj == "area" else o.resolution
        self.cuts = obj in ("area", "sum_start")
        self.use_net = bool(o.network) and self.cuts
        self.guide = NetworkGuide(search, o, (o.network_margins[0], o.network_margins[1]),
                                  RESERVE_S, NETWORK_BUILD_SHARE)
        self.net: TimeNetwork | None = None  # the network pruned to net_cut
        self.net_cut: float | None = None
        self.uncapped = False  # the next circuit solve is not capped
        self.ip_cut: float | None = None  # the cutoff at which the network-only model handed over
        self.ip_nogoods: list[list[tuple[int, int, int]]] = []
        self.ip_full = False  # the next network-only solve searches on past its first solution

    def closed(self) -> bool:
        """Whether the incumbent is within the tolerance of the bound."""
        s = self.s
        return s.fig_lb is not None and s.gap() <= self.o.tolerance * abs(s.inc.figure) + 1e-9

    def target(self) -> float:
        """Cutoff mode's cutoff (free part): a plan below it beats the incumbent by more than
        the tolerance, so proving that none exists certifies the incumbent."""
        s = self.s
        return s.inc.figure - s.prep.offset - (1.0 - 1e-9) * self.o.tolerance * abs(s.inc.figure)

    def run(self) -> None:
        s = self.s
        self.model.refine(s.inc.routes, None)
        for _ in range(self.o.max_rounds):
            if s.budget.expired(RESERVE_S):
                s.timed_out = True
                return
            s.info["rounds"][1] += 1
            incumbent = s.inc.figure - s.prep.offset  # figure of the free fires
            cut = incumbent if self.cuts else None
            if self.o.cutoff and cut is not None:
                cut = self.target()
            if not self.closed() and self.use_net and self.guide.net is None:
                self.network(cut if self.o.cutoff else None)
            if self.closed():
                s.fig_proven = True
                return
            if cut is not None and self.guide.net is not None:
                cut = self.guess(cut if self.o.cutoff else None)
            step = self.network_only(cut, incumbent)
            if step == "proven":
                s.fig_proven = True
                return
            if step == "next":
                continue
            if self.circuits(cut, incumbent):
                return

    def network(self, cutoff: float | None = None) -> None:
        """Build the network for the plans within the incumbent (or ``cutoff``); its bound; or give it up."""
        if self.guide.build(cutoff) is None:
            # no network from here on: never solve with one pruned for another cutoff
            self.use_net, self.net, self.net_cut = False, None, None
            return
        self.s.raise_lb(self.guide.bound())  # every plan within its cutoff; the others exceed it
        self.net_cut = None

    def guess(self, fixed: float | None = None) -> float:
        """The guessed cutoff (or ``fixed``, at most the network's), the network pruned to it
        and its Lagrangian walks offered."""
        s = self.s
        cut = self.guide.cutoff()
        if fixed is not None and self.guide.net is not None:
            cut = min(fixed, self.guide.held(s.inc.figure - s.prep.offset, self.guide.net))
        if cut != self.net_cut:
            t = time.perf_counter()
            self.net, self.net_cut = self.guide.prune(cut), cut
            s.info["network"]["arcs_kept"] = self.net.n_arcs
            s.info["network"]["cutoff"] = s.prep.offset + cut
            # a Lagrangian heuristic: the network's least reduced-cost walks, repaired
            # (repeats and missed fires dropped)
            if s.inc.offer_plan(walk_routes(self.net, s.prep, s.k_goal)):
                s.info["network"]["walk_incumbent"] = s.inc.figure
            s.info["time_s"]["network"] += time.perf_counter() - t
        return cut

    def network_only(self, cut: float | None, incumbent: float) -> str:
        """Solve the pruned network alone under ``cut`` until it concludes.

        Returns ``"proven"``, ``"next"`` (a new round: better plan or new
        guess) or ``""`` (the circuits take over).
        """
        s, base = self.s, self.s.prep.offset
        while (self.guide.net is not None and self.net is not None and cut is not None
               and cut != self.ip_cut):
            # first the network alone (tight LP, no big-M); the circuits if it does not close
            t = time.perf_counter()
            left = s.budget.remaining() - RESERVE_S
            if left < 0.5:
                return ""
            early = cut < incumbent and not self.ip_full
            ip = network_ip(self.net, s.prep, s.k_goal, cut, self.scale,
                            max(0.05, NETWORK_SOLVE_SHARE * left), s.seed, self.o.workers,
                            s.inc.routes, self.ip_nogoods, first_solution=early)
            self.ip_full = False
            times = s.info["time_s"]
            times["network_ip"] = times.get("network_ip", 0.0) + time.perf_counter() - t
            s.info["network"]["ip"] = s.info["network"].get("ip", []) + [ip.status]
            # plans excluded by a no-good are no better than the incumbent (see network_ip)
            held = min(cut, s.inc.figure - base) if self.ip_nogoods else cut
            if ip.status == "INFEASIBLE":
                if self.guide.nothing_within(held) or self.closed():
                    return "proven"
                if self.guide.net is None:
                    self.net, self.net_cut = None, None
                return "next"
            if math.isfinite(ip.bound):
                s.raise_lb(base + min(ip.bound, held))
            improved = s.inc.offer_plan(ip.routes or None)
            if self.closed():
                return "proven"
            if improved:
                return "next"  # re-prune the network to the new incumbent first
            if early and ip.routes and not ip.proven:
                self.ip_full = True  # stopped at a first solution that did not help: search on
                continue
            if not ip.proven or not ip.routes:
                self.ip_cut = cut  # the circuits take over at this cutoff
                return ""
            # its plan is no better than the incumbent: exclude it, look for the next one
            self.ip_nogoods.append([(i, ([-1] + r)[q], j) for i, r in enumerate(ip.routes)
                                    for q, j in enumerate(r)])
        return ""

    def circuits(self, cut: float | None, incumbent: float) -> bool:
        """One circuit solve under ``cut`` (tied to the network); whether the phase ends.

        With a network, a solve is capped so that a better plan it finds
        re-prunes the network (to the new incumbent) before the proof is
        attempted; an uncapped solve follows a capped one that found nothing
        better.
        """
        s, o = self.s, self.o
        left = s.budget.remaining() - RESERVE_S
        capped = self.guide.net is not None and not self.uncapped and left > 2.0 * NETWORK_SOLVE_MIN_S
        tl = max(NETWORK_SOLVE_MIN_S, NETWORK_SOLVE_SHARE * left) if capped else left
        r = self.model.solve(Phase.FIGURE, s.k_goal, tl, s.seed, o.workers, s.inc.routes, cut,
                             o.linearization_level,
                             self.net if self.guide.net is not None else None)
        self.uncapped = False
        if r.status == "INFEASIBLE" and cut is not None:
            # no plan's image lies within the cutoff: every plan's figure exceeds it
            if self.guide.nothing_within(cut, incumbent) or self.closed():
                s.fig_proven = True
                return True
            if self.guide.net is None:
                self.net, self.net_cut = None, None
            return False
        if math.isfinite(r.bound):
            # CP-SAT bounds the plans within the cutoff; the others exceed the cutoff
            s.raise_lb(s.prep.offset + min(self.scale * r.bound,
                                           cut if cut is not None else math.inf))
        improved = s.inc.offer(r.routes)
        if self.closed():
            s.fig_proven = True
            return True
        if not r.proven and capped and not s.budget.expired(0.5):
            self.uncapped = not improved  # better plan: re-prune and retry; none: no cap next
            return False
        if r.routes is None or not r.proven:
            s.timed_out = True
            return True
        if not self.model.refine(r.routes, r.starts):
            s.stalled = True
            return True
        return False


class CpsatBackend:
    """``cpsat`` behind the :class:`exact.backend.ExactBackend` skeleton."""

    name = "cpsat"
    options_type = CpsatOptions

    def supports(self, objective: Objective) -> bool:
        """The circuit model knows the built-in figures by name (area, sum_start, makespan)."""
        return objective.name in OBJECTIVES

    def prepare(self, search: Search) -> None:
        o: CpsatOptions = search.options
        search.info.update({"resolution_s": o.resolution, "area_unit_m2": AREA_UNIT,
                            "rounds": [0, 0]})
        check_ticks(search.prep.instance, search.prep, o.resolution)
        search.model = CircuitModel(search.prep, o.resolution)

    def incumbent(self, search: Search) -> Sequence[Routes | None]:
        return warm_start_incumbent(search)

    def count_phase(self, search: Search) -> None:
        o: CpsatOptions = search.options
        prep, budget = search.prep, search.budget
        if not search.count_proven and o.network and not budget.expired(0.5):
            # the unpruned network's most fires over walks: a count bound (and a candidate)
            nc = network_count(prep, o.network_resolution, o.network_max_arcs,
                               0.3 * budget.remaining(), search.seed, o.workers)
            if nc is not None:
                search.info["count_network"] = {"arcs": nc.arcs, "status": nc.status}
                if math.isfinite(nc.bound):
                    search.count_ub = min(search.count_ub,
                                          prep.base_count + int(math.floor(nc.bound + 1e-9)))
                search.inc.offer_plan(nc.routes)
                search.count_closed()
        model: CircuitModel = search.model

        def solve(seconds: float) -> CountSolve:
            r = model.solve(Phase.COUNT, 0, seconds, search.seed, o.workers, search.inc.routes,
                            None, o.linearization_level)
            ub = int(math.floor(r.bound + 1e-9)) if math.isfinite(r.bound) else None
            return CountSolve(ub, r.routes, r.proven, r.starts)

        count_rounds(search, solve, lambda r: model.refine(r.routes or [], r.starts),
                     lambda: RESERVE_S, o.max_rounds)

    def figure_phase(self, search: Search) -> None:
        _FigureSearch(search, search.model).run()

    def finish(self, search: Search) -> Result:
        search.info["stalled"] = search.stalled
        times = search.info.get("time_s", {})
        if "figure" in times:
            times["figure"] -= times.get("network", 0.0)
        res = search.result("cpsat", rel_tol=search.options.tolerance)
        res.info["tolerance"] = float(res.info["gap_abs"])
        return res


@reports_progress
def solve(
    instance: Instance,
    *,
    objective: str = "area",
    time_limit: float | None = None,
    seed: int = 0,
    state: MissionState | None = None,
    observed: npt.NDArray[np.bool_] | None = None,
    start_plans: Sequence[Plan] | None = None,
    on_incumbent: OnIncumbent | None = None,
    on_bound: OnBound | None = None,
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
    on_incumbent, on_bound
        Called with every better plan found and every bound proven on the way
        (:mod:`exact.progress`).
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
        coarse level), ``network_memory`` (bool, default True: the network's
        walks remember the fire they left and may not go straight back to it,
        :mod:`exact.network_memory`, with multipliers raised by subgradient
        ascent), ``cutoff`` (bool, default False: certify the best start plan;
        the figure phase looks only for plans better than it by more than the
        tolerance, with every network level built for that cutoff, so the
        status is ``optimal`` exactly when none exists and the count is
        proven, else ``time_limit`` or ``feasible`` with the bound reached).

    Returns
    -------
    Result
        ``info["tolerance"]``: the certified absolute gap between the
        re-scored figure and the proven bound. ``info["network"]``: arcs
        built and kept, the Lagrangian bound, the last cutoff.
        ``info["time_s"]``: seconds spent on the incumbent, the count phase,
        the network and the CP-SAT figure phase.
    """
    return backend.run(CpsatBackend(), instance, objective=objective, time_limit=time_limit,
                       seed=seed, state=state, observed=observed, start_plans=start_plans,
                       on_incumbent=on_incumbent, on_bound=on_bound, options=options)
