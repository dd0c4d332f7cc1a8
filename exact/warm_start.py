"""A warm start for ``milp`` and ``cpsat`` from the ``routes`` backend's plan (its plan only)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

from . import routes
from .problem import BoolArray, Prepared

if TYPE_CHECKING:
    from .backend import Search


def warm_start_routes(prep: Prepared, time_limit: float | None, seed: int,
                      observed: BoolArray | None) -> list[list[int]] | None:
    """An incumbent (local routes) from the ``routes`` backend, or ``None``.

    Used by ``milp`` and ``cpsat`` as a warm start and objective cutoff. Only
    the *plan* is taken (it is re-scored by the caller through
    :func:`plan_key`); the ``routes`` bound is never used, so every proof those
    backends report still comes from their own model.
    """
    res = routes.solve(prep.instance, objective=prep.objective, time_limit=time_limit,
                       seed=seed, state=prep.state, observed=observed)
    local = {g: k for k, g in enumerate(prep.free)}
    out: list[list[int]] = []
    for i, r in enumerate(res.plan.routes):
        pre = tuple(prep.prefix[i])
        if tuple(r[: len(pre)]) != pre:
            return None
        rest = r[len(pre):]
        if any(g not in local or not prep.allowed[i, local[g]] for g in rest):
            return None
        out.append([local[g] for g in rest])
    return out if len(out) == prep.m else None


def warm_start_incumbent(search: Search) -> Sequence[list[list[int]] | None]:
    """The ``incumbent`` step of ``milp`` and ``cpsat``: with their option ``warm_start``, the
    ``routes`` plan found in a quarter of the budget (hint and cutoff of the figure phase)."""
    if not search.options.warm_start:
        return ()
    return (warm_start_routes(search.prep, search.budget.fraction(0.25), search.seed,
                              search.observed),)
