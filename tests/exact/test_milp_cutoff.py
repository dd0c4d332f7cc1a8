"""``milp``'s cutoff certificate: the best start plan certified optimal, or beaten, never a worse plan claimed optimal."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from exact import enumeration, milp
from instances import Plan, Status, evaluate, read_instance, write_solution

TINY = Path(__file__).resolve().parents[2] / "instances" / "library" / "tiny"
NAMES = ["tiny-2x4-u0", "tiny-2x4-c3", "tiny-2x5-c1"]


@pytest.fixture(scope="module")
def tiny():
    out = {}
    for name in NAMES:
        inst = read_instance(TINY / f"{name}.json")
        out[name] = (inst, enumeration.solve(inst))
    return out


def _worse(plan: Plan) -> Plan:
    """``plan`` with its routes reversed: another plan, here never better."""
    return Plan([tuple(reversed(r)) for r in plan.routes])


def test_cutoff_certifies_the_enumeration_optimum(tiny):
    for name, (inst, ref) in tiny.items():
        res = milp.solve(inst, start_plans=[ref.plan], cutoff=True, time_limit=30)
        assert res.status == Status.OPTIMAL, (name, res.info)
        assert evaluate(inst, res.plan).figures() == res.figures
        assert res.figures["mitigated"] == ref.figures["mitigated"]
        assert math.isclose(res.figures["area"], ref.figures["area"], rel_tol=1e-9)
        assert res.bound["count_proven"] and res.bound["mitigated"] == ref.figures["mitigated"]
        assert res.bound["area"] <= ref.figures["area"] * (1 + 1e-9)


def test_a_start_plan_that_is_not_optimal_is_beaten_not_certified(tiny):
    checked = 0
    for name, (inst, ref) in tiny.items():
        for start in (_worse(ref.plan), Plan([ref.plan.routes[0]] + [()] * (inst.n_uavs - 1))):
            ev = evaluate(inst, start)
            if (ev.mitigated, ev.area) == (ref.figures["mitigated"], ref.figures["area"]):
                continue  # happens to be optimal too
            checked += 1
            res = milp.solve(inst, start_plans=[start], cutoff=True, time_limit=30)
            assert res.status == Status.OPTIMAL, (name, res.info)
            assert res.figures["mitigated"] == ref.figures["mitigated"], name
            assert math.isclose(res.figures["area"], ref.figures["area"], rel_tol=1e-6), name
            # a budget too short to prove: the start plan may be returned, never called optimal
            short = milp.solve(inst, start_plans=[start], cutoff=True, time_limit=0.05)
            if short.plan == start:
                assert short.status != Status.OPTIMAL, name
    assert checked >= 3


def test_the_start_option_reads_a_solution_file(tiny, tmp_path):
    name = NAMES[0]
    inst, ref = tiny[name]
    path = tmp_path / "start.json"
    write_solution(ref, inst, path)
    res = milp.solve(inst, start=str(path), cutoff=True, time_limit=30, max_rounds=0)
    # no solve at all (no round): the incumbent is the file's plan, and nothing is proven
    assert res.plan == ref.plan and res.status != Status.OPTIMAL
    res = milp.solve(inst, start=str(path), cutoff=True, time_limit=30)
    assert res.plan == ref.plan and res.status == Status.OPTIMAL
    with pytest.raises(ValueError):
        milp.solve(inst, start=str(tmp_path / "missing.json"))


def test_a_cutoff_no_plan_lies_within_is_infeasible_not_a_stop(tiny):
    # windows of a cutoff within which the network holds no plan: no pair is left, and the
    # figure model says "infeasible" (nothing within), never an error that ends the search
    from exact.driver import Phase
    from exact.milp_model import Model
    from exact.network_plans import PlanWindows
    from exact.problem import prepare
    from exact.progress import Progress

    inst, _ = tiny[NAMES[0]]
    prep = prepare(inst, "area", None, None, Progress(None, None))
    model = Model(prep, PlanWindows(frozenset(), {}, {}))
    assert not model.pairs
    out = model.solve(Phase.FIGURE, 1, 10.0, 0, cutoff=1.0).outcome
    assert out.status == "infeasible" and not out.has_solution
