"""The time-expanded network relaxation behind ``cpsat``: every plan within the cutoff survives.

The relaxation is only as good as its validity argument (module docstring of
:mod:`exact.time_network`), so these tests follow real plans through the
pruned network: each mitigated route must map to a walk whose arcs all exist,
whose relaxed starts and costs never exceed the true ones, and whose
Lagrangian bound never exceeds the plan's figure.
"""

from __future__ import annotations

import numpy as np
import pytest

from exact import cpsat, enumeration
from exact.problem import prepare
from exact.time_network import build_network, lagrangian_prune
from instances import Plan, Status, evaluate, generators


def _instances():
    for k in range(12):
        m = 1 + k % 3
        yield generators.uniform(m, 5, 500 + k, spread_rate=(0.05, 0.25), speed=20.0,
                                 quench_rate=(16.0, 26.0, 20.0)[:m] if m > 1 else 20.0)


def _random_plans(inst, rng, count):
    plans = []
    for _ in range(count):
        owner = rng.integers(-1, inst.n_uavs, size=inst.n_fires)
        order = rng.permutation(inst.n_fires)
        plans.append(Plan([tuple(int(j) for j in order if owner[j] == i)
                           for i in range(inst.n_uavs)]))
    return plans


def _walk_survives(net, prep, plan, ev):
    """Follow each route's mitigated fires through the network; check costs and starts."""
    arcs = {}
    for e in range(net.n_arcs):
        arcs[(int(net.arc_uav[e]), int(net.arc_tail[e]), int(net.node_fire[net.arc_head[e]]))] = e
    local = {g: k for k, g in enumerate(prep.free)}
    for i, route in enumerate(plan.routes):
        node = -1
        for j in route:
            if ev.fire_missed[j] or np.isnan(ev.fire_start[j]):
                continue
            e = arcs.get((i, node, local[j]))
            if e is None:
                return False
            assert net.arc_start[e] <= ev.fire_start[j] + 1e-9
            assert net.arc_cost[e] <= ev.fire_area_start[j] + 1e-9
            node = int(net.arc_head[e])
    return True


@pytest.mark.parametrize("resolution", [0.1, 1.0])
def test_every_plan_within_the_cutoff_keeps_its_walk(resolution):
    rng = np.random.default_rng(3)
    checked = 0
    for inst in _instances():
        prep = prepare(inst, "area")
        opt = enumeration.solve(inst)
        for plan in [opt.plan, *_random_plans(inst, rng, 6)]:
            ev = evaluate(inst, plan)
            k = int(ev.mitigated)
            raw = build_network(prep, resolution, ev.area, k, 10**6)
            assert raw is not None
            net = lagrangian_prune(raw, prep, ev.area, k)
            assert net.lagrangian_bound is not None
            assert net.lagrangian_bound <= ev.area + 1e-6 * max(1.0, ev.area)
            assert net.n_arcs <= raw.n_arcs
            assert _walk_survives(net, prep, plan, ev), (inst.name, plan)
            checked += 1
        # and the bound at the optimum's count never exceeds the optimum
        k = opt.figures["mitigated"]
        raw = build_network(prep, resolution, opt.figures["area"] * 1.5 + 1.0, k, 10**6)
        net = lagrangian_prune(raw, prep, opt.figures["area"] * 1.5 + 1.0, k)
        assert net.lagrangian_bound <= opt.figures["area"] + 1e-6 * max(1.0, opt.figures["area"])
    assert checked == 12 * 7


def test_pruning_removes_arcs_and_tightens_with_the_cutoff():
    inst = generators.paper(8, n_uavs=2, run=0)
    prep = prepare(inst, "area")
    opt = enumeration.solve(inst)
    area, k = opt.figures["area"], opt.figures["mitigated"]
    raw = build_network(prep, 0.1, 2 * area, k, 10**6)
    loose = lagrangian_prune(raw, prep, 2 * area, k)
    tight = lagrangian_prune(loose, prep, area, k)
    assert tight.n_arcs < loose.n_arcs <= raw.n_arcs
    assert _walk_survives(tight, prep, opt.plan, evaluate(inst, opt.plan))
    # a cutoff below the Lagrangian bound leaves no walk at all for the fires
    assert tight.lagrangian_bound is not None
    empty = lagrangian_prune(tight, prep, tight.lagrangian_bound * 0.9, k)
    assert empty.n_arcs == 0


def test_network_refuses_what_it_cannot_model():
    inst = generators.paper(6, n_uavs=2, run=0)
    with pytest.raises(ValueError, match="area and sum_start"):
        build_network(prepare(inst, "makespan"), 0.1, 1e9, 6, 10**6)
    assert build_network(prepare(inst, "area"), 0.1, 1e9, 6, max_arcs=5) is None


@pytest.mark.parametrize("opts", [{"network": False}, {"network_guess": 1e-7},
                                  {"network_resolution": 2.0}])
def test_cpsat_without_or_with_odd_networks_still_reaches_the_optimum(opts):
    # no network, a guessed cutoff far too low (several infeasible rounds), a coarse network
    for k, inst in enumerate(_instances()):
        if k % 3:
            continue
        ref = enumeration.solve(inst)
        res = cpsat.solve(inst, time_limit=30, warm_start=False, **opts)
        assert res.status == Status.OPTIMAL, (opts, res.info)
        assert res.figures["mitigated"] == ref.figures["mitigated"]
        assert abs(res.figures["area"] - ref.figures["area"]) <= res.info["tolerance"] + 1e-9
        assert res.bound["area"] <= ref.figures["area"] + 1e-6 * max(1.0, ref.figures["area"])


def test_pruned_network_with_coarse_multipliers_keeps_every_plan(monkeypatch):
    # force the large-network path: multipliers from the 10x coarser network's LP
    from exact import time_network

    monkeypatch.setattr(time_network, "DIRECT_LP_ARCS", 10)
    rng = np.random.default_rng(5)
    for inst in list(_instances())[:6]:
        prep = prepare(inst, "area")
        for plan in [enumeration.solve(inst).plan, *_random_plans(inst, rng, 4)]:
            ev = evaluate(inst, plan)
            net = time_network.pruned_network(prep, 0.1, ev.area, int(ev.mitigated), 10**6)
            assert net is not None and net.lagrangian_bound is not None
            assert net.lagrangian_bound <= ev.area + 1e-6 * max(1.0, ev.area)
            assert _walk_survives(net, prep, plan, ev)


@pytest.mark.parametrize("objective", ["area", "sum_start"])
def test_plan_windows_hold_for_every_plan_within_the_cutoff(objective):
    # legs, start lower bounds and figure caps read off the pruned network (what milp's
    # figure phase restricts its model to) must hold for every plan within the cutoff
    from exact.network_plans import plan_windows

    rng = np.random.default_rng(11)
    checked = 0
    for inst in _instances():
        prep = prepare(inst, objective)
        opt = enumeration.solve(inst, objective=objective)
        for plan in [opt.plan, *_random_plans(inst, rng, 6)]:
            ev = evaluate(inst, plan)
            k, fig = int(ev.mitigated), float(getattr(ev, objective))
            for cut in (fig, 1.3 * fig + 1.0):
                raw = build_network(prep, 0.1, cut, k, 10**6)
                net = lagrangian_prune(raw, prep, cut, k)
                win = plan_windows(net, prep, cut, k)
                for i, route in enumerate(plan.routes):
                    prev = -1
                    for j in route:
                        if ev.fire_missed[j]:
                            continue
                        assert (i, prev, j) in win.arcs
                        assert win.earliest[(i, j)] <= ev.fire_start[j] + 1e-9
                        true = ev.fire_area_start[j] if objective == "area" else ev.fire_start[j]
                        assert true <= win.max_cost[(i, j)] + 1e-9
                        prev = j
                checked += 1
    assert checked == 12 * 7 * 2


def test_levelled_network_with_guessed_cutoffs_keeps_every_plan_within_its_cutoff(monkeypatch):
    # the levelled build (coarse LP, guided finer levels) for guessed cutoffs: the network
    # says which cutoff it holds, and every plan within that cutoff keeps its walk
    from exact import network_plans, time_network

    monkeypatch.setattr(time_network, "DIRECT_LP_ARCS", 10)
    rng = np.random.default_rng(8)
    held = 0
    for inst in list(_instances())[:8]:
        prep = prepare(inst, "area")
        opt = enumeration.solve(inst)
        k = int(opt.figures["mitigated"])
        cache: dict = {}
        for margins in ((0.0, 0.0), (0.05, 0.01), (0.5, 0.5)):
            net = time_network.pruned_network(prep, 0.1, 2.0 * opt.figures["area"] + 1.0, k,
                                              10**6, margins=margins, cache=cache)
            assert net is not None and net.cutoff is not None
            assert min(net.lagrangian_bound, net.cutoff) <= opt.figures["area"] + 1e-6 * opt.figures["area"]
            for plan in [opt.plan, *_random_plans(inst, rng, 4)]:
                ev = evaluate(inst, plan)
                if int(ev.mitigated) >= k and ev.area <= net.cutoff:
                    assert _walk_survives(net, prep, plan, ev)
                    held += 1
            walks = network_plans.walk_routes(net, prep, k)
            assert walks is None or all(len(set(r)) == len(r) for r in walks)
    assert held >= 8
