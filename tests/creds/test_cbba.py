"""CBBA with a time-discounted reward (creds/cbba.py): convergence, conflict-freedom, feasibility, contract.

Seeded random instances (1-6 UAVs, 3-18 fires), graphs (complete, line,
ring, random geometric), observation masks and mid-mission states with
locked tasks.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from analysis import registry
from creds import comm, kernels
from creds.cbba import plan_cbba, solve
from creds.costs import build_problem, get_cost
from instances import Plan, evaluate, generators
from tests.creds import random_cases

GRAPHS = random_cases.GRAPHS


def _graph(kind: str, m: int, seed: int):  # type: ignore[no-untyped-def]
    return random_cases.graph(kind, m, seed, connected=True)


def _case(k: int):  # type: ignore[no-untyped-def]
    """Instance, graph, mask and state of case ``k`` (``tests/creds/random_cases.py``)."""
    return random_cases.case(k, rng_seed=700, instance_seed=300, connected=True,
                             lock_last=False)


@pytest.mark.parametrize("k", range(40))
def test_converges_conflict_free_feasible_observed_locked_first(k: int) -> None:
    inst, graph, mask, state = _case(k)
    run = plan_cbba(inst, graph=graph, observed=mask, state=state)
    plan, info = run.plan, run.info
    assert info["converged"], info
    routes = plan.routes
    flat = [j for r in routes for j in r]
    assert len(flat) == len(set(flat)), "a fire in two routes"
    ev = evaluate(inst, plan, state)
    locked = state.locked if state is not None else (None,) * inst.n_uavs
    for i, r in enumerate(routes):
        if locked[i] is not None:
            assert r and r[0] == locked[i]
        for j in r[(1 if locked[i] is not None else 0):]:
            assert not ev.fire_missed[j], f"fire {j} routed to UAV {i} but missed"
            if mask is not None:
                assert mask[i, j]
            if state is not None:
                assert j not in state.done
    adj = comm.adjacency(graph, inst.n_uavs, inst.uav_ids)
    assert info["messages"] == info["iterations"] * int(adj.sum())
    assert info["bytes"] == info["messages"] * comm.beliefs_message_bytes(inst.n_fires, inst.n_uavs,
                                                                          "cbba")


@pytest.mark.parametrize("kind", GRAPHS)
def test_paper_instance_every_graph_saves_what_it_plans(kind: str) -> None:
    inst = generators.paper(20, "heterogeneous", run=4)
    run = plan_cbba(inst, graph=_graph(kind, inst.n_uavs, 4))
    plan, info = run.plan, run.info
    assert info["converged"]
    assert sum(len(r) for r in plan.routes) >= 15
    assert not evaluate(inst, plan).fire_missed[[j for r in plan.routes for j in r]].any()


def test_gains_match_rescheduling_every_insertion() -> None:
    inst = generators.paper(12, "heterogeneous", run=2)
    prob = build_problem(inst, get_cost("sum_start"))
    kp = prob.kp
    k = math.log(0.9) / 60
    cand = [int(j) for j in prob.agents[0].candidates]

    def path_times(path: list[int]) -> tuple[np.ndarray, np.ndarray] | None:
        L = len(path)
        before, starts = np.empty(L + 1), np.empty(max(L, 1))
        ok = kernels.cbba_times(kp, 0, np.array(path, dtype=np.int64), L, before, starts)
        return (before, starts[:L]) if ok else None

    path = cand[:3]
    times = path_times(path)
    assert times is not None
    base = sum(math.exp(k * t) for t in times[1])
    gain, pos = np.empty(len(cand)), np.empty(len(cand), dtype=np.int64)
    kernels.cbba_gains(kp, 0, np.array(path, dtype=np.int64), len(path), times[0], times[1], k,
                       np.isin(np.arange(inst.n_fires), path), gain, pos)
    got = {j: (float(g), int(e)) for j, g, e in zip(cand, gain, pos, strict=True) if e >= 0}
    for j in cand[3:]:
        best = -math.inf
        for e in range(len(path) + 1):
            p2 = path[:e] + [j] + path[e:]
            t2 = path_times(p2)
            if t2 is not None:
                best = max(best, sum(math.exp(k * t) for t in t2[1]) - base)
        if best == -math.inf:
            assert j not in got
        else:
            assert got[j][0] == pytest.approx(best, rel=1e-12, abs=1e-12)


def test_options_are_validated_and_deterministic() -> None:
    inst = generators.paper(15, "homogeneous", run=0)
    for bad in ({"discount": 0.0}, {"discount": 1.5}, {"w1": 0}, {"max_iter": 0},
                {"max_bundle": 0}, {"bogus": 1}):
        with pytest.raises(ValueError):
            solve(inst, **bad)
    with pytest.raises(ValueError, match="either graph or comm_range"):
        solve(inst, graph=comm.line(5), comm_range=100.0)
    a, b = solve(inst, seed=1), solve(inst, seed=2)
    assert a.plan.routes == b.plan.routes
    assert solve(inst, max_bundle=1).plan.routes != a.plan.routes
    assert max(len(r) for r in solve(inst, max_bundle=2).plan.routes) <= 2


def test_range_limited_graph_plans_per_component() -> None:
    inst = generators.paper(15, "homogeneous", run=3)
    res = solve(inst, comm_range=1.0)  # nobody in range: every UAV alone
    assert res.info["components"] == inst.n_uavs
    assert res.info["messages"] == 0
    flat = [j for r in res.plan.routes for j in r]
    assert len(flat) == len(set(flat))  # conflicts resolved at the end


def test_registry_method_cli_and_mission(capsys) -> None:  # type: ignore[no-untyped-def]
    from analysis.cli import main
    from creds.mission import simulate

    assert "cbba" in registry.names("heuristic")
    assert registry.spec("cbba").kind == "heuristic"
    assert main(["solve", "lib:paper-example", "--method", "cbba", "--json"]) == 0
    assert '"cbba"' in capsys.readouterr().out
    assert main(["solve", "lib:paper-example", "--method", "cbba", "--option", "bogus=1"]) == 2
    capsys.readouterr()
    inst = generators.paper(15, "heterogeneous", run=1)
    res = simulate(inst, registry.get("cbba"), "partial", seed=1, sharing="none",
                   record_trace=False, report_messages=True)
    assert res.replans and all(r.iterations is not None for r in res.replans)
    assert res.metrics()["messages"] > 0
    assert json.dumps(res.metrics())
    assert Plan(res.replans[0].routes)
