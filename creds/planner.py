"""CREDS: REDS bundles + conflict-aware consensus, as a library function and registry methods.

:func:`plan_creds` runs the decentralized planner and returns the plan with
its run statistics; :func:`solve_creds` (registry ``creds``, DPMC cost) and
:func:`solve_baseline` (registry ``baseline``, sum of execution times) wrap it
in the shared :class:`instances.Result`, re-scored by the evaluator.

One iteration (Algorithms 1 and 2 of the paper):

1. *bundle phase* -- every UAV, from its own beliefs only, adds its best valid
   task (``bundle="single"``, the paper's Algorithm 1: one task per
   iteration) or keeps adding until no task is valid (``bundle="full"``, the
   usual CBBA bundle phase);
2. *consensus* -- one synchronous message round over the communication graph
   (:func:`creds.consensus.consensus_round`; the paper's rules on a complete
   graph, the CBBA table with timestamps otherwise);
3. *release* -- a UAV that lost a task discards it and every task it added
   after it, and resets their bids.

Converged when, in every connected component of the graph, all UAVs agree on
the winners and the winners have not changed for ``w1`` consecutive
iterations. If that has not happened after ``max_iter`` iterations (``3m`` by
default, as in the paper), *deadlock removal* runs ``w2`` further iterations
and keeps, among the assignments held at the cap and in those iterations, the
one with the fewest infeasible (unassigned) tasks; ties go to the lower total
path cost, then to the earlier iteration.

Every path a UAV holds is feasible at all times: a task is inserted only at a
position that keeps every start before its deadline, and removing tasks from a
path never delays the others (travel obeys the triangle inequality and the
quench time grows with the start time). So every fire in a returned route is
mitigated by the evaluator (except a locked task that is already too late,
which the evaluator skips).

Messages: in every iteration every UAV sends its beliefs row to each
neighbour, so ``info["messages"]`` is iterations x directed links and
``info["bytes"]`` that times :func:`creds.comm.beliefs_message_bytes` (a
header, a bid and a winner per fire, and the timestamps under the CBBA rules).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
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
from .consensus import NONE, RULES, Beliefs, better, csr
from .costs import COSTS, PathCost, Problem, build_problem, get_cost
from .planner_run import PlannerRun

if TYPE_CHECKING:
    import networkx as nx

kernels.warm_up("planner")  # loaded with numba (now, or when a large call loads it): no call pays

#: Options accepted by :func:`solve_creds` / :func:`solve_baseline` (see :func:`plan_creds`).
OPTIONS = ("cost", "graph", "comm_range", "rules", "w1", "w2", "max_iter", "bundle", "max_bundle")
BUNDLE_MODES = ("single", "full")


@dataclass
class _Snapshot:
    iteration: int
    routes: list[list[int]]
    infeasible: int
    cost: float
    conflicts_resolved: int
    bundles: list[list[int]]


def _snapshot(prob: Problem, S: kernels.KState, beliefs: Beliefs, it: int,
              n_plannable: int) -> _Snapshot:
    """The team's assignment now, with any remaining multi-claims given to the best bid."""
    m = prob.n_uavs
    bundles_now = [S.bundle[i, :S.blen[i]].tolist() for i in range(m)]
    claims: dict[int, list[int]] = {}
    for i in range(m):
        for j in bundles_now[i]:
            claims.setdefault(j, []).append(i)
    drop: dict[int, set[int]] = {}
    resolved = 0
    for j, owners in claims.items():
        if len(owners) < 2:
            continue
        resolved += 1
        best = owners[0]
        for o in owners[1:]:
            if better(beliefs.Y[o, j], o, beliefs.Y[best, j], best):
                best = o
        for o in owners:
            if o != best:
                drop.setdefault(o, set()).add(j)
    routes = []
    for i, view in enumerate(prob.agents):
        gone = drop.get(i, set())
        lock = view.locked
        route = ([lock] if lock is not None else []) + S.path[i, :S.plen[i]].tolist()
        routes.append([j for j in route if j not in gone or j == lock])
    assigned = len(claims)
    cost = float(sum(S.scost.tolist()))
    bundles = [[j for j in bundles_now[i] if j not in drop.get(i, set())] for i in range(m)]
    return _Snapshot(it, routes, n_plannable - assigned, cost, resolved, bundles)


def plan_creds(
    instance: Instance,
    *,
    cost: str | PathCost = "dpmc",
    graph: nx.Graph | None = None,
    comm_range: float | None = None,
    rules: str = "auto",
    w1: int = 2,
    w2: int | None = None,
    max_iter: int | None = None,
    bundle: str = "single",
    max_bundle: int | None = None,
    state: MissionState | None = None,
    observed: npt.ArrayLike | None = None,
    time_limit: float | None = None,
) -> PlannerRun:
    """Run CREDS (REDS + conflict-aware consensus) and return the plan and statistics.

    Parameters
    ----------
    instance
        The problem.
    cost
        ``"dpmc"`` (CREDS), ``"baseline"``, ``"area"``, ``"sum_start"`` or a
        :class:`creds.costs.PathCost`.
    graph
        Communication graph (networkx, nodes = UAV indices or ids); complete
        by default.
    comm_range
        Instead of ``graph``: UAVs within this distance (m) of each other, at
        their planning positions, communicate.
    rules
        ``"paper"`` (Algorithm 2), ``"cbba"`` (CBBA Table 1 with timestamps)
        or ``"auto"``: paper on a complete graph, cbba otherwise.
    w1
        Converged after this many consecutive iterations with agreed,
        unchanged winners.
    w2
        Deadlock-removal iterations after the cap (default ``m``).
    max_iter
        Iteration cap before deadlock removal.
        The default is ``max(3 m, 3 ceil(n / m))`` with ``n`` the fires
        some UAV may plan: the paper's ``3 m`` wherever there are at most
        ``m`` fires per UAV (all of the paper's study), and three rounds per
        fire-per-UAV beyond, since a UAV adds at most one task per round in
        ``bundle="single"`` and a cap of ``3 m`` would cut bundles short (one
        UAV with six fires would keep four). On a graph that is not complete
        the default is at least ``3 m + 6 d`` with ``d`` the graph's diameter,
        since a bid needs up to ``d`` rounds to reach every UAV.
    bundle
        ``"single"`` (one task per UAV per iteration, Algorithm 1) or ``"full"``.
    max_bundle
        Optional limit on a UAV's bundle length.
    state
        Mid-mission state: positions, ready times, done fires, locked tasks
        (each locked task stays first in its UAV's route and is not auctioned).
    observed
        ``(m, n)`` boolean mask: UAV ``i`` bids only on fires it observes.
    time_limit
        Wall-clock budget (s); when exceeded the run stops and the best
        assignment seen since the cap (or the current one) is returned.

    Raises
    ------
    ValueError
        On an invalid option value.
    """
    # the kernels for this size (numba loaded, once, for a large call) before the clock starts
    kernels.prepare(instance.n_uavs * instance.n_fires)
    started = time.perf_counter()
    cost_obj = get_cost(cost)
    m, n = instance.n_uavs, instance.n_fires
    if bundle not in BUNDLE_MODES:
        raise ValueError(f"bundle must be one of {', '.join(BUNDLE_MODES)}, got {bundle!r}")
    if rules not in (*RULES, "auto"):
        raise ValueError(f"rules must be one of auto, {', '.join(RULES)}, got {rules!r}")
    if int(w1) < 1:
        raise ValueError(f"w1 must be at least 1, got {w1!r}")
    cap = -1 if max_iter is None else int(max_iter)
    if max_iter is not None and cap < 1:
        raise ValueError(f"max_iter must be at least 1, got {max_iter!r}")
    w2 = m if w2 is None else int(w2)
    if w2 < 0:
        raise ValueError(f"w2 must be non-negative, got {w2!r}")
    if max_bundle is not None and int(max_bundle) < 1:
        raise ValueError(f"max_bundle must be at least 1, got {max_bundle!r}")
    if graph is not None and comm_range is not None:
        raise ValueError("give either graph or comm_range, not both")

    prob = build_problem(instance, cost_obj, state, observed)
    if comm_range is not None:
        positions = instance.uav_xy if state is None else state.positions
        graph_kind = f"range({float(comm_range):g} m)"
        adj = comm.adjacency(comm.range_limited(positions, float(comm_range)), m)
    else:
        graph_kind = "complete" if graph is None else "custom"
        adj = comm.adjacency(graph, m, instance.uav_ids)
    complete = comm.is_complete(adj) or m == 1
    comps = comm.components(adj)
    used_rules = rules if rules != "auto" else ("paper" if complete else "cbba")

    if prob.kind < 0:
        raise ValueError(f"plan_creds runs the compiled kernels of the built-in costs "
                         f"({', '.join(COSTS)}); a custom PathCost works with "
                         f"creds.costs.schedule and insertion_costs")
    kp = prob.kp
    S = kernels.new_state(m, n, kp.cand.shape[1])
    kernels.reset_schedules(kp, S)
    beliefs = Beliefs(m, n)
    Y, Z = beliefs.Y, beliefs.Z
    rows = beliefs.changed_rows
    Ys, Zs = np.empty_like(Y), np.empty_like(Z)
    indptr, indices = csr(adj)
    S_ts = beliefs.S
    Ss = np.empty_like(S_ts)
    comp_label = np.zeros(m, dtype=np.int64)
    for c, members in enumerate(comps):
        comp_label[list(members)] = c
    observable = np.zeros(n, dtype=bool)
    for v in prob.agents:
        observable[v.candidates] = True
    n_plannable = int(observable.sum())
    if max_iter is None:
        cap = max(3 * m, 3 * -(-n_plannable // m))
        if not complete:
            # news of a bid needs up to `diameter` rounds to cross the graph: with the
            # paper's 3m, DPMC ended in deadlock removal on 60 % of 5-UAV line graphs;
            # 3m + 6 d covers every DPMC run of benchmarks/convergence_graphs.py
            cap = max(cap, 3 * m + 6 * comm.diameter(adj))

    single = bundle == "single"
    mb = -1 if max_bundle is None else int(max_bundle)
    paper = used_rules == "paper"
    names = ("added", "conflicts", "messages_changed", "released", "assigned", "agree",
             "changed")
    rec: list[tuple[int, ...]] = []
    prev_Z = Z.copy()
    stable = 0
    converged = False
    deadlock = False
    time_hit = False
    it = 0
    snapshots: list[_Snapshot] = []
    quiet = False  # the last round changed no belief and released nothing
    rounds_skipped = 0  # rounds whose (unchanged) outcome was not recomputed
    # A skipped round (stats column 7): the beliefs are those the previous round produced
    # and left unchanged, so it (a deterministic function of them) would change nothing
    # either (the messages are still sent: a UAV cannot know that).
    while True:
        # up to the cap, when no time limit is checked between iterations, every iteration
        # runs in one kernel call; otherwise one iteration per call
        stop = cap if (time_limit is None and it < cap) else it + 1
        block = np.empty((stop - it, 8), dtype=np.int64)
        first = it
        it, stable, quiet = kernels.rounds(kp, S, Y, Z, rows, single, mb, paper, quiet, Ys, Zs,
                                           S_ts, Ss, indptr, indices, prev_Z, comp_label, n, it,
                                           stable, int(w1), stop, block)
        for r in block[:it - first].tolist():
            rec.append(tuple(r[:7]))
            rounds_skipped += r[7]
        if stable >= w1:
            converged = not deadlock
            if deadlock:
                snapshots.append(_snapshot(prob, S, beliefs, it, n_plannable))
            break
        if time_limit is not None and time.perf_counter() - started > time_limit:
            time_hit = True
            snapshots.append(_snapshot(prob, S, beliefs, it, n_plannable))
            break
        if it >= cap:
            deadlock = True
            snapshots.append(_snapshot(prob, S, beliefs, it, n_plannable))
            if it >= cap + w2:
                break
    stats: dict[str, list[int]] = {k: [int(r[q]) for r in rec] for q, k in enumerate(names)}
    links = int(adj.sum())  # directed links: one message per link and round
    msg_bytes = comm.beliefs_message_bytes(n, m, used_rules)

    if snapshots:
        chosen = min(snapshots, key=lambda s: (s.infeasible, s.cost, s.iteration))
    else:
        chosen = _snapshot(prob, S, beliefs, it, n_plannable)
    routes = chosen.routes
    info: dict[str, Any] = {
        "cost": cost_obj.name,
        "rules": used_rules,
        "graph": graph_kind,
        "components": len(comps),
        "bundle": bundle,
        "w1": int(w1),
        "w2": int(w2),
        "max_iter": int(cap),
        "iterations": int(it),
        "converged": bool(converged),
        "deadlock_removal": bool(deadlock or time_hit),
        "selected_iteration": int(chosen.iteration),
        "time_limit_hit": bool(time_hit),
        "final_conflicts_resolved": int(chosen.conflicts_resolved),
        "unassigned_observable": int(chosen.infeasible),
        "bundles": [[int(j) for j in b] for b in chosen.bundles],
        "messages": it * links,
        "bytes": it * links * msg_bytes,
        "message_bytes": int(msg_bytes),
        "rounds_not_recomputed": int(rounds_skipped),
        "stats": stats,
    }
    return PlannerRun(plan=Plan(routes), info=info)


def _registry_solve(method: str, instance: Instance, objective: str, time_limit: float | None,
                    state: MissionState | None, observed: npt.ArrayLike | None,
                    options: dict[str, Any]) -> Result:
    """Validate the options, plan, and score the plan with the shared evaluator."""
    check_objective(objective)
    check_options(options, OPTIONS)
    options, graph_name = comm.with_named_graph(options, instance.n_uavs)
    kernels.prepare(instance.n_uavs * instance.n_fires)  # before the clock: see plan_creds
    started = time.perf_counter()
    run = plan_creds(instance, state=state, observed=observed, time_limit=time_limit, **options)
    if graph_name is not None:
        run.info["graph"] = graph_name
    return make_result(instance, run.plan, method, Status.FEASIBLE, started=started,
                       objective=objective, info=run.info, state=state)


def solve_creds(
    instance: Instance,
    *,
    objective: str = "area",
    time_limit: float | None = None,
    seed: int = 0,
    state: MissionState | None = None,
    observed: npt.ArrayLike | None = None,
    **options: Any,
) -> Result:
    """The CREDS planner (DPMC cost unless ``cost=`` says otherwise), as a registry method.

    ``options`` are those of :func:`plan_creds` (:data:`OPTIONS`). The planner
    is deterministic (ties broken by UAV and fire index), so ``seed`` is
    accepted and unused; ``objective`` is recorded (CREDS optimises its path
    cost, not the objective directly).
    """
    return _registry_solve("creds", instance, objective, time_limit, state, observed, options)


def solve_baseline(
    instance: Instance,
    *,
    objective: str = "area",
    time_limit: float | None = None,
    seed: int = 0,
    state: MissionState | None = None,
    observed: npt.ArrayLike | None = None,
    **options: Any,
) -> Result:
    """The paper's baseline: CREDS with the sum-of-execution-times cost, as a registry method."""
    if options.setdefault("cost", "baseline") != "baseline":
        raise ValueError("baseline always uses cost='baseline'; use method 'creds' with cost=...")
    return _registry_solve("baseline", instance, objective, time_limit, state, observed, options)


__all__ = ["NONE", "OPTIONS", "plan_creds", "solve_baseline", "solve_creds"]
