"""Bounds and statuses of the exact backends: the typed :class:`Bound`, the trivial bounds, and :func:`finish`.

The lexicographic objective (most fires first, then the least figure) is
handled in two phases by every backend, and the bound each one reports has one
meaning (:class:`Bound`, and a result's ``bound`` mapping, :meth:`Bound.as_dict`):

* ``bound["mitigated"]``: a proven upper bound on the number of fires any plan
  mitigates;
* ``bound[objective]``: a proven lower bound on the figure of **every plan that
  mitigates at least** ``bound["min_count"]`` fires, where ``min_count`` is the
  count of the returned plan. When the count is proven (``count_proven``), this
  is a lower bound on the figure of the lexicographic optimum at its count;
  when it is not, it still bounds the optimum's figure from below, because the
  optimum mitigates at least as many fires as the returned plan.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from instances import Plan, Result, Status, make_result
from instances.objectives import rel_gap

from .problem import Prepared

#: Relative tolerance under which a re-scored figure equal to a proven lower
#: bound is called optimal by the continuous models (``milp``).
REL_TOL = 1e-7


@dataclass(frozen=True)
class Bound:
    """A proven bound (module docstring).

    Attributes
    ----------
    count
        Upper bound on the fires any plan mitigates (locked ones included).
    figure
        Lower bound on the figure of every plan mitigating at least
        ``min_count`` fires, or ``None`` when only the trivial one is known.
    min_count
        The count the figure bound holds from.
    """

    count: int
    figure: float | None
    min_count: int

    @property
    def count_proven(self) -> bool:
        """Whether a plan of ``min_count`` fires is proven to mitigate the most."""
        return self.count <= self.min_count

    def as_dict(self, objective: str) -> dict[str, Any]:
        """The ``bound`` mapping of a result."""
        return {
            "mitigated": int(self.count),
            objective: float(self.figure if self.figure is not None else -math.inf),
            "min_count": int(self.min_count),
            "count_proven": bool(self.count_proven),
        }


def trivial_count_bound(prep: Prepared) -> int:
    """Fires any UAV could start before its deadline, plus the locked ones."""
    return prep.base_count + int(prep.allowed.any(axis=0).sum())


def trivial_figure_bound(prep: Prepared, k: int) -> float:
    """A lower bound on the figure of every plan mitigating at least ``k`` fires.

    Each free fire's term is at least its value at its earliest possible
    start (direct flight from an origin; the terms grow with the start); a plan
    mitigating ``k`` fires has ``k - base_count`` free ones, so the sum (or,
    for a maximum such as the makespan, the order statistic) of the smallest
    per-fire terms bounds it.
    """
    kk = max(0, k - prep.base_count)
    ok = prep.allowed
    obj = prep.obj
    start = prep.earliest
    area = prep.area(np.arange(prep.nf)[None, :], start)
    completion = start + prep.quench(np.arange(prep.m)[:, None], np.arange(prep.nf)[None, :],
                                     np.where(ok, start, 0.0))
    vals = np.where(ok, obj.terms(start, area, completion), np.inf).min(axis=0)
    vals = np.sort(vals[np.isfinite(vals)])
    if obj.additive:
        return obj.total(vals[:kk], prep.base)
    if kk == 0 or not vals.size:
        return prep.base
    return max(prep.base, float(vals[min(kk, vals.size) - 1]))


def bound_dict(prep: Prepared, count_ub: int, fig_lb: float, min_count: int) -> dict[str, Any]:
    """The ``bound`` mapping of a result (module docstring gives its meaning)."""
    return Bound(count_ub, fig_lb, min_count).as_dict(prep.objective)


def finish(
    prep: Prepared,
    plan: Plan,
    method: str,
    *,
    started: float,
    count_ub: int,
    fig_lb: float | None,
    optimal_claim: bool,
    timed_out: bool,
    info: dict[str, Any] | None = None,
    rel_tol: float = REL_TOL,
    abs_tol: float = 1e-9,
) -> Result:
    """Score ``plan`` with the evaluator and attach an honest status and bound.

    The status is ``optimal`` only if ``optimal_claim`` holds **and** the
    re-scored plan attains the proven count and its figure is within
    ``rel_tol`` (relative) or ``abs_tol`` of the proven lower bound; otherwise
    ``time_limit`` if the budget ran out, else ``feasible``. The figure bound is
    never allowed above the plan's own figure (it would then not be a bound
    on a plan that exists), and never below the trivial bound.
    """
    res = make_result(prep.instance, plan, method, Status.FEASIBLE, started=started,
                      objective=prep.objective, state=prep.state)
    ev = res.evaluation
    k = int(ev.mitigated)
    fig = prep.figure_of(ev)
    count_ub = max(min(int(count_ub), trivial_count_bound(prep)), k)
    lb = trivial_figure_bound(prep, k)
    if fig_lb is not None and math.isfinite(fig_lb):
        lb = max(lb, float(fig_lb))
    clamped = lb > fig + max(abs_tol, 1e-9 * abs(fig))
    lb = min(lb, fig)  # the returned plan itself mitigates >= k fires, so L <= its figure
    gap_abs = fig - lb
    within = gap_abs <= max(abs_tol, rel_tol * abs(fig))
    if optimal_claim and count_ub == k and within:
        status = Status.OPTIMAL
    elif timed_out:
        status = Status.TIME_LIMIT
    else:
        status = Status.FEASIBLE
    inf = dict(info or {})
    if clamped:  # a model bound above a real plan: only possible through the MILP's eps margin
        inf["bound_clamped"] = True
    inf.setdefault("gap_abs", gap_abs)
    g_rel = rel_gap(fig, lb)  # (figure - bound) / bound; None when the bound is 0 < figure
    inf.setdefault("gap_rel", g_rel if math.isfinite(g_rel) else None)
    return Result(
        method=res.method, status=status, plan=res.plan, evaluation=ev, objective=prep.objective,
        bound=bound_dict(prep, count_ub, lb, k), runtime_s=time.perf_counter() - started,
        info=inf,
    )
