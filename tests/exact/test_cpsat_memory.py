"""The fire-remembering network bound of ``cpsat``: exact over walks without immediate returns, valid for every plan.

:mod:`exact.network_memory` never builds the remembering network (nodes that
know the fire they were entered from); these tests build it explicitly on
small networks and compare, and follow real plans through the networks pruned
with it.
"""

from __future__ import annotations

import functools
import math
import sys

import numpy as np
import pytest

from exact import cpsat, enumeration, network_memory, routes, time_network
from exact.problem import prepare
from exact.time_network import build_network, lagrangian_prune
from instances import Status, evaluate, generators
from tests.exact.test_time_network import _instances, _random_plans, _walk_survives


def _explicit(net, lam, mu, m):
    """Least reduced cost per UAV and per arc over walks of the explicit remembering network."""
    fire = net.arc_fire()
    rc = net.arc_cost - (mu - lam[fire])
    out: dict[int, list[int]] = {}
    for e in range(net.n_arcs):
        if net.arc_tail[e] >= 0:
            out.setdefault(int(net.arc_tail[e]), []).append(e)
    sys.setrecursionlimit(10_000)

    @functools.cache
    def after(v: int, came: int) -> float:  # node v entered from fire `came`
        best = 0.0
        for e in out.get(v, []):
            if int(fire[e]) != came:
                best = min(best, rc[e] + after(int(net.arc_head[e]), int(net.node_fire[v])))
        return best

    into: dict[int, list[int]] = {}
    for e in range(net.n_arcs):
        into.setdefault(int(net.arc_head[e]), []).append(e)

    @functools.cache
    def before(v: int, not_from: int) -> float:  # least walk to v not entered from `not_from`
        best = math.inf
        for e in into.get(v, []):
            u = int(net.arc_tail[e])
            came = -1 if u < 0 else int(net.node_fire[u])
            if came == not_from:
                continue
            pre = 0.0 if u < 0 else before(u, int(fire[e]))
            best = min(best, pre + rc[e])
        return best

    sp = np.zeros(m)
    through = np.empty(net.n_arcs)
    for e in range(net.n_arcs):
        u, v = int(net.arc_tail[e]), int(net.arc_head[e])
        came = -1 if u < 0 else int(net.node_fire[u])
        pre = 0.0 if u < 0 else before(u, int(fire[e]))
        through[e] = pre + rc[e] + after(v, came)
        if u < 0:
            sp[net.arc_uav[e]] = min(sp[net.arc_uav[e]], rc[e] + after(v, -1))
    return sp, through


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_remembering_paths_equal_the_explicit_remembering_network(seed):
    rng = np.random.default_rng(seed)
    differs = 0
    for inst in list(_instances())[seed::3]:
        prep = prepare(inst, "area")
        opt = enumeration.solve(inst)
        k = int(opt.figures["mitigated"])
        net = build_network(prep, 0.5, 3.0 * opt.figures["area"] + 1.0, k, 10**6)
        lam = rng.uniform(0.0, 2.0, prep.nf) * opt.figures["area"] / max(1, k)
        mu = float(rng.uniform(0.5, 2.0)) * opt.figures["area"] / max(1, k)
        L, sp, through = network_memory.memory_paths(net, lam, mu, prep.m, k)
        sp_x, through_x = _explicit(net, lam, mu, prep.m)
        assert np.allclose(sp, sp_x) and np.allclose(through, through_x)
        assert L == pytest.approx(mu * k - lam.sum() + sp_x.sum())
        # never below the plain network's walks, which may return at once
        L0, _, through0 = time_network._reduced_paths(net, prep, lam, mu, k)
        assert L >= L0 - 1e-9 and (through >= through0 - 1e-9).all()
        differs += bool((through > through0 + 1e-9).any())
    assert differs  # some walk through some arc did go straight back


def test_remembering_pruning_and_ascent_keep_every_plan_within_the_cutoff():
    rng = np.random.default_rng(4)
    for inst in _instances():
        prep = prepare(inst, "area")
        opt = enumeration.solve(inst)
        for plan in [opt.plan, *_random_plans(inst, rng, 4)]:
            ev = evaluate(inst, plan)
            k = int(ev.mitigated)
            raw = build_network(prep, 0.1, ev.area, k, 10**6)
            plain = lagrangian_prune(raw, prep, ev.area, k)
            mem = lagrangian_prune(raw, prep, ev.area, k, memory=True)
            assert mem.memory and mem.n_arcs <= plain.n_arcs
            assert plain.lagrangian_bound <= mem.lagrangian_bound <= ev.area + 1e-6 * max(1.0, ev.area)
            lam, mu, L = network_memory.memory_multipliers(mem, prep.m, k, mem.multipliers,
                                                           ev.area, 5.0)
            assert mem.lagrangian_bound - 1e-9 <= L <= ev.area + 1e-6 * max(1.0, ev.area)
            asc = lagrangian_prune(mem, prep, ev.area, k, multipliers=(lam, mu))
            for net in (mem, asc):
                assert _walk_survives(net, prep, plan, ev), (inst.name, plan)


def test_remembering_ascent_raises_the_bound_of_a_coarse_network():
    # at 2 s per tick a 3x12 paper instance's plain LP bound is 3.3 % below the optimum;
    # walks that cannot go straight back, with fitted multipliers, bound it closer
    inst = generators.paper(12, n_uavs=3, run=0)
    prep = prepare(inst, "area")
    opt = routes.solve(inst, time_limit=20)
    assert opt.status == Status.OPTIMAL
    area, k = opt.figures["area"], int(opt.figures["mitigated"])
    raw = build_network(prep, 2.0, area, k, 10**6)
    plain = lagrangian_prune(raw, prep, area, k)
    mem = lagrangian_prune(raw, prep, area, k, memory=True)
    _, _, L = network_memory.memory_multipliers(mem, prep.m, k, mem.multipliers, area, 20.0)
    assert plain.lagrangian_bound < mem.lagrangian_bound < L <= area
    assert L - plain.lagrangian_bound >= 0.1 * (area - plain.lagrangian_bound)  # a tenth of the gap


def test_levelled_remembering_network_keeps_every_plan(monkeypatch):
    # every level large: the first level bounded by the ascent alone, the guided ones too
    monkeypatch.setattr(time_network, "DIRECT_LP_ARCS", 10)
    rng = np.random.default_rng(6)
    for inst in list(_instances())[:8]:
        prep = prepare(inst, "area")
        for plan in [enumeration.solve(inst).plan, *_random_plans(inst, rng, 3)]:
            ev = evaluate(inst, plan)
            net = time_network.pruned_network(prep, 0.1, ev.area, int(ev.mitigated), 10**6,
                                              memory=True)
            assert net is not None and net.memory and net.lagrangian_bound is not None
            assert net.lagrangian_bound <= ev.area + 1e-6 * max(1.0, ev.area)
            assert _walk_survives(net, prep, plan, ev)


@pytest.mark.parametrize("memory", [True, False])
def test_cpsat_reaches_the_optimum_with_and_without_memory(memory, monkeypatch):
    monkeypatch.setattr(time_network, "DIRECT_LP_ARCS", 50)  # the levelled build, small
    for k, inst in enumerate(_instances()):
        if k % 3 != 1:
            continue
        ref = enumeration.solve(inst)
        res = cpsat.solve(inst, time_limit=30, network_memory=memory)
        assert res.status == Status.OPTIMAL, res.info
        assert res.figures["mitigated"] == ref.figures["mitigated"]
        assert abs(res.figures["area"] - ref.figures["area"]) <= res.info["tolerance"] + 1e-9
        assert res.bound["area"] <= ref.figures["area"] + 1e-6 * max(1.0, ref.figures["area"])
