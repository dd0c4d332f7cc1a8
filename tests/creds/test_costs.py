"""Path costs and the vectorised insertion kernel, against first principles and brute force."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from creds.costs import (
    DPMC,
    FEAS_TOL,
    Baseline,
    PathCost,
    build_problem,
    get_cost,
    insertion_costs,
    schedule,
)
from instances import MissionState, Plan, evaluate, generators, physics


def _by_hand(inst, i, path, t_ready=0.0, pos=None):
    """Start, radius and completion of each task of ``path`` from the docs/design.md formulas."""
    x, y = inst.uav_xy[i] if pos is None else pos
    t, out = t_ready, []
    for j in path:
        fx, fy = inst.fire_xy[j]
        ts = max(t + math.hypot(fx - x, fy - y) / inst.speed[i], inst.ignition_time[j])
        r = inst.radius[j] + inst.spread_rate[j] * (ts - inst.ignition_time[j])
        tq = float(physics.quench_time_from_radius(r, inst.quench_rate[i], inst.spread_rate[j]))
        out.append((ts, r, ts + tq))
        t, x, y = ts + tq, fx, fy
    return out


def test_dpmc_is_product_of_deadline_and_start_sums(example):
    inst = example
    cost = DPMC()
    prob = build_problem(inst, cost)
    path = [0, 2, 1]  # f1, f3, f2 for U1 (the paper's path)
    sched = schedule(prob, prob.agents[0], cost, path)
    rows = _by_hand(inst, 0, path)
    rc = inst.critical_radius[0]
    deadline_cost = sum(math.sqrt(math.pi * rc[j] ** 2) - math.sqrt(math.pi * r * r)
                        for j, (_, r, _) in zip(path, rows, strict=True))
    start_cost = sum(ts for ts, _, _ in rows)
    assert sched.feasible
    assert sched.cost == pytest.approx(deadline_cost * start_cost, rel=1e-12)
    assert np.allclose(sched.start, [ts for ts, _, _ in rows], rtol=1e-13)
    assert np.allclose(sched.completion, [c for _, _, c in rows], rtol=1e-13)


def test_baseline_is_sum_of_execution_times(example):
    inst = example
    cost = Baseline()
    prob = build_problem(inst, cost)
    path = [4, 3]
    sched = schedule(prob, prob.agents[1], cost, path)
    rows = _by_hand(inst, 1, path)
    # execution time = travel + quench; their sum is the last completion time
    assert sched.cost == pytest.approx(rows[-1][2], rel=1e-13)


def test_infeasible_path_costs_inf(example):
    inst = example
    cost = DPMC()
    prob = build_problem(inst, cost)
    # U2 can never start f2 in time (its deadline for U2 is negative)
    assert inst.deadlines[1, 1] < 0
    assert schedule(prob, prob.agents[1], cost, [1]).cost == math.inf
    assert 1 not in prob.agents[1].candidates
    # U1 with f2 behind three other fires misses it
    sched = schedule(prob, prob.agents[0], cost, [0, 2, 3, 1])
    assert not sched.feasible and sched.cost == math.inf


def test_schedule_agrees_with_evaluator_mid_mission():
    inst = generators.popup(3, 10, 4, popup_fraction=0.4, horizon=200)
    state = MissionState.at(inst, 50.0, positions=[[100, 100], [500, 500], [900, 100]],
                            ready_times=[50.0, 80.0, 50.0], done=[0])
    cost = get_cost("dpmc")
    prob = build_problem(inst, cost, state)
    routes = [[], [], []]
    for i, a in enumerate(prob.agents):  # grow a feasible route per UAV by appending
        for j in a.candidates:
            if any(j in r for r in routes):
                continue
            if schedule(prob, a, cost, routes[i] + [int(j)]).feasible:
                routes[i].append(int(j))
    ev = evaluate(inst, Plan(routes), state)
    for i, a in enumerate(prob.agents):
        sched = schedule(prob, a, cost, routes[i])
        assert sched.feasible
        assert np.allclose(sched.start, ev.fire_start[routes[i]], rtol=1e-12)
        assert np.allclose(sched.completion, ev.fire_completion[routes[i]], rtol=1e-12)
        assert not ev.fire_missed[routes[i]].any()


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000), cname=st.sampled_from(["dpmc", "baseline", "area", "sum_start"]),
       popup=st.booleans(), length=st.integers(0, 5))
def test_insertion_costs_match_brute_force(seed, cname, popup, length):
    """C_ij and its position equal the best of all explicit insertions, scored by schedule()."""
    inst = (generators.popup(2, 9, seed, popup_fraction=0.4, horizon=300) if popup
            else generators.uniform(2, 9, seed))
    rng = np.random.default_rng(seed)
    cost = get_cost(cname)
    prob = build_problem(inst, cost)
    a = prob.agents[seed % 2]
    path: list[int] = []
    for j in rng.permutation(inst.n_fires)[:length]:
        for pos in range(len(path) + 1):
            trial = path[:pos] + [int(j)] + path[pos:]
            if schedule(prob, a, cost, trial).feasible:
                path = trial
                break
    sched = schedule(prob, a, cost, path)
    C, eta = insertion_costs(prob, a, cost, sched)
    for k, j in enumerate(a.candidates):
        if j in path:
            continue
        vals = [schedule(prob, a, cost, path[:e] + [int(j)] + path[e:]).cost
                for e in range(len(path) + 1)]
        best = min(vals)
        if math.isinf(best):
            assert math.isinf(C[k])
        else:
            assert C[k] == pytest.approx(best - sched.cost, rel=1e-9, abs=1e-6)
            assert vals[int(eta[k])] == pytest.approx(best, rel=1e-12)


def test_feasibility_margin_is_conservative(example):
    """A start within FEAS_TOL of the deadline is refused: the planner never claims a fire
    that floating-point noise could make the evaluator miss."""
    inst = example
    arrival = inst.uav_fire_distance[0, 5] / inst.speed[0]  # U1 straight to f6
    rc = inst.critical_radius[0, 5]
    s = inst.spread_rate[5]
    radius = inst.radius.copy()
    for slack, expect in ((0.5 * FEAS_TOL, False), (10 * FEAS_TOL, True)):
        radius[5] = rc - s * (arrival + slack)  # deadline = arrival + slack
        var = inst.replace(radius=radius)
        prob = build_problem(var, DPMC())
        assert (5 in prob.agents[0].candidates) is expect
        # the evaluator itself mitigates it either way (start strictly before the deadline)
        assert evaluate(var, Plan([[5], []])).mitigated == 1


def test_locked_task_is_a_fixed_prefix(example):
    inst = example
    cost = DPMC()
    state = MissionState.at(inst, 10.0, locked=[2, None])
    prob = build_problem(inst, cost, state)
    a = prob.agents[0]
    assert a.locked == 2 and a.locked_feasible
    rows = _by_hand(inst, 0, [2], t_ready=10.0)
    ts, r, c = rows[0]
    assert a.origin_time == pytest.approx(c - 10.0)  # times relative to the clock
    rc = inst.critical_radius[0, 2]
    assert a.base[0] == pytest.approx(rc - r)  # sqrt(pi) is applied in combine
    assert a.base[1] == pytest.approx(ts - 10.0)
    assert 2 not in a.candidates and 2 not in prob.agents[1].candidates


def test_custom_cost_plugs_in(example):
    class Makespan(PathCost):
        name = "makespan"
        n_terms = 1

        def terms(self, ts, c, c_prev, r, rc):
            return [c - c_prev]

        def combine(self, sums):
            return sums[0]

    inst = example
    cost = get_cost(Makespan())
    prob = build_problem(inst, cost)
    s = schedule(prob, prob.agents[0], cost, [0, 2])
    assert s.cost == pytest.approx(s.completion[-1])
    with pytest.raises(ValueError, match="unknown cost"):
        get_cost("nope")


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 10_000), cname=st.sampled_from(["dpmc", "baseline"]),
       lengths=st.lists(st.integers(0, 4), min_size=3, max_size=3))
def test_batched_insertion_equals_per_uav(seed, cname, lengths):
    """Padding shorter paths and candidate lists in a batch changes nothing."""
    from creds.costs import insertion_costs_batch

    inst = generators.popup(3, 12, seed, popup_fraction=0.3, horizon=200,
                            speed=[26.0, 20.0, 16.0], quench_rate=[26.0, 20.0, 16.0])
    obs = np.random.default_rng(seed).random((3, 12)) < 0.7
    cost = get_cost(cname)
    prob = build_problem(inst, cost, observed=obs)
    scheds = []
    for a, length in zip(prob.agents, lengths, strict=True):
        path: list[int] = []
        for j in a.candidates[:length]:
            if schedule(prob, a, cost, path + [int(j)]).feasible:
                path.append(int(j))
        scheds.append(schedule(prob, a, cost, path))
    batch = insertion_costs_batch(prob, cost, [(a, s, None) for a, s in
                                               zip(prob.agents, scheds, strict=True)])
    for a, s, (C, eta) in zip(prob.agents, scheds, batch, strict=True):
        C1, eta1 = insertion_costs(prob, a, cost, s)
        np.testing.assert_array_equal(C, C1)
        np.testing.assert_array_equal(eta, eta1)
    # an explicit candidate subset gives the matching entries
    a, s = prob.agents[0], scheds[0]
    if a.candidates.size:
        sub = a.candidates[::2]
        Cs, _ = insertion_costs(prob, a, cost, s, sub)
        np.testing.assert_array_equal(Cs, insertion_costs(prob, a, cost, s)[0][::2])


def test_objective_costs_are_built_from_the_objective(example):
    """An additive objective is a path cost (compiled for the built-in ones); makespan is refused."""
    from creds.costs import AreaCost, ObjectiveCost, SumStartCost, objective_cost
    from instances import objectives

    assert isinstance(objective_cost("area"), AreaCost) and objective_cost("area").kind >= 0
    assert isinstance(get_cost("sum_start"), SumStartCost) and get_cost("sum_start").kind >= 0
    with pytest.raises(ValueError, match="cannot model the objective 'makespan'"):
        objective_cost("makespan")
    toy = objectives.register(objectives.Objective(
        "toy_completion", "s", "summed completion times", lambda s, a, c: c))
    try:
        cost = get_cost("toy_completion")
        assert isinstance(cost, ObjectiveCost) and cost.kind == -1  # not compiled: Python
        prob = build_problem(example, cost)
        sched = schedule(prob, prob.agents[0], cost, [0, 2])
        assert sched.feasible
        assert sched.cost == pytest.approx(float(np.sum(sched.completion)))
        area = schedule(prob, prob.agents[0], AreaCost(), [0, 2])
        assert area.cost == pytest.approx(float(np.sum(
            evaluate(example, Plan([[0, 2], []])).fire_area_start[[0, 2]])))
        assert toy.additive
    finally:
        objectives.unregister("toy_completion")
