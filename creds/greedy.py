"""Centralized sequential greedy insertion: the non-decentralized peer of CREDS.

One planner sees every UAV: at each step it evaluates, for every UAV, the
marginal cost of inserting every unassigned fire at every position of that
UAV's path (the same compiled insertion kernel, :func:`creds.kernels.insertion`,
and the same costs as CREDS), and commits the single cheapest (UAV, fire, position).
It stops when no insertion keeps a path feasible. This is the sequential
greedy algorithm that CBBA's consensus approximates; comparing the two
isolates what decentralization costs.
"""

from __future__ import annotations

import time
from typing import Any

import numpy.typing as npt

from instances import (
    Instance,
    MissionState,
    Plan,
    Result,
    Status,
    check_objective,
    check_options,
    make_result,
)

from . import kernels
from .costs import COSTS, PathCost, build_problem, get_cost
from .planner_run import PlannerRun

kernels.warm_up("greedy")  # load the compiled kernels now, so that no planning call pays for it

OPTIONS = ("cost",)


def plan_greedy(
    instance: Instance,
    *,
    cost: str | PathCost = "dpmc",
    state: MissionState | None = None,
    observed: npt.ArrayLike | None = None,
) -> PlannerRun:
    """Sequential greedy insertion; returns the plan and statistics.

    Ties go to the lower UAV index, then the lower fire index.
    """
    cost_obj = get_cost(cost)
    prob = build_problem(instance, cost_obj, state, observed)
    if prob.kind < 0:
        raise ValueError(f"plan_greedy runs the compiled kernels of the built-in costs "
                         f"({', '.join(COSTS)}); a custom PathCost works with "
                         f"creds.costs.schedule and insertion_costs")
    m = instance.n_uavs
    S = kernels.new_state(m, instance.n_fires, prob.kp.cand.shape[1])
    kernels.reset_schedules(prob.kp, S)
    steps = kernels.greedy(prob.kp, S)
    routes = [([a.locked] if a.locked is not None else []) + S.path[i, :S.plen[i]].tolist()
              for i, a in enumerate(prob.agents)]
    return PlannerRun(Plan(routes), {"cost": cost_obj.name, "steps": int(steps),
                                     "path_costs": [float(c) for c in S.scost.tolist()]})


def solve(
    instance: Instance,
    *,
    objective: str = "area",
    time_limit: float | None = None,
    seed: int = 0,
    state: MissionState | None = None,
    observed: npt.ArrayLike | None = None,
    **options: Any,
) -> Result:
    """Registry method ``greedy`` (DPMC cost unless ``cost=`` says otherwise).

    Deterministic; ``seed`` and ``time_limit`` are accepted and unused.
    """
    check_objective(objective)
    check_options(options, OPTIONS)
    started = time.perf_counter()
    run = plan_greedy(instance, state=state, observed=observed, **options)
    return make_result(instance, run.plan, "greedy", Status.FEASIBLE, started=started,
                       objective=objective, info=run.info, state=state)
