"""The evaluator against hand computation and docs/design.md's plan semantics."""

from __future__ import annotations

import math

import numpy as np
import pytest

from instances import (
    MissionState,
    Plan,
    SolutionError,
    compare,
    evaluate,
    gap,
    objective_key,
)
from instances.generators import uniform


def hand_quench(r: float, q: float, s: float) -> float:
    rc = q / (2 * math.pi * s)
    rho = r / rc
    return rc / s * (-math.log(1 - rho) - rho)


def test_hand_computed_schedule_on_worked_example(example) -> None:
    """U1 (26 m/s, 26 m^2/s) flies f1 -> f3 -> f2; U2 (16, 16) flies f5 -> f6 -> f4; s = 0.07."""
    s = 0.07
    fires = {1: (100, 400, 5), 2: (200, 600, 50), 3: (300, 400, 15), 4: (480, 480, 15),
             5: (600, 700, 10), 6: (800, 200, 5)}
    expected = {}
    for (x0, y0), v, q, route in (((200, 385), 26, 26, [1, 3, 2]), ((700, 610), 16, 16, [5, 6, 4])):
        t, x, y = 0.0, x0, y0
        for f in route:
            fx, fy, r0 = fires[f]
            start = t + math.hypot(fx - x, fy - y) / v
            r = r0 + s * start
            assert r < q / (2 * math.pi * s)  # before the deadline
            tq = hand_quench(r, q, s)
            expected[f] = (start, start + tq, math.pi * r * r, tq)
            t, x, y = start + tq, fx, fy
    ev = evaluate(example, Plan([(0, 2, 1), (4, 5, 3)]))
    for f, (start, end, area, tq) in expected.items():
        j = f - 1
        assert ev.fire_start[j] == pytest.approx(start, rel=1e-12)
        assert ev.fire_completion[j] == pytest.approx(end, rel=1e-12)
        assert ev.fire_area_start[j] == pytest.approx(area, rel=1e-12)
        assert ev.fire_quench_time[j] == pytest.approx(tq, rel=1e-12)
    assert ev.mitigated == 6 and ev.success
    assert ev.area == pytest.approx(sum(e[2] for e in expected.values()))
    assert ev.sum_start == pytest.approx(sum(e[0] for e in expected.values()))
    assert ev.makespan == pytest.approx(max(e[1] for e in expected.values()))
    assert ev.quench_time == pytest.approx(sum(e[3] for e in expected.values()))
    a0 = sum(math.pi * fires[f][2] ** 2 for f in fires)
    assert ev.fer == pytest.approx((ev.area - a0) / a0)
    assert ev.fire_uav.tolist() == [0, 0, 0, 1, 1, 1]


def test_missed_fire_is_skipped_without_travel(example) -> None:
    # f2 (radius 50) is beyond U2's critical radius (36.4 m) from the start: missed by U2.
    with_f2 = evaluate(example, Plan([(), (4, 1, 3)]))
    without = evaluate(example, Plan([(), (4, 3)]))
    assert with_f2.fire_missed[1] and not with_f2.success
    assert math.isnan(with_f2.fire_start[1])
    assert with_f2.fire_uav[1] == 1  # routed, but missed
    for j in (4, 3):
        assert with_f2.fire_start[j] == without.fire_start[j]
    assert with_f2.mitigated == without.mitigated == 2


def test_unrouted_fires_are_missed(example) -> None:
    ev = evaluate(example, Plan.empty(2))
    assert ev.mitigated == 0 and not ev.success and ev.n_missed == 6
    assert ev.area == 0 and ev.makespan == 0 and ev.fer == 0


def test_start_is_strictly_before_deadline() -> None:
    """A start exactly at the deadline is missed; a hair earlier is mitigated.

    With the initial radius equal to the critical radius the deadline is the
    ignition time exactly, and a UAV that arrives earlier starts exactly then.
    """
    base = uniform(1, 1, seed=0, speed=10.0, quench_rate=20.0, spread_rate=0.1).replace(
        uav_xy=np.array([[0.0, 0.0]]), fire_xy=np.array([[100.0, 0.0]]),
        ignition_time=np.array([50.0]),
    )
    rc = float(base.critical_radius[0, 0])
    at = base.replace(radius=np.array([rc]))
    assert at.deadlines[0, 0] == 50.0
    ev = evaluate(at, Plan([(0,)]))
    assert ev.fire_missed[0] and ev.mitigated == 0
    below = base.replace(radius=np.array([rc * (1 - 1e-9)]))
    ev = evaluate(below, Plan([(0,)]))
    assert ev.mitigated == 1 and ev.fire_start[0] == 50.0 and math.isfinite(ev.fire_quench_time[0])


def test_popup_fire_cannot_start_before_ignition() -> None:
    inst = uniform(1, 2, seed=3).replace(
        uav_xy=np.array([[0.0, 0.0]]), fire_xy=np.array([[100.0, 0.0], [200.0, 0.0]]),
        radius=np.array([5.0, 5.0]), ignition_time=np.array([0.0, 500.0]),
    )
    ev = evaluate(inst, Plan([(0, 1)]))
    assert ev.fire_start[1] == pytest.approx(500.0)  # waits at the fire for it to ignite
    assert ev.fire_area_start[1] == pytest.approx(math.pi * 25.0)  # ignites at its initial radius


def test_mid_mission_state(example) -> None:
    full = evaluate(example, Plan([(0, 2, 1), (4, 5, 3)]))
    # After U1 finished f1 and U2 finished f5: restart from there with those fires done.
    state = MissionState.at(
        example,
        time=min(full.fire_completion[0], full.fire_completion[4]),
        positions=[example.fire_xy[0], example.fire_xy[4]],
        ready_times=[full.fire_completion[0], full.fire_completion[4]],
        done={0, 4},
        locked=[2, None],
    )
    ev = evaluate(example, Plan([(2, 1), (5, 3)]), state)
    for j in (1, 2, 3, 5):
        assert ev.fire_start[j] == pytest.approx(full.fire_start[j], rel=1e-12)
    assert ev.fire_done[[0, 4]].all() and not ev.fire_missed[[0, 4]].any()
    assert ev.mitigated == 4 and ev.success
    with pytest.raises(SolutionError, match="locked"):
        evaluate(example, Plan([(1, 2), (5, 3)]), state)
    with pytest.raises(SolutionError, match="already done"):
        evaluate(example, Plan([(2, 0), (5, 3)]), state)


def test_invalid_plans(example) -> None:
    with pytest.raises(SolutionError, match="appears twice"):
        evaluate(example, Plan([(0, 1), (1,)]))
    with pytest.raises(SolutionError, match="out of range"):
        evaluate(example, Plan([(0, 9), ()]))
    with pytest.raises(SolutionError, match="routes for 2 UAVs"):
        evaluate(example, Plan([(0,)]))


def test_ordering_of_plans(example) -> None:
    good = evaluate(example, Plan([(0, 2, 1), (4, 5, 3)]))
    five = evaluate(example, Plan([(0, 2, 5), (4, 3)]))
    worse_area = evaluate(example, Plan([(2, 0, 1), (4, 5, 3)]))
    assert compare(good, five) == -1 and compare(five, good) == 1
    assert compare(good, good) == 0
    assert objective_key(good)[0] == -6
    if worse_area.mitigated == good.mitigated:
        assert compare(good, worse_area) == (-1 if good.area < worse_area.area else 1)
    for obj in ("sum_start", "makespan"):
        assert compare(good, five, obj) == -1  # more fires first, whatever the figure
    g = gap(five, good)
    assert g["missed_extra"] == 1 and math.isnan(g["rel"])
    assert gap(good, good)["rel"] == 0.0
