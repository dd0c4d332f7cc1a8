"""The golden cases: plans, iteration counts and figures that speed work must not change.

Every case is rebuilt from generator seeds, so the data file holds only the
answers. :func:`cases` yields ``(key, thunk)`` pairs; a thunk returns the
JSON-ready answer of its case. ``tests/test_golden.py`` compares every answer
with ``tests/data/golden.json.gz`` (exactly) and with
``tests/data/golden-v0.json.gz``, the answers of the numpy code before the
compiled kernels (the same plans but for a documented few). The
first file is rewritten only when a result is meant to change, by::

    .venv/bin/python -m tests.golden_cases --write

Cases: 240 generated instances from 2x5 to 20x100 (uniform with the paper's
heterogeneous team, pop-up fires, the paper's generator), each planned by
``creds`` (DPMC), ``baseline`` and ``greedy`` from the start, plus one variant
per instance in turn: a partial-observability mask, a mid-mission state (a
later clock, fires done, locked tasks, UAVs still busy), a line or
range-limited communication graph (CBBA rules), or the ``full`` bundle mode.
Every plan is scored by ``instances.evaluate``; a random plan with missed
fires is scored too. Twelve short closed-loop missions (full and partial
observability, both planners) give the mission metrics, and sixteen missions
of the paper's PO study (own detections only, ``D_i``: long OMS searches)
hold the search's compiled steps to the numpy code they replaced.
"""

from __future__ import annotations

import gzip
import json
import math
import sys
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np

DATA = Path(__file__).parent / "data" / "golden.json.gz"
#: The answers of the numpy code before the compiled kernels (see tests/test_golden.py).
DATA_V0 = Path(__file__).parent / "data" / "golden-v0.json.gz"

SIZES = ((2, 5, 40), (3, 8, 40), (5, 10, 40), (5, 25, 60), (10, 50, 40), (20, 100, 20))
TEAM = (26.0, 26.0, 16.0, 16.0, 16.0)
VARIANTS = ("po", "state", "graph", "full")
#: Missions of the paper's PO study (``sharing="none"``), recorded with the numpy OMS
#: step before its kernels (commit b04a178); not in the v0 file, which predates them.
N_MISSION_DI = 16


def _f(x: float) -> float | str:
    x = float(x)
    return x if math.isfinite(x) else repr(x)


def _figures(ev: Any) -> dict[str, Any]:
    return {k: (_f(v) if isinstance(v, float) else v) for k, v in ev.figures().items()}


def _instance(m: int, n: int, k: int) -> Any:
    from instances import generators

    team = [TEAM[i % 5] for i in range(m)]
    side = 1000.0 * math.sqrt(m / 5)
    kind = k % 3
    if kind == 0:
        return generators.uniform(m, n, 1000 + k, width=side, height=side, speed=team,
                                  quench_rate=team)
    if kind == 1:
        return generators.popup(m, n, 2000 + k, width=side, height=side, speed=team,
                                quench_rate=team, popup_fraction=0.3, horizon=300.0)
    return generators.paper(n, "homogeneous" if k % 2 else "heterogeneous", run=k,
                            set_seed=k % 4, n_uavs=m, width=side, height=side)


def _state(inst: Any, rng: np.random.Generator) -> Any:
    from instances import MissionState

    m, n = inst.n_uavs, inst.n_fires
    t = float(rng.uniform(5.0, 60.0))
    order = rng.permutation(n)
    n_done = int(rng.integers(0, max(1, n // 5) + 1))
    done = {int(j) for j in order[:n_done]}
    free = [int(j) for j in order[n_done:]]
    locked: list[int | None] = []
    for _ in range(m):
        if free and rng.random() < 0.4:
            locked.append(free.pop())
        else:
            locked.append(None)
    lo = np.array([0.0, 0.0])
    hi = np.array([inst.width, inst.height])
    pos = rng.uniform(lo, hi, size=(m, 2))
    ready = t + rng.uniform(0.0, 20.0, size=m) * (rng.random(m) < 0.5)
    return MissionState(t, pos, ready, frozenset(done), tuple(locked))


def _plan_case(inst: Any, method: str, **kw: Any) -> dict[str, Any]:
    from analysis import registry

    res = registry.get(method)(inst, **kw)
    info = res.info
    return {
        "routes": [list(map(int, r)) for r in res.plan.routes],
        "iterations": info.get("iterations", info.get("steps")),
        "converged": info.get("converged"),
        "figures": _figures(res.evaluation),
    }


def _random_plan_case(inst: Any, rng: np.random.Generator) -> dict[str, Any]:
    from instances import Plan, evaluate

    routes: list[list[int]] = [[] for _ in range(inst.n_uavs)]
    for j in rng.permutation(inst.n_fires):
        if rng.random() < 0.9:
            routes[int(rng.integers(inst.n_uavs))].append(int(j))
    ev = evaluate(inst, Plan(routes))
    return {"routes": routes, "figures": _figures(ev),
            "start": [_f(x) for x in ev.fire_start], "missed": ev.fire_missed.tolist()}


def _mission_case(k: int) -> dict[str, Any]:
    from creds.mission import simulate
    from instances import generators

    n = (10, 15, 20)[k % 3]
    inst = generators.paper(n, "heterogeneous" if k % 2 else "homogeneous", run=k, set_seed=5)
    obs = "partial" if k % 4 >= 2 else "full"
    planner = "baseline" if k % 6 == 5 else "creds"
    # recorded when "graph" was the default sharing model (it only matters under partial)
    res = simulate(inst, planner, obs, seed=k, record_trace=False, sharing="graph")
    out = res.metrics()
    return {key: (_f(v) if isinstance(v, float) else v) for key, v in out.items()}


def _mission_di_case(k: int) -> dict[str, Any]:
    """A mission of the paper's PO study: own detections only (``D_i``), long OMS searches."""
    from creds.mission import simulate
    from instances import generators

    n = (15, 20, 25)[k % 3]
    inst = generators.paper(n, "heterogeneous" if k % 2 else "homogeneous", run=k, set_seed=0)
    planner = "baseline" if k % 4 >= 2 else "creds"
    res = simulate(inst, planner, "partial", seed=k, sharing="none", record_trace=False)
    out = res.metrics()
    return {key: (_f(v) if isinstance(v, float) else v) for key, v in out.items()}


def cases() -> Iterator[tuple[str, Callable[[], dict[str, Any]]]]:
    """Every golden case as ``(key, thunk)``, in a fixed order."""
    count = 0
    for m, n, reps in SIZES:
        for k in range(reps):
            inst = _instance(m, n, k)
            base = f"{m}x{n}/{k}"
            for method in ("creds", "baseline", "greedy"):
                yield f"{base}/{method}", (lambda i=inst, me=method: _plan_case(i, me))
            variant = VARIANTS[count % len(VARIANTS)]
            rng = np.random.default_rng([m, n, k])
            if variant == "po":
                mask = rng.random((m, n)) < 0.7
                yield f"{base}/creds-po", (lambda i=inst, o=mask: _plan_case(i, "creds", observed=o))
                yield f"{base}/greedy-po", (lambda i=inst, o=mask: _plan_case(i, "greedy",
                                                                              observed=o))
            elif variant == "state":
                st = _state(inst, rng)
                for method in ("creds", "baseline", "greedy"):
                    yield f"{base}/{method}-state", (
                        lambda i=inst, s=st, me=method: _plan_case(i, me, state=s))
            elif variant == "graph":
                if k % 2:
                    import networkx as nx

                    g = nx.path_graph(m)
                    yield f"{base}/creds-line", (lambda i=inst, gg=g: _plan_case(
                        i, "creds", graph=gg))
                else:
                    r = 0.45 * inst.width
                    yield f"{base}/creds-range", (lambda i=inst, rr=r: _plan_case(
                        i, "creds", comm_range=rr))
            else:
                yield f"{base}/creds-full", (lambda i=inst: _plan_case(i, "creds", bundle="full"))
            yield f"{base}/random-plan", (lambda i=inst, g=rng: _random_plan_case(i, g))
            count += 1
    for k in range(12):
        yield f"mission/{k}", (lambda kk=k: _mission_case(kk))
    for k in range(N_MISSION_DI):
        yield f"mission-di/{k}", (lambda kk=k: _mission_di_case(kk))


def compute() -> dict[str, Any]:
    """Every case's answer, by key."""
    return {key: thunk() for key, thunk in cases()}


def load(path: Path = DATA) -> dict[str, Any]:
    """The recorded answers."""
    with gzip.open(path, "rt", encoding="utf-8") as fh:
        return json.load(fh)  # type: ignore[no-any-return]


def main(argv: list[str]) -> int:
    if argv != ["--write"]:
        print("usage: python -m tests.golden_cases --write", file=sys.stderr)
        return 2
    out = compute()
    DATA.parent.mkdir(parents=True, exist_ok=True)
    with gzip.open(DATA, "wt", encoding="utf-8") as fh:
        json.dump(out, fh, sort_keys=True, separators=(",", ":"))
    print(f"wrote {len(out)} cases to {DATA}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
