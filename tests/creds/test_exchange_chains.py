"""creds-exchange's moves of three UAVs and pair insertions, against brute force.

``chains.chain_scan`` (``eject_chain``) and ``chains.transfer_scan``
(``relay``, ``cycle``) against the same moves scored path by path with
``Scorer.figure`` (``creds.costs.schedule``'s cost); ``pair_dp.tail_split``
(``tails``) and ``pair_dp.split_feasible`` against every split and order; ``inserts.insert_moves`` (``pair_insert``):
its moves are feasible, keep every fire and score what they claim, and one is
found whenever a pair can take an unassigned fire outright. The planner-level
guarantees of these moves run in ``test_exchange.py`` (every round).
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from creds import comm
from creds.costs import AreaCost, build_problem
from creds.exchange import chains, inserts, pair_dp, plan_exchange
from creds.exchange.scoring import Scorer, tables
from creds.planner import plan_creds
from instances import generators
from tests.creds import random_cases

EPS = 1e-6


def _setup(k: int):  # type: ignore[no-untyped-def]
    """Scorer, paths (CREDS' plan, every other route without its last fire), tables, graph and
    unassigned fires of random case ``k``."""
    inst, graph, mask, state = random_cases.case(k, rng_seed=500, instance_seed=900,
                                                 connected=False, lock_last=True)
    prob = build_problem(inst, AreaCost(), state, mask)
    ev = Scorer(prob, "area")
    plan = plan_creds(inst, graph=graph, observed=mask, state=state).plan
    paths = [list(r[1:]) if a.locked is not None else list(r)
             for r, a in zip(plan.routes, prob.agents, strict=True)]
    paths = [p[:-1] if i % 2 == 0 else p for i, p in enumerate(paths)]
    paths = [p if ev.figure(i, p) < math.inf else [] for i, p in enumerate(paths)]
    routed = {j for p in paths for j in p}
    observable = {j for a in prob.agents for j in a.candidates.tolist()}
    unassigned = sorted(observable - routed)
    rts = tables(ev, prob.agents, paths, inst.n_fires, reorder=False)
    adj = comm.adjacency(graph, inst.n_uavs, inst.uav_ids)
    return ev, paths, rts, adj, unassigned


def _rows(rts):  # type: ignore[no-untyped-def]
    """The concatenated task rows of the tables, as ``moves.candidates`` builds them."""
    m = len(rts)
    lens = [len(rt.path) for rt in rts]
    ur = np.repeat(np.arange(m, dtype=np.int64), lens)
    fr = np.concatenate([rt.arr for rt in rts])
    rem = np.concatenate([rt.rem for rt in rts])
    ins_f = np.vstack([rt.ins for rt in rts])
    ins_m = np.vstack([rt.ins_minus for rt in rts if rt.path])
    first = np.concatenate([[0], np.cumsum(lens)[:-1]]).astype(np.int64)
    return ur, fr, rem, ins_f, ins_m, first, np.array(lens, dtype=np.int64)


def _best_ins(ev, u, path, j):  # type: ignore[no-untyped-def]
    """The least figure of ``path`` with fire ``j`` inserted anywhere (inf if none)."""
    if not ev.cand_mask[u, j]:
        return math.inf
    return min(ev.figure(u, path[:e] + [j] + path[e:]) for e in range(len(path) + 1))


def _without(path, j):  # type: ignore[no-untyped-def]
    return [x for x in path if x != j]


CHAIN_CASES = [k for k in range(48) if 1 + k % 6 >= 3]


@pytest.mark.parametrize("k", CHAIN_CASES[:16])
def test_eject_chains_match_brute_force(k):
    ev, paths, rts, adj, unassigned = _setup(k)
    if not unassigned or not any(paths):
        pytest.skip("no unassigned fire or no route")
    ur, fr, rem, ins_f, ins_m, first, lens = _rows(rts)
    rows, costs = chains.chain_scan(ur, fr, rem, ins_f, ins_m, adj,
                                    np.array(unassigned, dtype=np.int64), first, lens)
    got = {}
    for (x, ra, rb, w), c in zip(rows.tolist(), costs.tolist(), strict=True):
        i, kk = int(ur[ra]), int(ur[rb])
        assert adj[i, kk] and adj[kk, w] and w not in (i, kk)
        got[(x, i, kk)] = c
    m = len(paths)
    fig = [ev.figure(i, p) for i, p in enumerate(paths)]
    ref = {}
    for x, u in enumerate(unassigned):
        for i in range(m):
            for a in paths[i]:
                ca = _best_ins(ev, i, _without(paths[i], a), u) - fig[i]
                if ca == math.inf:
                    continue
                for kk in range(m):
                    if kk == i or not adj[i, kk]:
                        continue
                    for b in paths[kk]:
                        cb = _best_ins(ev, kk, _without(paths[kk], b), a) - fig[kk]
                        for w in range(m):
                            if w in (i, kk) or not adj[kk, w] or cb == math.inf:
                                continue
                            c = ca + cb + _best_ins(ev, w, paths[w], b) - fig[w]
                            if c < ref.get((x, i, kk), math.inf):
                                ref[(x, i, kk)] = c
    assert got.keys() == ref.keys()
    for key, c in ref.items():
        assert math.isclose(got[key], c, rel_tol=1e-7, abs_tol=1e-5), key


@pytest.mark.parametrize("k", CHAIN_CASES[:16])
def test_relays_and_cycles_match_brute_force(k):
    ev, paths, rts, adj, _u = _setup(k)
    if not any(paths):
        pytest.skip("no route")
    ur, fr, rem, ins_f, ins_m, first, lens = _rows(rts)
    rows, gains = chains.transfer_scan(ur, fr, rem, ins_f, ins_m, adj, first, lens, EPS, True)
    got = {}
    for (ra, rb, rc, w), g in zip(rows.tolist(), gains.tolist(), strict=True):
        i, kk = int(ur[ra]), int(ur[rb])
        assert adj[i, kk] and adj[kk, w] and w not in (i, kk) and g > EPS
        assert rc < 0 or (ur[rc] == w and adj[w, i])
        got[(i, kk, w)] = g
    m = len(paths)
    fig = [ev.figure(i, p) for i, p in enumerate(paths)]
    ref = {}
    for i, kk in itertools.permutations(range(m), 2):
        if not adj[i, kk]:
            continue
        for a in paths[i]:
            out_a = fig[i] - ev.figure(i, _without(paths[i], a))
            for b in paths[kk]:
                g2 = out_a + fig[kk] - _best_ins(ev, kk, _without(paths[kk], b), a)
                if not g2 > EPS:
                    continue  # the kernel extends only partial moves that gain already
                for w in range(m):
                    if w in (i, kk) or not adj[kk, w]:
                        continue
                    opts = [g2 - (_best_ins(ev, w, paths[w], b) - fig[w])]
                    if adj[w, i]:
                        opts += [g2 + fig[w] - _best_ins(ev, w, _without(paths[w], c), b)
                                 - _best_ins(ev, i, _without(paths[i], a), c)
                                 + ev.figure(i, _without(paths[i], a)) for c in paths[w]]
                    for g in opts:
                        if g > max(EPS, ref.get((i, kk, w), -math.inf)):
                            ref[(i, kk, w)] = g
    for key in got.keys() | ref.keys():  # rounding may move a gain across EPS
        a, b = got.get(key, EPS), ref.get(key, EPS)
        assert math.isclose(a, b, rel_tol=1e-7, abs_tol=1e-5), (key, a, b)


@pytest.mark.parametrize("seed", range(5))
def test_tail_reoptimisation_is_exact_on_small_pairs(seed):
    inst = generators.uniform(2, 9, 80 + seed, spread_rate=(0.02, 0.08), speed=(15.0, 25.0),
                              quench_rate=(15.0, 25.0))
    ev = Scorer(build_problem(inst, AreaCost(), None, None), "area")
    rng = np.random.default_rng(seed)
    fires = [int(j) for j in rng.permutation(9)]
    Pi, Pk = fires[:5], fires[5:]
    Pi = [j for x, j in enumerate(Pi) if ev.figure(0, Pi[:x + 1]) < math.inf]
    Pk = [j for x, j in enumerate(Pk) if ev.figure(1, Pk[:x + 1]) < math.inf]
    ri, rk = tables(ev, build_problem(inst, AreaCost()).agents, [Pi, Pk], 9, reorder=False)
    p, q = max(0, len(Pi) - 3), max(0, len(Pk) - 3)
    tail = Pi[p:] + Pk[q:]
    cur = ev.figure(0, Pi) + ev.figure(1, Pk)
    opt = math.inf
    for split in itertools.product((0, 1), repeat=len(tail)):
        a = [j for j, s in zip(tail, split, strict=True) if s == 0]
        b = [j for j, s in zip(tail, split, strict=True) if s == 1]
        fa = min(ev.figure(0, Pi[:p] + list(o)) for o in itertools.permutations(a))
        fb = min(ev.figure(1, Pk[:q] + list(o)) for o in itertools.permutations(b))
        opt = min(opt, fa + fb)
    res = pair_dp.tail_split(ev, 0, 1, ri, rk, p, q, cur, 1e-9)
    if opt < cur - 1e-6:
        assert res is not None
        gain, ni, nk = res
        assert ni[:p] == Pi[:p] and nk[:q] == Pk[:q]  # the prefixes kept
        assert sorted(ni + nk) == sorted(Pi + Pk)
        got = ev.figure(0, ni) + ev.figure(1, nk)
        assert math.isclose(got, opt, rel_tol=1e-9) and math.isclose(cur - gain, opt, rel_tol=1e-9)
    else:
        assert res is None or res[0] <= 1e-6


def _brute_feasible(ev, i, k, fires):  # type: ignore[no-untyped-def]
    for split in itertools.product((0, 1), repeat=len(fires)):
        sides = ([j for j, s in zip(fires, split, strict=True) if s == 0],
                 [j for j, s in zip(fires, split, strict=True) if s == 1])
        if all(any(ev.figure(u, list(p)) < math.inf for p in itertools.permutations(side))
               for u, side in zip((i, k), sides, strict=True)):
            return True
    return False


def test_split_feasibility_is_exact():
    outcomes = []
    for seed in range(8):
        inst = generators.uniform(2, 7, 60 + seed, spread_rate=(0.1, 0.3), speed=(12.0, 18.0),
                                  quench_rate=(12.0, 18.0))
        mask = np.random.default_rng(seed).random((2, 7)) < 0.85 if seed % 2 else None
        ev = Scorer(build_problem(inst, AreaCost(), None, mask), "area")
        rng = np.random.default_rng(seed)
        for _ in range(6):
            fires = [int(j) for j in rng.permutation(7)[: int(rng.integers(2, 7))]]
            want = _brute_feasible(ev, 0, 1, fires)
            got = pair_dp.split_feasible(ev.K, ev.cand_mask, ev.t0_arr, 0, 1,
                                         np.array(fires, dtype=np.int64))
            assert got == want, (seed, fires)
            outcomes.append(want)
    assert any(outcomes) and not all(outcomes)  # both answers were checked


@pytest.mark.parametrize("k", CHAIN_CASES[:20])
def test_pair_insertions_are_feasible_and_score_what_they_claim(k):
    ev, paths, rts, adj, unassigned = _setup(k)
    m = len(paths)
    found = 0
    for i, kk in itertools.combinations(range(m), 2):
        if not adj[i, kk]:
            continue
        moves = inserts.insert_moves(ev, rts, adj, i, kk, unassigned, 12, pair_dp.Splits())
        assert len(moves) <= 1
        fits = [u for u in unassigned if len(paths[i]) + len(paths[kk]) < 12
                and (ev.cand_mask[i, u] or ev.cand_mask[kk, u])
                and _brute_feasible(ev, i, kk, paths[i] + paths[kk] + [u])]
        if fits:  # a pair that can take an unassigned fire outright gets a move
            assert moves
        for gain, _fires, u, new, links in moves:
            found += 1
            assert u in unassigned and {i, kk} <= set(new)
            before = {j for w in new for j in paths[w]}
            after = [j for p in new.values() for j in p]
            assert len(after) == len(set(after)) and set(after) == before | {u}
            for w, p in new.items():
                assert ev.figure(w, p) < math.inf and all(ev.cand_mask[w, j] for j in p)
            old = sum(ev.figure(w, paths[w]) for w in new)
            assert math.isclose(gain, old - sum(ev.figure(w, p) for w, p in new.items()),
                                rel_tol=1e-9, abs_tol=1e-6)
            assert all(adj[a, b] for a, b in links) and len(links) == len(new) - 1
    if not found:
        pytest.skip("no pair insertion in this case")


def test_relay_and_vacancy_messages_only_with_their_moves_and_unassigned_fires():
    inst = generators.uniform(5, 30, 11, spread_rate=(0.15, 0.3))
    run = plan_exchange(inst)
    ex = run.info["exchange"]
    assert ex["unassigned_observable"] > 0
    assert ex["messages_by_kind"]["relay"] > 0 and ex["messages_by_kind"]["vacancy"] > 0
    off = plan_exchange(inst, moves="insert,eject,pair,move,swap,reorder")
    assert off.info["exchange"]["messages_by_kind"]["relay"] == 0
    assert off.info["exchange"]["messages_by_kind"]["vacancy"] == 0
    full = plan_exchange(generators.uniform(3, 6, 2, spread_rate=0.01))
    assert full.info["exchange"]["unassigned_observable"] == 0
    assert full.info["exchange"]["messages_by_kind"]["relay"] == 0
    assert full.info["exchange"]["messages_by_kind"]["vacancy"] == 0
