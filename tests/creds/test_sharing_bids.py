"""``sharing="bids"``: a fire on some UAV's route becomes known to the whole team."""

from __future__ import annotations

import numpy as np

from creds.mission import simulate
from instances import Instance, generators


def test_a_planned_fire_is_received_by_the_others_at_the_replan() -> None:
    # U1 sees fire a (50 m) at once; U2, 900 m away, sees nothing; b is far from both
    inst = Instance(name="bids", width=1000, height=1000, uav_ids=("U1", "U2"),
                    uav_xy=[[0, 0], [900, 900]], speed=[10.0, 10.0], quench_rate=[20.0, 20.0],
                    sensing_radius=[100.0, 100.0], fire_ids=("a", "b"),
                    fire_xy=[[50, 0], [500, 950]], radius=[5.0, 5.0], spread_rate=[0.01, 0.01],
                    ignition_time=[0.0, 0.0])
    res = simulate(inst, "edf", "partial", seed=0, sharing="bids", record_trace=False,
                   horizon=60.0)
    got = {(k, i, j) for t, k, i, j in res.events if t == 0.0 and k in ("detect", "receive")}
    assert ("detect", 0, 0) in got and ("receive", 1, 0) in got
    assert not any(j == 1 for _t, k, _i, j in res.events if k == "receive")  # b: nobody bid
    none = simulate(inst, "edf", "partial", seed=0, sharing="none", record_trace=False,
                    horizon=60.0)
    assert not any(k == "receive" for _t, k, _i, _j in none.events)


def test_bids_sharing_only_adds_knowledge_of_planned_fires() -> None:
    inst = generators.paper(20, "heterogeneous", 3)
    res = simulate(inst, "creds", "partial", seed=3, sharing="bids", record_trace=False,
                   stop_on_loss=False)
    planned_before: dict[int, float] = {}
    for rp in res.replans:
        for r in rp.routes:
            for j in r:
                planned_before.setdefault(j, rp.time)
    for t, k, _i, j in res.events:
        if k == "receive":
            assert j in planned_before and planned_before[j] <= t + 1e-9
    assert np.isfinite(res.fire_detect).any()
