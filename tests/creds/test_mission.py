"""The closed-loop mission: consistency with the evaluator, events, observability, metrics."""

from __future__ import annotations

import json
import math
import pickle
from typing import Any

import numpy as np
import pytest

from analysis import registry
from creds.mission import QUENCH, SEARCH, TRAVEL, MissionResult, simulate
from instances import Instance, Result, evaluate, generators
from instances.library import load
from tests.creds.mission_helpers import pos_at

PLANNERS = ["edf"] + [
    pytest.param(name, marks=pytest.mark.skipif(not registry.available(name),
                                                 reason=f"planner {name!r} not importable yet"))
    for name in ("creds", "baseline", "greedy")
]


def _static_instances() -> list[Instance]:
    out = [load("paper-example")]
    out += [generators.paper(15, "heterogeneous", run) for run in range(2)]
    out += [generators.paper(20, "homogeneous", 3)]
    out += [generators.uniform(3, 8, seed) for seed in range(3)]
    out += [generators.clustered(2, 7, 5)]
    return out



# ------------------------------------------------------------------ consistency (Done when)
@pytest.mark.parametrize("planner", PLANNERS)
@pytest.mark.parametrize("k", range(len(_static_instances())))
def test_full_observability_equals_static_evaluator(planner: str, k: int) -> None:
    inst = _static_instances()[k]
    res = simulate(inst, planner, "full", seed=k, stop_on_loss=False, record_trace=False)
    assert len(res.replans) == 1 and res.n_replans == 0
    plan = res.plans[0]
    # the executed plan is the planner's plan for the initial problem
    assert plan == registry.get(planner)(inst, seed=k).plan
    ev = evaluate(inst, plan)
    mit = np.isfinite(ev.fire_start)
    np.testing.assert_array_equal(np.isfinite(res.fire_start), mit)
    np.testing.assert_allclose(res.fire_start[mit], ev.fire_start[mit], rtol=0, atol=1e-6)
    np.testing.assert_allclose(res.fire_completion[mit], ev.fire_completion[mit], rtol=0, atol=1e-6)
    np.testing.assert_array_equal(res.fire_uav[mit], ev.fire_uav[mit])
    # every fire the evaluator misses is lost in the mission, and vice versa
    np.testing.assert_array_equal(res.fire_lost, ev.fire_missed)
    assert res.success == ev.success
    assert res.quench_time == pytest.approx(ev.quench_time, abs=1e-6)
    assert res.fer == pytest.approx(ev.fer, abs=1e-9)
    assert res.area == pytest.approx(ev.area, rel=1e-12)
    if ev.success:
        assert res.completion_time == pytest.approx(ev.makespan, abs=1e-6)
    assert res.search_time == 0.0


def test_full_observability_distance_is_the_route_length() -> None:
    inst = generators.paper(15, "heterogeneous", 1)
    res = simulate(inst, "edf", "full", stop_on_loss=False, record_trace=False)
    ev = evaluate(inst, res.plans[0])
    for i, route in enumerate(res.plans[0].routes):
        p, d = inst.uav_xy[i], 0.0
        for j in route:
            if np.isfinite(ev.fire_start[j]):
                d += float(np.linalg.norm(inst.fire_xy[j] - p))
                p = inst.fire_xy[j]
        assert res.uav_distance[i] == pytest.approx(d, rel=1e-12, abs=1e-9)
        assert res.uav_quench_time[i] == pytest.approx(
            float(np.nansum(np.where(ev.fire_uav == i, ev.fire_quench_time, np.nan))), abs=1e-6)


def test_failure_records_the_lost_fire_and_its_last_deadline() -> None:
    # one slow UAV, two fires: it cannot reach the far one before its deadline
    inst = Instance(name="lose", width=1000, height=1000, uav_ids=("U1",), uav_xy=[[0, 0]],
                    speed=[5.0], quench_rate=[20.0], sensing_radius=[300.0],
                    fire_ids=("near", "far"), fire_xy=[[10, 0], [900, 900]], radius=[5.0, 10.0],
                    spread_rate=[0.1, 0.1], ignition_time=[0.0, 0.0])
    res = simulate(inst, "edf", "full")
    assert not res.success and res.reason == "fire_lost"
    assert res.failed_fire == "far"
    assert res.failed_time == pytest.approx(float(inst.deadlines[:, 1].max()), abs=1e-9)
    assert res.end_time == res.failed_time
    assert math.isnan(res.completion_time)
    # it goes on after the loss when asked, and quenches the near fire
    cont = simulate(inst, "edf", "full", stop_on_loss=False)
    assert cont.failed_fire == "far" and np.isfinite(cont.fire_completion[0])
    assert cont.fire_lost.tolist() == [False, True]


# ------------------------------------------------------------------ the worked example (Done when)
@pytest.mark.skipif(not registry.available("creds"), reason="creds.planner not importable yet")
def test_paper_example_partial_uav_searches_after_its_path_empties(example) -> None:
    inst = example
    res = simulate(inst, "creds", "partial", seed=0)
    assert res.success
    first = res.plans[0].to_ids(inst)
    assert first == {"U1": ["f1", "f3", "f2"], "U2": ["f5", "f4"]}  # the paper's paths
    u2 = inst.uav_index("U2")
    f4, f6 = inst.fire_index("f4"), inst.fire_index("f6")
    done_f4 = next(t for t, k, i, j in res.events if k == "complete" and j == f4)
    found_f6 = next(t for t, k, i, j in res.events if k == "detect" and j == f6)
    assert done_f4 < found_f6
    assert next(i for t, k, i, j in res.events if k == "detect" and j == f6) == u2
    # the trace shows U2 in OMS search between finishing f4 and detecting f6
    tr = res.trace
    assert tr is not None
    between = (tr.times > done_f4) & (tr.times < found_f6)
    assert between.any() and np.all(tr.modes[between, u2] == SEARCH)
    assert np.all(tr.levels[between, u2] >= 0)
    # f6 is detected before U2's deadline for it and quenched by U2
    assert found_f6 < inst.deadlines[u2, f6]
    assert res.fire_uav[f6] == u2
    assert res.n_replans >= 1 and res.search_time > 0


# ------------------------------------------------------------------ partial observability
@pytest.mark.parametrize("planner", PLANNERS)
def test_partial_detections_are_within_sensing_range(planner: str) -> None:
    inst = generators.paper(20, "heterogeneous", 4)
    res = simulate(inst, planner, "partial", seed=3, record_trace=False, stop_on_loss=False,
                   sharing="graph")  # with flooding, a replan is caused by a first detection
    detects = [(t, i, j) for t, k, i, j in res.events if k == "detect"]
    assert detects
    for t, i, j in detects:
        d = float(np.linalg.norm(pos_at(res.segments[i], t) - inst.fire_xy[j]))
        assert d <= inst.sensing_radius[i] + 1e-6
    # nothing is planned before somebody has detected it
    for rp in res.replans:
        for route in rp.routes:
            for j in route:
                assert res.fire_detect[j] <= rp.time + 1e-9
    # every replan after the first was caused by a detection at that instant
    for rp in res.replans[1:]:
        assert rp.trigger and all(res.fire_detect[j] == rp.time for j in rp.trigger)


def test_search_stays_inside_the_area_and_moves_at_most_at_speed() -> None:
    inst = generators.paper(15, "homogeneous", 2)
    res = simulate(inst, "edf", "partial", seed=7, stop_on_loss=False, dt=1.0)
    assert res.search_time > 0
    for i, seg in enumerate(res.segments):
        assert np.all(seg[:, [2, 4]] >= 0) and np.all(seg[:, [2, 4]] <= inst.width)
        assert np.all(seg[:, [3, 5]] >= 0) and np.all(seg[:, [3, 5]] <= inst.height)
        moving = np.isfinite(seg[:, 1]) & (seg[:, 1] > seg[:, 0])
        length = np.hypot(seg[moving, 4] - seg[moving, 2], seg[moving, 5] - seg[moving, 3])
        assert np.all(length <= inst.speed[i] * (seg[moving, 1] - seg[moving, 0]) + 1e-9)
        # segments chain continuously in time and space
        assert np.all(np.diff(seg[:, 0]) >= 0)
        cont = seg[1:, 0] == seg[:-1, 1]
        np.testing.assert_allclose(seg[1:, 2:4][cont], seg[:-1, 4:6][cont], atol=1e-9)
    tr = res.trace
    assert tr is not None
    assert np.all((tr.positions >= 0) & (tr.positions <= 1000))


def test_same_seed_same_mission_other_seed_other_search() -> None:
    inst = generators.paper(20, "heterogeneous", 1)
    a = simulate(inst, "edf", "partial", seed=5)
    b = simulate(inst, "edf", "partial", seed=5)
    c = simulate(inst, "edf", "partial", seed=6)
    assert a.events == b.events and a.metrics() == b.metrics()
    np.testing.assert_array_equal(a.trace.positions, b.trace.positions)  # type: ignore[union-attr]
    searched = [i for i, s in enumerate(a.segments) if np.any(s[:, 6] == SEARCH)]
    assert searched
    i = searched[0]
    sa, sc = a.segments[i], c.segments[i]
    assert sa[sa[:, 6] == SEARCH].shape != sc[sc[:, 6] == SEARCH].shape or not np.array_equal(
        sa[sa[:, 6] == SEARCH], sc[sc[:, 6] == SEARCH])


def _recording(planner: str, log: list[dict[str, Any]]):
    fn = registry.get(planner)

    def rec(instance: Instance, **kw: Any) -> Result:
        log.append({"time": kw["state"].time, "observed": kw["observed"].copy(),
                    "locked": kw["state"].locked, "done": kw["state"].done})
        return fn(instance, **kw)

    return rec


def test_sharing_rules() -> None:
    inst = generators.paper(20, "heterogeneous", 2)
    shared: list[dict[str, Any]] = []
    simulate(inst, _recording("edf", shared), "partial", seed=1, record_trace=False,
             sharing="graph")
    for call in shared:  # complete graph: every UAV knows every detection
        obs = call["observed"]
        for i, lk in enumerate(call["locked"]):
            if lk is not None:
                obs[i, lk] = obs[:, lk].any()
        assert np.all(obs == obs[0])
    local: list[dict[str, Any]] = []
    res = simulate(inst, _recording("edf", local), "partial", seed=1, sharing="none",
                   record_trace=False)
    first = local[0]["observed"]
    within = inst.uav_fire_distance <= inst.sensing_radius[:, None]
    np.testing.assert_array_equal(first, within)  # own detections only
    assert not np.all(first == first[0])
    # comm_range 0 isolates every UAV: same as no sharing
    iso = simulate(inst, "edf", "partial", seed=1, comm_range=0.0, record_trace=False,
                   sharing="graph")
    assert iso.events == res.events


def test_sharing_floods_over_the_communication_graph() -> None:
    # U1 - U2 linked (300 m apart, range 350 m), U3 900 m away: isolated
    inst = Instance(name="line", width=1000, height=1000, uav_ids=("U1", "U2", "U3"),
                    uav_xy=[[0, 0], [300, 0], [900, 0]], speed=[20.0] * 3, quench_rate=[20.0] * 3,
                    sensing_radius=[100.0] * 3, fire_ids=("a", "b"), fire_xy=[[50, 50], [900, 900]],
                    radius=[5.0, 5.0], spread_rate=[0.01, 0.01], ignition_time=[0.0, 0.0])
    log: list[dict[str, Any]] = []
    simulate(inst, _recording("edf", log), "partial", seed=0, comm_range=350.0, record_trace=False,
             horizon=30.0, sharing="graph")
    np.testing.assert_array_equal(log[0]["observed"][:, 0], [True, True, False])
    assert not log[0]["observed"][:, 1].any()


def test_locked_task_is_kept_and_a_planner_moving_it_is_rejected() -> None:
    inst = generators.paper(20, "homogeneous", 0)
    log: list[dict[str, Any]] = []
    res = simulate(inst, _recording("edf", log), "partial", seed=2, record_trace=False,
                   stop_on_loss=False)
    locked_calls = [c for c in log if any(lk is not None for lk in c["locked"])]
    assert locked_calls, "no replan happened mid-flight; pick another instance"
    for c in locked_calls:
        rp = next(r for r in res.replans if r.time == c["time"])
        for i, lk in enumerate(c["locked"]):
            if lk is not None:
                assert rp.routes[i][0] == lk
                # the UAV then starts that fire at the arrival time computed when it left
                dep = max(t for t, k, u, j in res.events if k == "depart" and u == i and j == lk
                          and t <= c["time"])
                start = next(t for t, k, u, j in res.events if k == "start" and u == i and j == lk)
                seg = res.segments[i]
                row = seg[(seg[:, 0] == dep) & (seg[:, 6] == TRAVEL)][0]
                d = math.hypot(row[4] - row[2], row[5] - row[3])
                assert start == pytest.approx(dep + d / inst.speed[i], abs=1e-9)

    edf = registry.get("edf")

    def drops_locks(instance: Instance, **kw: Any) -> Result:
        r = edf(instance, **kw)
        if any(lk is not None for lk in kw["state"].locked):
            from instances import Plan, make_result
            return make_result(instance, Plan.empty(instance.n_uavs), "bad", "feasible")
        return r

    with pytest.raises(ValueError, match="locked"):
        simulate(inst, drops_locks, "partial", seed=2, record_trace=False, stop_on_loss=False)


def test_popup_fires_are_unknown_until_ignition() -> None:
    inst = generators.popup(3, 8, 4, popup_fraction=0.4, horizon=300.0, spread_rate=0.02)
    late = np.flatnonzero(inst.ignition_time > 0)
    assert late.size
    for obs in ("full", "partial"):
        res = simulate(inst, "edf", obs, seed=0, stop_on_loss=False)
        for j in late:
            assert not res.fire_detect[j] < inst.ignition_time[j]
            if np.isfinite(res.fire_start[j]):
                assert res.fire_start[j] >= inst.ignition_time[j]
        tr = res.trace
        assert tr is not None
        before = tr.times[:, None] < inst.ignition_time[None, late]
        assert np.all(np.isnan(tr.radii[:, late][before]))
        if obs == "full":  # one replan per distinct ignition time
            assert res.n_replans == len(np.unique(inst.ignition_time[late]))
            assert [r.time for r in res.replans[1:]] == sorted(np.unique(inst.ignition_time[late]))


def test_trace_radii_follow_the_physics(example) -> None:
    inst = example
    res = simulate(inst, "edf", "full", stop_on_loss=False, trace_dt=2.0)
    tr = res.trace
    assert tr is not None
    assert tr.times[0] == 0 and tr.times[-1] == res.end_time
    np.testing.assert_allclose(tr.radii[0], inst.radius)
    for j in range(inst.n_fires):
        if np.isfinite(res.fire_start[j]):
            grow = tr.times <= res.fire_start[j]
            np.testing.assert_allclose(tr.radii[grow, j], inst.radius[j] + inst.spread_rate[j] * tr.times[grow])
            quench = (tr.times > res.fire_start[j]) & (tr.times < res.fire_completion[j])
            assert np.all(np.diff(tr.radii[quench, j]) < 0)  # shrinking
            assert np.all(tr.radii[tr.times >= res.fire_completion[j], j] == 0)
            i = res.fire_uav[j]
            at = quench & (tr.modes[:, i] == QUENCH)
            np.testing.assert_allclose(tr.positions[at, i], np.broadcast_to(inst.fire_xy[j], (at.sum(), 2)))


def test_result_is_picklable_and_json_ready(example) -> None:
    inst = example
    res = simulate(inst, "edf", "partial", seed=1)
    back = pickle.loads(pickle.dumps(res))
    assert isinstance(back, MissionResult) and back.metrics() == res.metrics()
    doc = json.loads(json.dumps(res.to_dict(inst), allow_nan=False))
    for key in ("success", "completion_time", "quench_time", "fer", "n_replans", "iterations",
                "converged", "distance", "search_time", "failed_fire", "failed_time", "trace"):
        assert key in doc
    assert len(doc["trace"]["times"]) == len(doc["trace"]["positions"])


def test_bad_arguments(example) -> None:
    inst = example
    with pytest.raises(ValueError, match="observability"):
        simulate(inst, "edf", "some")
    with pytest.raises(ValueError, match="sharing"):
        simulate(inst, "edf", "partial", sharing="radio")
    with pytest.raises(ValueError, match="dt"):
        simulate(inst, "edf", "partial", dt=0)
    with pytest.raises(KeyError):
        simulate(inst, "nope")


def test_horizon_ends_an_endless_search() -> None:
    # a fire that never grows, far from a UAV with a tiny sensor: found late or never
    inst = Instance(name="still", width=1000, height=1000, uav_ids=("U1",), uav_xy=[[0, 0]],
                    speed=[10.0], quench_rate=[20.0], sensing_radius=[1.0], fire_ids=("f",),
                    fire_xy=[[990, 990]], radius=[2.0], spread_rate=[0.0], ignition_time=[0.0])
    res = simulate(inst, "edf", "partial", seed=0, horizon=60.0)
    assert not res.success and res.reason == "horizon" and res.end_time == 60.0
    assert res.failed_fire is None
    assert res.search_time == pytest.approx(60.0)
