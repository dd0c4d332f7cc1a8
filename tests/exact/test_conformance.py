"""Conformance of the exact backends against the brute-force oracle (``enumerate``).

Every backend must reach the enumeration optimum on tiny random instances
(equal count; figure within 1e-6 relative for the continuous models, within
the tolerance CP-SAT reports for itself), its plan must re-score to the
figures it claims, its bound must be valid against the oracle, and its status
must not claim more than it proves.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from exact import cpsat, enumeration, milp, routes
from instances import MissionState, Status, evaluate, generators

BACKENDS = {"routes": routes.solve, "milp": milp.solve, "cpsat": cpsat.solve}


def _instances() -> list[tuple[str, object, np.ndarray | None]]:
    """36 tiny instances: fast-spreading fires (some unsavable), 1-3 UAVs, a third masked."""
    out = []
    for k in range(36):
        m = 1 + k % 3
        n = 4 + k % 3
        inst = generators.uniform(m, n, 1000 + k, spread_rate=(0.06, 0.3), speed=20.0,
                                  quench_rate=(16.0, 26.0, 20.0)[:m] if m > 1 else 20.0)
        mask = None
        if k % 3 == 2:
            rng = np.random.default_rng(k)
            mask = rng.random((m, n)) < 0.7
        out.append((f"k{k}-{m}x{n}{'-masked' if mask is not None else ''}", inst, mask))
    return out


INSTANCES = _instances()


@pytest.fixture(scope="module")
def oracle():
    return {name: enumeration.solve(inst, observed=mask) for name, inst, mask in INSTANCES}


def test_suite_has_unsavable_and_masked_cases(oracle):
    unsaved = [n for n, inst, _ in INSTANCES if oracle[n].figures["mitigated"] < inst.n_fires]
    masked = [n for n, _, mask in INSTANCES if mask is not None]
    assert len(INSTANCES) >= 30
    assert len(unsaved) >= 10, "the suite must contain instances where not every fire is saved"
    assert len(masked) >= 10


def _check(res, ref, inst, mask, objective, name, backend, tol_rel=1e-6):
    # the plan re-scores to what the result claims
    ev = evaluate(inst, res.plan)
    assert ev.figures() == res.figures, (name, backend)
    if mask is not None:  # the mask is honoured
        for i, r in enumerate(res.plan.routes):
            assert all(mask[i, j] for j in r), (name, backend)
    fig, opt = res.figures[objective], ref.figures[objective]
    assert res.figures["mitigated"] == ref.figures["mitigated"], (name, backend)
    if backend == "cpsat":
        tol = res.info["tolerance"] + 1e-9 * max(1.0, abs(opt))
    else:
        tol = tol_rel * max(1.0, abs(opt))
    assert abs(fig - opt) <= tol, (name, backend, fig, opt)
    # bounds are valid against the oracle, and the status is what was proven
    assert res.bound["mitigated"] >= ref.figures["mitigated"]
    assert res.bound[objective] <= opt + 1e-6 * max(1.0, abs(opt)), (name, backend, res.bound)
    assert "bound_clamped" not in res.info, (name, backend)  # no model bound above a real plan
    assert res.status == Status.OPTIMAL, (name, backend, res.status, res.info)
    assert res.bound["mitigated"] == res.figures["mitigated"] and res.bound["count_proven"]


@pytest.mark.parametrize("backend", sorted(BACKENDS))
def test_backends_reach_the_enumeration_optimum(backend, oracle):
    for name, inst, mask in INSTANCES:
        # milp and cpsat alone (no warm start from routes): their own search and proof
        opts = {} if backend == "routes" else {"warm_start": False}
        res = BACKENDS[backend](inst, time_limit=30, observed=mask, **opts)
        _check(res, oracle[name], inst, mask, "area", name, backend)


@pytest.mark.parametrize("backend", ["milp", "cpsat"])
def test_warm_started_backends_still_prove_with_their_own_model(backend, oracle):
    # the warm start takes the routes plan only; the bound and status must still
    # be the model's own and right against the oracle
    for name, inst, mask in INSTANCES[::2]:
        res = BACKENDS[backend](inst, time_limit=30, observed=mask, warm_start=True)
        _check(res, oracle[name], inst, mask, "area", name, backend)


def _late_instances() -> list[tuple[str, object, np.ndarray | None]]:
    """Fires igniting after 0 (half of them, within 40 s), close to the UAVs: some are
    reached before they ignite (the UAV waits), fast spread makes some unsavable."""
    out = []
    for k in range(12):
        m = 1 + k % 3
        n = 4 + k % 3
        inst = generators.popup(m, n, 2000 + k, popup_fraction=0.5, horizon=40.0,
                                width=500.0, height=500.0, spread_rate=(0.06, 0.3),
                                speed=20.0,
                                quench_rate=(16.0, 26.0, 20.0)[:m] if m > 1 else 20.0)
        mask = None
        if k % 4 == 3:
            mask = np.random.default_rng(50 + k).random((m, n)) < 0.75
        out.append((f"late{k}-{m}x{n}{'-masked' if mask is not None else ''}", inst, mask))
    return out


LATE = _late_instances()


@pytest.fixture(scope="module")
def late_oracle():
    return {name: enumeration.solve(inst, observed=mask) for name, inst, mask in LATE}


def test_late_suite_has_waits_late_ignitions_and_unsavable_fires(late_oracle):
    waits = late = unsaved = 0
    for name, inst, _ in LATE:
        ev = evaluate(inst, late_oracle[name].plan)
        served = [j for r in late_oracle[name].plan.routes for j in r if not ev.fire_missed[j]]
        late += sum(inst.ignition_time[j] > 0 for j in served)
        # started exactly at ignition (> 0): the UAV was there first and waited
        waits += sum(inst.ignition_time[j] > 0 and ev.fire_start[j] == inst.ignition_time[j]
                     for j in served)
        unsaved += late_oracle[name].figures["mitigated"] < inst.n_fires
    assert late >= 10 and waits >= 3 and unsaved >= 3, (late, waits, unsaved)


@pytest.mark.parametrize("objective", ["area", "sum_start"])
@pytest.mark.parametrize("backend", sorted(BACKENDS))
def test_late_ignitions_and_waits(backend, objective, late_oracle):
    # every backend reaches the oracle's optimum where fires ignite late, UAVs wait for
    # them and some fires cannot be saved; every plan is re-scored by the evaluator
    for name, inst, mask in LATE if objective == "area" else LATE[::2]:
        ref = (late_oracle[name] if objective == "area"
               else enumeration.solve(inst, objective=objective, observed=mask))
        res = BACKENDS[backend](inst, objective=objective, time_limit=30, observed=mask)
        _check(res, ref, inst, mask, objective, name, backend)


@pytest.mark.parametrize("backend", ["enumerate", *sorted(BACKENDS)])
def test_start_plans_are_never_beaten_by_the_result(backend):
    # with a budget too small to search, the result is still at least the best start plan
    # (re-scored); a start plan that does not fit (wrong UAV count) is ignored
    from instances import Plan

    fns = {"enumerate": enumeration.solve, **BACKENDS}
    for name, inst, mask in LATE[:6]:
        ref = enumeration.solve(inst, observed=mask)
        bad = Plan([()] * (inst.n_uavs + 1))
        res = fns[backend](inst, observed=mask, time_limit=0.05, start_plans=[bad, ref.plan])
        assert evaluate(inst, res.plan).figures() == res.figures
        assert res.figures["mitigated"] == ref.figures["mitigated"], (name, backend)
        assert res.figures["area"] <= ref.figures["area"] * (1 + 1e-9) + 1e-9, (name, backend)
        with pytest.raises(ValueError):
            fns[backend](inst, start_plans=["not a plan"])


@pytest.mark.parametrize("objective", ["sum_start", "makespan"])
@pytest.mark.parametrize("backend", sorted(BACKENDS))
def test_other_objectives(backend, objective):
    for name, inst, mask in INSTANCES[:9]:
        ref = enumeration.solve(inst, objective=objective, observed=mask)
        res = BACKENDS[backend](inst, objective=objective, time_limit=30, observed=mask)
        if backend == "cpsat" and res.status != Status.OPTIMAL:
            # CP-SAT may stop at its discretisation: then it must say so, and still be right
            assert res.status == Status.FEASIBLE and res.info["stalled"]
            assert res.bound[objective] <= ref.figures[objective] + 1e-6
            assert res.figures["mitigated"] == ref.figures["mitigated"]
            assert res.figures[objective] - ref.figures[objective] <= res.info["tolerance"] + 1e-9
            continue
        _check(res, ref, inst, mask, objective, name, backend)


def test_mid_mission_state_is_honoured():
    inst = generators.uniform(2, 6, 7, spread_rate=(0.05, 0.15))
    st = MissionState.at(inst, 30.0, positions=[[500.0, 500.0], [100.0, 900.0]],
                         ready_times=[30.0, 55.0], done={0}, locked=[3, None])
    ref = enumeration.solve(inst, state=st)
    assert ref.plan.routes[0][0] == 3 and 0 not in ref.plan.assigned()
    for backend, fn in BACKENDS.items():
        res = fn(inst, state=st, time_limit=30)
        assert evaluate(inst, res.plan, st).figures() == res.figures
        _check_state(res, ref, backend)


def _check_state(res, ref, backend):
    assert res.figures["mitigated"] == ref.figures["mitigated"], backend
    tol = res.info.get("tolerance", 1e-6 * ref.figures["area"]) + 1e-9
    assert abs(res.figures["area"] - ref.figures["area"]) <= tol, backend
    assert res.bound["area"] <= ref.figures["area"] + 1e-6
    assert res.status == Status.OPTIMAL


def test_nothing_savable_gives_optimal_empty_plan():
    inst = generators.uniform(2, 4, 3, spread_rate=5.0)  # every deadline already passed
    for fn in (enumeration.solve, *BACKENDS.values()):
        res = fn(inst, time_limit=10)
        assert res.figures["mitigated"] == 0
        assert res.status == Status.OPTIMAL
        assert res.bound["mitigated"] == 0


def test_column_generation_bound_is_valid(oracle):
    for name, inst, mask in INSTANCES[::4]:
        res = routes.solve(inst, observed=mask, force_cg=True, time_limit=20)
        ref = oracle[name]
        assert res.info["mode"] == "cg"
        assert res.bound["mitigated"] >= ref.figures["mitigated"]
        assert res.figures["mitigated"] <= ref.figures["mitigated"]
        if res.bound["count_proven"]:
            assert res.bound["area"] <= ref.figures["area"] + 1e-6 * ref.figures["area"]
        if res.status == Status.OPTIMAL:
            assert res.figures["mitigated"] == ref.figures["mitigated"]
            assert math.isclose(res.figures["area"], ref.figures["area"], rel_tol=1e-6)


def test_time_limit_statuses_do_not_lie():
    inst = generators.paper(12, n_uavs=2, run=3)  # too large to prove in a fraction of a second
    for backend in ("milp", "cpsat"):
        res = BACKENDS[backend](inst, time_limit=1.0)
        assert res.runtime_s <= 1.0 + 3.0
        assert res.status in (Status.TIME_LIMIT, Status.OPTIMAL), res.status
        assert res.status != Status.INFEASIBLE
        assert res.bound is not None and res.bound["mitigated"] >= res.figures["mitigated"]
        if res.status == Status.TIME_LIMIT:
            assert res.bound["area"] <= res.figures["area"]
    ref = routes.solve(inst)
    assert ref.status == Status.OPTIMAL, (ref.bound, ref.figures, ref.info)
    for backend in ("milp", "cpsat"):
        res = BACKENDS[backend](inst, time_limit=1.0)
        assert res.bound["mitigated"] >= ref.figures["mitigated"]
        if res.bound["count_proven"]:
            assert res.bound["area"] <= ref.figures["area"] * (1 + 1e-6)


def test_enumeration_refuses_large_instances_and_bad_arguments():
    inst = generators.uniform(2, 9, 0)
    with pytest.raises(ValueError, match="at most 8"):
        enumeration.solve(inst)
    small = generators.uniform(2, 4, 0)
    for fn in (enumeration.solve, *BACKENDS.values()):
        with pytest.raises(ValueError):
            fn(small, objective="nope")
        with pytest.raises(ValueError):
            fn(small, bogus_option=1)
        with pytest.raises(ValueError):
            fn(small, observed=np.ones((3, 4), dtype=bool))


def test_deterministic_for_a_seed():
    inst = generators.uniform(2, 6, 11, spread_rate=(0.05, 0.2))
    for fn in BACKENDS.values():
        a, b = fn(inst, seed=3, time_limit=20), fn(inst, seed=3, time_limit=20)
        assert a.plan == b.plan
