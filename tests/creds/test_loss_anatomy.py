"""The loss classifier on hand-built missions, one of each kind of loss."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

import pytest

from creds.edf import solve as edf
from creds.mission import simulate
from creds.mission.loss_anatomy import REASONS, loss_anatomy, shares
from instances import Instance, Plan, Result


def _inst(uav_xy: list[list[float]], fire_xy: list[list[float]], radius: list[float], *,
          quench: list[float] | None = None, ignition: list[float] | None = None,
          sensing: float = 100.0) -> Instance:
    m, n = len(uav_xy), len(fire_xy)
    return Instance(name="hand", width=1000, height=1000,
                    uav_ids=tuple(f"U{i + 1}" for i in range(m)), uav_xy=uav_xy,
                    speed=[10.0] * m, quench_rate=quench or [20.0] * m,
                    sensing_radius=[sensing] * m, fire_ids=tuple("abcdefgh"[:n]),
                    fire_xy=fire_xy, radius=radius, spread_rate=[0.05] * n,
                    ignition_time=ignition or [0.0] * n)


def _planner(rewrite: Callable[[int, tuple[tuple[int, ...], ...]], list[list[int]]]) -> Any:
    """EDF with its routes rewritten by ``rewrite(call, routes)`` (locked tasks kept first)."""
    calls = [0]

    def plan(instance: Instance, **kw: Any) -> Result:
        res = edf(instance, **kw)
        routes = rewrite(calls[0], res.plan.routes)
        calls[0] += 1
        return dataclasses.replace(res, plan=Plan(tuple(tuple(r) for r in routes)))

    plan.__name__ = "hand"
    return plan


def _reasons(res: Any, inst: Instance) -> list[str]:
    assert not res.success
    return [r["reason"] for r in loss_anatomy(res, inst)]


def test_never_detected() -> None:
    # the fire is 1.2 km away and lost within 20 s: no search can reach it in time
    inst = _inst([[0, 0]], [[900, 900]], [63.66197724 - 1.0], sensing=100.0)
    res = simulate(inst, "edf", "partial", seed=0, record_trace=False)
    (rec,) = loss_anatomy(res, inst)
    assert rec["reason"] == "never_detected" and rec["known_at"] is None and rec["knowers"] == []


def test_known_too_late_and_whether_another_uav_could() -> None:
    # U1 sees the fire at once (50 m) but needs 5 s; its deadline is 2 s away; U2 is far
    inst = _inst([[0, 0], [950, 950]], [[50, 0]], [63.66197724 - 0.1])
    res = simulate(inst, "edf", "partial", seed=0, record_trace=False)
    (rec,) = loss_anatomy(res, inst)
    assert rec["reason"] == "known_too_late" and rec["known_at"] == 0.0
    assert rec["slack"] < 0 and rec["other_could"] is False


def test_never_planned() -> None:
    # fire b (index 1) is easy, but the planner never routes it
    inst = _inst([[0, 0]], [[50, 0], [100, 0]], [5.0, 40.0])
    drop_b = _planner(lambda call, routes: [[j for j in r if j != 1] for r in routes])
    res = simulate(inst, drop_b, "full", seed=0, record_trace=False)
    (rec,) = loss_anatomy(res, inst)
    assert rec["reason"] == "never_planned" and rec["planned_in"] == 0 and rec["slack"] > 0


def test_dropped_by_a_later_replan() -> None:
    # U1 routes [a, b]; while it quenches the large a, a pop-up c ignites (t = 10 s) and the
    # replan leaves b out
    inst = _inst([[0, 0]], [[50, 0], [100, 0], [150, 0]], [30.0, 45.0, 5.0],
                 ignition=[0.0, 0.0, 10.0])

    def rewrite(call: int, routes: tuple[tuple[int, ...], ...]) -> list[list[int]]:
        if call == 0:
            return [[0, 1]]
        return [[j for j in r if j != 1] for r in routes]

    res = simulate(inst, _planner(rewrite), "full", seed=0, record_trace=False)
    assert _reasons(res, inst) == ["dropped"]


def test_skipped_on_leaving() -> None:
    # U1 (slow quench) has b after the long a and skips it (its own deadline has passed);
    # U2 (fast quench, later deadline) could have done it, but was never given it
    inst = _inst([[0, 0], [0, 200]], [[50, 0], [100, 0]], [45.0, 40.0], quench=[10.0, 40.0])
    res = simulate(inst, _planner(lambda call, routes: [[0, 1], []]), "full", seed=0,
                   record_trace=False)
    assert any(k == "skip" for _t, k, _i, _j in res.events)
    assert _reasons(res, inst) == ["skipped"]


def test_queued_behind_a_long_task() -> None:
    # one UAV: b's deadline passes while U1 is still quenching a
    inst = _inst([[0, 0]], [[50, 0], [100, 0]], [45.0, 55.0])
    res = simulate(inst, _planner(lambda call, routes: [[0, 1]]), "full", seed=0,
                   record_trace=False)
    assert _reasons(res, inst) == ["queued"]


def test_a_successful_mission_has_no_losses_and_shares_sum_to_100() -> None:
    inst = _inst([[0, 0]], [[50, 0]], [5.0])
    res = simulate(inst, "edf", "full", seed=0, record_trace=False)
    assert res.success and loss_anatomy(res, inst) == []
    s = shares(["dropped", "dropped", "queued", "never_detected"])
    assert s["dropped"] == 50.0 and sum(s.values()) == pytest.approx(100.0)
    assert set(s) == set(REASONS)


def test_simulate_json_reports_the_losses() -> None:
    import json
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    p = subprocess.run([sys.executable, "-c", "from analysis.cli import run; run()", "simulate",
                        "lib:paper/paper-hetero-5x25-set0-run3", "--json", "--no-trace"],
                       capture_output=True, text=True, cwd=root, timeout=300)
    assert p.returncode == 0, p.stderr[-500:]
    doc = json.loads(p.stdout)
    assert doc["success"] is False and doc["losses"]
    assert {r["reason"] for r in doc["losses"]} <= set(REASONS)
    assert doc["losses"][0]["fire"] == doc["failed_fire"]
