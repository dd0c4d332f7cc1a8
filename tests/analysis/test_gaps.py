"""The one gap definition: relative to the reference, the same in every place that prints one."""

from __future__ import annotations

import math
import time

import pytest

from instances import Plan, generators, objectives


def test_rel_gap_is_relative_to_the_reference() -> None:
    assert objectives.rel_gap(150.0, 100.0) == pytest.approx(0.5)  # not 50/150
    assert objectives.rel_gap(0.0, 0.0) == 0.0 and math.isinf(objectives.rel_gap(1.0, 0.0))
    g = objectives.gap({"mitigated": 3, "area": 150.0}, {"mitigated": 3, "area": 100.0})
    assert g == {"missed_extra": 0.0, "rel": pytest.approx(0.5)}


def test_exact_info_gap_rel_divides_by_the_bound() -> None:
    """``info["gap_rel"]`` of an exact result is (figure - bound) / bound, as in reports."""
    from exact.common import finish, prepare

    inst = generators.uniform(2, 4, seed=3, spread_rate=0.1)
    prep = prepare(inst, "area")
    plan = Plan(((0, 1), (2, 3)))
    probe = finish(prep, plan, "probe", started=time.perf_counter(), count_ub=inst.n_fires,
                   fig_lb=None, optimal_claim=False, timed_out=True)
    fig = probe.evaluation.area
    res = finish(prep, plan, "probe", started=time.perf_counter(), count_ub=inst.n_fires,
                 fig_lb=fig / 2.0, optimal_claim=False, timed_out=True)
    lb = res.bound["area"]
    assert lb == pytest.approx(max(fig / 2.0, lb))
    assert res.info["gap_rel"] == pytest.approx((fig - lb) / lb)
    assert res.info["gap_rel"] == pytest.approx(objectives.rel_gap(fig, lb))
