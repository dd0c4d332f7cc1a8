"""The exchange planner: CREDS' plan, then synchronous rounds of agreed pairwise moves.

:func:`plan_exchange` runs the rounds (the moves and the agreement:
:mod:`creds.exchange.moves`; their scores: :mod:`creds.exchange.scoring`; the
messages: :mod:`creds.exchange.messages`); :func:`solve` is the registry's
``creds-exchange``. Both load the kernels (:func:`creds.exchange.jit.load`,
once per process) before their clocks start.
"""

from __future__ import annotations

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
    check_options,
    evaluate,
    make_result,
    objective_key,
)
from instances.objectives import Objective

from .. import comm
from .. import kernels as creds_kernels
from ..costs import AgentView, PathCost, Problem, build_problem, get_cost, schedule
from ..planner import OPTIONS as CREDS_OPTIONS
from ..planner import plan_creds
from ..planner_run import PlannerRun
from . import moves as mv
from .jit import load
from .messages import Messages
from .moves import DEFAULT_MOVES, MOVES, PairMove
from .pair_dp import PAIR_EXACT
from .scoring import Route, Scorer, scored_by, tables

if TYPE_CHECKING:  # networkx is imported only where a graph is built (as in creds.comm)
    import networkx as nx

#: Options of the exchange phase (besides those of :func:`creds.planner.plan_creds`).
EXCHANGE_OPTIONS = ("max_rounds", "moves", "pair_exact", "pair_partners")
#: Options accepted by :func:`solve`.
OPTIONS = (*CREDS_OPTIONS, *EXCHANGE_OPTIONS)
#: Default round cap. Every round that executes a move strictly improves the
#: lexicographic objective, so the loop ends anyway; the cap bounds the time.
MAX_ROUNDS = 100
#: Default number of best-scored idle neighbours a UAV ranks for the pair moves (a pair is
#: tried when each of its two UAVs ranks the other).
PAIR_PARTNERS = 2

def _adjacency(instance: Instance, graph: nx.Graph | None, comm_range: float | None,
               state: MissionState | None) -> tuple[npt.NDArray[np.bool_], str]:
    """The communication graph exactly as :func:`creds.planner.plan_creds` builds it."""
    m = instance.n_uavs
    if comm_range is not None:
        positions = instance.uav_xy if state is None else state.positions
        return (comm.adjacency(comm.range_limited(positions, float(comm_range)), m),
                f"range({float(comm_range):g} m)")
    return comm.adjacency(graph, m, instance.uav_ids), "complete" if graph is None else "custom"


def _enabled(max_rounds: int, pair_exact: int, pair_partners: int,
             moves: str | tuple[str, ...] | list[str] | None,
             creds_options: dict[str, Any]) -> frozenset[str]:
    """The move types allowed; ``ValueError`` on an invalid option value or an unknown option."""
    if isinstance(max_rounds, bool) or not isinstance(max_rounds, (int, np.integer)) \
            or max_rounds < 0:
        raise ValueError(f"max_rounds must be a non-negative integer, got {max_rounds!r}")
    if isinstance(pair_exact, bool) or not isinstance(pair_exact, (int, np.integer)) \
            or not 0 <= pair_exact <= 16:
        raise ValueError(f"pair_exact must be an integer in 0..16, got {pair_exact!r}")
    if isinstance(pair_partners, bool) or not isinstance(pair_partners, (int, np.integer)) \
            or pair_partners < 0:
        raise ValueError(f"pair_partners must be a non-negative integer, got {pair_partners!r}")
    if moves is None:
        enabled = frozenset(DEFAULT_MOVES)
    else:
        names = [x.strip() for x in moves.split(",")] if isinstance(moves, str) else list(moves)
        bad = sorted(set(names) - set(MOVES))
        if bad:
            raise ValueError(f"unknown move(s) {', '.join(map(str, bad))}; "
                             f"valid: {', '.join(MOVES)}")
        enabled = frozenset(names)
    unknown = sorted(set(creds_options) - set(CREDS_OPTIONS))
    if unknown:
        raise ValueError(f"unknown option(s) {', '.join(unknown)}; valid: {', '.join(OPTIONS)}")
    return enabled


def _feasible_prefix(prob: Problem, agent: AgentView, cost: PathCost,
                     path: list[int]) -> tuple[list[int], float]:
    """``path`` without the tasks the evaluator would skip (kept in order; normally all
    kept), and its figure."""
    s = schedule(prob, agent, cost, path)
    if s.feasible:  # every task starts in time: so does every prefix (normal case)
        return list(path), float(s.cost)
    kept: list[int] = []
    for j in path:
        if schedule(prob, agent, cost, [*kept, j]).feasible:
            kept.append(j)
    return kept, float(schedule(prob, agent, cost, kept).cost)


def _routes(agents: list[AgentView], paths: list[list[int]]) -> list[list[int]]:
    """The routes: each UAV's locked task (if any) first, then its plannable path."""
    return [([a.locked] if a.locked is not None else []) + list(p)
            for a, p in zip(agents, paths, strict=True)]


def _pair_links(cands: list[mv.Candidate], score: npt.NDArray[np.float64],
                nbrs: list[list[int]], pair_partners: int) -> list[tuple[int, int]]:
    """The linked pairs ``i < k`` that try the costlier pair moves: UAVs with no cheap move
    left that rank each other among their ``pair_partners`` best-scored idle neighbours."""
    busy = {u for c in cands for u in c[0][3]}
    sc = score.tolist()
    top: dict[int, set[int]] = {}
    for i in range(len(nbrs)):
        if i in busy:
            continue
        row = sc[i]
        ranked = sorted((-row[w], w) for w in nbrs[i] if w not in busy)
        top[i] = {w for _s, w in ranked[:pair_partners]}
    return sorted({(i, k) for i, ws in top.items() for k in ws if i < k and i in top[k]})


def _start_paths(ev: Scorer, prob: Problem, cost: PathCost,
                 plan: Plan) -> tuple[list[list[int]], list[float]]:
    """Each UAV's plannable path in ``plan`` (its locked task left out; the tasks the evaluator
    would skip dropped) and its figure."""
    paths: list[list[int]] = []
    figures: list[float] = []
    for a, r in zip(prob.agents, plan.routes, strict=True):
        p = list(r[1:]) if a.locked is not None and r and r[0] == a.locked else list(r)
        fig = ev.figure(a.i, p)  # schedule's cost (inf: infeasible), compiled
        kept, fig = (p, fig) if fig < np.inf else _feasible_prefix(prob, a, cost, p)
        paths.append(kept)
        figures.append(fig)
    return paths, figures


def _execute(chosen: list[mv.Candidate], routes: list[Route], ev: Scorer, paths: list[list[int]],
             figures: list[float], unassigned: list[int], eps: float, msgs: Messages,
             counts: dict[str, int]) -> tuple[set[int], list[list[int]], int]:
    """Execute the round's matched moves (updating ``paths``, ``figures``, ``unassigned``,
    ``msgs`` and ``counts``); returns the UAVs changed, the UAV pairs that executed a move and
    the moves rejected (re-scored no better)."""
    changed: set[int] = set()
    executed: list[list[int]] = []
    rejected = 0
    for key, kind, _res, spec in chosen:
        new = mv.apply(spec, routes)
        # each new path re-scored in full (inf if a task starts too late): the compiled
        # path_figure, the very arithmetic and figure of creds.costs.schedule
        # (test_path_figure_is_schedules_cost) without its Python overhead
        figs = {i: ev.figure(i, p) for i, p in new.items()}
        dcount = sum(len(p) - len(paths[i]) for i, p in new.items())
        dfig = sum(figures[i] - fg for i, fg in figs.items())
        if not all(fg < np.inf for fg in figs.values()) or dcount < 0 or \
                (dcount == 0 and not dfig > 0.5 * eps):
            rejected += 1  # rounding made the move no better: not executed
            continue
        before = {j for i in new for j in paths[i]}
        after = {j for p in new.values() for j in p}
        if not set(new) <= set(key[3]) or not after - before <= set(unassigned):
            rejected += 1  # never happens: a move changes only its UAVs, takes only free fires
            continue
        for j in sorted(after - before):
            unassigned.remove(j)
            msgs.claim(next(iter(new)))
        for j in sorted(before - after):
            unassigned.append(j)
        unassigned.sort()
        for i, p in new.items():
            paths[i] = p
            figures[i] = figs[i]
            changed.add(i)
        counts[kind] += 1
        if len(new) == 2:
            executed.append(sorted(new))
            msgs.accept()
    return changed, executed, rejected


def plan_exchange(
    instance: Instance,
    *,
    state: MissionState | None = None,
    observed: npt.ArrayLike | None = None,
    graph: nx.Graph | None = None,
    comm_range: float | None = None,
    max_rounds: int = MAX_ROUNDS,
    pair_exact: int = PAIR_EXACT,
    pair_partners: int = PAIR_PARTNERS,
    moves: str | tuple[str, ...] | list[str] | None = None,
    objective: str | Objective = "area",
    time_limit: float | None = None,
    record: bool = False,
    **creds_options: Any,
) -> PlannerRun:
    """CREDS, then synchronous rounds of pairwise exchange between linked UAVs.

    Parameters
    ----------
    instance
        The problem.
    state, observed, graph, comm_range
        As for :func:`creds.planner.plan_creds` (the exchange uses the same
        communication graph and observations).
    max_rounds
        Round cap (default :data:`MAX_ROUNDS`); ``0`` returns CREDS' plan.
    moves
        Move types allowed (default :data:`~creds.exchange.moves.DEFAULT_MOVES`:
        all of :data:`~creds.exchange.moves.MOVES` but ``chain``); a
        comma-separated string or a sequence.
    objective
        ``"area"`` or ``"sum_start"`` (the moves are scored with that figure)
        or ``"makespan"``, which is not additive along a path and is improved
        through the area (:func:`creds.exchange.scoring.scored_by`); any other
        objective raises :func:`instances.objectives.unsupported`.
    time_limit
        Wall-clock budget (s) for CREDS and the rounds together.
    record
        Also keep the routes after every round (``info["exchange"]["history"]``,
        starting with CREDS'; for tests and plots).
    pair_exact, pair_partners
        The exact ``pair`` move is tried on two routes holding at most
        ``pair_exact`` fires together (default :data:`PAIR_EXACT`; 0 turns it
        off), by two linked UAVs with no cheap move left that each rank the
        other among their ``pair_partners`` idle neighbours of best single-move
        score (default :data:`PAIR_PARTNERS`; the same rule for ``cross`` and
        ``chain`` on larger pairs, where enabled).
    **creds_options
        Options of :func:`creds.planner.plan_creds` (``cost``, ``rules``,
        ``w1``, ``w2``, ``max_iter``, ``bundle``, ``max_bundle``).

    Returns
    -------
    PlannerRun
        ``info`` holds CREDS' statistics under ``"creds"``, with the routes of
        CREDS' plan the rounds started from (``info["creds"]["routes"]``, fire
        indices per UAV), and the exchange's under ``"exchange"`` (``rounds``,
        ``moves`` per type, ``messages`` and ``bytes`` per kind and in total,
        ``converged``, ``trace`` = (count, figure) after each round, starting
        with CREDS', and ``pairs`` = the UAV pairs that executed a move in each
        round).

    Raises
    ------
    ValueError
        On an invalid option value or an objective the exchange does not support.
    """
    # the kernels, CREDS' for this size and the exchange's, loaded before the clock starts
    creds_kernels.prepare(instance.n_uavs * instance.n_fires)
    load()
    started = time.perf_counter()
    scored = scored_by(objective)
    enabled = _enabled(max_rounds, pair_exact, pair_partners, moves, creds_options)
    run = plan_creds(instance, graph=graph, comm_range=comm_range, state=state,
                     observed=observed, time_limit=time_limit, **creds_options)
    cost = get_cost(scored.name)
    prob = build_problem(instance, cost, state, observed)
    adj, graph_kind = _adjacency(instance, graph, comm_range, state)
    m, n = instance.n_uavs, instance.n_fires
    agents = prob.agents
    ev = Scorer(prob, scored)
    paths, figures = _start_paths(ev, prob, cost, run.plan)
    locked_ok = sum(1 for a in agents if a.locked is not None and a.locked_feasible)
    observable = np.zeros(n, dtype=bool)
    for a in agents:
        observable[a.candidates] = True
    routed = {j for p in paths for j in p}
    unassigned = sorted(j for j in np.flatnonzero(observable).tolist() if j not in routed)
    nbrs = [np.flatnonzero(adj[i]).tolist() for i in range(m)]
    msgs = Messages(adj, nbrs)

    routes: list[Route] = [None] * m  # type: ignore[list-item]
    changed = set(range(m))

    def totals() -> tuple[int, float]:
        return locked_ok + sum(len(p) for p in paths), float(sum(figures))

    trace = [totals()]
    history: list[list[list[int]]] = [_routes(agents, paths)] if record else []
    eps = 1e-9 * max(1.0, abs(trace[0][1]))
    counts = dict.fromkeys(MOVES, 0)
    pair_log: list[list[list[int]]] = []
    rejected = 0
    rounds = 0
    converged: bool = False
    time_hit = False
    reorder = "reorder" in enabled
    pair_evals = 0
    pair_cache: dict[tuple[int, int, tuple[int, ...], tuple[int, ...]], list[PairMove]] = {}
    pair_kinds = enabled & {"cross", "chain", "pair"}
    while rounds < max_rounds:
        if time_limit is not None and time.perf_counter() - started > time_limit:
            time_hit = True
            break
        rounds += 1
        ch = sorted(changed)
        for i, t in zip(ch, tables(ev, [agents[i] for i in ch], [paths[i] for i in ch], n,
                                   reorder), strict=True):
            routes[i] = t
        msgs.routes(ch, paths)
        cands, score = mv.candidates(routes, adj, unassigned, enabled, eps, m)
        if pair_kinds:
            extra: dict[tuple[int, int], list[PairMove]] = {}
            for i, k in _pair_links(cands, score, nbrs, pair_partners):
                ck = (i, k, tuple(paths[i]), tuple(paths[k]))
                if ck not in pair_cache:
                    pair_cache[ck] = mv.pair_moves(ev, routes, i, k, eps, pair_kinds,
                                                      pair_exact)
                    pair_evals += 1
                extra[(i, k)] = pair_cache[ck]
            if extra:
                cands = sorted(cands + mv.pair_candidates(extra, m), key=lambda c: c[0])
        if not cands:
            converged = True
            pair_log.append([])
            trace.append(totals())
            if record:
                history.append(_routes(agents, paths))
            break
        chosen, props = mv.match(cands, m)
        msgs.proposals(props)
        changed, executed, bad = _execute(chosen, routes, ev, paths, figures, unassigned, eps,
                                          msgs, counts)
        rejected += bad
        pair_log.append(executed)
        trace.append(totals())
        if record:
            history.append(_routes(agents, paths))
        if not changed:
            converged = True  # the only improving moves were rounding noise
            break
    exchange_info: dict[str, Any] = {
        "rounds": rounds, "max_rounds": int(max_rounds), "converged": bool(converged),
        "time_limit_hit": time_hit, "graph": graph_kind, "objective_cost": cost.name,
        "moves": counts, "rejected": rejected, "pair_evaluations": pair_evals,
        **msgs.info(),
        "trace": [[int(c), float(f)] for c, f in trace], "pairs": pair_log,
        "unassigned_observable": len(unassigned), "fallback": False,
    }
    if record:
        exchange_info["history"] = history
    info: dict[str, Any] = {
        "iterations": int(run.info.get("iterations", 0)) + rounds,
        "converged": bool(run.info.get("converged", False)) and bool(converged),
        # CREDS' consensus messages and bytes plus the exchange's (same field sizes)
        "messages": int(run.info.get("messages", 0)) + exchange_info["messages"],
        "bytes": int(run.info.get("bytes", 0)) + exchange_info["bytes"],
        "creds": {**run.info, "routes": [list(r) for r in run.plan.routes]},
        "exchange": exchange_info,
    }
    return PlannerRun(Plan(_routes(agents, paths)), info)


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
    """creds-exchange: CREDS, then decentralized pairwise moves, swaps and re-orders.

    ``options`` are :data:`OPTIONS` (those of :func:`creds.planner.plan_creds`
    and ``max_rounds``, ``moves``, ``pair_exact``, ``pair_partners``); anything
    else is a ``ValueError``, as is an objective the exchange does not support
    (:func:`creds.exchange.scoring.scored_by`). Deterministic: ``seed`` is
    accepted and unused. The plan is re-scored by the evaluator; if it were
    lexicographically worse than CREDS' plan (it never should be), CREDS'
    plan is returned and ``info["exchange"]["fallback"]`` is true.
    """
    scored_by(objective)
    check_options(options, OPTIONS)
    options, graph_name = comm.with_named_graph(options, instance.n_uavs)
    creds_kernels.prepare(instance.n_uavs * instance.n_fires)  # before the clock, as above
    load()
    started = time.perf_counter()
    run = plan_exchange(instance, state=state, observed=observed, objective=objective,
                        time_limit=time_limit, **options)
    if graph_name is not None:
        run.info["exchange"]["graph"] = run.info["creds"]["graph"] = graph_name
    plan = run.plan
    creds_plan = Plan(run.info["creds"]["routes"])
    if plan != creds_plan:
        mine = objective_key(evaluate(instance, plan, state), objective)
        theirs = objective_key(evaluate(instance, creds_plan, state), objective)
        if mine > theirs:
            plan = creds_plan
            run.info["exchange"]["fallback"] = True
    return make_result(instance, plan, "creds-exchange", Status.FEASIBLE, started=started,
                       objective=objective, info=run.info, state=state)


__all__ = ["EXCHANGE_OPTIONS", "MAX_ROUNDS", "OPTIONS", "PAIR_EXACT", "PAIR_PARTNERS",
           "plan_exchange", "solve"]
