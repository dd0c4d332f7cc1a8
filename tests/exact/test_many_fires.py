"""Fire sets past 64 fires: ``routes`` on 65, 100 and 200 fires against a known optimum.

The instances are independent blocks of a few fires each, far apart, so that
no UAV can reach another block's fire before its deadline (checked). The
optimum of the whole is then the union of the blocks' optima, each proven by
brute-force enumeration; the fires are shuffled, so every block's fires lie
across several 64-bit words of a fire set. A fire index past 63 lost from a
set (the old single-word masks) shows as a fire served twice, a wrong count
or an invalid plan.
"""

from __future__ import annotations

import numpy as np
import pytest

from exact import enumeration, fireset, routes
from instances import Instance, Plan, Status, evaluate, generators

SPACING = 40_000.0  # metres between blocks: hours of flight against deadlines of minutes


def _blocks(n_fires: int, seed: int, fires_per_block: int = 5) -> tuple[Instance, list[list[int]]]:
    """An instance of independent blocks (1-2 UAVs, ``fires_per_block`` fires each), shuffled.

    The UAVs are alike (one speed, one quench rate), so branch-and-price builds one
    completion table for them all and the test stays fast.

    Returns the instance and, per block, the indices of its fires in it.
    """
    rng = np.random.default_rng(seed)
    n_blocks = -(-n_fires // fires_per_block)
    side = int(np.ceil(np.sqrt(n_blocks)))
    uav_xy, speed, quench, fire_xy, radius, spread, ign, block_of = [], [], [], [], [], [], [], []
    for b in range(n_blocks):
        nf = min(fires_per_block, n_fires - b * fires_per_block)
        m = 1 + b % 2
        blk = generators.uniform(m, nf, seed * 1000 + b, width=600.0, height=600.0,
                                 spread_rate=(0.04, 0.2), speed=20.0, quench_rate=20.0)
        off = np.array([(b % side) * SPACING, (b // side) * SPACING])
        uav_xy.append(blk.uav_xy + off)
        speed.append(blk.speed)
        quench.append(blk.quench_rate)
        fire_xy.append(blk.fire_xy + off)
        radius.append(blk.radius)
        spread.append(blk.spread_rate)
        ign.append(blk.ignition_time)
        block_of += [b] * nf
    perm = rng.permutation(n_fires)  # fire j of the instance is fire perm[j] of the blocks
    cat = np.concatenate
    fxy, rad, spr, ig = cat(fire_xy)[perm], cat(radius)[perm], cat(spread)[perm], cat(ign)[perm]
    uxy = cat(uav_xy)
    inst = Instance(name=f"blocks-{n_fires}-s{seed}", width=side * SPACING, height=side * SPACING,
                    uav_ids=tuple(f"U{i + 1}" for i in range(len(uxy))), uav_xy=uxy,
                    speed=cat(speed), quench_rate=cat(quench), sensing_radius=np.zeros(len(uxy)),
                    fire_ids=tuple(f"f{j + 1}" for j in range(n_fires)), fire_xy=fxy, radius=rad,
                    spread_rate=spr, ignition_time=ig)
    members = [[j for j in range(n_fires) if block_of[perm[j]] == b] for b in range(n_blocks)]
    return inst, members


def _uavs_of(inst: Instance, fires: list[int]) -> list[int]:
    """The UAVs within a block's square (its own UAVs)."""
    centre = inst.fire_xy[fires].mean(axis=0)
    d = np.linalg.norm(inst.uav_xy - centre, axis=1)
    return [int(i) for i in np.flatnonzero(d < SPACING / 2)]


def _oracle(inst: Instance, members: list[list[int]]) -> Plan:
    """The union of the blocks' brute-force optima, as a plan of the whole instance."""
    routes_: list[tuple[int, ...]] = [() for _ in range(inst.n_uavs)]
    for fires in members:
        uavs = _uavs_of(inst, fires)
        res = enumeration.solve(inst.subset(fires=fires, uavs=uavs))
        assert res.status == Status.OPTIMAL
        for local, r in enumerate(res.plan.routes):
            routes_[uavs[local]] = tuple(fires[k] for k in r)
    return Plan(routes_)


@pytest.mark.parametrize("n_fires", [65, 100, 200])
def test_routes_past_64_fires_reaches_the_blocks_optimum(n_fires):
    inst, members = _blocks(n_fires, seed=n_fires)
    # the blocks are independent: no UAV saves any fire of another block, even alone
    for fires in members[:3]:
        own = set(_uavs_of(inst, fires))
        for i in range(inst.n_uavs):
            if i not in own:
                alone = [()] * inst.n_uavs
                alone[i] = (fires[0],)
                assert evaluate(inst, Plan(alone)).mitigated == 0
    assert max(max(f) for f in members) == n_fires - 1
    ref = evaluate(inst, _oracle(inst, members))
    res = routes.solve(inst, time_limit=60)
    ev = evaluate(inst, res.plan)  # the plan re-scores to what the result claims
    assert ev.figures() == res.figures
    served = [k for r in res.plan.routes for k in r]
    assert len(served) == len(set(served))
    assert any(k >= 64 for k in served)
    assert ev.mitigated == ref.mitigated
    assert res.bound["mitigated"] >= ref.mitigated
    assert res.bound["area"] <= ref.area + 1e-6 * ref.area
    if res.status == Status.OPTIMAL:
        assert abs(ev.area - ref.area) <= 1e-6 * max(1.0, ref.area)


def test_fire_sets_hold_every_index():
    nf = 200
    fires = [0, 1, 63, 64, 65, 127, 128, 199]
    row = fireset.of(fires, nf)
    assert row.shape == (fireset.words(nf),) == (4,)
    sets = np.stack([row, fireset.empty(1, nf)[0]])
    cand = np.arange(nf)
    held = fireset.has(sets, cand)
    assert sorted(np.flatnonzero(held[0]).tolist()) == fires
    assert not held[1].any()
    added = fireset.add(sets, np.array([130, 64]))
    assert fireset.has(added, np.array([130]))[0, 0] and fireset.has(added, np.array([64]))[1, 0]
    rows, ks = fireset.members(added, nf)
    assert sorted(ks[rows == 0].tolist()) == sorted(fires + [130])
    assert ks[rows == 1].tolist() == [64]
    assert fireset.equal(added, added[1]).tolist() == [False, True]
    assert fireset.key(added[0]) != fireset.key(row)
    order = np.lexsort(fireset.keys(np.stack([row, row, added[1]])))
    assert fireset.changes(np.stack([row, row, added[1]])[order]).sum() == 2
