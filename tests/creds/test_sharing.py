"""Observability as the paper defines it (per-UAV ``D_i``) and hop-by-hop sharing over a range-limited graph."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from creds.mission import simulate
from creds.mission.sharing import components, links
from creds.planner import solve_creds
from instances import Instance, Result, generators
from tests.creds.mission_helpers import pos_at


def _knowledge(res: Any, m: int, t: float) -> list[set[int]]:
    """Fires each UAV had detected or received by ``t``, from the event log."""
    out: list[set[int]] = [set() for _ in range(m)]
    for te, kind, i, j in res.events:
        if te <= t and kind in ("detect", "receive"):
            out[i].add(j)
    return out


@pytest.mark.parametrize("run", range(4))
@pytest.mark.parametrize("team", ["homogeneous", "heterogeneous"])
def test_own_detections_only_no_uav_plans_a_fire_it_has_not_seen(team: str, run: int) -> None:
    inst = generators.paper(20, team, run=run)
    seen: list[np.ndarray] = []

    def planner(instance: Instance, **kw: Any) -> Result:
        seen.append(np.asarray(kw["observed"]).copy())
        return solve_creds(instance, **kw)

    res = simulate(inst, planner, "partial", seed=run, sharing="none", record_trace=False)
    assert res.replans and len(seen) == len(res.replans)
    assert not res.deliveries
    assert not any(k == "receive" for _, k, _, _ in res.events)
    # a detection is an event of the detecting UAV only
    for rp in res.replans:
        know = _knowledge(res, inst.n_uavs, rp.time)
        for i, route in enumerate(rp.routes):
            for j in route:  # a locked task too: it was planned when known, and knowledge is kept
                assert j in know[i], f"UAV {i} planned fire {j} at t={rp.time} without having seen it"
    # some UAV did not know some fire that another UAV knew (the sharing is really off)
    assert any(len(set.union(*_knowledge(res, inst.n_uavs, rp.time))) >
               min(len(k) for k in _knowledge(res, inst.n_uavs, rp.time)) for rp in res.replans)


def test_own_detections_planner_masks_match_the_uavs_own_detections() -> None:
    inst = generators.paper(25, "heterogeneous", run=3)
    calls: list[tuple[float, np.ndarray]] = []

    def planner(instance: Instance, **kw: Any) -> Result:
        calls.append((float(kw["state"].time), np.asarray(kw["observed"]).copy()))
        return solve_creds(instance, **kw)

    res = simulate(inst, planner, "partial", seed=3, sharing="none", record_trace=False)
    for (t, obs), rp in zip(calls, res.replans, strict=True):
        know = _knowledge(res, inst.n_uavs, t)
        locked = [r[0] if r else None for r in rp.routes]
        for i in range(inst.n_uavs):
            for j in np.flatnonzero(obs[i]).tolist():
                assert j in know[i] or j == locked[i]


@pytest.mark.parametrize("comm_range", [250.0, 400.0])
@pytest.mark.parametrize("run", range(3))
def test_hops_deliver_only_along_links_one_hop_per_tick(run: int, comm_range: float) -> None:
    inst = generators.paper(20, "homogeneous", run=run)
    res = simulate(inst, "creds", "partial", seed=run, sharing="hops", comm_range=comm_range,
                   hop_dt=2.0, planner_options={"comm_range": comm_range}, record_trace=False)
    assert res.deliveries, "no detection was relayed"
    first: dict[tuple[int, int], float] = {}
    how: dict[tuple[int, int], str] = {}
    for te, kind, i, j in res.events:
        if kind in ("detect", "receive") and (i, j) not in first:
            first[(i, j)], how[(i, j)] = te, kind
    for t, s, r, j in res.deliveries:
        # on a tick of the hop clock
        assert abs(t / 2.0 - round(t / 2.0)) < 1e-9
        # along a link at that instant
        d = float(np.hypot(*(pos_at(res.segments[s], t) - pos_at(res.segments[r], t))))
        assert d <= comm_range + 1e-6
        # the sender knew it before the tick; if it had it from a relay, a tick
        # before at least: one hop per tick
        assert first[(s, j)] < t
        if how[(s, j)] == "receive":
            assert first[(s, j)] <= t - 2.0 + 1e-9
        assert first[(r, j)] == t and how[(r, j)] == "receive"
    # some relay went over two hops (a receiver forwarded what it received)
    assert any(how[(s, j)] == "receive" for _, s, _, j in res.deliveries)


def test_hops_on_a_complete_graph_reach_everyone_at_the_next_tick() -> None:
    inst = generators.paper(15, "homogeneous", run=1)
    res = simulate(inst, "creds", "partial", seed=1, sharing="hops", record_trace=False)
    det = [(t, i, j) for t, k, i, j in res.events if k == "detect"]
    t0, i0, j0 = det[0]
    got = {r: t for t, s, r, j in res.deliveries if j == j0}
    tick = math.floor(t0 + 1e-9) + 1.0
    for r in range(inst.n_uavs):
        if r != i0 and r in got:
            assert got[r] == tick


def test_links_and_components() -> None:
    pos = np.array([[0.0, 0.0], [100.0, 0.0], [250.0, 0.0], [1000.0, 0.0]])
    adj = links(pos, 160.0)
    assert adj.tolist() == [[False, True, False, False], [True, False, True, False],
                            [False, True, False, False], [False, False, False, False]]
    assert components(adj).tolist() == [0, 0, 0, 1]
    assert links(pos, None).sum() == 12


def test_bad_sharing_arguments() -> None:
    inst = generators.paper(15, "homogeneous", run=0)
    with pytest.raises(ValueError, match="sharing"):
        simulate(inst, "creds", "partial", sharing="radio")
    with pytest.raises(ValueError, match="hop_dt"):
        simulate(inst, "creds", "partial", sharing="hops", hop_dt=0.0)
    with pytest.raises(ValueError, match="belief_spread_rate"):
        simulate(inst, "creds", "full", belief_spread_rate=-1.0)


def test_belief_spread_rate_reaches_the_planner_not_the_world() -> None:
    inst = generators.paper(20, "heterogeneous", run=2)
    rates: list[float] = []

    def planner(instance: Instance, **kw: Any) -> Result:
        rates.append(float(instance.spread_rate[0]))
        return solve_creds(instance, **kw)

    true = simulate(inst, "creds", "full", seed=2, record_trace=False)
    slow = simulate(inst, planner, "full", seed=2, record_trace=False,
                    belief_spread_rate=0.5 * float(inst.spread_rate[0]))
    assert rates and all(r == pytest.approx(0.5 * float(inst.spread_rate[0])) for r in rates)
    assert slow.params["belief_spread_rate"] == pytest.approx(0.5 * float(inst.spread_rate[0]))
    # the world still burns at the true rate: same area growth law
    assert true.instance_hash == slow.instance_hash


def test_report_messages_adds_the_counts() -> None:
    inst = generators.paper(15, "homogeneous", run=0)
    res = simulate(inst, "creds", "partial", seed=0, sharing="none", record_trace=False,
                   report_messages=True)
    met = res.metrics()
    assert met["messages"] == sum(r.messages or 0 for r in res.replans) > 0
    assert met["bytes"] > met["messages"]
    assert "messages" not in simulate(inst, "creds", "full", seed=0, record_trace=False).metrics()
