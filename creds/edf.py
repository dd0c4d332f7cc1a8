"""Earliest-deadline-first list scheduling: a simple, honest reference heuristic."""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np
import numpy.typing as npt

from instances import (
    Instance,
    MissionState,
    Plan,
    Result,
    Status,
    check_objective,
    make_result,
    physics,
)

from .planner_run import PlannerRun


def plan_edf(
    instance: Instance,
    *,
    state: MissionState | None = None,
    observed: npt.NDArray[np.bool_] | None = None,
) -> PlannerRun:
    """Assign fires in order of their earliest deadline, each to the UAV that starts it first.

    Each UAV keeps its clock and position; a fire goes at the end of the route
    of the UAV (among those that observe it) that would start it earliest
    (:func:`instances.physics.start_time`), if that start is in time
    (:func:`instances.physics.in_time`); otherwise it is left out. A locked
    task stays first in its UAV's route. Deterministic (ties to the lower UAV
    index); ``info`` is empty.
    """
    st = state or MissionState.initial(instance)
    m, n = instance.n_uavs, instance.n_fires
    mask = np.ones((m, n), dtype=bool) if observed is None else np.asarray(observed, dtype=bool)
    clock = st.ready_times.astype(float).copy()
    pos = st.positions.astype(float).copy()
    routes: list[list[int]] = [[] for _ in range(m)]
    todo = [j for j in range(n) if j not in st.done]

    def commit(i: int, j: int, ts: float) -> None:
        r = physics.radius_at(instance.radius[j], instance.spread_rate[j], instance.ignition_time[j], ts)
        tq = float(physics.quench_time_from_radius(r, instance.quench_rate[i], instance.spread_rate[j]))
        clock[i] = ts + tq
        pos[i] = instance.fire_xy[j]
        routes[i].append(j)

    def start_time(i: int, j: int) -> float:
        d = math.dist(pos[i], instance.fire_xy[j])
        return physics.start_time(float(clock[i] + d / instance.speed[i]),
                                  float(instance.ignition_time[j]))

    def in_time(i: int, j: int, ts: float) -> bool:
        return physics.in_time(ts, float(instance.deadlines[i, j]))

    for i, lock in enumerate(st.locked):
        if lock is not None:
            ts = start_time(i, lock)
            if in_time(i, lock, ts):
                commit(i, lock, ts)
            else:  # the locked task is lost; it stays first in the route, costing nothing
                routes[i].append(lock)
            todo.remove(lock)
    eff_deadline = np.where(mask, instance.deadlines, -np.inf).max(axis=0)
    for j in sorted(todo, key=lambda j: (eff_deadline[j], j)):
        best, best_ts = -1, math.inf
        for i in range(m):
            if not mask[i, j]:
                continue
            ts = start_time(i, j)
            if in_time(i, j, ts) and ts < best_ts:
                best, best_ts = i, ts
        if best >= 0:
            commit(best, j, best_ts)
    return PlannerRun(Plan(routes))


def solve(
    instance: Instance,
    *,
    objective: str = "area",
    time_limit: float | None = None,
    seed: int = 0,
    state: MissionState | None = None,
    observed: npt.NDArray[np.bool_] | None = None,
    **options: Any,
) -> Result:
    """Registry method ``edf`` (:func:`plan_edf`).

    Deterministic; ``seed`` and ``time_limit`` are accepted and unused.
    """
    check_objective(objective)
    if options:
        raise ValueError(f"edf takes no options, got {', '.join(options)}")
    t_start = time.perf_counter()
    run = plan_edf(instance, state=state, observed=observed)
    return make_result(instance, run.plan, "edf", Status.FEASIBLE, started=t_start,
                       objective=objective, state=state)
