"""creds-exchange (creds/exchange/): the guarantees of the protocol, and its API.

Property checks over seeded random instances (1-6 UAVs, 3-18 fires, some
fires unsavable), graphs (complete, line, ring, random geometric, range
limited), partial-observability masks and mid-mission states with locked
tasks: conflict-free after every round, every routed fire mitigated,
monotone lexicographic objective per round, round cap, determinism, moves
only between linked UAVs, observed fires only, locked tasks first, never
worse than CREDS. The kernels are checked in ``test_exchange_kernels.py``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from analysis import registry
from creds import comm
from creds.exchange import (
    DEFAULT_MOVES,
    MAX_ROUNDS,
    MOVES,
    OPTIONS,
    STARTS,
    plan_exchange,
    solve,
)
from creds.planner import plan_creds
from instances import (
    MissionState,
    Plan,
    evaluate,
    generators,
    library,
    objective_key,
    objectives,
)
from tests.creds import random_cases


def _graph(kind: str, m: int, seed: int):  # type: ignore[no-untyped-def]
    return random_cases.graph(kind, m, seed, connected=False)


def _case(k: int):  # type: ignore[no-untyped-def]
    """Instance, graph, mask and state of case ``k`` (``tests/creds/random_cases.py``)."""
    return random_cases.case(k, rng_seed=500, instance_seed=900, connected=False,
                             lock_last=True)


CASES = list(range(48))


def _adj(inst, graph):  # type: ignore[no-untyped-def]
    return comm.adjacency(graph, inst.n_uavs, inst.uav_ids)


@pytest.mark.parametrize("k", CASES)
def test_protocol_properties_per_round(k):
    _check_run(k, *_case(k))


@pytest.mark.parametrize("k", CASES[::2])
def test_protocol_properties_of_pair_insertions(k):
    # pair insertions run only where no other move improves: alone with reorder, they run early
    _check_run(k, *_case(k), moves="pair_insert,reorder")


# the larger paper instances with the pair move off (the cross and chain moves run) or on
# pairs of at most 6 fires (the tails move runs)
PAPER_CASES = [(f"paper/paper-{t}-5x25-set0-run{r}", g, mask)
               for t, r, g, mask in (("homo", 1, "line", False), ("hetero", 2, "ring", True),
                                     ("homo", 5, "complete", False), ("hetero", 4, "geometric", True),
                                     ("hetero", 7, "complete", True), ("homo", 3, "line", True))]


@pytest.mark.parametrize("name,kind,masked", PAPER_CASES)
def test_protocol_properties_without_the_pair_move(name, kind, masked):
    inst = library.load(name)
    mask = (np.random.default_rng(len(name)).random((inst.n_uavs, inst.n_fires)) < 0.8
            if masked else None)
    _check_run(name, inst, _graph(kind, inst.n_uavs, 3), mask, None, pair_exact=0)
    _check_run(name, inst, _graph(kind, inst.n_uavs, 3), mask, None, moves="chain,cross,reorder")
    _check_run(name, inst, _graph(kind, inst.n_uavs, 3), mask, None, pair_exact=6,
               moves="tails,reorder")


def test_the_suite_exercises_every_move():
    used: dict[str, int] = dict.fromkeys(MOVES, 0)
    for k in CASES:
        inst, graph, mask, state = _case(k)
        for opts in ({}, {"moves": "pair_insert,reorder"}):
            for key, v in plan_exchange(inst, graph=graph, observed=mask, state=state,
                                        **opts).info["exchange"]["moves"].items():
                used[key] += v
    for name, kind, _masked in PAPER_CASES:
        inst = library.load(name)
        for opts in ({"pair_exact": 0}, {"moves": "chain,cross,reorder"},
                     {"pair_exact": 6, "moves": "tails,reorder"}):
            for key, v in plan_exchange(inst, graph=_graph(kind, inst.n_uavs, 3),
                                        **opts).info["exchange"]["moves"].items():
                used[key] += v
    # chain (2-3 consecutive fires to a neighbour) rarely improves once moves and swaps ran;
    # test_chain_and_cross_kernels_match_brute_force checks it
    assert all(v > 0 for key, v in used.items() if key != "chain"), used


def test_default_moves_leave_chain_out():
    # chain is off by default (it changed no area plan where measured) and still an option
    assert set(DEFAULT_MOVES) == set(MOVES) - {"chain"}
    inst = generators.paper(25, "heterogeneous", 1)
    assert plan_exchange(inst).info["exchange"]["moves"]["chain"] == 0
    run = plan_exchange(inst, moves=MOVES)
    assert run.info["exchange"]["moves"].keys() == set(MOVES)


def _check_run(k, inst, graph, mask, state, **opts):  # type: ignore[no-untyped-def]
    run = plan_exchange(inst, graph=graph, observed=mask, state=state, record=True, **opts)
    ex = run.info["exchange"]
    hist, trace, pairs, chains = ex["history"], ex["trace"], ex["pairs"], ex["chains"]
    adj = _adj(inst, graph)
    m = inst.n_uavs
    obs = np.ones((m, inst.n_fires), dtype=bool) if mask is None else mask
    assert 1 <= len(hist) == len(trace) == len(pairs) + 1 == len(chains) + 1
    assert ex["rounds"] <= MAX_ROUNDS and ex["rounds"] == len(pairs)
    done = set(state.done) if state is not None else set()
    for r, routes in enumerate(hist):
        flat = [j for route in routes for j in route]
        assert len(flat) == len(set(flat)), ("conflict", k, r)  # each fire in at most one route
        assert not done & set(flat)
        for i, route in enumerate(routes):
            lock = state.locked[i] if state is not None else None
            if lock is not None:
                assert route[0] == lock and lock not in route[1:]  # locked first, never moved
            for j in route[1:] if lock is not None else route:
                assert obs[i, j], ("a UAV received a fire it does not observe", k, r, i, j)
        # the planner's (count, figure) of the round is the evaluator's, and every routed
        # fire (but a locked one already too late) is mitigated
        ev = evaluate(inst, Plan(routes), state)
        missed = [j for i, route in enumerate(routes) for j in route
                  if ev.fire_missed[j] and not (state is not None and j == state.locked[i])]
        assert not missed, (k, r, missed)
        assert trace[r][0] == ev.mitigated
        if state is None:
            assert math.isclose(trace[r][1], ev.area, rel_tol=1e-9, abs_tol=1e-6)
    # monotone: every round that executed a move is strictly better, none is worse
    for r in range(1, len(trace)):
        (c0, a0), (c1, a1) = trace[r - 1], trace[r]
        assert (-c1, a1) <= (-c0, a0 + 1e-9 * max(1.0, abs(a0))), (k, r)
        if pairs[r - 1] or chains[r - 1] or hist[r] != hist[r - 1]:
            assert c1 > c0 or a1 < a0, (k, r)
    # only linked UAVs exchanged directly; a UAV is in at most one move of a round
    for r, (rnd, chained) in enumerate(zip(pairs, chains, strict=True)):
        for i, j in rnd + [lk for links in chained for lk in links]:
            assert adj[i, j], ("unlinked pair exchanged", k, i, j)
        used = [u for pr in rnd for u in pr] + [u for links in chained
                                                 for u in {x for lk in links for x in lk}]
        assert len(used) == len(set(used))
        changed = {i for i in range(m) if hist[r + 1][i] != hist[r][i]}
        for links in chained:  # a move of three UAVs changed at least two of their routes
            uavs = {x for lk in links for x in lk}
            assert len(uavs) == 3 and len(uavs & changed) >= 2, (k, r, links)
    assert ex["converged"] == (ex["rounds"] < MAX_ROUNDS or not ex["time_limit_hit"]) \
        or ex["rounds"] == MAX_ROUNDS
    assert ex["messages"] == sum(ex["messages_by_kind"].values())
    assert ex["bytes"] == sum(ex["bytes_by_kind"].values())


@pytest.mark.parametrize("k", CASES[::3])
def test_registry_result_never_worse_than_creds_and_deterministic(k):
    inst, graph, mask, state = _case(k)
    res = solve(inst, graph=graph, observed=mask, state=state)
    again = solve(inst, graph=graph, observed=mask, state=state, seed=7)
    assert res.plan == again.plan  # deterministic; the seed is unused
    base = plan_creds(inst, graph=graph, observed=mask, state=state)
    assert res.info["exchange"]["fallback"] is False
    assert objective_key(res.evaluation) <= objective_key(evaluate(inst, base.plan, state))
    res.plan.validate(inst)
    starts, sel = res.info["starts"], res.info["selection"]
    assert 1 <= len(starts) <= STARTS and res.info["exchange"]["start"] < len(starts)
    chosen = starts[res.info["exchange"]["start"]]
    assert chosen["mitigated"] == res.evaluation.mitigated  # the best start's plan
    assert all((-x["mitigated"], x["figure"]) >= (-chosen["mitigated"], chosen["figure"])
               for x in starts)
    if len(comm.components(_adj(inst, graph))) > 1:
        assert len(starts) == 1 and sel["messages"] == 0  # one start on a disconnected team
    assert res.info["iterations"] == sum(x["iterations"] for x in starts) + sel["rounds"]
    for key in ("messages", "bytes"):  # every start's CREDS consensus and exchange, and the pick
        assert res.info[key] == sum(x[key] for x in starts) + sel[key]
    assert res.info["converged"] == all(x["converged"] for x in starts)
    one = solve(inst, graph=graph, observed=mask, state=state, starts=1)
    assert one.info["iterations"] == one.info["creds"]["iterations"] + one.info["exchange"]["rounds"]
    for key in ("messages", "bytes"):  # one start: CREDS' consensus plus the exchange's
        assert one.info[key] == one.info["creds"][key] + one.info["exchange"][key]
    assert objective_key(res.evaluation) <= objective_key(one.evaluation)


def test_round_cap_and_zero_rounds():
    inst = library.load("paper/paper-hetero-5x25-set0-run3")
    zero = plan_exchange(inst, max_rounds=0)
    assert zero.plan == Plan(zero.info["creds"]["routes"]) and zero.info["exchange"]["rounds"] == 0
    assert not zero.info["exchange"]["converged"]
    one = plan_exchange(inst, max_rounds=1, record=True)
    assert one.info["exchange"]["rounds"] == 1 and len(one.info["exchange"]["history"]) == 2
    full = plan_exchange(inst)
    assert full.info["exchange"]["converged"] and full.info["exchange"]["rounds"] > 1
    k = [tuple(-c for c in (t[0],)) + (t[1],) for t in full.info["exchange"]["trace"]]
    assert k == sorted(k, reverse=True)  # (-count, area) never increases


def test_time_limit_stops_the_rounds():
    inst = library.load("paper/paper-hetero-5x25-set0-run3")
    res = solve(inst, time_limit=1e-9)
    ex = res.info["exchange"]
    assert ex["time_limit_hit"] and ex["rounds"] == 0 and not ex["converged"]
    assert not res.info["converged"]


def test_improves_creds_on_paper_instance():
    # CREDS saves 24 of 25 here; a plan saving all 25 exists (instances/library/paper/best.csv)
    inst = library.load("paper/paper-hetero-5x25-set0-run3")
    res = registry.get("creds-exchange")(inst, starts=1)  # from CREDS' own plan
    cr = registry.get("creds")(inst)
    assert cr.figures["mitigated"] == 24
    assert res.figures["mitigated"] == 25
    moves = res.info["exchange"]["moves"]
    assert sum(moves[k] for k in ("insert", "eject", "eject_chain", "pair_insert")) >= 1


def test_disconnected_team_exchanges_within_components_only():
    inst = generators.paper(20, "heterogeneous", run=2)
    run = plan_exchange(inst, comm_range=250.0, record=True)
    adj = comm.adjacency(comm.range_limited(inst.uav_xy, 250.0), inst.n_uavs)
    assert len(comm.components(adj)) > 1
    for rnd in run.info["exchange"]["pairs"]:
        for i, j in rnd:
            assert adj[i, j]
    assert run.info["exchange"]["graph"] == "range(250 m)"


# ----------------------------------------------------------------------------- API
def test_options_are_validated():
    inst = library.load("paper-example")
    with pytest.raises(ValueError, match="unknown option"):
        solve(inst, nonsense=1)
    with pytest.raises(ValueError, match="max_rounds"):
        solve(inst, max_rounds=-1)
    with pytest.raises(ValueError, match="pair_exact"):
        solve(inst, pair_exact=40)
    with pytest.raises(ValueError, match="unknown move"):
        solve(inst, moves="move,teleport")
    with pytest.raises(ValueError, match="objective"):
        solve(inst, objective="nonsense")
    assert set(OPTIONS) >= {"max_rounds", "moves", "pair_exact", "comm_range", "graph"}


def test_an_objective_it_cannot_model_is_refused():
    toy = objectives.register(objectives.Objective(
        "toy_completion_sum", "s", "summed completion times (a test objective)",
        lambda start, area, completion: completion))
    try:
        inst = library.load("paper-example")
        with pytest.raises(ValueError, match="creds-exchange cannot model the objective"):
            solve(inst, objective=toy.name)
        with pytest.raises(ValueError, match="creds-exchange cannot model the objective"):
            plan_exchange(inst, objective=toy)
    finally:
        objectives.unregister(toy.name)


def test_moves_option_restricts_the_neighbourhood():
    inst = library.load("paper/paper-homo-5x25-set0-run1")
    run = plan_exchange(inst, moves="reorder")
    used = {k for k, v in run.info["exchange"]["moves"].items() if v}
    assert used <= {"reorder"}
    assert all(not rnd for rnd in run.info["exchange"]["pairs"])  # no pair move at all
    assert set(MOVES) >= {"move", "swap", "reorder", "insert", "pair"}


def test_registry_method_and_cli(capsys):
    import json

    from analysis.cli import main

    assert "creds-exchange" in registry.names("heuristic")
    assert registry.spec("creds-exchange").kind == "heuristic"
    code = main(["solve", "lib:paper-example", "--method", "creds-exchange", "--json"])
    out = capsys.readouterr().out
    assert code == 0
    assert '"creds-exchange"' in out
    code = main(["solve", "lib:paper-example", "--method", "creds-exchange",
                 "--option", "bogus=1"])
    assert code == 2
    capsys.readouterr()
    code = main(["simulate", "lib:paper-example", "--planner", "creds-exchange",
                 "--observability", "partial", "--seed", "2", "--json", "--no-trace"])
    doc = json.loads(capsys.readouterr().out)
    assert code == 0 and doc["planner"] == "creds-exchange"
    assert all(r["iterations"] is not None for r in doc["replans"])


@pytest.mark.parametrize("observability", ["full", "partial"])
def test_mission_replans_with_creds_exchange_keep_locked_tasks(observability):
    from creds.mission import simulate

    inst = generators.paper(15, "heterogeneous", run=1)
    seen: list[tuple[MissionState | None, object]] = []
    method = registry.get("creds-exchange")

    def planner(instance, **kw):  # type: ignore[no-untyped-def]
        res = method(instance, **kw)
        seen.append((kw.get("state"), res.plan))
        return res

    simulate(inst, planner, observability, seed=1, record_trace=False)
    assert seen  # the mission planned with creds-exchange
    locked_seen = 0
    for state, plan in seen:
        if state is None:
            continue
        for i, j in enumerate(state.locked):
            if j is not None:
                locked_seen += 1
                assert plan.routes[i][0] == j  # type: ignore[attr-defined]
    if observability == "partial":  # replans from mid-mission states, with locked tasks
        assert len(seen) > 1 and locked_seen > 0
