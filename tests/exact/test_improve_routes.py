"""The local-search incumbent of the exact backends: never worse, always feasible."""

from __future__ import annotations

import numpy as np

from exact.common import greedy_routes, improve_routes, plan_key, prepare
from instances import generators


def test_local_search_never_worsens_and_keeps_routes_feasible():
    improved = 0
    for k in range(10):
        inst = generators.uniform(1 + k % 3, 7, 40 + k, spread_rate=(0.05, 0.2))
        mask = np.random.default_rng(k).random((inst.n_uavs, inst.n_fires)) < 0.8
        for objective in ("area", "sum_start"):
            prep = prepare(inst, objective, observed=mask)
            start = greedy_routes(prep)
            out = improve_routes(prep, start)
            assert plan_key(prep, out) <= plan_key(prep, start)
            improved += plan_key(prep, out) < plan_key(prep, start)
            for i, r in enumerate(out):
                assert len(set(r)) == len(r)
                assert all(prep.allowed[i, j] for j in r)  # the mask is honoured
                assert prep.route_schedule(i, r)[1]  # every fire still mitigated
            assert sorted(j for r in out for j in r) == sorted(set(j for r in out for j in r))
    assert improved >= 5  # it does something on most instances


def test_local_search_leaves_makespan_and_respects_a_zero_budget():
    inst = generators.paper(8, n_uavs=2, run=0)
    prep = prepare(inst, "makespan")
    start = greedy_routes(prep)
    assert improve_routes(prep, start) == [list(r) for r in start]
    prep = prepare(inst, "area")
    assert plan_key(prep, improve_routes(prep, greedy_routes(prep), time_limit=0.0)) \
        == plan_key(prep, greedy_routes(prep))
