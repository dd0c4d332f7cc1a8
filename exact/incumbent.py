"""Incumbent handling: plans scored by the evaluator, the best start, and the reported best plan.

A backend never grades its own plans: every candidate (local routes) is
re-scored by the evaluator (:func:`plan_key`), the incumbent is replaced only by
a better key (:class:`Incumbent`), and every better key reaches the solve's
``on_incumbent`` callback (:class:`exact.progress.Progress`). The first
incumbent is the best of the ``start_plans`` the caller passes (the registry
passes the registered heuristics' plans); the empty plan is the fallback.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from instances import Plan, evaluate

from .problem import Prepared

Routes = list[list[int]]
Key = tuple[int, float]


def plan_key(prep: Prepared, local_routes: Sequence[Sequence[int]]) -> Key:
    """Lexicographic key ``(-count, figure)`` of local routes, by the evaluator.

    A key better than every one reported before goes to the solve's
    ``on_incumbent`` callback (``prep.progress``).
    """
    ev = evaluate(prep.instance, prep.to_plan(local_routes), prep.state)
    key = (-int(ev.mitigated), prep.figure_of(ev))
    prep.progress.incumbent(key, lambda: prep.to_plan(local_routes))
    return key


def keep_better(prep: Prepared, best: Routes, best_key: Key,
                routes: Routes | None) -> tuple[Routes, Key, bool]:
    """The better of an incumbent and candidate routes, by the evaluator's key.

    Returns ``(routes, key, improved)``; ``routes=None`` keeps the incumbent.
    """
    if routes is None:
        return best, best_key, False
    key = plan_key(prep, routes)
    if key < best_key:
        return routes, key, True
    return best, best_key, False


def local_routes(prep: Prepared, plan: Plan) -> Routes | None:
    """The free part of ``plan`` in local indices, missed fires dropped, or ``None``.

    A missed fire is skipped by the evaluator at no cost (no travel, no time),
    so dropping it leaves the schedule and every figure unchanged; the models
    only route fires they mitigate. Returns ``None`` when the plan does not fit
    the prepared problem: wrong number of routes, a route that does not open
    with the UAV's locked fire, a done fire, or a fire the UAV may not serve
    (unobserved). Such a plan is simply not used as an incumbent.
    """
    if plan.n_uavs != prep.m:
        return None
    try:
        ev = evaluate(prep.instance, plan, prep.state)
    except Exception:  # noqa: BLE001 - an invalid plan is just not a usable start
        return None
    local = {g: k for k, g in enumerate(prep.free)}
    out: Routes = []
    for i, r in enumerate(plan.routes):
        pre = tuple(prep.prefix[i])
        if tuple(r[: len(pre)]) != pre:
            return None
        route: list[int] = []
        for g in r[len(pre):]:
            if g not in local:
                return None
            if bool(ev.fire_missed[g]):
                continue
            if not prep.allowed[i, local[g]]:
                return None
            route.append(local[g])
        out.append(route)
    return out


def best_start(prep: Prepared, start_plans: Sequence[Plan] | None,
               *candidates: Sequence[Sequence[int]] | None) -> tuple[Routes, Key]:
    """The lexicographically best of the given start plans and candidate local routes.

    ``start_plans`` are global :class:`Plan` objects (typically the registered
    heuristics' plans, passed by the registry as ``start_plans=...``);
    ``candidates`` are local routes the backend has (a warm start). Unusable
    plans (see :func:`local_routes`) are ignored; the empty plan is the
    fallback. Every candidate is scored by the evaluator (:func:`plan_key`),
    so an exact backend that starts from the returned routes and only ever
    replaces them by a better plan returns a plan that is never
    lexicographically worse than any start plan.
    """
    best: Routes = [[] for _ in range(prep.m)]
    key = plan_key(prep, best)
    pool: list[Sequence[Sequence[int]] | None] = list(candidates)
    for p in start_plans or ():
        pool.append(local_routes(prep, p))
    for routes in pool:
        if routes is None:
            continue
        best, key, _ = keep_better(prep, best, key, [list(r) for r in routes])
    return best, key


def check_start_plans(start_plans: Any) -> list[Plan]:
    """Validate the ``start_plans`` keyword: ``None`` or a sequence of :class:`Plan`."""
    if start_plans is None:
        return []
    plans = list(start_plans)
    for p in plans:
        if not isinstance(p, Plan):
            raise ValueError(f"start_plans must hold instances.Plan objects, got {type(p).__name__}")
    return plans


class Incumbent:
    """The best plan of a solve so far, as local routes with their evaluator key."""

    def __init__(self, prep: Prepared, routes: Routes, key: Key):
        self.prep, self.routes, self.key = prep, routes, key

    @property
    def count(self) -> int:
        """Fires the incumbent mitigates (locked ones included)."""
        return -self.key[0]

    @property
    def figure(self) -> float:
        """The incumbent's figure."""
        return self.key[1]

    def offer(self, routes: Routes | None) -> bool:
        """Take ``routes`` if the evaluator ranks them better; whether they were taken."""
        self.routes, self.key, took = keep_better(self.prep, self.routes, self.key, routes)
        return took

    def offer_plan(self, routes: Routes | None) -> bool:
        """:meth:`offer` for routes a relaxation produced (repeats or missed fires repaired)."""
        if routes is None:
            return False
        return self.offer(local_routes(self.prep, self.prep.to_plan(routes)))
