"""Seeded random planning cases shared by the decentralized planners' property tests.

Case ``k``: 1-6 UAVs, 3-18 fires (``instances.generators.uniform`` with a
mixed team and spread rates 0.05-0.2 m/s), a communication graph in turn
complete, line, ring or random geometric, an observation mask on every
third case and a mid-mission state (a fire done, locked tasks, UAVs moved
and busy) on every fourth.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from creds import comm
from instances import MissionState, generators

GRAPHS = ("complete", "line", "ring", "geometric")


def graph(kind: str, m: int, seed: int, *, connected: bool = True) -> Any:
    """The graph ``kind`` on ``m`` UAVs (``None``: complete)."""
    if kind == "line":
        return comm.line(m)
    if kind == "ring":
        return comm.ring(m) if m > 2 else comm.line(m)
    if kind == "geometric":
        return comm.random_geometric(m, 0.6, seed=seed, connected=connected)
    return None


def case(k: int, *, rng_seed: int, instance_seed: int, connected: bool = True,
         lock_last: bool = False) -> tuple[Any, Any, Any, Any]:
    """Instance, graph, mask and state of case ``k`` (deterministic for the seeds).

    ``lock_last`` also locks a task of the last UAV in the mid-mission state.
    """
    rng = np.random.default_rng(rng_seed + k)
    m = 1 + k % 6
    n = 3 + (k * 7) % 16
    team = [float(x) for x in rng.choice([14.0, 16.0, 20.0, 26.0], m)]
    inst = generators.uniform(m, n, instance_seed + k, spread_rate=(0.05, 0.2), speed=team,
                              quench_rate=team[::-1])
    g = graph(GRAPHS[k % 4], m, k, connected=connected)
    mask = rng.random((m, n)) < 0.75 if k % 3 == 1 else None
    state = None
    if k % 4 == 3 and n >= 4:
        fires = rng.permutation(n)
        locked: list[int | None] = [None] * m
        locked[0] = int(fires[1])
        if lock_last and m > 1:
            locked[m - 1] = int(fires[2])
        state = MissionState.at(inst, 30.0, positions=inst.uav_xy + rng.uniform(-50, 50, (m, 2)),
                                ready_times=30.0 + rng.uniform(0, 20, m), done=[int(fires[0])],
                                locked=locked)
        if mask is not None:
            for i, j in enumerate(locked):
                if j is not None:
                    mask[i, j] = True
    return inst, g, mask, state
