"""Brute force over assignments and orders (at most 8 free fires): the test oracle.

For each UAV every elementary sequence of fires in which every fire starts
strictly before its deadline is enumerated depth-first with the shared physics
(earliest starts, which are optimal for a fixed order because the quench time
grows with the start time). Routes with a missed fire need not be enumerated:
the evaluator skips a missed fire at no cost, so dropping it from the route
gives the same figures. Per UAV and fire set the best sequence is kept, and the
team's best disjoint combination is found by a dynamic program over subsets
(``3^n`` per UAV). Nothing here depends on the dominance or the models of the
other backends.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from instances import Instance, MissionState, Plan, Result, physics
from instances.objectives import Objective

from . import backend
from .backend import Search
from .incumbent import Routes
from .options import EnumerateOptions
from .problem import Budget, Prepared, scalar_term
from .progress import OnBound, OnIncumbent, reports_progress

MAX_FIRES = EnumerateOptions.max_fires

#: Per fire-set bitmask, the best ``(figure, sequence)`` of one UAV, or of the team's routes.
Table = dict[int, tuple[float, tuple[int, ...]]]


def _uav_routes(prep: Prepared, i: int, budget: Budget) -> Table | None:
    """Best (figure, sequence) per fire-set bitmask for UAV ``i``; ``None`` on time out.

    Generic over the objective: each fire adds its term, joined as the
    objective combines them (a sum, or a maximum).
    """
    obj = prep.obj
    term, join = scalar_term(obj), obj.join
    q = float(prep.instance.quench_rate[i])
    best: Table = {0: (obj.identity, ())}
    cand = [k for k in range(prep.nf) if prep.allowed[i, k]]
    # stack of (sequence, mask, clock, figure)
    stack: list[tuple[tuple[int, ...], int, float, float]] = [
        ((), 0, float(prep.origin_t[i]), obj.identity)]
    steps = 0
    while stack:
        seq, mask, clock, cost = stack.pop()
        steps += 1
        if steps % 4096 == 0 and budget.expired():
            return None
        prev = seq[-1] if seq else -1
        for k in cand:
            if mask >> k & 1:
                continue
            fly = prep.travel0[i, k] if prev < 0 else prep.travel[i, prev, k]
            ts = physics.start_time(clock + float(fly), float(prep.t0[k]))
            if not physics.in_time(ts, float(prep.deadline[i, k])):
                continue
            r = prep.radius_of(k, ts)
            done_t = ts + float(physics.quench_time_from_radius(r, q, prep.spread[k]))
            c = join(cost, term(ts, math.pi * r * r, done_t))
            nm = mask | (1 << k)
            nseq = seq + (k,)
            old = best.get(nm)
            if old is None or c < old[0]:
                best[nm] = (c, nseq)
            stack.append((nseq, nm, done_t, c))
    return best


class EnumerateBackend:
    """``enumerate`` behind the :class:`exact.backend.ExactBackend` skeleton: both phases in one DP."""

    name = "enumerate"
    options_type = EnumerateOptions

    def supports(self, objective: Objective) -> bool:
        """Every objective whose terms do not decrease with the start (the DP keeps earliest starts)."""
        return True

    def prepare(self, search: Search) -> None:
        prep, max_fires = search.prep, search.options.max_fires
        if prep.nf > max_fires:
            raise ValueError(f"enumerate handles at most {max_fires} free fires, got {prep.nf} "
                             f"(use --method routes, or raise the guard: --option max_fires=N)")

    def incumbent(self, search: Search) -> Sequence[Routes | None]:
        return ()

    def count_phase(self, search: Search) -> None:
        """Every UAV's best route per fire set, then the team's best disjoint combination."""
        prep = search.prep
        per_uav = []
        for i in range(prep.m):
            r = _uav_routes(prep, i, search.budget)
            if r is None:
                search.timed_out = True
                search.info["reason"] = "time limit during enumeration"
                return
            per_uav.append(r)
        obj = prep.obj
        comb: dict[int, tuple[float, tuple[tuple[int, ...], ...]]] = {0: (obj.identity, ())}
        for i in range(prep.m):
            nxt: dict[int, tuple[float, tuple[tuple[int, ...], ...]]] = {}
            for mask, (cost, routes) in comb.items():
                for smask, (c, seq) in per_uav[i].items():
                    if smask & mask:
                        continue
                    nm = mask | smask
                    nc = obj.join(cost, c)
                    old = nxt.get(nm)
                    if old is None or nc < old[0]:
                        nxt[nm] = (nc, routes + (seq,))
            comb = nxt
        best_mask = max(comb, key=lambda mk: (bin(mk).count("1"), -comb[mk][0]))
        cost, routes = comb[best_mask]
        search.inc.routes = [list(r) for r in routes]
        search.inc.key = (-(prep.base_count + bin(best_mask).count("1")), obj.join(prep.base, cost))
        search.count_ub = search.inc.count
        search.fig_lb = search.inc.figure
        search.count_proven = search.fig_proven = True
        search.info.update(route_sets=sum(len(r) for r in per_uav), combinations=len(comb))

    def figure_phase(self, search: Search) -> None:
        """Nothing left: the count phase's DP found the figure too."""

    def finish(self, search: Search) -> Result:
        return search.result("enumerate", rel_tol=1e-9)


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
    """Solve exactly by brute force; at most ``max_fires`` (default 8) free fires.

    Parameters
    ----------
    instance
        The instance.
    objective
        ``area`` (canonical), ``sum_start``, ``makespan`` or a registered
        objective (:func:`instances.objectives.register`), each after the
        count of mitigated fires (lexicographic).
    time_limit
        Seconds; on expiry the best start plan is returned with status
        ``time_limit`` and the trivial bounds.
    seed
        Unused (deterministic).
    state
        Supported: ready times and positions per UAV, done fires excluded,
        locked first tasks.
    observed
        Optional ``(m, n)`` mask; UAV ``i`` may only serve fires it observes.
    start_plans
        Plans of which the best (re-scored) is returned on a time-out; the
        enumeration itself does not need them.
    on_incumbent, on_bound
        Called with every better plan and every bound (:mod:`exact.progress`).
    **options
        ``max_fires`` (int): raise the size guard (the run time grows
        factorially).

    Raises
    ------
    ValueError
        More free fires than ``max_fires``; unknown option or objective.
    """
    return backend.run(EnumerateBackend(), instance, objective=objective, time_limit=time_limit,
                       seed=seed, state=state, observed=observed, start_plans=start_plans,
                       on_incumbent=on_incumbent, on_bound=on_bound, options=options,
                       plannable=lambda prep: True)
