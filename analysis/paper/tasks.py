"""The study's mission builders shared by its sections: the paper's planner options and the main study's missions."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from analysis.campaign import Task, make_task
from instances import generators

from .constants import (
    COMM_RANGE,
    FIRES,
    METHODS,
    MISSION,
    OBS,
    PEER,
    RANGE,
    RANGE_METHODS,
    SHARED,
    TEAMS,
)


def spread_rate_of(spread_rate: float | None) -> float:
    """The study's spread rate: ``spread_rate``, or the paper preset's when ``None``."""
    return generators.PAPER_SPREAD_RATE if spread_rate is None else spread_rate


def paper_options(n_uavs: int) -> dict[str, Any]:
    """Planner options of the paper's simulations: the iteration cap fixed at ``3 m``.

    ("The maximum limit of iterations is fixed at 3m for the simulation
    studies.") Pinned so that the study does not follow later changes of the
    planner's default cap.
    """
    return {"max_iter": 3 * int(n_uavs)}


def method_options(method: str, n_uavs: int, *, comm_range: float | None = None) -> dict[str, Any]:
    """Planner options of a study mission: the paper's cap for the REDS planners, the graph.

    CBBA keeps its own cap (:func:`creds.cbba.plan_cbba`). On the range-limited
    graph the planners get ``comm_range`` and keep their own caps too (news
    needs up to ``d`` rounds to cross a graph of diameter ``d``).
    """
    opts = {} if method == PEER else paper_options(n_uavs)
    if comm_range is not None:
        opts.pop("max_iter", None)
        opts["comm_range"] = float(comm_range)
    return opts


def study_tasks(runs: int, *, spread_rate: float | None = None, set_seed: int = 0,
                methods: Sequence[str] = METHODS, fires: Sequence[int] = FIRES,
                range_runs: int = 0, range_methods: Sequence[str] = RANGE_METHODS,
                peer_runs: int | None = None, shared_runs: int = 0) -> list[Task]:
    """Missions of the main study; group ``<team>-<FO|PO|POR|POG>-<n_fires>``.

    FO and PO (the paper's per-UAV ``D_i``) for every method, ``runs`` runs
    (PO of the methods other than the paper's two: ``peer_runs``, default
    ``runs``); with ``range_runs`` > 0 also POR (range-limited hop-by-hop
    sharing) for the ``range_methods`` (those of ``methods``), ``range_runs``
    runs; with ``shared_runs`` > 0 also POG (every detection flooded at once
    to the whole team) for the paper's two methods.
    """
    peer_runs = runs if peer_runs is None else peer_runs
    sr = spread_rate_of(spread_rate)
    tasks = []
    for team in TEAMS:
        for n in fires:
            for k in range(max(runs, range_runs, peer_runs, shared_runs)):
                inst = generators.paper(n, team, run=k, set_seed=set_seed, spread_rate=sr)
                for tag, obs in (*OBS.items(), (RANGE, "partial"), (SHARED, "partial")):
                    if tag == RANGE:
                        if k >= range_runs:
                            continue
                        ms = [m for m in methods if m in range_methods]
                    elif tag == SHARED:
                        if k >= shared_runs:
                            continue
                        ms = [m for m in methods if m in METHODS]
                    else:
                        ms = [m for m in methods
                              if k < (peer_runs if tag == "PO" and m not in METHODS else runs)]
                    cr = COMM_RANGE if tag == RANGE else None
                    for m in ms:
                        tasks.append(make_task(inst, m, kind="mission", seed=k,
                                               group=f"{team}-{tag}-{n}", observability=obs,
                                               options=method_options(m, inst.n_uavs, comm_range=cr),
                                               mission=MISSION[tag]))
    return tasks
