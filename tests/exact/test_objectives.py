"""A registered objective (summed completion times) reaches the generic backends; the models refuse it."""

from __future__ import annotations

import itertools
import math

import pytest

from exact import cpsat, enumeration, milp, routes
from instances import Plan, Status, evaluate, generators, objectives
from instances.objectives import Objective


@pytest.fixture()
def completion_sum():
    obj = objectives.register(Objective("sum_completion", "s", "summed completion times",
                                        lambda start, area, completion: completion, "sum"))
    yield obj
    objectives.unregister(obj.name)


@pytest.fixture()
def latest_start():
    obj = objectives.register(Objective("latest_start", "s", "the last start of mitigation",
                                        lambda start, area, completion: start, "max"))
    yield obj
    objectives.unregister(obj.name)


def _brute_force(inst, obj):
    """The best key over every assignment of fires to UAVs (or none) and every order."""
    best = None
    n, m = inst.n_fires, inst.n_uavs
    for owner in itertools.product(range(m + 1), repeat=n):
        sets = [[j for j in range(n) if owner[j] == i] for i in range(m)]
        for orders in itertools.product(*(itertools.permutations(s) for s in sets)):
            ev = evaluate(inst, Plan([tuple(r) for r in orders]))
            key = (-int(ev.mitigated), obj.value(ev))
            if best is None or key < best:
                best = key
    return best


@pytest.mark.parametrize("solve", [enumeration.solve, routes.solve])
def test_generic_backends_reach_the_brute_force_optimum_of_a_registered_objective(completion_sum,
                                                                                   solve):
    for seed in range(4):
        inst = generators.uniform(2, 4, 300 + seed, spread_rate=(0.05, 0.3), speed=20.0)
        res = solve(inst, objective=completion_sum.name)
        ev = evaluate(inst, res.plan)
        key = (-int(ev.mitigated), completion_sum.value(ev))  # re-scored by the evaluator
        best = _brute_force(inst, completion_sum)
        assert key[0] == best[0], seed
        assert math.isclose(key[1], best[1], rel_tol=1e-9, abs_tol=1e-9), (seed, key, best)
        assert res.status == Status.OPTIMAL
        assert res.bound[completion_sum.name] <= key[1] * (1 + 1e-9)


@pytest.mark.parametrize("solve, options", [(milp.solve, {}), (cpsat.solve, {}),
                                             (routes.solve, {"mode": "cg"})])
def test_the_models_refuse_it_in_one_line(completion_sum, solve, options):
    inst = generators.uniform(2, 4, 300, spread_rate=0.1)
    with pytest.raises(ValueError, match="cannot model the objective 'sum_completion'") as err:
        solve(inst, objective=completion_sum.name, **options)
    assert "\n" not in str(err.value)


@pytest.mark.parametrize("solve", [enumeration.solve, routes.solve])
def test_a_registered_maximum_too(latest_start, solve):
    for seed in range(3):
        inst = generators.uniform(2, 4, 310 + seed, spread_rate=(0.05, 0.3), speed=20.0)
        res = solve(inst, objective=latest_start.name)
        ev = evaluate(inst, res.plan)
        best = _brute_force(inst, latest_start)
        assert (-int(ev.mitigated), latest_start.value(ev)) == pytest.approx(best), seed
        assert res.status == Status.OPTIMAL
