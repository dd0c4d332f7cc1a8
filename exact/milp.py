"""Arc-flow MILP (cvxpy + HiGHS or another MIP solver) with tangent cuts on the convex quench time.

Variables, per UAV ``i`` and fire ``j`` it may serve (observed, startable):

* ``x[i,a,b]`` binary arcs over ``{origin} + fires + {end}`` (``a != b``; fire
  arcs ``a -> b`` only when ``b`` can still start before its latest start
  after the earliest completion of ``a``);
* ``y[i,j]`` binary, fire ``j`` mitigated by ``i`` (flow through ``j``);
* ``T[i,j]``, ``Q[i,j]`` start and quench time, zero when ``y[i,j] = 0``
  (disaggregated per UAV, so that tangents need no big-M);
* ``A[j]`` area at start (``area``), ``z`` makespan (``makespan``).

Constraints: at most one arc out of each origin; in-flow = out-flow = ``y``;
``sum_i y[i,j] <= 1``; ``e[i,j] y <= T <= l[i,j] y`` (earliest and latest
start; ``l`` is the deadline less ``eps`` = :data:`DEADLINE_EPS`, or tighter,
see below); ``Q <= g(l) y``; big-M sequencing with the least ``M`` the windows
allow, ``T_b >= T_a + Q_a + tau_ab - M_ab (1 - x_ab) - e_b (1 - y_b)``,
``M_ab = l_a + g(l_a) + tau_ab - e_b``; the arrival cut
``T_b >= sum_a (earliest completion of a + tau_ab) x_ab``; 2-cycle cuts
``x_ab + x_ba <= y_a``; ``Q[i,j] >= (g(p) - g'(p) p) y + g'(p) T`` for tangent
points ``p`` of the convex quench time ``g`` (valid lower bounds, exact at
``p``), and the same for the convex area ``pi (r0 + s (t - t0))^2``. All rows
are assembled as scipy sparse matrices (no scalar cvxpy loops); the model
is :class:`exact.milp_model.Model`.

Lexicographic objective in two phases: (1) maximise ``sum y``, an integral
objective, under the cutoff ``incumbent + 1/2`` fires: only plans with more
fires are sought, and "nothing within it" proves the incumbent's count; (2)
with ``sum y >= k``, minimise the figure. Each phase
runs a cut loop: solve, extract the routes, re-time them with the exact
physics (earliest starts), and if the plan's true value differs from the
model's, add tangents at the true and the model start times (and a no-good on
any route prefix whose last fire is truly missed), then resolve. With
tangents at the true start times of a route the model can no longer
under-estimate that route's timing, so the loop ends after finitely many
rounds. Since tangents under-estimate, every model is a relaxation (of the
problem with the deadline margin ``eps``) and its proven MIP bound is a valid
bound. HiGHS's primal solution status is checked before any value is read.

**Count phase: the network of every plan** (``area``, ``sum_start``). When
start windows are wide (fires igniting late, so that a UAV may wait), the
sequencing rows alone give a weak LP (the count bound of a 1-UAV, 8-fire
instance stays at 8 through thousands of nodes). The time-expanded network of
:mod:`exact.time_network`, built without a cutoff at a coarse resolution
(every plan's walk is in it), joins the count model as a continuous flow
(:meth:`~exact.milp_model.Model._network_rows`): a time-indexed relaxation in
which each walk waits for the ignitions and meets the deadlines.

**Figure phase under a cutoff** (``area``, ``sum_start``). The time-expanded
network of :mod:`exact.time_network` is built for every plan within the
incumbent (:func:`~exact.time_network.pruned_network`), giving a Lagrangian
bound ``L``. A guessed cutoff ``c = min(incumbent, L (1 + g))`` (``g`` doubled
after each guess nothing lies within) restricts the model to what every plan
within ``c`` satisfies (:func:`~exact.time_network.plan_windows`, argued
there): only the legs with a surviving network arc, per pair a start window
from the least relaxed start entering it to the latest start at which its
figure stays below the figure cap, pairs without surviving arcs dropped. The
network's surviving arcs also join the model as a continuous flow
(:meth:`Model._network_rows`), which makes its LP about as tight as the
network's. HiGHS is given ``c`` as its objective cutoff: "nothing within the
cutoff" proves every plan's figure ``> c``; a bound from the restricted model
is a bound on the plans within ``c``, so ``min(bound, c)`` bounds all of them.
When ``c`` is the incumbent's figure, nothing within it proves the incumbent
optimal. The network and its pruning are this package's own relaxation (no
other backend's bound or plan is used for the proof); another backend's
*plan* may only enter as a start (``start_plans``, ``warm_start``, ``start``).

**Cutoff certificate** (option ``cutoff``). The best start plan's count and
figure are the cutoffs, with no guess below them: the count phase proves that
no plan has one fire more, the figure phase that no plan at that count lies
within the incumbent's figure (the network pruned to it, the model restricted
to what those plans satisfy). ``optimal`` then certifies the start plan (or a
better one found on the way); otherwise the bound proven so far is returned.

**Solvers** (option ``solver``): :mod:`exact.milp_solvers`.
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
from .bounds import REL_TOL
from .driver import CountSolve, NetworkGuide, Phase, count_rounds
from .incumbent import Routes, local_routes
from .milp_model import Model
from .network_plans import plan_windows
from .options import (
    NETWORK_GUESS,
    NETWORK_MARGINS,
    NETWORK_MAX_ARCS,
    NETWORK_RESOLUTION,
    MilpOptions,
)
from .problem import DEADLINE_EPS
from .progress import OnBound, OnIncumbent, reports_progress
from .time_network import TimeNetwork, build_network
from .warm_start import warm_start_incumbent

__all__ = ["NETWORK_GUESS", "NETWORK_MARGINS", "NETWORK_MAX_ARCS", "NETWORK_RESOLUTION", "solve"]

#: Up to this many arcs the count network's flow joins the count model (the figure
#: phase's cap is the option ``network_flow_arcs``).
NETWORK_FLOW_ARCS = 20_000
#: s per tick of the count model's network (:func:`_count_network`), tried in order.
COUNT_RESOLUTIONS = (1.0, 2.0, 5.0)


class _FigureSearch:
    """The figure phase of ``milp``: cut rounds under network-guided cutoffs (module docstring)."""

    def __init__(self, search: Search, model: Model):
        self.s, self.model, self.active = search, model, model
        self.o: MilpOptions = search.options
        self.guide = NetworkGuide(search, self.o, NETWORK_MARGINS, 0.5)
        if self.o.cutoff:
            # the cutoff certificate: no guesses below the incumbent, its figure is the cutoff
            self.guide.guess = math.inf
        self.net_cut: float | None = None

    def run(self) -> None:
        s, o = self.s, self.o
        if s.stalled:
            return
        if (o.network and s.prep.objective in ("area", "sum_start")
                and not s.budget.expired(0.5)):
            self.build()
        self.model.refine(s.inc.routes, None)  # tangents at the incumbent's true start times
        while not s.stalled and not s.fig_proven:
            incumbent = s.inc.figure - s.prep.offset
            cut = incumbent
            if self.guide.net is not None:
                cut = self.guess()
            if not self.rounds(cut, incumbent):
                break

    def build(self) -> None:
        """Build the network for the plans within the incumbent, and raise the bound to its own."""
        if self.guide.build() is not None:
            self.s.raise_lb(self.guide.bound())  # every plan within its cutoff; the others exceed it

    def guess(self) -> float:
        """The guessed cutoff; the model restricted to the plans within it."""
        s, cut = self.s, self.guide.cutoff()
        if cut != self.net_cut:
            net = self.guide.prune(cut)
            self.active = Model(s.prep, plan_windows(net, s.prep, cut, s.k_goal),
                                 net if net.n_arcs <= self.o.network_flow_arcs else None)
            self.active.refine(s.inc.routes, None)
            self.net_cut = cut
            s.info["network"].update(cutoff=s.prep.offset + cut, legs=len(self.active.arcs),
                                     binaries=self.active.nb)
        return cut

    def rounds(self, cut: float, incumbent: float) -> bool:
        """Cut rounds under ``cut``; whether to go on with a new guess (nothing within it)."""
        s, active = self.s, self.active
        for _ in range(self.o.max_rounds):
            if s.budget.expired(active.reserve()):
                s.timed_out = True
                return False
            s.info["rounds"][1] += 1
            hcut = cut + max(1e-6, 1e-7 * abs(cut))
            res = active.solve(Phase.FIGURE, s.k_goal, s.budget.remaining() - active.reserve(),
                               s.seed, cutoff=hcut, solver=self.o.solver)
            out = res.outcome
            # HiGHS prunes every node at the cutoff but may still keep a solution above it:
            # proven optimal above the cutoff means, like infeasible, none within it
            if out.status == "infeasible" or (out.proven and out.value > hcut):
                had = self.guide.net is not None
                if self.guide.nothing_within(cut, incumbent, settle=False):
                    return False
                if had and self.guide.net is None:
                    # nothing within the network's own guessed cutoff: rebuilt wider
                    self.build()
                    self.net_cut, self.active = None, self.model
                return True
            if math.isfinite(out.bound):
                # the model holds every plan within the cutoff; the others exceed it
                s.raise_lb(s.prep.offset + min(out.bound, cut))
            if res.routes is None:
                s.timed_out = True
                return False
            s.inc.offer(res.routes)
            if not out.proven:
                s.timed_out = True
                return False
            if s.fig_lb is not None and s.gap() <= max(1e-9, REL_TOL * abs(s.inc.figure)):
                s.fig_proven = True
                return False
            if not active.refine(res.routes, res.starts):
                s.stalled = True
                return False
        return False


def _count_network(search: Search) -> TimeNetwork | None:
    """The time-expanded network of every plan, as a flow in the count model (or ``None``).

    Built without a cutoff (every plan's walk is in it, module
    :mod:`exact.time_network`), at :data:`COUNT_RESOLUTIONS` s per tick, the first
    that stays within :data:`NETWORK_FLOW_ARCS` arcs; its flow makes the count
    model's LP a time-indexed one, much tighter than the sequencing rows alone
    when windows are wide (late ignitions).
    """
    s = search
    if not s.options.network or s.prep.objective not in ("area", "sum_start"):
        return None
    t = time.perf_counter()
    net = None
    for res in COUNT_RESOLUTIONS:
        if s.budget.expired(1.0):
            break
        net = build_network(s.prep, res, math.inf, 0, NETWORK_FLOW_ARCS,
                            time_limit=s.budget.fraction(0.1))
        if net is not None:
            break
    s.info["count_network"] = (None if net is None
                               else {"resolution_s": net.resolution, "arcs": net.n_arcs})
    s.info.setdefault("time_s", {})["count_network"] = time.perf_counter() - t
    return net


def _start_file(search: Search) -> tuple[Routes | None, ...]:
    """The plan of the ``start`` option's solution file, as local routes (a start plan)."""
    path = search.options.start
    if not path:
        return ()
    from instances import read_solution

    plan, _ = read_solution(path, search.prep.instance)
    return (local_routes(search.prep, plan),)


class MilpBackend:
    """``milp`` behind the :class:`exact.backend.ExactBackend` skeleton."""

    name = "milp"
    options_type = MilpOptions

    def supports(self, objective: Objective) -> bool:
        """The arc-flow model knows the built-in figures by name (area, sum_start, makespan)."""
        return objective.name in OBJECTIVES

    def prepare(self, search: Search) -> None:
        search.info.update({"rounds": [0, 0], "deadline_eps": DEADLINE_EPS})

    def incumbent(self, search: Search) -> Sequence[Routes | None]:
        return (*warm_start_incumbent(search), *_start_file(search))

    def count_phase(self, search: Search) -> None:
        o: MilpOptions = search.options
        if o.cutoff:  # what the certificate is about: the best start plan's value
            search.info["cutoff"] = {"mitigated": search.inc.count,
                                     search.prep.objective: search.inc.figure}
        net = None if search.count_proven else _count_network(search)
        model = search.model = Model(search.prep, None, net)
        search.info["binaries"] = model.nb

        def solve(seconds: float) -> CountSolve:
            # a cutoff half a fire above the incumbent: only plans with more fires are sought,
            # and "nothing within it" proves the incumbent's count
            k = search.inc.count - search.prep.base_count
            r = model.solve(Phase.COUNT, 0, seconds, search.seed, cutoff=-(k + 0.5),
                            solver=o.solver)
            out = r.outcome
            if out.status == "infeasible" or (out.proven and out.value > -(k + 0.5)):
                return CountSolve(k, None, True, None)
            return CountSolve(r.count_ub, r.routes, out.proven, r.starts)

        count_rounds(search, solve, lambda r: model.refine(r.routes or [], r.starts),
                     model.reserve, o.max_rounds)

    def figure_phase(self, search: Search) -> None:
        fs = _FigureSearch(search, search.model)
        fs.run()
        search.model = fs.active

    def finish(self, search: Search) -> Result:
        active: Model | None = search.model
        if active is not None:
            search.info["stalled"] = search.stalled
            search.info["cuts"] = (sum(len(v) for v in active.q_points.values())
                                   + sum(len(v) for v in active.a_points.values()))
            search.info["nogoods"] = len(active.nogoods)
        return search.result("milp")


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
    """Solve with the arc-flow MILP and a tangent-cut loop (see the module docstring).

    Parameters
    ----------
    instance
        The instance.
    objective
        ``area`` (canonical), ``sum_start`` or ``makespan``, lexicographic after
        the count of mitigated fires.
    time_limit
        Seconds for both phases and all cut rounds (``None``: no limit).
    seed
        HiGHS random seed.
    state
        Supported: ready times and positions per UAV, done fires excluded,
        locked first tasks (the locked part is fixed before modelling).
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
        ``max_rounds`` (int, default 50): cut rounds per phase;
        ``warm_start`` (bool, default False): also start from the plan of the
        ``routes`` backend (given a quarter of the time limit; its bound is
        not used); ``network`` (bool, default True: the network as a flow in the count
        model, and pruning the figure phase's
        model by the time-expanded network, ``area`` and ``sum_start``);
        ``network_resolution`` (s per tick, default 0.1), ``network_max_arcs``
        (default :data:`~exact.options.NETWORK_MAX_ARCS`), ``network_guess`` (first
        guessed cutoff above the network's Lagrangian bound, relative, default
        0.002); ``network_flow_arcs`` (default 20,000: up to this many pruned
        arcs the network's flow joins the figure phase's model); ``solver`` (default ``HIGHS``: any MIP solver cvxpy has installed,
        :mod:`exact.milp_solvers`); ``cutoff`` (bool, default False: certify the
        best start plan, module docstring); ``start`` (path of a
        ``creds-solution/1`` file whose plan joins the start plans).

    Returns
    -------
    Result
        ``optimal`` when both phases closed (count proven, figure within
        :data:`REL_TOL` of the MIP bound); ``info`` lists the
        rounds and cut counts, ``info["network"]`` the pruning. Plans that
        start a fire less than :data:`~exact.problem.DEADLINE_EPS` before its
        deadline are outside the model.
    """
    return backend.run(MilpBackend(), instance, objective=objective, time_limit=time_limit,
                       seed=seed, state=state, observed=observed, start_plans=start_plans,
                       on_incumbent=on_incumbent, on_bound=on_bound, options=options)
