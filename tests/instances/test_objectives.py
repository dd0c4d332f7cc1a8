"""Objectives as objects (instances.objectives): the built-in ones and a toy added by a user."""

from __future__ import annotations

import math

import numpy as np
import pytest

from instances import objectives
from instances.evaluate import evaluate
from instances.plan import Plan


def test_builtin_objectives_read_the_evaluator(example) -> None:
    plan = Plan(tuple((j,) for j in range(example.n_uavs)))
    ev = evaluate(example, plan)
    for name in objectives.OBJECTIVES:
        obj = objectives.get(name)
        assert obj.value(ev) == getattr(ev, name)
        mit = np.isfinite(ev.fire_start)
        terms = obj.terms(ev.fire_start[mit], ev.fire_area_start[mit], ev.fire_completion[mit])
        assert obj.total(terms) == pytest.approx(getattr(ev, name), rel=1e-12)


def test_unknown_objective_names_the_choices() -> None:
    with pytest.raises(ValueError, match="choose one of area, sum_start, makespan"):
        objectives.get("speed")
    assert "milp cannot model" in str(objectives.unsupported("milp", "area"))


def test_a_toy_objective_ranks_plans(example) -> None:
    toy = objectives.register(objectives.Objective(
        "sum_completion", "s", "summed completion times", lambda s, a, c: c))
    try:
        assert toy.code == len(objectives.OBJECTIVES)
        assert "sum_completion" in objectives.names()
        a = evaluate(example, Plan(((0, 2), (3,))))
        b = evaluate(example, Plan(((2, 0), (3,))))
        va, vb = toy.value(a), toy.value(b)
        assert va == pytest.approx(float(np.nansum(a.fire_completion)))
        assert a.mitigated == b.mitigated == 3 and va != vb
        assert objectives.compare(a, b, "sum_completion") == (-1 if va < vb else 1)
        assert objectives.objective_key(a, toy) == (-a.mitigated, va)
        with pytest.raises(ValueError, match="exists"):
            objectives.register(toy)
    finally:
        objectives.unregister("sum_completion")
    assert "sum_completion" not in objectives.names()


def test_max_objective_base_is_at_least_the_clock() -> None:
    mk = objectives.get("makespan")
    assert not mk.additive and mk.identity == -math.inf
    assert mk.base([], [], [], clock=5.0) == 5.0
    assert mk.base([1.0], [2.0], [7.0], clock=5.0) == 7.0
    assert objectives.get("area").base([1.0, 2.0], [3.0, 4.0], [5.0, 6.0]) == 7.0
