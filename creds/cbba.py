"""CBBA with a time-discounted reward: the standard decentralized peer of CREDS.

The Consensus-Based Bundle Algorithm (Choi, Brunet and How 2009) as most of
its users run it: each UAV ``i`` scores its path ``p_i`` by the
time-discounted reward

``S_i(p_i) = sum_{j in p_i} lambda^((t_start_ij - t_now) / 60) R_j``

(``lambda`` = ``discount`` per minute, ``R_j = 1``: every fire is worth the
same, and worth less the later it is started). One iteration:

1. *bundle building* -- every UAV, from its own beliefs only, repeatedly adds
   the fire of largest marginal gain ``c_ij = max_eta S_i(p_i (+)_eta j) -
   S_i(p_i)`` among those it can outbid (``c_ij > y_ij``, ties to the lower
   UAV index), inserted at its best position ``eta``; only positions where
   every start of the path stays strictly before its deadline count (the
   schedule rules of :func:`creds.costs.schedule`: travel at ``v_i``, wait for
   an ignition, quench time from the radius at the start). The bid is
   ``min(c_ij, previous bid of the bundle)`` (the bid warping of Johnson,
   Ponda, Choi and How 2010, which gives the diminishing marginal gains
   CBBA's convergence proof needs);
2. *consensus* -- one synchronous round of the CBBA table with timestamps
   over the communication graph (:func:`creds.consensus.consensus_round`,
   ``rules="cbba"``; bids are stored as ``-bid`` since the table keeps the
   lowest);
3. *release* -- a UAV that was outbid on a bundle task drops it and every
   task it added after it (resetting those later tasks' bids).

Converged when, in every connected component of the graph, all UAVs hold the
same winners and the winners have not changed for ``w1`` consecutive
iterations; otherwise the run stops at ``max_iter`` (default ``3 m + 6 d`` for
graph diameter ``d``, at least 30) and every fire held by several UAVs stays
only with the UAV its holders' beliefs name (else the highest bidder), so the
plan is conflict-free (dropping a task never delays a path).

As for CREDS: a UAV bids only on fires it observes (``observed``), locked
tasks of a :class:`~instances.MissionState` stay first in their routes and are
not auctioned, and ``info["messages"]`` counts one beliefs row per directed
link and iteration, ``info["bytes"]`` their size
(:func:`creds.comm.beliefs_message_bytes` with the timestamps of the CBBA
table).

Each UAV's path schedule and marginal gains are compiled kernels
(:mod:`creds.kernels.cbba`), recomputed only when its path changed.
"""

from __future__ import annotations

import math
import time
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from instances import (
    Instance,
    MissionState,
    Plan,
    Result,
    Status,
    check_objective,
    check_options,
    make_result,
)

from . import comm, kernels
from .consensus import NONE, Beliefs, consensus_round
from .costs import build_problem, get_cost
from .planner_run import PlannerRun

kernels.warm_up("consensus", "cbba")  # the rounds and the gains: no planning call pays for them

if TYPE_CHECKING:
    import networkx as nx

#: Options accepted by :func:`solve` (see :func:`plan_cbba`).
OPTIONS = ("graph", "comm_range", "discount", "w1", "max_iter", "max_bundle")


def _gains(kp: kernels.KProblem, i: int, path: list[int], k: float, n: int, cand: list[int],
           gain: npt.NDArray[np.float64], pos: npt.NDArray[np.int64]) -> list[tuple[int, float, int]]:
    """``(fire, gain, position)`` of UAV ``i``'s candidates with a feasible insertion, in order.

    The path's schedule and the gains are compiled kernels
    (:func:`creds.kernels.cbba_times`, :func:`creds.kernels.cbba_gains`).
    """
    L = len(path)
    arr = np.array(path, dtype=np.int64)
    before, starts = np.empty(L + 1), np.empty(max(L, 1))
    feasible = kernels.cbba_times(kp, i, arr, L, before, starts)
    assert feasible  # every held path is feasible
    skip = np.zeros(n, dtype=np.bool_)
    skip[arr] = True
    kernels.cbba_gains(kp, i, arr, L, before, starts, k, skip, gain, pos)
    K = len(cand)
    return [(j, g, e) for j, g, e in zip(cand, gain[:K].tolist(), pos[:K].tolist(), strict=True)
            if e >= 0]


def plan_cbba(
    instance: Instance,
    *,
    graph: nx.Graph | None = None,
    comm_range: float | None = None,
    discount: float = 0.9,
    w1: int = 2,
    max_iter: int | None = None,
    max_bundle: int | None = None,
    state: MissionState | None = None,
    observed: npt.ArrayLike | None = None,
    time_limit: float | None = None,
) -> PlannerRun:
    """Run CBBA with the time-discounted reward; return the plan and run statistics.

    Parameters
    ----------
    instance
        The problem.
    graph, comm_range
        Communication graph (networkx, nodes = UAV indices or ids; complete by
        default) or, instead, the range (m) within which UAVs at their
        planning positions communicate.
    discount
        ``lambda``, the reward's discount per minute, in ``(0, 1]``.
    w1
        Converged after this many consecutive iterations with agreed,
        unchanged winners.
    max_iter
        Iteration cap (default ``max(30, 3 m + 6 d)``, ``d`` the diameter).
    max_bundle
        Optional limit on a UAV's bundle length.
    state, observed
        Mid-mission state and the ``(m, n)`` mask of the fires each UAV observes.
    time_limit
        Wall-clock budget (s); when exceeded the current beliefs are used.

    Raises
    ------
    ValueError
        On an invalid option value.
    """
    started = time.perf_counter()
    if not (0.0 < float(discount) <= 1.0):
        raise ValueError(f"discount must be in (0, 1], got {discount!r}")
    if int(w1) < 1:
        raise ValueError(f"w1 must be at least 1, got {w1!r}")
    if max_iter is not None and int(max_iter) < 1:
        raise ValueError(f"max_iter must be at least 1, got {max_iter!r}")
    if max_bundle is not None and int(max_bundle) < 1:
        raise ValueError(f"max_bundle must be at least 1, got {max_bundle!r}")
    if graph is not None and comm_range is not None:
        raise ValueError("give either graph or comm_range, not both")
    m, n = instance.n_uavs, instance.n_fires
    prob = build_problem(instance, get_cost("sum_start"), state, observed)
    if comm_range is not None:
        positions = instance.uav_xy if state is None else state.positions
        graph_kind = f"range({float(comm_range):g} m)"
        adj = comm.adjacency(comm.range_limited(positions, float(comm_range)), m)
    else:
        graph_kind = "complete" if graph is None else "custom"
        adj = comm.adjacency(graph, m, instance.uav_ids)
    comps = comm.components(adj)
    label = np.zeros(m, dtype=np.int64)
    for c, members in enumerate(comps):
        label[list(members)] = c
    cap = int(max_iter) if max_iter is not None else max(30, 3 * m + 6 * comm.diameter(adj))
    mb = math.inf if max_bundle is None else int(max_bundle)
    kp = prob.kp
    k = math.log(float(discount)) / 60.0
    cands = [prob.agents[i].candidates.tolist() for i in range(m)]
    width = max(kp.cand.shape[1], 1)
    gain, pos = np.empty(width), np.empty(width, dtype=np.int64)
    beliefs = Beliefs(m, n)
    Y, Z = beliefs.Y, beliefs.Z
    bundles: list[list[int]] = [[] for _ in range(m)]  # in order of addition
    paths: list[list[int]] = [[] for _ in range(m)]
    bids: list[list[float]] = [[] for _ in range(m)]  # the bid of each bundle task (warped)
    cache: list[list[tuple[int, float, int]] | None] = [None] * m  # (fire, gain, position)
    prev_Z = Z.copy()
    stable, it = 0, 0
    converged = time_hit = False
    added_total = released_total = 0
    while True:
        it += 1
        # 1. bundle building, each UAV on its own beliefs
        for i in range(m):
            while len(bundles[i]) < mb:
                entry = cache[i]
                if entry is None:
                    entry = cache[i] = _gains(kp, i, paths[i], k, n, cands[i], gain, pos)
                cap_bid = bids[i][-1] if bids[i] else math.inf
                best_j, best_g, best_e = -1, -math.inf, -1
                Yi, Zi = Y[i], Z[i]
                for j, g, e in entry:
                    b = min(g, cap_bid)
                    if not b > 0.0:
                        continue
                    yj = -float(Yi[j]) if Yi[j] < math.inf else -math.inf
                    zj = int(Zi[j])
                    if b > yj or (b == yj and zj != NONE and i < zj):
                        if g > best_g or (g == best_g and j < best_j):
                            best_j, best_g, best_e = j, g, e
                if best_j < 0:
                    break
                b = min(best_g, cap_bid)
                paths[i].insert(best_e, best_j)
                bundles[i].append(best_j)
                bids[i].append(b)
                Y[i, best_j], Z[i, best_j] = -b, i
                cache[i] = None
                added_total += 1
        # 2. consensus over the graph
        consensus_round(beliefs, adj, it, "cbba")
        # 3. release: from the first bundle task lost, drop it and everything added after it
        for i in range(m):
            bd = bundles[i]
            lost = next((k for k, j in enumerate(bd) if Z[i, j] != i), None)
            if lost is None:
                continue
            for j in bd[lost + 1:]:
                if Z[i, j] == i:
                    Y[i, j], Z[i, j] = np.inf, NONE
            dropped = set(bd[lost:])
            released_total += len(dropped)
            bundles[i] = bd[:lost]
            bids[i] = bids[i][:lost]
            paths[i] = [j for j in paths[i] if j not in dropped]
            cache[i] = None
        agree = all(bool(np.all(Z[list(c)] == Z[c[0]])) for c in comps)
        changed = bool(np.any(Z != prev_Z))
        prev_Z = Z.copy()
        stable = stable + 1 if (agree and not changed) else 0
        if stable >= w1:
            converged = True
            break
        if time_limit is not None and time.perf_counter() - started > time_limit:
            time_hit = True
            break
        if it >= cap:
            break
    # conflict-free: a fire held by several UAVs stays with the winner of the holders' beliefs
    holders: dict[int, list[int]] = {}
    for i in range(m):
        for j in paths[i]:
            holders.setdefault(j, []).append(i)
    for j, hs in holders.items():
        if len(hs) < 2:
            continue
        named = [int(Z[i, j]) for i in hs if int(Z[i, j]) in hs]
        keep = min(named) if named else min(hs, key=lambda i: (float(Y[i, j]), i))
        for i in hs:
            if i != keep:
                paths[i] = [x for x in paths[i] if x != j]
    st = state if state is not None else MissionState.initial(instance)
    routes = []
    for i in range(m):
        lock = st.locked[i]
        routes.append(([int(lock)] if lock is not None else []) + [int(j) for j in paths[i]])
    links = int(adj.sum())
    msg_bytes = comm.beliefs_message_bytes(n, m, "cbba")
    info: dict[str, Any] = {
        "rules": "cbba",
        "score": "time-discounted reward",
        "discount": float(discount),
        "graph": graph_kind,
        "components": len(comps),
        "w1": int(w1),
        "max_iter": int(cap),
        "iterations": int(it),
        "converged": bool(converged),
        "time_limit_hit": bool(time_hit),
        "added": int(added_total),
        "released": int(released_total),
        "messages": it * links,
        "bytes": it * links * msg_bytes,
        "message_bytes": int(msg_bytes),
    }
    return PlannerRun(Plan(tuple(tuple(r) for r in routes)), info)


def solve(
    instance: Instance,
    *,
    objective: str = "area",
    time_limit: float | None = None,
    seed: int = 0,
    state: MissionState | None = None,
    observed: npt.ArrayLike | None = None,
    **options: Any,
) -> Result:
    """CBBA with a time-discounted reward, as a registry method (options of :func:`plan_cbba`).

    Deterministic (ties by UAV and fire index), so ``seed`` is unused;
    ``objective`` is recorded (CBBA maximises its own score).
    """
    check_objective(objective)
    check_options(options, OPTIONS)
    options, graph_name = comm.with_named_graph(options, instance.n_uavs)
    started = time.perf_counter()
    run = plan_cbba(instance, state=state, observed=observed, time_limit=time_limit, **options)
    if graph_name is not None:
        run.info["graph"] = graph_name
    return make_result(instance, run.plan, "cbba", Status.FEASIBLE, started=started,
                       objective=objective, info=run.info, state=state)


__all__ = ["OPTIONS", "plan_cbba", "solve"]
