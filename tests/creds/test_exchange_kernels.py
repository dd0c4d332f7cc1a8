"""creds-exchange's kernels (creds/exchange/): move tables, path figures, multi-fire moves, pair DP.

Each compiled kernel against a reference: the shared cost kernels of
:mod:`creds.costs` (insertion tables, path schedules), brute force over
orders and splits (``cross``, ``chain``, the exact ``pair`` programme and its
bound) and the scalar rules of :mod:`instances.physics` (the pair
programme's lower bounds); and the compilation on first use (importing the
package compiles nothing; the warm-up loads every type a plan uses).
"""

from __future__ import annotations

import itertools
import math
import subprocess
import sys
from types import SimpleNamespace

import numpy as np
import pytest

from creds.costs import (
    AgentView,
    AreaCost,
    PathCost,
    PathSchedule,
    Problem,
    SumStartCost,
    build_problem,
    insertion_costs_batch,
    schedule,
)
from creds.exchange import kernels, pair_dp
from creds.exchange.scoring import Scorer, tables
from creds.planner import plan_creds
from instances import generators, physics
from tests.creds import random_cases
from tests.paths import ROOT

CASES = list(range(48))


def _case(k: int):  # type: ignore[no-untyped-def]
    """Instance, graph, mask and state of case ``k``, as in ``test_exchange.py``."""
    return random_cases.case(k, rng_seed=500, instance_seed=900, connected=False,
                             lock_last=True)


def _tables_reference(prob: Problem, cost: PathCost, agents: list[AgentView],
                      paths: list[list[int]], n: int) -> list[SimpleNamespace]:
    """The tables of :func:`creds.exchange.scoring.tables` computed with the shared kernels.

    One batched call of :func:`creds.costs.insertion_costs_batch` covers every
    path and every path-minus-one-task of the batch.
    """
    items: list[tuple[AgentView, PathSchedule, None]] = []
    scheds: list[tuple[PathSchedule, list[PathSchedule]]] = []
    for a, path in zip(agents, paths, strict=True):
        full = schedule(prob, a, cost, path)
        minus = [schedule(prob, a, cost, path[:p] + path[p + 1:]) for p in range(len(path))]
        scheds.append((full, minus))
        items.append((a, full, None))
        items.extend((a, s, None) for s in minus)
    res = insertion_costs_batch(prob, cost, items)
    out: list[SimpleNamespace] = []
    k = 0
    for a, path, (full, minus) in zip(agents, paths, scheds, strict=True):
        L = len(path)
        ins = np.full((L + 1, n), math.inf)
        eta = np.zeros((L + 1, n), dtype=np.int64)
        cand = a.candidates
        if len(cand):
            for row in range(L + 1):
                C, e = res[k + row]
                ins[row, cand] = C
                eta[row, cand] = e
        k += L + 1
        if L:
            idx = np.arange(L)
            own = ins[1 + idx, path].copy()  # re-inserting a removed task is allowed
            ins[:, path] = math.inf  # a task already in the path cannot be inserted again
            ins[1 + idx, path] = own
        ins[~np.isfinite(ins)] = math.inf  # nan from an infeasible schedule: never a move
        fig = float(full.cost)
        rem = [fig - float(s.cost) if math.isfinite(s.cost) else -math.inf for s in minus]
        out.append(SimpleNamespace(figure=fig, rem=np.array(rem, dtype=float), ins=ins[0],
                                   eta=eta[0], ins_minus=ins[1:], eta_minus=eta[1:]))
    return out


def _lower(prob: Problem, ev: Scorer, i: int, j: int) -> float:
    """The scalar rule of ``Scorer.lo``: fire ``j``'s term on UAV ``i``'s path flown to first
    (``inf`` if UAV ``i`` may not take ``j`` or cannot start it in time even so)."""
    if not ev.cand_mask[i, j]:
        return math.inf
    a = prob.agents[i]
    ign = float(prob.ign[j])
    ts = physics.start_time(a.origin_time + float(a.origin_dist[j]) / a.speed, ign)
    if not physics.in_time(ts, float(a.deadline[j])):
        return math.inf
    r = physics.radius_scalar(float(prob.r0[j]), float(prob.s[j]), ign, ts)
    return math.pi * r * r if ev.area else ts


@pytest.mark.parametrize("k", [k for k in CASES if 1 + k % 6 >= 2][:20])
def test_chain_and_cross_kernels_match_brute_force(k):
    inst, _g, mask, state = _case(k)
    cost = AreaCost()
    prob = build_problem(inst, cost, state, mask)
    ev = Scorer(prob, cost.name)
    base = plan_creds(inst, observed=mask, state=state).plan
    paths = [list(r[1:]) if a.locked is not None else list(r)
             for r, a in zip(base.routes, prob.agents, strict=True)]
    rts = tables(ev, prob.agents, paths, inst.n_fires, reorder=False)

    def fig(u, p):  # type: ignore[no-untyped-def]
        return schedule(prob, prob.agents[u], cost, p).cost

    a, b = 0, 1
    ra, rb = rts[a], rts[b]
    f0 = fig(a, paths[a]) + fig(b, paths[b])
    g, _c, _p, _e = kernels.chain_gain(ev.K, ev.cand_mask, a, b, ra.arr, ra.bef, ra.accs, rb.arr,
                                       rb.bef, rb.accs, True, -1e18)
    best = -1e18
    for c in (2, 3):
        for p in range(len(paths[a]) - c + 1):
            seg = paths[a][p:p + c]
            if all(ev.cand_mask[b, j] for j in seg):
                for e in range(len(paths[b]) + 1):
                    best = max(best, f0 - fig(a, paths[a][:p] + paths[a][p + c:])
                               - fig(b, paths[b][:e] + seg + paths[b][e:]))
    assert math.isclose(g, best, rel_tol=1e-9, abs_tol=1e-6)
    g, _p, _q = kernels.cross_gain(ev.K, ev.cand_mask, a, b, ra.arr, ra.bef, ra.accs, rb.arr,
                                   rb.bef, rb.accs, True, -1e18)
    best = -1e18
    Pa, Pb = paths[a], paths[b]
    for p in range(len(Pa) + 1):
        for q in range(len(Pb) + 1):
            if (p, q) == (len(Pa), len(Pb)):
                continue
            if all(ev.cand_mask[b, j] for j in Pa[p:]) and all(ev.cand_mask[a, j] for j in Pb[q:]):
                best = max(best, f0 - fig(a, Pa[:p] + Pb[q:]) - fig(b, Pb[:q] + Pa[p:]))
    assert math.isclose(g, best, rel_tol=1e-9, abs_tol=1e-6) or (g == -1e18 and best == -math.inf)


@pytest.mark.parametrize("k", range(12))
def test_compiled_tables_match_the_shared_kernels(k):
    inst, _graph_, mask, state = _case(k + 1)
    cost = AreaCost()
    prob = build_problem(inst, cost, state, mask)
    ev = Scorer(prob, cost.name)
    rng = np.random.default_rng(k)
    base = plan_creds(inst, observed=mask, state=state).plan
    paths = []
    for a, r in zip(prob.agents, base.routes, strict=True):
        p = list(r[1:]) if a.locked is not None else list(r)
        paths.append([int(j) for j in rng.permutation(p)] if k % 2 else p)
    paths = [p if schedule(prob, a, cost, p).feasible else []
             for a, p in zip(prob.agents, paths, strict=True)]
    mine = tables(ev, prob.agents, paths, inst.n_fires, reorder=False)
    ref = _tables_reference(prob, cost, prob.agents, paths, inst.n_fires)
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
    ev = Scorer(prob, cost.name)
    rng = np.random.default_rng(3)
    for _ in range(200):
        i = int(rng.integers(3))
        path = [int(j) for j in rng.permutation(12)[: int(rng.integers(0, 6))]]
        s = schedule(prob, prob.agents[i], cost, path)
        got = kernels.path_figure(ev.K, i, ev.t0[i], -1, ev.base[i],
                                  np.array(path, dtype=np.int64), len(path), True)
        if s.feasible:
            assert math.isclose(got, s.cost, rel_tol=1e-12, abs_tol=1e-9)
        else:
            assert got == math.inf


@pytest.mark.parametrize("k", range(0, 48, 3))
def test_path_figure_is_schedules_cost(k):
    # the executed moves are re-scored with Scorer.figure: schedule's cost bit for bit (inf
    # where schedule finds the path infeasible), random paths on the mission-state cases
    inst, _graph_, mask, state = _case(k)
    rng = np.random.default_rng(k)
    for cost in (AreaCost(), SumStartCost()):
        prob = build_problem(inst, cost, state, mask)
        ev = Scorer(prob, cost.name)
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
        if any(not ev.cand_mask[i, j] for j in a) or any(not ev.cand_mask[k, j] for j in b):
            continue
        fa = min((kernels.path_figure(ev.K, i, ev.t0[i], -1, ev.base[i],
                                      np.array(p, dtype=np.int64), len(p), True)
                  for p in itertools.permutations(a)), default=ev.base[i])
        fb = min((kernels.path_figure(ev.K, k, ev.t0[k], -1, ev.base[k],
                                      np.array(p, dtype=np.int64), len(p), True)
                  for p in itertools.permutations(b)), default=ev.base[k])
        best = min(best, fa + fb)
    return best


@pytest.mark.parametrize("seed", range(6))
def test_pair_reoptimisation_is_exact_on_small_pairs(seed):
    inst = generators.uniform(2, 6, 40 + seed, spread_rate=(0.02, 0.08), speed=(15.0, 25.0),
                              quench_rate=(15.0, 25.0))
    cost = AreaCost()
    mask = None if seed % 2 == 0 else np.random.default_rng(seed).random((2, 6)) < 0.8
    prob = build_problem(inst, cost, None, mask)
    ev = Scorer(prob, cost.name)
    run = plan_creds(inst, observed=mask)
    Pi, Pk = list(run.plan.routes[0]), list(run.plan.routes[1])
    fires = Pi + Pk
    cur = float(schedule(prob, prob.agents[0], cost, Pi).cost
                + schedule(prob, prob.agents[1], cost, Pk).cost)
    opt = _brute_pair(ev, 0, 1, fires)
    res = pair_dp.best_split(ev, 0, 1, Pi, Pk, cur, 1e-9)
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
    if any(not ev.cand_mask[u, j] for j in (*start, *seq_fires)):
        return math.inf
    return min(kernels.path_figure(ev.K, u, ev.t0[u], -1, ev.base[u],
                                   np.array([*start, *p], dtype=np.int64), len(start) + len(p),
                                   True) for p in itertools.permutations(seq_fires))


@pytest.mark.parametrize("seed", range(4))
def test_pair_split_bound_never_exceeds_the_best_completion(seed):
    # the bound the pair programme drops labels with (`split_bound`): for a prefix of UAV i's
    # route, acc + bound <= the best total of any completion (i flies some of the fires left
    # after the prefix, in any order; k does the others, exactly), by brute force
    f = 6
    inst = generators.uniform(2, f, 70 + seed, spread_rate=(0.02, 0.08), speed=(15.0, 25.0),
                              quench_rate=(15.0, 25.0))
    cost = AreaCost()
    mask = None if seed % 2 == 0 else np.random.default_rng(seed).random((2, f)) < 0.8
    ev = Scorer(build_problem(inst, cost, None, mask), cost.name)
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
        bound = pair_dp.split_bound(f, m, trm, best_k, -math.inf, sub, low)
        true = min(_brute_best(ev, i, list(x), prefix)
                   + best_k[sum(1 << b for b in left if b not in x)]
                   for r in range(len(left) + 1) for x in itertools.combinations(left, r))
        assert acc + bound <= true * (1 + 1e-12) or true == math.inf
        if math.isfinite(true):
            checked += 1
            # with a limit the first sum below it is returned: never below the least
            assert pair_dp.split_bound(f, m, trm, best_k, acc + bound + 1.0, sub, low) >= bound
    assert checked >= 10


def test_pair_lower_bounds_match_the_scalar_rule():
    # the per-fire lower bounds of the pair programme (`Scorer.lo`) are the scalar rule, every entry
    inst = generators.uniform(4, 15, 3, spread_rate=(0.02, 0.08))
    for cost in (AreaCost(), SumStartCost()):
        for mask in (None, np.random.default_rng(1).random((4, 15)) < 0.7):
            prob = build_problem(inst, cost, None, mask)
            ev = Scorer(prob, cost.name)
            ref = [[_lower(prob, ev, i, j) for j in range(15)] for i in range(4)]
            assert np.array_equal(ev.lo, np.array(ref))


def test_importing_the_package_compiles_nothing():
    code = ("import sys, creds.exchange; from creds.exchange import jit; "
            "print('numba' in sys.modules, "
            "any(hasattr(f, 'signatures') for f in jit.registered().values()))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         cwd=ROOT).stdout.split()
    assert out == ["False", "False"]  # numba not imported, every kernel still a plain function


_WARM_CHECK = """
from creds.exchange import jit, load_kernels, plan_exchange
from instances import library
from tests.creds import random_cases

load_kernels()
before = {name: list(fn.signatures) for name, fn in jit.registered().items()}
assert all(len(s) <= 1 for s in before.values()), before  # callees: in their callers
inst = library.load("paper/paper-hetero-5x25-set0-run3")
plan_exchange(inst)
plan_exchange(inst, objective="sum_start", moves="chain,cross,reorder", pair_exact=0)
for k in (3, 7):
    inst, graph, mask, state = random_cases.case(k, rng_seed=500, instance_seed=900,
                                                 connected=False, lock_last=True)
    plan_exchange(inst, graph=graph, observed=mask, state=state)
after = {name: list(fn.signatures) for name, fn in jit.registered().items()}
print(after == before)
"""


def test_the_warm_up_loads_every_type_a_plan_uses():
    # after load_kernels, in a fresh process, no plan compiles or loads a kernel: the
    # warm-up calls each one with the argument types of a plan (so no plan pays for it)
    out = subprocess.run([sys.executable, "-c", _WARM_CHECK], capture_output=True, text=True,
                         check=True, cwd=ROOT).stdout.split()
    assert out == ["True"]
