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
import time
from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from instances import Instance, MissionState, Plan, Result, physics

from .common import (
    Budget,
    best_start,
    check_common_args,
    check_start_plans,
    finish,
    greedy_routes,
    prepare,
)

MAX_FIRES = 8


def _uav_routes(prep: Any, i: int, budget: Budget) -> dict[int, tuple[float, tuple[int, ...]]] | None:
    """Best (cost, sequence) per fire-set bitmask for UAV ``i``; ``None`` on time out."""
    inst = prep.instance
    q = float(inst.quench_rate[i])
    obj = prep.objective
    best: dict[int, tuple[float, tuple[int, ...]]] = {0: (float(prep.origin_t[i]) if obj == "makespan" else 0.0, ())}
    cand = [k for k in range(prep.nf) if prep.allowed[i, k]]
    # stack of (sequence, mask, clock, cost)
    stack: list[tuple[tuple[int, ...], int, float, float]] = [((), 0, float(prep.origin_t[i]), 0.0)]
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
            ts = max(clock + float(fly), float(prep.t0[k]))
            if not ts < prep.deadline[i, k]:
                continue
            r = float(physics.radius_at(prep.radius[k], prep.spread[k], prep.t0[k], ts))
            done_t = ts + float(physics.quench_time_from_radius(r, q, prep.spread[k]))
            if obj == "area":
                c = cost + math.pi * r * r
            elif obj == "sum_start":
                c = cost + ts
            else:
                c = done_t
            nm = mask | (1 << k)
            nseq = seq + (k,)
            old = best.get(nm)
            if old is None or c < old[0]:
                best[nm] = (c, nseq)
            stack.append((nseq, nm, done_t, c))
    return best


def solve(
    instance: Instance,
    *,
    objective: str = "area",
    time_limit: float | None = None,
    seed: int = 0,
    state: MissionState | None = None,
    observed: npt.NDArray[np.bool_] | None = None,
    start_plans: Sequence[Plan] | None = None,
    **options: Any,
) -> Result:
    """Solve exactly by brute force; at most ``max_fires`` (default 8) free fires.

    Parameters
    ----------
    instance
        The instance.
    objective
        ``area`` (canonical), ``sum_start`` or ``makespan``, each after the
        count of mitigated fires (lexicographic).
    time_limit
        Seconds; on expiry the greedy incumbent is returned with status
        ``time_limit`` and the trivial bounds.
    seed
        Unused (deterministic).
    state
        Supported: ready times and positions per UAV, done fires excluded,
        locked first tasks.
    observed
        Optional ``(m, n)`` mask; UAV ``i`` may only serve fires it observes.
    start_plans
        Plans of which the best (re-scored) is returned on a time-out instead of
        the greedy one, if better; the enumeration itself does not need them.
    **options
        ``max_fires`` (int): raise the size guard (the run time grows
        factorially).

    Raises
    ------
    ValueError
        More free fires than ``max_fires``; unknown option or objective.
    """
    started = time.perf_counter()
    check_common_args(seed, options, ("max_fires",), "enumerate")
    plans = check_start_plans(start_plans)
    budget = Budget(time_limit, started)
    prep = prepare(instance, objective, state, observed)
    max_fires = int(options.get("max_fires", MAX_FIRES))
    if prep.nf > max_fires:
        raise ValueError(f"enumerate handles at most {max_fires} free fires, got {prep.nf} "
                         f"(use --method routes, or raise the guard: --option max_fires=N)")
    per_uav = []
    for i in range(prep.m):
        r = _uav_routes(prep, i, budget)
        if r is None:
            plan = prep.to_plan(best_start(prep, plans, greedy_routes(prep))[0])
            return finish(prep, plan, "enumerate", started=started, count_ub=prep.base_count + prep.nf,
                          fig_lb=None, optimal_claim=False, timed_out=True,
                          info={"reason": "time limit during enumeration"})
        per_uav.append(r)
    # combine: best[mask] = (cost, routes) over the UAVs processed so far
    combine_max = objective == "makespan"
    comb: dict[int, tuple[float, tuple[tuple[int, ...], ...]]] = {0: (-math.inf if combine_max else 0.0, ())}
    for i in range(prep.m):
        nxt: dict[int, tuple[float, tuple[tuple[int, ...], ...]]] = {}
        for mask, (cost, routes) in comb.items():
            for smask, (c, seq) in per_uav[i].items():
                if smask & mask:
                    continue
                nm = mask | smask
                nc = max(cost, c) if combine_max else cost + c
                old = nxt.get(nm)
                if old is None or nc < old[0]:
                    nxt[nm] = (nc, routes + (seq,))
        comb = nxt
    best_mask = max(comb, key=lambda mk: (bin(mk).count("1"), -comb[mk][0]))
    count = prep.base_count + bin(best_mask).count("1")
    cost, routes = comb[best_mask]
    if objective == "area":
        fig = prep.base_area + cost
    elif objective == "sum_start":
        fig = prep.base_sum_start + cost
    else:
        fig = max(prep.base_makespan, cost)
    plan = prep.to_plan(routes)
    n_seq = sum(len(r) for r in per_uav)
    return finish(prep, plan, "enumerate", started=started, count_ub=count, fig_lb=fig,
                  optimal_claim=True, timed_out=False,
                  info={"route_sets": n_seq, "combinations": len(comb)}, rel_tol=1e-9)
