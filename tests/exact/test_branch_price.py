"""Branch-and-price (``routes`` in column-generation mode) against the brute-force oracle.

The root bound, the reduced-cost enumeration, the completion bound and the
branching are each exercised: forced branching (a column cap of one) must give
the same optima as the plain run, and the completion bound must never exceed
the least reduced cost of a continuation found by exhaustive search.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from exact import enumeration, routes
from exact.branch_price import CompletionBound
from exact.problem import prepare
from instances import MissionState, Plan, Status, evaluate, generators


def _instances() -> list[tuple[str, object, np.ndarray | None]]:
    out = []
    for k in range(18):
        m = 1 + k % 3
        n = 5 + k % 3
        inst = generators.uniform(m, n, 500 + k, spread_rate=(0.05, 0.25), speed=20.0,
                                  quench_rate=(16.0, 26.0, 20.0)[:m] if m > 1 else 20.0)
        mask = None
        if k % 3 == 1:
            mask = np.random.default_rng(k).random((m, n)) < 0.75
        out.append((f"b{k}-{m}x{n}", inst, mask))
    return out


INSTANCES = _instances()


@pytest.fixture(scope="module")
def oracle():
    return {name: enumeration.solve(inst, observed=mask) for name, inst, mask in INSTANCES}


def _same_optimum(res, ref, inst, name):
    assert evaluate(inst, res.plan).figures() == res.figures, name
    assert res.status == Status.OPTIMAL, (name, res.status, res.info.get("stop_reason"))
    assert res.figures["mitigated"] == ref.figures["mitigated"], name
    assert math.isclose(res.figures["area"], ref.figures["area"], rel_tol=1e-7, abs_tol=1e-7), name
    assert res.bound["mitigated"] == ref.figures["mitigated"], name
    assert res.bound["area"] <= ref.figures["area"] * (1 + 1e-9) + 1e-9, name


@pytest.mark.parametrize("max_columns", [400_000, 1])
def test_branch_and_price_reaches_the_oracle_optimum(oracle, max_columns):
    """With a cap of one column every node is branched: the tree alone must prove."""
    for name, inst, mask in INSTANCES:
        res = routes.solve(inst, observed=mask, mode="cg", max_columns=max_columns,
                           time_limit=60)
        assert res.info["mode"] == "cg"
        _same_optimum(res, oracle[name], inst, name)


@pytest.mark.parametrize("seed", [2014, 2020])
def test_branching_closes_a_root_gap(seed):
    """3x8 instances whose root bound is below the optimum: the tree must close the gap."""
    inst = generators.uniform(3, 8, seed, spread_rate=(0.03, 0.12), speed=20.0,
                              quench_rate=(16.0, 26.0, 20.0))
    ref = enumeration.solve(inst)
    res = routes.solve(inst, mode="cg", max_columns=1, time_limit=60)
    assert res.info["bp_figure"]["nodes"] > 1
    assert res.info["bp_figure"]["root_lb"] < ref.figures["area"] * (1 - 1e-6)
    _same_optimum(res, ref, inst, str(seed))
    plain = routes.solve(inst, mode="cg", time_limit=60)
    _same_optimum(plain, ref, inst, str(seed))


def test_count_phase_from_an_empty_incumbent(oracle):
    """The count phase alone, started from the empty plan, proves the oracle's count."""
    from exact.branch_price import Phase
    from exact.problem import Budget

    for name, inst, mask in INSTANCES[::2]:
        prep = prepare(inst, "area", observed=mask)
        ph = Phase(prep, None, [[] for _ in range(prep.m)], Budget(30), 0, max_columns=1)
        out = ph.run()
        assert out.proven, name
        assert -out.value == oracle[name].figures["mitigated"], name
        assert math.floor(-out.bound + 1e-6) == oracle[name].figures["mitigated"], name


def test_sum_start_objective(oracle):
    for name, inst, mask in INSTANCES[::3]:
        ref = enumeration.solve(inst, observed=mask, objective="sum_start")
        res = routes.solve(inst, observed=mask, mode="cg", objective="sum_start", time_limit=60)
        assert res.status == Status.OPTIMAL, name
        assert res.figures["mitigated"] == ref.figures["mitigated"]
        assert math.isclose(res.figures["sum_start"], ref.figures["sum_start"], rel_tol=1e-7)


def test_mid_mission_state():
    inst = generators.uniform(2, 7, 77, spread_rate=(0.05, 0.12), speed=20.0,
                              quench_rate=(16.0, 26.0))
    st = MissionState.initial(inst)
    st = MissionState(time=20.0, positions=st.positions, ready_times=np.array([20.0, 25.0]),
                      done=frozenset({3}), locked=(1, None))
    ref = enumeration.solve(inst, state=st)
    res = routes.solve(inst, state=st, mode="cg", time_limit=60)
    assert res.status == Status.OPTIMAL
    assert res.plan.routes[0][0] == 1
    assert res.figures["mitigated"] == ref.figures["mitigated"]
    assert math.isclose(res.figures["area"], ref.figures["area"], rel_tol=1e-7)


def _continuations(prep, i, allowed, offset, start_fire, t_done, depth):
    """Least reduced cost of any continuation (repeats allowed, no immediate repeat)."""
    best = 0.0
    if depth == 0:
        return best
    for k in np.flatnonzero(allowed):
        if k == start_fire:
            continue
        ts = max(t_done + prep.travel[i, start_fire, k], prep.t0[k])
        if not ts < prep.deadline[i, k]:
            continue
        done = ts + float(prep.quench(i, k, ts))
        val = float(prep.area(k, ts)) + offset[k]
        best = min(best, val + _continuations(prep, i, allowed, offset, k, done, depth - 1))
    return best


def test_completion_bound_is_a_lower_bound():
    rng = np.random.default_rng(3)
    for seed in range(4):
        inst = generators.uniform(2, 5, 900 + seed, spread_rate=(0.03, 0.1), speed=20.0,
                                  quench_rate=(16.0, 26.0))
        prep = prepare(inst, "area")
        for i in range(prep.m):
            allowed = prep.allowed[i]
            cb = CompletionBound(prep, i, allowed)
            offset = rng.normal(-300.0, 400.0, prep.nf)
            H = cb.table(offset)
            for j, t in itertools.product(range(prep.nf), rng.uniform(0, 400, 6)):
                true = _continuations(prep, i, allowed, offset, j, float(t), 4)
                got = float(cb.lookup(H, np.array([j]), np.array([t]))[0])
                assert got <= true + 1e-6, (seed, i, j, t, got, true)


def test_start_plans_are_never_beaten_by_the_result():
    inst = generators.paper(25, "heterogeneous", run=3)
    # an arbitrary valid start plan: earliest deadline order on one UAV
    plan = Plan([tuple(range(0, 25, 5)), (), (), (), ()])
    res = routes.solve(inst, time_limit=4, start_plans=[plan])
    ev = evaluate(inst, plan)
    assert (-res.figures["mitigated"], res.figures["area"]) <= (-ev.mitigated, ev.area)
    assert res.status in (Status.OPTIMAL, Status.TIME_LIMIT)
    assert res.runtime_s <= 4 + 2.0
    with pytest.raises(ValueError, match="start_plans"):
        routes.solve(inst, time_limit=1, start_plans=[[1, 2]])


def test_paper_size_is_proven():
    """The paper's size (5 UAVs, 25 fires): proven optimal, bound equal to the figure."""
    inst = generators.paper(25, "heterogeneous", run=1)
    res = routes.solve(inst, time_limit=120)
    assert res.info["mode"] == "cg"
    assert res.status == Status.OPTIMAL, res.info.get("stop_reason")
    assert res.bound["count_proven"]
    assert res.figures["area"] - res.bound["area"] <= 1e-7 * res.figures["area"]


def test_late_ignitions_waits_and_unsavable_fires():
    """The conformance suite's late-ignition instances, with and without forced branching."""
    from tests.exact.test_conformance import LATE

    for name, inst, mask in LATE:
        ref = enumeration.solve(inst, observed=mask)
        for cap in (400_000, 1):
            res = routes.solve(inst, observed=mask, mode="cg", max_columns=cap, time_limit=30)
            _same_optimum(res, ref, inst, f"{name} cap {cap}")


def test_root_bounds_are_reported_as_they_improve_and_are_valid():
    """Branch-and-price sends each better root bound to ``on_bound`` (a killed run keeps the
    last one); every one holds against the optimum of the full route enumeration."""
    # fast fires: not every one can be saved, so the count phase runs too
    inst = generators.paper(10, "heterogeneous", run=2, n_uavs=3, spread_rate=0.15)
    ref = routes.solve(inst, mode="enumerate")  # the set packing over every route
    assert ref.status == Status.OPTIMAL and ref.info["mode"] == "enumerate"
    opt_count, opt_area = ref.figures["mitigated"], ref.figures["area"]
    assert opt_count < inst.n_fires
    seen: list[dict] = []
    res = routes.solve(inst, mode="cg", time_limit=120, on_bound=seen.append)
    assert res.info["mode"] == "cg"
    assert len(seen) > 2  # more than the two phase-end reports of the skeleton
    for b in seen:
        assert b["mitigated"] >= opt_count
        if b["count_proven"] and b["min_count"] >= opt_count:
            assert b["area"] <= opt_area * (1 + 1e-9)
    if res.status == Status.OPTIMAL:
        assert res.figures["mitigated"] == opt_count
        assert abs(res.figures["area"] - opt_area) <= 1e-6 * opt_area
    # forced branching (a column cap of one; an instance whose figure phase branches): the
    # tree's bounds, reported as subtrees close, hold too
    inst = generators.paper(10, "heterogeneous", run=4, n_uavs=3, spread_rate=0.1)
    ref = routes.solve(inst, mode="enumerate")
    opt_count, opt_area = ref.figures["mitigated"], ref.figures["area"]
    tree: list[dict] = []
    res = routes.solve(inst, mode="cg", time_limit=120, on_bound=tree.append, max_columns=1)
    assert res.info["bp_figure"]["nodes"] > 1 and res.status == Status.OPTIMAL
    assert res.figures["area"] == pytest.approx(opt_area, rel=1e-9)
    assert tree
    for b in tree:
        assert b["mitigated"] >= opt_count
        if b["count_proven"] and b["min_count"] >= opt_count:
            assert b["area"] <= opt_area * (1 + 1e-9)


def test_a_start_one_fire_short_does_not_stall_the_count_phase():
    """The heuristics but the exchange save 24 of 25 fires here; the count phase must find the
    25-fire optimum
    (with a beam pricing by default it once stalled at 24)."""
    from analysis.runner import start_plans
    from instances.library import load

    inst = load("paper/paper-homo-5x25-set0-run8")
    got, _ = start_plans(inst, objective="area", seed=0, state=None, observed=None,
                         time_limit=None)
    # the exchange (since its multi-UAV moves) saves all 25 here: the starts are the others
    plans = [p for _, p in got if evaluate(inst, p).mitigated < 25]
    assert max(evaluate(inst, p).mitigated for p in plans) == 24
    res = routes.solve(inst, time_limit=120, start_plans=plans)
    assert res.figures["mitigated"] == 25
    assert res.status == Status.OPTIMAL, res.info.get("stop_reason")


def test_dynamic_ng_sets_forbid_the_cycles_the_lp_uses():
    """A route that revisits a fire, used by the LP, stops being an ng-route once its cycle's
    fires remember the revisited fire; elementary routes stay ng-routes."""
    from exact.bp_master import Master
    from exact.branch_price import Phase
    from exact.ng_sets import forbid_cycles, is_ng_route
    from exact.problem import Budget

    inst = generators.uniform(2, 12, 41, spread_rate=(0.01, 0.02), speed=30.0)
    prep = prepare(inst, "area")
    ph = Phase(prep, None, [[], []], Budget(None), 0, ng_size=2)
    # fire 0's two nearest fires (its ng-set of size 2) exclude some fire a: the cycle 0 a 0
    far = next(k for k in range(1, prep.nf) if not (ph.ng[0, k >> 6] >> (k & 63)) & 1)
    cyc = (0, far, 0)
    assert is_ng_route(ph.ng, cyc)
    master = Master(prep, None)
    cols = [(0, cyc), (1, (1, 2))]
    master.add(cols, {c: 1.0 for c in cols})
    x = np.zeros(len(master.cols) + 1)
    x[master.index[(0, cyc)]] = 0.5
    x[master.index[(1, (1, 2))]] = 1.0
    assert forbid_cycles(ph.ng, master.cols, x)
    assert (ph.ng[far, 0] >> 0) & 1  # fire ``far`` now remembers fire 0
    assert not is_ng_route(ph.ng, cyc)
    assert is_ng_route(ph.ng, (1, 2)) and is_ng_route(ph.ng, (0, far))
    assert not forbid_cycles(ph.ng, master.cols, x)  # nothing more to add
    # an integral LP of elementary routes is a plan (offered as incumbent), a fractional one not
    y = np.zeros(len(master.cols) + 1)
    y[master.index[(1, (1, 2))]] = 1.0
    assert master.integral_plan(y) == [[], [1, 2]]
    assert master.integral_plan(x) is None
