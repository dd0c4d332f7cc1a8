"""creds-exchange (creds/exchange.py): the guarantees of the protocol, its kernels, its API.

Property checks over seeded random instances (1-6 UAVs, 3-18 fires, some
fires unsavable), graphs (complete, line, ring, random geometric, range
limited), partial-observability masks and mid-mission states with locked
tasks: conflict-free after every round, every routed fire mitigated,
monotone lexicographic objective per round, round cap, determinism, moves
only between linked UAVs, observed fires only, locked tasks first, never
worse than CREDS.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from analysis import registry
from creds import comm
from creds.costs import AreaCost, SumStartCost, build_problem, schedule
from creds.exchange import (
    DEFAULT_MOVES,
    MAX_ROUNDS,
    MOVES,
    OPTIONS,
    _Eval,
    _nb_chain,
    _nb_cross,
    _nb_run,
    _split_bound,
    _tables,
    _tables_reference,
    plan_exchange,
    solve,
)
from creds.planner import plan_creds
from instances import MissionState, evaluate, generators, library, objective_key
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


def _key(inst, routes, state):  # type: ignore[no-untyped-def]
    from instances import Plan
    return objective_key(evaluate(inst, Plan(routes), state))


@pytest.mark.parametrize("k", CASES)
def test_protocol_properties_per_round(k):
    _check_run(k, *_case(k))


# the larger paper instances with the pair move off: the cross and chain moves run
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


def test_the_suite_exercises_every_move():
    used: dict[str, int] = dict.fromkeys(MOVES, 0)
    for k in CASES:
        inst, graph, mask, state = _case(k)
        for key, v in plan_exchange(inst, graph=graph, observed=mask,
                                    state=state).info["exchange"]["moves"].items():
            used[key] += v
    for name, kind, _masked in PAPER_CASES:
        inst = library.load(name)
        for opts in ({"pair_exact": 0}, {"moves": "chain,cross,reorder"}):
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


@pytest.mark.parametrize("k", [k for k in CASES if 1 + k % 6 >= 2][:20])
def test_chain_and_cross_kernels_match_brute_force(k):
    inst, _g, mask, state = _case(k)
    cost = AreaCost()
    prob = build_problem(inst, cost, state, mask)
    ev = _Eval(prob, cost)
    base = plan_creds(inst, observed=mask, state=state).plan
    paths = [list(r[1:]) if a.locked is not None else list(r)
             for r, a in zip(base.routes, prob.agents, strict=True)]
    rts = _tables(ev, prob.agents, paths, inst.n_fires, reorder=False)

    def fig(u, p):  # type: ignore[no-untyped-def]
        return schedule(prob, prob.agents[u], cost, p).cost

    a, b = 0, 1
    ra, rb = rts[a], rts[b]
    f0 = fig(a, paths[a]) + fig(b, paths[b])
    g, _c, _p, _e = _nb_chain(ev.K, ev.cand_mask, a, b, ra.arr, ra.bef, ra.accs, rb.arr, rb.bef,
                              rb.accs, True, -1e18)
    best = -1e18
    for c in (2, 3):
        for p in range(len(paths[a]) - c + 1):
            seg = paths[a][p:p + c]
            if all(ev.cand_mask[b, j] for j in seg):
                for e in range(len(paths[b]) + 1):
                    best = max(best, f0 - fig(a, paths[a][:p] + paths[a][p + c:])
                               - fig(b, paths[b][:e] + seg + paths[b][e:]))
    assert math.isclose(g, best, rel_tol=1e-9, abs_tol=1e-6)
    g, _p, _q = _nb_cross(ev.K, ev.cand_mask, a, b, ra.arr, ra.bef, ra.accs, rb.arr, rb.bef,
                          rb.accs, True, -1e18)
    best = -1e18
    Pa, Pb = paths[a], paths[b]
    for p in range(len(Pa) + 1):
        for q in range(len(Pb) + 1):
            if (p, q) == (len(Pa), len(Pb)):
                continue
            if all(ev.cand_mask[b, j] for j in Pa[p:]) and all(ev.cand_mask[a, j] for j in Pb[q:]):
                best = max(best, f0 - fig(a, Pa[:p] + Pb[q:]) - fig(b, Pb[:q] + Pa[p:]))
    assert math.isclose(g, best, rel_tol=1e-9, abs_tol=1e-6) or (g == -1e18 and best == -math.inf)


def _check_run(k, inst, graph, mask, state, **opts):  # type: ignore[no-untyped-def]
    run = plan_exchange(inst, graph=graph, observed=mask, state=state, record=True, **opts)
    ex = run.info["exchange"]
    hist, trace, pairs = ex["history"], ex["trace"], ex["pairs"]
    adj = _adj(inst, graph)
    m = inst.n_uavs
    obs = np.ones((m, inst.n_fires), dtype=bool) if mask is None else mask
    assert 1 <= len(hist) == len(trace) == len(pairs) + 1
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
        from instances import Plan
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
        if pairs[r - 1] or hist[r] != hist[r - 1]:
            assert c1 > c0 or a1 < a0, (k, r)
    # only linked UAVs exchanged directly
    for rnd in pairs:
        for i, j in rnd:
            assert adj[i, j], ("unlinked pair exchanged", k, i, j)
        used = [u for pr in rnd for u in pr]
        assert len(used) == len(set(used))  # a UAV in at most one pair move per round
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
    assert res.info["iterations"] == res.info["creds"]["iterations"] + res.info["exchange"]["rounds"]
    for key in ("messages", "bytes"):  # CREDS' consensus plus the exchange's
        assert res.info[key] == res.info["creds"][key] + res.info["exchange"][key]
    assert res.info["converged"] == (res.info["creds"]["converged"]
                                     and res.info["exchange"]["converged"])


def test_round_cap_and_zero_rounds():
    inst = library.load("paper/paper-hetero-5x25-set0-run3")
    zero = plan_exchange(inst, max_rounds=0)
    assert zero.plan == zero.creds_plan and zero.info["exchange"]["rounds"] == 0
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
    res = registry.get("creds-exchange")(inst)
    cr = registry.get("creds")(inst)
    assert cr.figures["mitigated"] == 24
    assert res.figures["mitigated"] == 25
    assert res.info["exchange"]["moves"]["eject"] + res.info["exchange"]["moves"]["insert"] >= 1


def test_disconnected_team_exchanges_within_components_only():
    inst = generators.paper(20, "heterogeneous", run=2)
    run = plan_exchange(inst, comm_range=250.0, record=True)
    adj = comm.adjacency(comm.range_limited(inst.uav_xy, 250.0), inst.n_uavs)
    assert len(comm.components(adj)) > 1
    for rnd in run.info["exchange"]["pairs"]:
        for i, j in rnd:
            assert adj[i, j]
    assert run.info["exchange"]["graph"] == "range(250 m)"


# ----------------------------------------------------------------------------- kernels
@pytest.mark.parametrize("k", range(12))
def test_compiled_tables_match_the_shared_kernels(k):
    inst, _graph_, mask, state = _case(k + 1)
    cost = AreaCost()
    prob = build_problem(inst, cost, state, mask)
    ev = _Eval(prob, cost)
    rng = np.random.default_rng(k)
    base = plan_creds(inst, observed=mask, state=state).plan
    paths = []
    for a, r in zip(prob.agents, base.routes, strict=True):
        p = list(r[1:]) if a.locked is not None else list(r)
        paths.append([int(j) for j in rng.permutation(p)] if k % 2 else p)
    paths = [p if schedule(prob, a, cost, p).feasible else []
             for a, p in zip(prob.agents, paths, strict=True)]
    mine = _tables(ev, prob.agents, paths, inst.n_fires, reorder=False)
    ref = _tables_reference(prob, cost, ev, prob.agents, paths, inst.n_fires, reorder=False)
    for a, x, y in zip(prob.agents, mine, ref, strict=True):
        assert math.isclose(x.figure, y.figure, rel_tol=1e-9, abs_tol=1e-6)
        np.testing.assert_allclose(x.rem, y.rem, rtol=1e-7, atol=1e-5)
        for row_x, row_y, eta_x, eta_y in ((x.ins, y.ins, x.eta, y.eta),
                                           *zip(x.ins_minus, y.ins_minus, x.eta_minus,
                                                y.eta_minus, strict=True)):
            fin = np.isfinite(row_y)
            assert np.array_equal(np.isfinite(row_x), fin), a.i
            np.testing.assert_allclose(row_x[fin], row_y[fin], rtol=1e-7, atol=1e-5)
            # the same best position, unless two positions tie
            tie = ~np.isclose(row_x, row_y, rtol=0, atol=1e-9)
            assert np.all((eta_x[fin] == eta_y[fin]) | tie[fin])


def test_scalar_evaluator_matches_schedule():
    inst = generators.uniform(3, 12, 77, spread_rate=(0.05, 0.2))
    cost = AreaCost()
    prob = build_problem(inst, cost)
    ev = _Eval(prob, cost)
    rng = np.random.default_rng(3)
    for _ in range(200):
        i = int(rng.integers(3))
        path = [int(j) for j in rng.permutation(12)[: int(rng.integers(0, 6))]]
        s = schedule(prob, prob.agents[i], cost, path)
        got = _nb_run(ev.K, i, ev.t0[i], -1, ev.base[i], np.array(path, dtype=np.int64),
                      len(path), True)
        if s.feasible:
            assert math.isclose(got, s.cost, rel_tol=1e-12, abs_tol=1e-9)
        else:
            assert got == math.inf


@pytest.mark.parametrize("k", range(0, 48, 3))
def test_path_figure_is_schedules_cost(k):
    # the executed moves are re-scored with _Eval.figure: schedule's cost bit for bit (inf
    # where schedule finds the path infeasible), random paths on the mission-state cases
    inst, _graph_, mask, state = _case(k)
    rng = np.random.default_rng(k)
    for cost in (AreaCost(), SumStartCost()):
        prob = build_problem(inst, cost, state, mask)
        ev = _Eval(prob, cost)
        infeasible = 0
        for _ in range(60):
            a = prob.agents[int(rng.integers(inst.n_uavs))]
            pool = a.candidates.tolist()
            path = [int(j) for j in rng.permutation(pool)[: int(rng.integers(0, 7))]] \
                if pool else []
            s = schedule(prob, a, cost, path)
            got = ev.figure(a.i, path)
            assert got == (float(s.cost) if s.feasible else math.inf)
            infeasible += not s.feasible
        assert infeasible < 60


def _brute_pair(ev, i, k, fires):  # type: ignore[no-untyped-def]
    best = math.inf
    for split in itertools.product((0, 1), repeat=len(fires)):
        a = [j for j, s in zip(fires, split, strict=True) if s == 0]
        b = [j for j, s in zip(fires, split, strict=True) if s == 1]
        if any(j not in ev.cand[i] for j in a) or any(j not in ev.cand[k] for j in b):
            continue
        fa = min((_nb_run(ev.K, i, ev.t0[i], -1, ev.base[i], np.array(p, dtype=np.int64), len(p),
                          True) for p in itertools.permutations(a)), default=ev.base[i])
        fb = min((_nb_run(ev.K, k, ev.t0[k], -1, ev.base[k], np.array(p, dtype=np.int64), len(p),
                          True) for p in itertools.permutations(b)), default=ev.base[k])
        best = min(best, fa + fb)
    return best


@pytest.mark.parametrize("seed", range(6))
def test_pair_reoptimisation_is_exact_on_small_pairs(seed):
    inst = generators.uniform(2, 6, 40 + seed, spread_rate=(0.02, 0.08), speed=(15.0, 25.0),
                              quench_rate=(15.0, 25.0))
    cost = AreaCost()
    mask = None if seed % 2 == 0 else np.random.default_rng(seed).random((2, 6)) < 0.8
    prob = build_problem(inst, cost, None, mask)
    ev = _Eval(prob, cost)
    run = plan_creds(inst, observed=mask)
    Pi, Pk = list(run.plan.routes[0]), list(run.plan.routes[1])
    fires = Pi + Pk
    cur = float(schedule(prob, prob.agents[0], cost, Pi).cost
                + schedule(prob, prob.agents[1], cost, Pk).cost)
    opt = _brute_pair(ev, 0, 1, fires)
    res = ev.pair_exact(0, 1, Pi, Pk, cur, 1e-9)
    if opt < cur - 1e-6:
        assert res is not None
        gain, ni, nk = res
        assert sorted(ni + nk) == sorted(fires)
        assert math.isclose(cur - gain, opt, rel_tol=1e-9)
        got = (schedule(prob, prob.agents[0], cost, ni).cost
               + schedule(prob, prob.agents[1], cost, nk).cost)
        assert math.isclose(got, opt, rel_tol=1e-9)
    else:
        assert res is None or res[0] <= 1e-6


def _brute_best(ev, u, seq_fires, start=()):  # type: ignore[no-untyped-def]
    """Least figure of UAV ``u`` flying ``start`` then the fires ``seq_fires`` in any order."""
    if any(j not in ev.cand[u] for j in (*start, *seq_fires)):
        return math.inf
    return min(_nb_run(ev.K, u, ev.t0[u], -1, ev.base[u], np.array([*start, *p], dtype=np.int64),
                       len(start) + len(p), True) for p in itertools.permutations(seq_fires))


@pytest.mark.parametrize("seed", range(4))
def test_pair_split_bound_never_exceeds_the_best_completion(seed):
    # the bound the pair programme drops labels with (`_split_bound`): for a prefix of UAV i's
    # route, acc + bound <= the best total of any completion (i flies some of the fires left
    # after the prefix, in any order; k does the others, exactly), by brute force
    f = 6
    inst = generators.uniform(2, f, 70 + seed, spread_rate=(0.02, 0.08), speed=(15.0, 25.0),
                              quench_rate=(15.0, 25.0))
    cost = AreaCost()
    mask = None if seed % 2 == 0 else np.random.default_rng(seed).random((2, f)) < 0.8
    ev = _Eval(build_problem(inst, cost, None, mask), cost)
    i, k = 0, 1
    best_k = np.array([_brute_best(ev, k, [b for b in range(f) if s >> b & 1])
                       for s in range(1 << f)])
    low = np.zeros(1 << f, dtype=np.int64)
    for s in range(2, 1 << f):
        low[s] = 0 if s & 1 else low[s >> 1] + 1
    sub = np.empty(1 << f)
    rng = np.random.default_rng(seed)
    checked = 0
    for _ in range(60):
        prefix = [int(j) for j in rng.permutation(f)[: int(rng.integers(0, 4))]]
        acc = _brute_best(ev, i, [], prefix)
        if acc == math.inf:
            continue
        left = [b for b in range(f) if b not in prefix]
        trm = np.full(f, math.inf)
        for b in left:
            trm[b] = _brute_best(ev, i, [], [*prefix, b]) - acc  # b flown next
        m = sum(1 << b for b in prefix)
        bound = _split_bound(f, m, trm, best_k, -math.inf, sub, low)
        true = min(_brute_best(ev, i, list(x), prefix)
                   + best_k[sum(1 << b for b in left if b not in x)]
                   for r in range(len(left) + 1) for x in itertools.combinations(left, r))
        assert acc + bound <= true * (1 + 1e-12) or true == math.inf
        if math.isfinite(true):
            checked += 1
            # with a limit the first sum below it is returned: never below the least
            assert _split_bound(f, m, trm, best_k, acc + bound + 1.0, sub, low) >= bound
    assert checked >= 10


def test_pair_lower_bounds_match_the_scalar_rule():
    # the per-fire lower bounds of the pair programme (`_Eval.lo`) are `_Eval.lower`, every entry
    inst = generators.uniform(4, 15, 3, spread_rate=(0.02, 0.08))
    for cost in (AreaCost(), SumStartCost()):
        for mask in (None, np.random.default_rng(1).random((4, 15)) < 0.7):
            ev = _Eval(build_problem(inst, cost, None, mask), cost)
            ref = [[ev.lower(i, j) for j in range(15)] for i in range(4)]
            assert np.array_equal(ev.lo, np.array(ref))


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
