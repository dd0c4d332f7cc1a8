"""The rounds of the exchange from one start: agreed pairwise moves until none improves.

:func:`exchange_rounds` runs the synchronous rounds from one plan of CREDS
(the moves and the agreement: :mod:`creds.exchange.moves`; their scores:
:mod:`creds.exchange.scoring`; the messages: :mod:`creds.exchange.messages`)
and returns the final routes and the exchange's statistics.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
import numpy.typing as npt

from instances import Plan

from ..costs import AgentView, PathCost, Problem, schedule
from . import inserts as ins_mod
from . import moves as mv
from .messages import Messages
from .moves import MOVES, PairMove
from .pair_dp import Splits
from .scoring import Route, Scorer, tables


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
             counts: dict[str, int]
             ) -> tuple[set[int], list[list[int]], list[list[list[int]]], int]:
    """Execute the round's matched moves (updating ``paths``, ``figures``, ``unassigned``,
    ``msgs`` and ``counts``); returns the UAVs changed, the UAV pairs that executed a move,
    the links of the executed moves of three UAVs and the moves rejected (re-scored no
    better)."""
    changed: set[int] = set()
    executed: list[list[int]] = []
    chained: list[list[list[int]]] = []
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
        elif len(new) > 2:
            chained.append(mv.links(spec))
            for _ in range(len(new) - 1):
                msgs.accept()
    return changed, executed, chained, rejected


def exchange_rounds(ev: Scorer, prob: Problem, cost: PathCost, plan: Plan,
                    adj: npt.NDArray[np.bool_], enabled: frozenset[str], *, max_rounds: int,
                    pair_exact: int, pair_partners: int, time_limit: float | None,
                    started: float, record: bool,
                    splits: Splits) -> tuple[list[list[int]], dict[str, Any]]:
    """The rounds from CREDS' ``plan``: the final routes (locked tasks first) and the
    exchange's statistics (``info["exchange"]`` of :func:`creds.exchange.plan_exchange`,
    without ``graph``); ``splits`` keeps the pair programmes (across starts)."""
    m, n = prob.n_uavs, prob.n_fires
    agents = prob.agents
    paths, figures = _start_paths(ev, prob, cost, plan)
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
    chain_log: list[list[list[list[int]]]] = []
    rejected = 0
    rounds = 0
    converged: bool = False
    time_hit = False
    reorder = "reorder" in enabled
    pair_evals = 0
    pair_cache: dict[tuple[int, int, tuple[int, ...], tuple[int, ...]], list[PairMove]] = {}
    pair_kinds = enabled & {"cross", "chain", "pair", "tails"}
    insert_cache: dict[tuple[Any, ...], list[ins_mod.Insertion]] = {}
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
        if "eject_chain" in enabled and unassigned:
            msgs.relays(paths)
        cands, score = mv.candidates(routes, adj, unassigned, enabled, eps, m)
        if pair_kinds:
            extra: dict[tuple[int, int], list[PairMove]] = {}
            for i, k in _pair_links(cands, score, nbrs, pair_partners):
                ck = (i, k, tuple(paths[i]), tuple(paths[k]))
                if ck not in pair_cache:
                    pair_cache[ck] = mv.pair_moves(ev, routes, i, k, eps, pair_kinds,
                                                   pair_exact, splits)
                    pair_evals += 1
                extra[(i, k)] = pair_cache[ck]
            if extra:
                cands = sorted(cands + mv.pair_candidates(extra, m), key=lambda c: c[0])
        if "pair_insert" in enabled and unassigned and not cands:
            # nothing else improves: the pairs try to save one more fire (the costliest moves)
            msgs.vacancies(paths)
            ins: list[ins_mod.Insertion] = []
            for i in range(m):
                for k in nbrs[i]:
                    if i < k:
                        near = sorted({i, k, *nbrs[i], *nbrs[k]})
                        ik = (i, k, tuple(tuple(paths[w]) for w in near), tuple(unassigned))
                        if ik not in insert_cache:
                            insert_cache[ik] = ins_mod.insert_moves(
                                ev, routes, adj, i, k, unassigned, pair_exact, splits)
                            pair_evals += 1
                        ins += insert_cache[ik]
            cands = sorted(mv.insert_candidates(ins, m), key=lambda c: c[0])
        if not cands:
            converged = True
            pair_log.append([])
            chain_log.append([])
            trace.append(totals())
            if record:
                history.append(_routes(agents, paths))
            break
        chosen, props = mv.match(cands, m)
        msgs.proposals(props)
        changed, executed, chained, bad = _execute(chosen, routes, ev, paths, figures,
                                                   unassigned, eps, msgs, counts)
        rejected += bad
        pair_log.append(executed)
        chain_log.append(chained)
        trace.append(totals())
        if record:
            history.append(_routes(agents, paths))
        if not changed:
            converged = True  # the only improving moves were rounding noise
            break
    exchange_info: dict[str, Any] = {
        "rounds": rounds, "max_rounds": int(max_rounds), "converged": bool(converged),
        "time_limit_hit": time_hit, "objective_cost": cost.name,
        "moves": counts, "rejected": rejected, "pair_evaluations": pair_evals,
        **msgs.info(),
        "trace": [[int(c), float(f)] for c, f in trace], "pairs": pair_log,
        "chains": chain_log,
        "unassigned_observable": len(unassigned), "fallback": False,
    }
    if record:
        exchange_info["history"] = history
    return _routes(agents, paths), exchange_info
