"""The exact-backend skeleton: the :class:`ExactBackend` protocol, the :class:`Search` state and :func:`run`.

Every exact backend is a formulation behind one skeleton. :func:`run` does
what they all share, in this order: build the options dataclass from the
``**options`` mapping (:mod:`exact.options`), check the start plans, prepare the
problem (:mod:`exact.problem`) with the solve's callbacks
(:mod:`exact.progress`), let the backend refuse an objective it cannot model,
and answer a problem with nothing to plan at once. Then the backend's steps:

1. ``prepare(search)``: build its model;
2. ``incumbent(search)``: candidate local routes of its own (a warm start), of
   which, with the start plans, the best re-scored one is the first incumbent
   (:func:`exact.incumbent.best_start`);
3. ``count_phase(search)``: the most fires (:func:`exact.driver.count_rounds`
   for a model solved in rounds);
4. ``figure_phase(search)``: the least figure at that count;
5. ``finish(search)``: the result, re-scored by the evaluator with an honest
   status and bound (:func:`exact.bounds.finish`).

The bound proven after each phase goes to ``on_bound``; every better
incumbent to ``on_incumbent``.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
import numpy.typing as npt

from instances import Instance, MissionState, Plan, Result
from instances.objectives import Objective

from .bounds import REL_TOL, Bound, finish, trivial_count_bound
from .incumbent import Incumbent, Routes, best_start, check_start_plans
from .options import BackendOptions
from .problem import Budget, Prepared, prepare
from .progress import OnBound, OnIncumbent, Progress


@dataclass
class Search:
    """The state of one solve, shared by the skeleton and the backend's steps.

    Attributes
    ----------
    prep, budget, seed, options, started
        The prepared problem, the wall-clock budget, the seed, the backend's
        options dataclass and the :func:`time.perf_counter` reading at the call.
    inc
        The incumbent (set after the ``incumbent`` step).
    count_ub
        Proven upper bound on the count (locked fires included).
    count_proven, fig_proven
        Whether each phase closed.
    fig_lb
        Proven lower bound on the figure of every plan of at least the
        incumbent's count at the figure phase (``None``: none yet).
    timed_out, stalled
        The budget ran out; the model stopped improving its relaxation.
    model, observed
        The backend's model; the observability mask of the call.
    k_goal
        The free fires of the incumbent when the figure phase began: the
        count every plan of the figure phase mitigates at least.
    info
        The result's ``info``.
    """

    prep: Prepared
    budget: Budget
    seed: int
    options: Any
    started: float
    inc: Incumbent = field(init=False)
    count_ub: int = 0
    count_proven: bool = False
    fig_lb: float | None = None
    fig_proven: bool = False
    timed_out: bool = False
    stalled: bool = False
    model: Any = None
    observed: Any = None
    k_goal: int = 0
    info: dict[str, Any] = field(default_factory=dict)

    def raise_lb(self, value: float) -> None:
        """Raise the figure bound to ``value`` (a bound is never lowered)."""
        self.fig_lb = max(self.fig_lb if self.fig_lb is not None else -math.inf, value)

    def gap(self) -> float:
        """The incumbent's figure less the proven figure bound (``inf`` without one)."""
        return math.inf if self.fig_lb is None else self.inc.figure - self.fig_lb

    def count_closed(self) -> bool:
        """Record and return whether the incumbent attains the count bound."""
        if self.inc.count >= self.count_ub:
            self.count_proven = True
        return self.count_proven

    def bound(self) -> Bound:
        """The bound proven so far."""
        return Bound(self.count_ub, self.fig_lb, self.inc.count)

    def report_bound(self) -> None:
        """Send :meth:`bound` to the solve's ``on_bound`` callback."""
        self.prep.progress.bound(self.bound().as_dict(self.prep.objective))

    def result(self, method: str, rel_tol: float = REL_TOL) -> Result:
        """:func:`exact.bounds.finish` of the incumbent with the proven bound."""
        return finish(self.prep, self.prep.to_plan(self.inc.routes), method, started=self.started,
                      count_ub=self.count_ub, fig_lb=self.fig_lb,
                      optimal_claim=self.count_proven and self.fig_proven,
                      timed_out=self.timed_out, info=self.info, rel_tol=rel_tol)


class ExactBackend(Protocol):
    """A formulation run by :func:`run` (module docstring)."""

    @property
    def name(self) -> str:
        """The registry name (the result's ``method``)."""

    @property
    def options_type(self) -> type[BackendOptions]:
        """Its options dataclass."""

    def supports(self, objective: Objective) -> bool:
        """Whether the formulation models ``objective`` (else :func:`run` refuses it)."""

    def prepare(self, search: Search) -> None:
        """Build the model (``search.model``) and check what needs the prepared problem."""

    def incumbent(self, search: Search) -> Sequence[Routes | None]:
        """Candidate local routes of the backend's own for the first incumbent."""

    def count_phase(self, search: Search) -> None:
        """Raise the count to its proven maximum, or as far as the budget allows."""

    def figure_phase(self, search: Search) -> None:
        """Lower the figure at the incumbent's count, proving a bound on the way."""

    def finish(self, search: Search) -> Result:
        """The result (normally ``search.result(name)``)."""


def run(
    backend: ExactBackend,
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
    options: Mapping[str, Any] | None = None,
    plannable: Callable[[Prepared], bool] | None = None,
) -> Result:
    """Solve ``instance`` with ``backend`` (module docstring); the registry's signature.

    ``plannable(prep)`` says whether there is anything to plan (default: a free
    fire some UAV may start); when not, the backend's ``finish`` gets the
    locked fires alone, proven optimal.
    """
    from instances import objectives

    started = time.perf_counter()
    opts = backend.options_type.from_mapping(options or {}, seed)
    plans = check_start_plans(start_plans)
    budget = Budget(time_limit, started)
    prep = prepare(instance, objective, state, observed, Progress(on_incumbent, on_bound))
    if not backend.supports(prep.obj):
        raise objectives.unsupported(backend.name, prep.obj)
    search = Search(prep, budget, int(seed), opts, started, observed=observed)
    if not (plannable or _plannable)(prep):
        search.inc = Incumbent(prep, [[] for _ in range(prep.m)], (-prep.base_count, prep.base))
        search.count_ub = prep.base_count
        search.count_proven = search.fig_proven = True
        return backend.finish(search)
    backend.prepare(search)
    t = time.perf_counter()
    search.inc = Incumbent(prep, *best_start(prep, plans, *backend.incumbent(search)))
    search.info.setdefault("time_s", {})["incumbent"] = time.perf_counter() - t
    search.count_ub = trivial_count_bound(prep)
    search.count_closed()
    t = time.perf_counter()
    backend.count_phase(search)
    search.info["time_s"]["count"] = time.perf_counter() - t
    search.report_bound()
    search.k_goal = search.inc.count - prep.base_count
    t = time.perf_counter()
    backend.figure_phase(search)
    search.info["time_s"]["figure"] = time.perf_counter() - t
    search.report_bound()
    return backend.finish(search)


def _plannable(prep: Prepared) -> bool:
    return prep.nf > 0 and bool(prep.allowed.any())

