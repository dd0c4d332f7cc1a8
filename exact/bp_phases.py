"""Both lexicographic phases of branch-and-price, one after the other (``routes``' large mode).

:func:`solve_phases` improves the start plan by exact pair moves, runs the
count phase (:class:`exact.branch_price.Phase` with no count to keep) unless the
incumbent's count is already proven, and then the figure phase at the proven
count; the completion tables are built once and shared by both.
"""

from __future__ import annotations

import math
from typing import Any

from .bp_pricing import CompletionBound
from .branch_price import MAX_COLUMNS, Phase
from .incumbent import keep_better, plan_key
from .lns import pair_improve
from .problem import Budget, Prepared


def solve_phases(prep: Prepared, incumbent: list[list[int]], budget: Budget, seed: int,
                 count_ub: int, info: dict[str, Any], max_columns: int = MAX_COLUMNS,
                 count_only: bool = False, beam: int = 0,
                 ng_size: int = 8, pricing: str = "auto") -> tuple[list[list[int]], int, float | None, bool, str]:
    """Both phases; returns ``(routes, count upper bound (free fires), figure lower bound
    (free part), proven, reason)``."""
    routes = [list(r) for r in incumbent]
    key = plan_key(prep, routes)
    k_inc = -key[0] - prep.base_count
    count_proven = k_inc >= count_ub
    cb_cache: dict[bytes, CompletionBound] = {}  # the physics tables, shared by both phases
    if not count_proven and not budget.expired(0.5):
        # exact pair moves first: they usually recover the fire the heuristics lost, and then
        # the count is proven by the trivial bound without a count phase
        sub = Budget(max(0.3, min(0.2 * budget.remaining(), 10.0)))
        routes, key, _ = keep_better(prep, routes, key, pair_improve(prep, routes, sub))
        k_inc = -key[0] - prep.base_count
        count_proven = k_inc >= count_ub
    if not count_proven:
        ph = Phase(prep, None, routes, budget, seed, ng_size, max_columns, cb_cache=cb_cache,
                   beam=beam, pricing=pricing)
        res = ph.run()
        info["bp_count"] = {k: v for k, v in res.stats.items() if k != "enumerated"} | {
            "enumerated": res.stats["enumerated"], "reason": res.reason}
        routes, _, _ = keep_better(prep, routes, key, res.routes)
        key = plan_key(prep, routes)
        k_inc = -key[0] - prep.base_count
        # the count bound: a better plan needs cost <= -(k+1); bound on -count is res.bound
        cub = int(math.floor(-res.bound + 1e-6)) if math.isfinite(res.bound) else count_ub
        count_ub = max(k_inc, min(count_ub, cub if not res.proven else k_inc))
        count_proven = count_ub <= k_inc
        if not count_proven:
            return routes, count_ub, None, False, "count: " + res.reason
    if count_only:
        return routes, count_ub, None, False, "count only"
    if prep.objective not in ("area", "sum_start"):
        # the makespan is not priced: only the incumbent is improved (exact pair moves)
        sub = Budget(max(0.5, min(0.5 * budget.remaining(), 10.0)))
        routes, _, _ = keep_better(prep, routes, plan_key(prep, routes),
                                   pair_improve(prep, routes, sub))
        return routes, count_ub, None, False, "objective"
    ph = Phase(prep, k_inc, routes, budget, seed, ng_size, max_columns, cb_cache=cb_cache,
                   beam=beam, pricing=pricing)
    res = ph.run()
    info["bp_figure"] = dict(res.stats) | {"reason": res.reason}
    better, _, _ = keep_better(prep, routes, key, res.routes)
    return better, count_ub, res.bound, res.proven and count_proven, res.reason
