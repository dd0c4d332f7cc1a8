"""Centralized sequential greedy insertion."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from creds.costs import build_problem, get_cost, insertion_costs, schedule
from creds.greedy import plan_greedy, solve
from instances import evaluate, generators


def test_paper_example_greedy_matches_creds_paths(example):
    inst = example
    res = solve(inst)
    assert [[inst.fire_ids[j] for j in r] for r in res.plan.routes] == [
        ["f1", "f3", "f2"], ["f5", "f6", "f4"]]
    assert res.evaluation.success


def test_first_step_is_the_global_cheapest_insertion():
    inst = generators.paper(15, "heterogeneous", run=2)
    cost = get_cost("dpmc")
    prob = build_problem(inst, cost)
    best = min(
        (float(c), a.i, int(j))
        for a in prob.agents
        for c, j in zip(insertion_costs(prob, a, cost, schedule(prob, a, cost, ()))[0],
                        a.candidates, strict=True)
    )
    run = plan_greedy(inst)
    plan, info = run.plan, run.info
    assert best[2] in plan.routes[best[1]]
    assert info["steps"] == len(plan.assigned())


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 10_000), m=st.integers(1, 4), n=st.integers(1, 12),
       cost=st.sampled_from(["dpmc", "baseline", "area"]), partial=st.booleans())
def test_greedy_plans_are_feasible_and_observed(seed, m, n, cost, partial):
    inst = generators.popup(m, n, seed, popup_fraction=0.3, horizon=200)
    obs = np.random.default_rng(seed).random((m, n)) < 0.6 if partial else None
    res = solve(inst, observed=obs, cost=cost)
    res.plan.validate(inst)
    ev = evaluate(inst, res.plan)
    for i, r in enumerate(res.plan.routes):
        assert not ev.fire_missed[list(r)].any()
        assert obs is None or obs[i, list(r)].all()
    assert res.plan == solve(inst, observed=obs, cost=cost).plan


def test_unknown_option(example):
    with pytest.raises(ValueError, match="unknown option"):
        solve(example, w1=3)
