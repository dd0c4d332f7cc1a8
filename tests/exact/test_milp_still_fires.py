"""``milp`` with fires that do not spread (no deadline): the enumeration's optimum, not an empty plan."""

from __future__ import annotations

import pytest

from exact import enumeration, milp
from instances import evaluate, generators, objectives


@pytest.mark.parametrize("objective", ["area", "sum_start"])
@pytest.mark.parametrize("seed", [2, 5])
def test_milp_matches_the_enumeration_with_a_still_fire(objective: str, seed: int) -> None:
    inst = generators.uniform(2, 4, seed=seed, width=300, height=300)
    sr = inst.spread_rate.copy()
    sr[0] = 0.0  # this fire never grows: it has no deadline
    inst = inst.replace(spread_rate=sr)
    ref = enumeration.solve(inst, objective=objective)
    res = milp.solve(inst, time_limit=30, objective=objective)
    assert res.status.value == "optimal"
    ev = evaluate(inst, res.plan)  # re-scored by the evaluator, not the solver's own figures
    assert ev.mitigated == ref.figures["mitigated"] == inst.n_fires
    assert objectives.compare(ev.figures(), ref.figures, objective, rtol=1e-6) == 0
