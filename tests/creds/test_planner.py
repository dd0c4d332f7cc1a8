"""CREDS planner: the paper's worked example, properties on random instances, mid-mission state."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from analysis import registry
from analysis.cli import main
from creds import comm
from creds.costs import build_problem, get_cost, insertion_costs, schedule
from creds.planner import plan_creds, solve_baseline, solve_creds
from instances import MissionState, Plan, Status, evaluate, generators

F = {f"f{k}": k - 1 for k in range(1, 7)}  # paper-example fire ids -> indices


def ids(inst, routes):
    return [[inst.fire_ids[j] for j in r] for r in routes]


# --------------------------------------------------------------------------- worked example
def test_paper_example_dpmc_full_observability(example):
    """The paper's worked example (supplementary material, full observability).

    Under DPMC the large fire f2 (r0 = 50 m) has the earliest deadline for U1
    (130 s; U2, slower and with a lower quench rate, can never reach it in
    time: its deadline for U2 is negative). Its temporal deadline cost
    ``sqrt(a_c) - sqrt(a(ts))`` is small, so U1's smallest first bid is f2:
    f2 is the first task of U1's bundle. The insertion then places it *last*
    in the path (after the small nearby f1 and f3), where it still starts
    before its deadline. The paper's paths are reproduced exactly:
    mu1 = [1, 3, 2], mu2 = [5, 6, 4], and every fire is mitigated.
    """
    inst = example
    res = solve_creds(inst)
    assert res.status == Status.FEASIBLE
    assert ids(inst, res.plan.routes) == [["f1", "f3", "f2"], ["f5", "f6", "f4"]]
    assert res.evaluation.success and res.evaluation.mitigated == 6
    assert res.evaluation.fire_uav[F["f2"]] == 0  # the faster U1 wins the large early fire
    assert res.info["bundles"][0][0] == F["f2"]
    assert res.info["converged"] and not res.info["deadlock_removal"]
    # why U1 picks f2 first: it is U1's smallest DPMC bid from the empty path
    cost = get_cost("dpmc")
    prob = build_problem(inst, cost)
    a = prob.agents[0]
    C, _ = insertion_costs(prob, a, cost, schedule(prob, a, cost, ()))
    assert a.candidates[int(np.argmin(C))] == F["f2"]
    # and, as the paper says, once f2 is in U1's path f4 becomes infeasible for U1
    C, _ = insertion_costs(prob, a, cost, schedule(prob, a, cost, res.plan.routes[0]))
    assert math.isinf(C[list(a.candidates).index(F["f4"])])


def test_paper_example_baseline_leaves_f2_out(example):
    """The baseline bids execution times: f2's is by far U1's largest (920 s against
    8-48 s for the others), so f2 is only considered after the small fires are in U1's
    path, and by then no position keeps it before its 130 s deadline. f2 is left out
    and the mission fails, as in the paper. (The paper's baseline paths are
    [1, 3, 6], [5, 4]; ours are [1, 3, 4, 6], [5]: the same failure, f2 excluded; the
    order of the small fires depends on details the paper does not give.)"""
    inst = example
    res = solve_baseline(inst)
    assert F["f2"] not in res.plan.assigned()
    assert not res.evaluation.success and res.evaluation.mitigated == 5
    cost = get_cost("baseline")
    prob = build_problem(inst, cost)
    a = prob.agents[0]
    C, _ = insertion_costs(prob, a, cost, schedule(prob, a, cost, ()))
    assert a.candidates[int(np.argmax(C))] == F["f2"]
    C, _ = insertion_costs(prob, a, cost, schedule(prob, a, cost, res.plan.routes[0]))
    assert math.isinf(C[list(a.candidates).index(F["f2"])])


def test_paper_example_partial_observability_bundles_and_paths(example):
    """Partial observability (300 m sensing): U1 sees f1-f4, U2 sees f4 and f5. The paper
    gives bundles [2, 1, 3] and [5, 4] and paths [1, 3, 2] and [5, 4]: reproduced."""
    inst = example
    obs = inst.uav_fire_distance < inst.sensing_radius[:, None]
    assert obs.astype(int).tolist() == [[1, 1, 1, 1, 0, 0], [0, 0, 0, 1, 1, 0]]
    res = solve_creds(inst, observed=obs)
    assert [[j + 1 for j in b] for b in res.info["bundles"]] == [[2, 1, 3], [5, 4]]
    assert [[j + 1 for j in r] for r in res.plan.routes] == [[1, 3, 2], [5, 4]]


# --------------------------------------------------------------------------- properties
@st.composite
def scenarios(draw):
    m = draw(st.integers(1, 5))
    n = draw(st.integers(1, 14))
    seed = draw(st.integers(0, 100_000))
    speeds = draw(st.lists(st.sampled_from([16.0, 20.0, 26.0]), min_size=m, max_size=m))
    quench = draw(st.lists(st.sampled_from([16.0, 20.0, 26.0]), min_size=m, max_size=m))
    popup = draw(st.booleans())
    inst = (generators.popup(m, n, seed, popup_fraction=0.3, horizon=300, speed=speeds,
                             quench_rate=quench) if popup
            else generators.clustered(m, n, seed, speed=speeds, quench_rate=quench))
    obs = None
    if draw(st.booleans()):
        rng = np.random.default_rng(seed)
        obs = rng.random((m, n)) < 0.7
    return inst, obs


@settings(max_examples=80, deadline=None)
@given(sc=scenarios(), cost=st.sampled_from(["dpmc", "baseline"]),
       bundle=st.sampled_from(["single", "full"]))
def test_plans_are_conflict_free_observed_feasible_and_capped(sc, cost, bundle):
    inst, obs = sc
    out = plan_creds(inst, cost=cost, observed=obs, bundle=bundle)
    out.plan.validate(inst)  # conflict-free: every fire in at most one route
    info = out.info
    assert info["iterations"] <= info["max_iter"] + info["w2"]
    assert info["converged"] or info["deadlock_removal"]
    ev = evaluate(inst, out.plan)
    for i, route in enumerate(out.plan.routes):
        for j in route:
            assert obs is None or obs[i, j]  # only observed fires
            assert not ev.fire_missed[j]  # every fire the planner scheduled is mitigated
    assert len(info["stats"]["assigned"]) == info["iterations"]


@settings(max_examples=10, deadline=None)
@given(sc=scenarios(), cost=st.sampled_from(["dpmc", "baseline"]))
def test_deterministic(sc, cost):
    inst, obs = sc
    a = solve_creds(inst, observed=obs, cost=cost, seed=1)
    b = solve_creds(inst, observed=obs, cost=cost, seed=2)
    assert a.plan == b.plan
    assert a.info["stats"] == b.info["stats"]


@settings(max_examples=50, deadline=None)
@given(seed=st.integers(0, 100_000), m=st.integers(4, 7), n=st.integers(2, 16),
       kind=st.sampled_from(["line", "ring", "rgg"]))
def test_dpmc_converges_on_connected_non_complete_graphs(seed, m, n, kind):
    """With the CBBA rule table, DPMC reaches agreement on line, ring and random geometric
    graphs. Information needs up to diameter rounds per hop chain, so the cap is raised
    above 3m here (on a line the diameter is m - 1)."""
    team = ([26.0, 16.0] * m)[:m]  # heterogeneous
    inst = generators.uniform(m, n, seed, speed=team, quench_rate=team)
    graph = {"line": comm.line(m), "ring": comm.ring(m),
             "rgg": comm.random_geometric(m, 0.6, seed=seed)}[kind]
    out = plan_creds(inst, graph=graph, max_iter=10 * m + 10)
    adj = comm.adjacency(graph, m)
    assert out.info["rules"] == ("paper" if comm.is_complete(adj) else "cbba")
    assert out.info["converged"]
    out.plan.validate(inst)
    assert out.info["final_conflicts_resolved"] == 0  # agreement, not end-of-run repair


# --------------------------------------------------------------------------- mid-mission
def test_plan_from_mid_mission_state_keeps_locked_first_and_skips_done():
    inst = generators.paper(15, "heterogeneous", run=3)
    state = MissionState.at(inst, 60.0, positions=inst.uav_xy + 50.0,
                            ready_times=[60, 90, 60, 60, 75], done=[0, 1],
                            locked=[None, None, 4, None, 7])
    for method in ("creds", "baseline", "greedy"):
        res = registry.get(method)(inst, state=state)
        assert res.plan.routes[2][0] == 4 and res.plan.routes[4][0] == 7
        assert not {0, 1} & set(res.plan.assigned())
        assert res.plan.assigned().count(4) == 1 and res.plan.assigned().count(7) == 1
        ev = res.evaluation
        assert not ev.fire_missed[res.plan.assigned()].any()


def test_locked_task_too_late_stays_first_and_costs_nothing(example):
    inst = example
    # U2 locked on f2, which it can never start before its deadline
    state = MissionState.at(inst, 0.0, locked=[None, 1])
    res = solve_creds(inst, state=state)
    assert res.plan.routes[1][0] == 1
    assert res.evaluation.fire_missed[1]
    others = [j for j in res.plan.assigned() if j != 1]
    assert not res.evaluation.fire_missed[others].any()


# --------------------------------------------------------------------------- API and CLI
def test_options_are_validated(example):
    inst = example
    with pytest.raises(ValueError, match="unknown option"):
        solve_creds(inst, colour="red")
    with pytest.raises(ValueError, match="bundle"):
        solve_creds(inst, bundle="half")
    with pytest.raises(ValueError, match="baseline"):
        solve_baseline(inst, cost="dpmc")
    with pytest.raises(ValueError, match="observed"):
        solve_creds(inst, observed=np.ones((3, 6), dtype=bool))
    with pytest.raises(ValueError, match="either"):
        solve_creds(inst, graph=comm.line(2), comm_range=10.0)


def test_comm_range_and_disconnected_team(example):
    inst = example  # UAVs ~550 m apart
    apart = solve_creds(inst, comm_range=100.0)
    assert apart.info["components"] == 2 and apart.info["rules"] == "cbba"
    apart.plan.validate(inst)
    together = solve_creds(inst, comm_range=1000.0)
    assert together.info["components"] == 1 and together.info["rules"] == "paper"
    assert together.plan == solve_creds(inst).plan


def test_info_has_per_iteration_statistics():
    res = solve_creds(generators.paper(20, "homogeneous", run=1))
    info = res.info
    for key in ("iterations", "converged", "deadlock_removal", "stats", "bundles"):
        assert key in info
    n_it = info["iterations"]
    assert all(len(v) == n_it for v in info["stats"].values())
    assert info["stats"]["agree"][-1] == 1
    assert sum(info["stats"]["added"]) >= res.evaluation.mitigated


def test_registry_and_cli(example, capsys):
    inst = example
    for name in ("creds", "baseline", "greedy"):
        assert registry.available(name)
        assert registry.get(name)(inst).status == Status.FEASIBLE
    assert main(["solve", "lib:paper-example", "--method", "baseline", "--json"]) == 0
    assert '"method": "baseline"' in capsys.readouterr().out


def test_deadlock_removal_picks_fewest_unassigned():
    """Force the cap to 1 iteration with single-task bundles: the run cannot converge, and
    deadlock removal keeps the assignment of the w2 extra iterations with the most tasks."""
    inst = generators.paper(15, "heterogeneous", run=0)
    out = plan_creds(inst, max_iter=1, w2=3)
    info = out.info
    assert not info["converged"] and info["deadlock_removal"]
    assert info["iterations"] == 4
    assigned = info["stats"]["assigned"]
    assert len(out.plan.assigned()) == max(assigned[0:4])
    assert info["selected_iteration"] == 1 + int(np.argmax(assigned))
    Plan(out.plan.routes).validate(inst)


def test_time_limit_and_max_bundle():
    inst = generators.paper(25, "heterogeneous", run=1)
    out = plan_creds(inst, time_limit=0.0)
    assert out.info["time_limit_hit"] and out.info["iterations"] == 1
    out.plan.validate(inst)
    assert not evaluate(inst, out.plan).fire_missed[out.plan.assigned()].any()
    capped = plan_creds(inst, max_bundle=2, bundle="full")
    assert max(len(r) for r in capped.plan.routes) <= 2
    assert capped.info["converged"]


def test_cbba_rules_on_complete_graph_agree_with_paper_rules_on_the_example(example):
    inst = example
    assert plan_creds(inst, rules="cbba").plan == plan_creds(inst, rules="paper").plan


@pytest.mark.parametrize(("m", "n"), [(1, 6), (1, 10), (2, 16), (3, 30)])
def test_default_cap_does_not_truncate_bundles(m, n):
    """Slow fires (every fire savable by one UAV): CREDS must plan all of them.

    A fixed cap of 3m rounds, with one task added per UAV per round, kept only
    about 3m + w2 tasks per UAV (one UAV with six fires planned four). The
    default cap grows with the fires per UAV; the paper's grid keeps 3m.
    """
    inst = generators.uniform(m, n, 1, spread_rate=(0.005, 0.01))
    greedy = registry.get("greedy")(inst)
    assert greedy.evaluation.mitigated == n  # the instance is fully savable
    res = solve_creds(inst)
    assert res.evaluation.mitigated == n
    assert res.info["converged"]
    paper = generators.paper(25, "heterogeneous", run=0)
    assert plan_creds(paper).info["max_iter"] == 3 * paper.n_uavs


def test_default_cap_scales_with_graph_diameter():
    """On a 5-UAV line (diameter 4) the paper's 3m cap ended most DPMC runs in deadlock
    removal; the default cap 3m + 6d lets them converge."""
    assert comm.diameter(comm.adjacency(comm.line(5), 5)) == 4
    assert comm.diameter(comm.adjacency(comm.complete(5), 5)) == 1
    for run in range(6):
        inst = generators.paper(15 + 5 * (run % 3), "heterogeneous", run=run)
        out = plan_creds(inst, graph=comm.line(inst.n_uavs))
        assert out.info["max_iter"] == 3 * 5 + 6 * 4
        assert out.info["converged"] and not out.info["deadlock_removal"]
