"""The compiled ng-route pricing against the vectorised labelling and against its own routes.

:func:`exact.ng_pricing.price` must give the very minimum of
:func:`exact.labelling._price` (the same ng-route relaxation, found with
stronger dominance and best-first search), with and without a completion
bound, in the count phase and for the additive objectives, past 64 fires too;
each route it returns must be a route of the UAV whose reduced cost, recomputed
from the physics, is the one it reports.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

from exact import ng_pricing
from exact.bp_pricing import CompletionBound
from exact.labelling import _ng_neighbours, _price
from exact.problem import Budget, prepare
from instances import generators, library


def _reduced_cost(prep, i, route, price, count):
    """A route's reduced cost from scratch: its figure (count: none) minus its fires' prices."""
    t = float(prep.origin_t[i])
    total = 0.0
    prev = -1
    for k in route:
        fly = prep.travel0[i, k] if prev < 0 else prep.travel[i, prev, k]
        ts = max(t + float(fly), float(prep.t0[k]))
        assert ts < prep.deadline[i, k], "a fire started at or after its deadline"
        tn = ts + float(prep.quench(i, k, ts))
        if not count:
            total += float(prep.area(k, ts)) if prep.objective == "area" else ts
        total -= float(price[k])
        t, prev = tn, k
    return total


CASES = [("paper/paper-hetero-5x25-set0-run0", "area"), ("scale/scale-5x50-s0", "area"),
         ("gen-70", "sum_start")]


def _instance(name):
    if name == "gen-70":  # past one 64-bit word of a fire set
        return generators.uniform(3, 70, 7, width=1500.0, height=1500.0)
    return library.load(name)


@pytest.mark.parametrize(("name", "objective"), CASES)
@pytest.mark.parametrize("count", [True, False])
def test_the_compiled_minimum_is_the_vectorised_one(name, objective, count):
    inst = _instance(name)
    prep = prepare(inst, objective)
    ng = _ng_neighbours(prep, 8)
    rng = np.random.default_rng(3)
    cache: dict[bytes, CompletionBound] = {}
    scale = 1.0 if count else float(np.median(prep.area(np.arange(prep.nf), prep.earliest[0]))
                                    if objective == "area" else np.median(prep.earliest[0]))
    checked = 0
    for _trial in range(2):
        price = rng.uniform(0.0, 1.2, prep.nf) * scale * (1.0 if count else 3.0)
        for i in range(min(prep.m, 2)):
            cb = CompletionBound.shared(prep, prep.allowed, cache, i)
            H = cb.table(-price, count)
            for with_h in (False, True):
                want = _price(prep, i, price, ng, Budget(None), 5_000_000, count,
                              functools.partial(cb.lookup, H) if with_h else None, with_rc=True)
                got = ng_pricing.price(prep, i, price, ng, Budget(None), 5_000_000,
                                       ng_pricing.mode_of(prep, count, True),
                                       H if with_h else None, cb.delta, cb.G, 8, 20)
                assert want is not None and got is not None
                assert got[0] == pytest.approx(want[0], rel=1e-9, abs=1e-9)
                if want[0] < -1e-6:
                    assert got[1], "a negative minimum and no column"
                for route, rc in got[1]:
                    assert rc < 0
                    assert rc == pytest.approx(_reduced_cost(prep, i, route, price, count),
                                               rel=1e-9, abs=1e-6)
                    assert rc >= got[0] - 1e-9
                checked += 1
    assert checked == 8


def test_the_label_cap_and_the_clock_give_no_minimum():
    inst = library.load("scale/scale-5x50-s0")
    prep = prepare(inst, "area")
    ng = _ng_neighbours(prep, 8)
    price = np.full(prep.nf, 0.9)
    assert ng_pricing.price(prep, 0, price, ng, Budget(None), 50, 0, None, 1.0, 1, 8, 20) is None
    spent = Budget(1e-9)
    assert ng_pricing.price(prep, 0, price, ng, spent, 5_000_000, 0, None, 1.0, 1, 8, 20) is None


def test_objectives_the_kernel_cannot_price_fall_back():
    inst = library.load("paper/paper-hetero-5x25-set0-run0")
    assert ng_pricing.mode_of(prepare(inst, "area"), True, True) == 0
    assert ng_pricing.mode_of(prepare(inst, "area"), False, True) == 1
    assert ng_pricing.mode_of(prepare(inst, "sum_start"), False, True) == 2
    assert ng_pricing.mode_of(prepare(inst, "makespan"), False, True) == 4
    assert ng_pricing.mode_of(prepare(inst, "makespan"), False, False) is None
