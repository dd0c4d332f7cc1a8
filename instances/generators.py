"""Seeded, reproducible instance generators and instance sets.

Every generator takes an integer ``seed`` and returns the same
:class:`~instances.instance.Instance` (hence byte-identical JSON) for the same
arguments. Coordinates and radii are rounded to the millimetre so that files
stay readable; the rounding is part of the generator, so it is reproducible.

Generators
----------
uniform
    Fires and UAV starts uniform in the area.
clustered
    Fires around a few ignition points (Gaussian spread), as wildfires are.
popup
    Like ``uniform`` (or ``clustered``) with a fraction of fires igniting later.
paper
    The CREDS paper's Monte-Carlo settings (5 UAVs, 1 km x 1 km, 300 m sensing,
    radii 5-15 m, 15/20/25 fires, fixed centres per set, homogeneous 20/20 or
    heterogeneous 2 x 26/26 + 3 x 16/16 teams).
"""

from __future__ import annotations

import csv
import json
import math
import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .instance import Instance
from .io import write_instance

#: Default radial spread rate (m/s) of the paper preset. The paper does not
#: state it; ``docs/calibration.md`` documents how this value was chosen from
#: the toolkit's own Monte-Carlo runs (``benchmarks/calibrate_spread.py``).
PAPER_SPREAD_RATE = 0.075

#: The paper's teams: (speeds m/s, quench rates m^2/s), same mean 20/20.
PAPER_TEAMS: dict[str, tuple[tuple[float, ...], tuple[float, ...]]] = {
    "homogeneous": ((20.0,) * 5, (20.0,) * 5),
    "heterogeneous": ((26.0, 26.0, 16.0, 16.0, 16.0), (26.0, 26.0, 16.0, 16.0, 16.0)),
}

_DEC = 3  # millimetre rounding


def _per_uav(value: float | Sequence[float], m: int, name: str) -> np.ndarray:
    arr = np.atleast_1d(np.asarray(value, dtype=float))
    if arr.size == 1:
        return np.full(m, float(arr[0]))
    if arr.size != m:
        raise ValueError(f"{name}: expected 1 or {m} values, got {arr.size}")
    return arr


def _build(
    name: str,
    width: float,
    height: float,
    uav_xy: np.ndarray,
    speed: np.ndarray,
    quench_rate: np.ndarray,
    sensing_radius: np.ndarray,
    fire_xy: np.ndarray,
    radius: np.ndarray,
    spread_rate: np.ndarray,
    ignition_time: np.ndarray,
    meta: dict[str, Any],
) -> Instance:
    m, n = len(uav_xy), len(fire_xy)
    # rounded to the millimetre, a point on the border of an area whose side is not a whole
    # number of millimetres would fall outside it: clipped after the rounding
    top = np.array([width, height])
    return Instance(
        name=name,
        width=width,
        height=height,
        uav_ids=tuple(f"U{i + 1}" for i in range(m)),
        uav_xy=np.minimum(np.round(uav_xy, _DEC), top),
        speed=speed,
        quench_rate=quench_rate,
        sensing_radius=sensing_radius,
        fire_ids=tuple(f"f{j + 1}" for j in range(n)),
        fire_xy=np.minimum(np.round(fire_xy, _DEC), top),
        radius=np.round(radius, _DEC),
        spread_rate=np.round(spread_rate, 6),
        ignition_time=np.round(ignition_time, _DEC),
        meta=meta,
    )


def uniform(
    n_uavs: int,
    n_fires: int,
    seed: int = 0,
    *,
    width: float = 1000.0,
    height: float = 1000.0,
    speed: float | Sequence[float] = 20.0,
    quench_rate: float | Sequence[float] = 20.0,
    sensing_radius: float | Sequence[float] = 300.0,
    radius: tuple[float, float] = (5.0, 15.0),
    spread_rate: float | tuple[float, float] = PAPER_SPREAD_RATE,
    margin: float = 0.0,
    name: str | None = None,
) -> Instance:
    """Fires and UAV starts uniform in ``[margin, width - margin] x [margin, height - margin]``.

    ``spread_rate`` is one value or a ``(low, high)`` range sampled per fire.
    """
    rng = np.random.default_rng(seed)
    lo, hi = np.array([margin, margin]), np.array([width - margin, height - margin])
    fire_xy = rng.uniform(lo, hi, size=(n_fires, 2))
    radii = rng.uniform(radius[0], radius[1], size=n_fires)
    uav_xy = rng.uniform([0.0, 0.0], [width, height], size=(n_uavs, 2))
    spread = _spread(rng, spread_rate, n_fires)
    meta = {
        "generator": "uniform",
        "seed": int(seed),
        "params": {"speed": _j(speed), "quench_rate": _j(quench_rate),
                   "sensing_radius": _j(sensing_radius), "radius": list(radius),
                   "spread_rate": _j(spread_rate), "margin": margin},
    }
    return _build(
        name or f"uniform-{n_uavs}x{n_fires}-s{seed}", width, height, uav_xy,
        _per_uav(speed, n_uavs, "speed"), _per_uav(quench_rate, n_uavs, "quench_rate"),
        _per_uav(sensing_radius, n_uavs, "sensing_radius"), fire_xy, radii, spread,
        np.zeros(n_fires), meta,
    )


def clustered(
    n_uavs: int,
    n_fires: int,
    seed: int = 0,
    *,
    n_clusters: int = 3,
    cluster_std: float = 60.0,
    width: float = 1000.0,
    height: float = 1000.0,
    speed: float | Sequence[float] = 20.0,
    quench_rate: float | Sequence[float] = 20.0,
    sensing_radius: float | Sequence[float] = 300.0,
    radius: tuple[float, float] = (5.0, 15.0),
    spread_rate: float | tuple[float, float] = PAPER_SPREAD_RATE,
    name: str | None = None,
) -> Instance:
    """Fires in Gaussian clusters around ``n_clusters`` ignition points.

    Ignition points are uniform in the area (kept ``2 cluster_std`` from the
    border); each fire picks a cluster uniformly and is offset by
    ``N(0, cluster_std^2)`` per axis, clipped to the area.
    """
    rng = np.random.default_rng(seed)
    pad = min(2 * cluster_std, 0.25 * min(width, height))
    centres = rng.uniform([pad, pad], [width - pad, height - pad], size=(n_clusters, 2))
    which = rng.integers(0, n_clusters, size=n_fires)
    fire_xy = centres[which] + rng.normal(0.0, cluster_std, size=(n_fires, 2))
    fire_xy = np.clip(fire_xy, [0.0, 0.0], [width, height])
    radii = rng.uniform(radius[0], radius[1], size=n_fires)
    uav_xy = rng.uniform([0.0, 0.0], [width, height], size=(n_uavs, 2))
    spread = _spread(rng, spread_rate, n_fires)
    meta = {
        "generator": "clustered",
        "seed": int(seed),
        "params": {"n_clusters": n_clusters, "cluster_std": cluster_std, "speed": _j(speed),
                   "quench_rate": _j(quench_rate), "sensing_radius": _j(sensing_radius),
                   "radius": list(radius), "spread_rate": _j(spread_rate)},
    }
    return _build(
        name or f"clustered-{n_uavs}x{n_fires}-s{seed}", width, height, uav_xy,
        _per_uav(speed, n_uavs, "speed"), _per_uav(quench_rate, n_uavs, "quench_rate"),
        _per_uav(sensing_radius, n_uavs, "sensing_radius"), fire_xy, radii, spread,
        np.zeros(n_fires), meta,
    )


def popup(
    n_uavs: int,
    n_fires: int,
    seed: int = 0,
    *,
    popup_fraction: float = 0.3,
    horizon: float = 600.0,
    base: str = "uniform",
    **kwargs: Any,
) -> Instance:
    """A ``uniform`` or ``clustered`` instance where a fraction of fires ignite later.

    ``round(popup_fraction * n_fires)`` fires, chosen at random, get ignition
    times uniform in ``(0, horizon]``; the others ignite at 0.
    """
    if base not in ("uniform", "clustered"):
        raise ValueError("base must be 'uniform' or 'clustered'")
    gen: Callable[..., Instance] = uniform if base == "uniform" else clustered
    inst = gen(n_uavs, n_fires, seed, **kwargs)
    rng = np.random.default_rng([seed, 7919])
    k = int(round(popup_fraction * n_fires))
    t0 = np.zeros(n_fires)
    chosen = rng.choice(n_fires, size=k, replace=False) if k else np.array([], dtype=int)
    t0[chosen] = horizon * (1.0 - rng.uniform(0.0, 1.0, size=k))  # in (0, horizon]
    meta = dict(inst.meta)
    meta["generator"] = "popup"
    meta["params"] = dict(meta["params"], popup_fraction=popup_fraction, horizon=horizon, base=base)
    return inst.replace(
        name=kwargs.get("name") or f"popup-{n_uavs}x{n_fires}-s{seed}",
        ignition_time=np.round(t0, _DEC),
        meta=meta,
    )


def paper(
    n_fires: int,
    team: str = "heterogeneous",
    run: int = 0,
    *,
    set_seed: int = 0,
    spread_rate: float = PAPER_SPREAD_RATE,
    n_uavs: int = 5,
    width: float = 1000.0,
    height: float = 1000.0,
    sensing_radius: float = 300.0,
    radius: tuple[float, float] = (5.0, 15.0),
    speed: float | Sequence[float] | None = None,
    quench_rate: float | Sequence[float] | None = None,
    clusters: int | None = None,
    cluster_std: float = 120.0,
) -> Instance:
    """One Monte-Carlo run of the CREDS paper's study.

    Fire centres are fixed per set (``set_seed``, ``n_fires``); initial radii
    (uniform in ``radius``) and UAV start positions (uniform in the area) are
    drawn per ``run``. ``team`` is ``"homogeneous"`` (all 20 m/s, 20 m^2/s) or
    ``"heterogeneous"`` (two at 26/26, three at 16/16); ``speed`` and
    ``quench_rate`` override it (the scalability study varies them).

    Centres are uniform in the area by default. With ``clusters=k`` they
    are spatially clustered, as the seed describes its scenario: ``k``
    cluster points uniform in the area (kept ``min(2 cluster_std, 25 %)``
    from the border), each fire offset from one of them (chosen uniformly)
    by ``N(0, cluster_std^2)`` per axis, clipped to the area; still fixed per
    set. The instance name then ends in ``-c{k}s{cluster_std}``.
    """
    if team not in PAPER_TEAMS:
        raise ValueError(f"team must be one of {sorted(PAPER_TEAMS)}")
    speeds, quenches = PAPER_TEAMS[team]
    if n_uavs != 5:
        speeds = tuple(speeds[k % 5] for k in range(n_uavs))
        quenches = tuple(quenches[k % 5] for k in range(n_uavs))
    sp = _per_uav(speeds if speed is None else speed, n_uavs, "speed")
    qr = _per_uav(quenches if quench_rate is None else quench_rate, n_uavs, "quench_rate")
    centre_rng = np.random.default_rng([set_seed, n_fires, 1])
    if clusters is None:
        fire_xy = centre_rng.uniform([0.0, 0.0], [width, height], size=(n_fires, 2))
    else:
        if int(clusters) < 1 or not (math.isfinite(cluster_std) and cluster_std > 0):
            raise ValueError(f"clusters must be >= 1 and cluster_std > 0, got {clusters}, "
                             f"{cluster_std}")
        pad = min(2 * cluster_std, 0.25 * min(width, height))
        cpts = centre_rng.uniform([pad, pad], [width - pad, height - pad], size=(int(clusters), 2))
        which = centre_rng.integers(0, int(clusters), size=n_fires)
        fire_xy = np.clip(cpts[which] + centre_rng.normal(0.0, cluster_std, size=(n_fires, 2)),
                          [0.0, 0.0], [width, height])
    run_rng = np.random.default_rng([set_seed, n_fires, 2, run])
    radii = run_rng.uniform(radius[0], radius[1], size=n_fires)
    uav_xy = run_rng.uniform([0.0, 0.0], [width, height], size=(n_uavs, 2))
    meta = {
        "generator": "paper",
        "seed": int(run),
        "params": {"team": team, "n_fires": n_fires, "run": run, "set_seed": set_seed,
                   "spread_rate": spread_rate, "sensing_radius": sensing_radius,
                   "radius": list(radius), "speed": sp.tolist(), "quench_rate": qr.tolist()},
    }
    tag = "homo" if team == "homogeneous" else "hetero"
    if (speed is not None or quench_rate is not None or spread_rate != PAPER_SPREAD_RATE
            or sensing_radius != 300.0 or tuple(radius) != (5.0, 15.0)
            or (width, height) != (1000.0, 1000.0)):
        # not the paper's settings: never named like a shipped (or the study's) instance; the
        # team stays in the name, so the two teams' instances of one set and run differ
        tag = f"{tag}-custom"
    layout = ""
    if clusters is not None:
        params = dict(meta["params"])  # type: ignore[call-overload]
        params.update(clusters=int(clusters), cluster_std=float(cluster_std))
        meta["params"] = params
        layout = f"-c{int(clusters)}s{cluster_std:g}"
    return _build(
        f"paper-{tag}-{n_uavs}x{n_fires}-set{set_seed}-run{run}{layout}", width, height, uav_xy,
        sp, qr,
        np.full(n_uavs, sensing_radius), fire_xy, radii, np.full(n_fires, spread_rate),
        np.zeros(n_fires), meta,
    )


GENERATORS: dict[str, Callable[..., Instance]] = {
    "uniform": uniform,
    "clustered": clustered,
    "popup": popup,
}


def instance_seed(seed: int, k: int) -> int:
    """The seed of the ``k``-th instance of a set generated with ``seed``."""
    return int(np.random.SeedSequence([int(seed), int(k)]).generate_state(1)[0])


def generate_set(
    out_dir: str | os.PathLike[str],
    kind: str,
    count: int,
    seed: int = 0,
    **params: Any,
) -> list[Path]:
    """Write ``count`` instances and an ``index.csv`` into ``out_dir``.

    ``kind`` is ``uniform``, ``clustered``, ``popup`` (with ``n_uavs`` and
    ``n_fires`` in ``params``) or ``paper`` (with ``n_fires`` and ``team``;
    instance ``k`` is run ``k`` of the set ``seed``). The index has one row per
    instance: name, file, sizes, seed, generator and its parameters (JSON).
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths: list[Path] = []
    rows: list[dict[str, Any]] = []
    for k in range(count):
        if kind == "paper":
            p = dict(params)
            n_fires = int(p.pop("n_fires"))
            team = str(p.pop("team", "heterogeneous"))
            inst = paper(n_fires, team, run=k, set_seed=seed, **p)
            s = k
        elif kind in GENERATORS:
            p = dict(params)
            n_uavs, n_fires = int(p.pop("n_uavs")), int(p.pop("n_fires"))
            s = instance_seed(seed, k)
            inst = GENERATORS[kind](n_uavs, n_fires, s, **p)
        else:
            raise ValueError(f"unknown generator {kind!r}; choose one of uniform, clustered, popup, paper")
        path = write_instance(inst, out / f"{inst.name}.json")
        paths.append(path)
        rows.append({
            "name": inst.name,
            "file": path.name,
            "n_uavs": inst.n_uavs,
            "n_fires": inst.n_fires,
            "seed": s,
            "set_seed": seed,
            "generator": kind,
            "params": json.dumps(inst.meta.get("params", {}), sort_keys=True),
            "hash": inst.content_hash,
        })
    with open(out / "index.csv", "w", newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]) if rows else ["name"], lineterminator="\n")
        writer.writeheader()
        writer.writerows(rows)
    return paths


def _spread(rng: np.random.Generator, spread_rate: float | tuple[float, float], n: int) -> np.ndarray:
    if isinstance(spread_rate, (tuple, list)):
        return rng.uniform(float(spread_rate[0]), float(spread_rate[1]), size=n)
    return np.full(n, float(spread_rate))


def _j(x: Any) -> Any:
    return list(x) if isinstance(x, (tuple, list, np.ndarray)) else x
