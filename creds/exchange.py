"""creds-exchange: CREDS' plan, then rounds of decentralized pairwise improvement.

:func:`plan_exchange` starts from the plan of :func:`creds.planner.plan_creds`
(same graph, observations and mission state) and runs synchronous *rounds*
over the same communication graph. In a round every UAV evaluates the moves
that touch its own route and at most **one** neighbour's:

* ``move``     -- give one of its fires to a neighbour (best position there);
* ``swap``     -- exchange one of its fires with one of the neighbour's (each
  inserted at its best position in the other route);
* ``reorder``  -- re-insert one of its own fires at the best position of its
  own route (best reinsertion), or reverse a segment of it (2-opt);
* ``insert``   -- take an unassigned fire it observes (one more fire saved);
* ``replace``  -- drop one of its fires for an unassigned one (fewer area at
  the same count; the dropped fire becomes unassigned);
* ``eject``    -- take an unassigned fire and give one of its own fires to a
  neighbour to make room (one more fire saved);
* ``pair``     -- the exact re-optimisation of the two routes (every split of
  their fires and every order), only when the two routes hold at most
  ``pair_exact`` fires together (default 0: off; it only uses the two UAVs'
  data).

Every move is scored with the shared cost kernels (:func:`creds.costs.schedule`
and :func:`creds.costs.insertion_costs_batch`) on the evaluator's figure along
a path (:class:`creds.costs.AreaCost` for ``objective="area"``), with the
planner's feasibility margin ``FEAS_TOL``; the objective is lexicographic:
fires saved first, then the figure.

**Agreement.** A move is executed only if every UAV it involves agrees. Each
UAV proposes its best improving move to the partner; a move is executed when
it is the best proposal of every UAV it touches (a locally dominant matching,
repeated within the round until no free UAV has a mutual proposal). That is
the greedy matching by gain: the UAV pairs executing moves in one round are
disjoint and an unassigned fire is taken by at most one UAV, so the moves of a
round do not interact and each keeps the gain it was scored with.

**Which pairs.** Only UAVs linked in the graph exchange; moves between UAVs
that are not linked are left out (no multi-hop relaying). Under partial
observability a UAV receives only fires it observes (its candidates); locked
tasks (``state.locked``) stay first in their route and are never moved; done
fires are never planned.

**Guarantees** (tested in ``tests/creds/test_exchange.py``): conflict-free after
every round (each fire in at most one route); every routed fire stays
feasible (every executed move is re-scheduled and kept only if feasible and
strictly improving, otherwise reverted); the lexicographic objective strictly
improves in every round that executes a move and never gets worse; at most
``max_rounds`` rounds (default :data:`MAX_ROUNDS`); deterministic (ties by move
type, then UAV index, then fire index). The registry result is re-scored by the
evaluator; if it were ever lexicographically worse than CREDS' plan, CREDS'
plan is returned (``info["exchange"]["fallback"]``).

**Messages** (``info["exchange"]``, per round, sizes in bytes: an index is 4,
a float 8, a message header 8 = sender and round):

* ``route``: a UAV whose route changed (every UAV in round 1) sends its route
  and the removal saving of each task to each neighbour: ``8 + 12 L``;
* ``offer``: on every directed link with a changed endpoint, the receiver of
  a route answers with its insertion cost of each of the sender's fires into
  its own route and into its route without each of its own fires:
  ``8 + 8 L_s (1 + L_r)``;
* ``proposal``: a UAV's best pair move, to the partner (``32``: type, two
  fires, partner, count gain, figure gain), once per matching step in which
  it is free and has one;
* ``accept``: the partner's agreement to an executed pair move (``16``);
* ``claim``: a UAV taking an unassigned fire floods its claim through its
  connected component (one message per directed link of the component,
  ``16`` each), as CREDS' consensus would.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import networkx as nx
import numpy as np
import numpy.typing as npt

from instances import (
    Instance,
    MissionState,
    Plan,
    Result,
    Status,
    check_objective,
    evaluate,
    make_result,
    objective_key,
)

from . import comm
from .costs import (
    AgentView,
    AreaCost,
    PathCost,
    PathSchedule,
    Problem,
    SumStartCost,
    build_problem,
    insertion_costs_batch,
    schedule,
)
from .planner import OPTIONS as CREDS_OPTIONS
from .planner import plan_creds

#: Options of the exchange phase (besides those of :func:`creds.planner.plan_creds`).
EXCHANGE_OPTIONS = ("max_rounds", "moves", "pair_exact")
#: Options accepted by :func:`solve`.
OPTIONS = (*CREDS_OPTIONS, *EXCHANGE_OPTIONS)
#: Move types, in tie-break order.
MOVES = ("insert", "eject", "pair", "move", "swap", "replace", "reorder")
#: Default round cap. Every round that executes a move strictly improves the
#: lexicographic objective, so the loop ends anyway; the cap bounds the time.
MAX_ROUNDS = 100
#: Sizes (bytes) of message fields: index, float, header (sender + round).
IDX_BYTES, FLOAT_BYTES, HEADER_BYTES = 4, 8, 8
PROPOSAL_BYTES, ACCEPT_BYTES, CLAIM_BYTES = 32, 16, 16
#: Largest route length for which a UAV also tries every 2-opt segment reversal.
TWO_OPT_MAX = 12

_INF = math.inf


@dataclass
class _Move:
    """A candidate move: ``dcount`` more fires saved, ``gain`` less figure."""

    kind: str
    dcount: int
    gain: float
    uavs: tuple[int, ...]
    new_paths: dict[int, list[int]]
    claim: int = -1  # unassigned fire taken, -1 if none
    fires: tuple[int, ...] = ()

    def key(self) -> tuple[Any, ...]:
        return (-self.dcount, -self.gain, MOVES.index(self.kind), self.uavs, self.fires)


@dataclass
class _Route:
    """One UAV's plannable path with its cached move tables."""

    path: list[int]
    figure: float
    rem: list[float]  # rem[p]: figure saved by removing path[p]
    ins: npt.NDArray[np.float64]  # (n,) marginal cost of inserting each fire (inf if not allowed)
    eta: npt.NDArray[np.int64]  # (n,) its best position
    ins_minus: npt.NDArray[np.float64]  # (L, n): the same into path without path[p]
    eta_minus: npt.NDArray[np.int64]


    rev: tuple[float, int, int]  # best 2-opt reversal: (gain, p, q) reverses path[p:q + 1]


def _tables(prob: Problem, cost: PathCost, agents: list[AgentView],
            paths: list[list[int]], n: int, two_opt: bool) -> list[_Route]:
    """Removal savings, insertion tables and best reversal of the given UAVs' paths.

    One batched kernel call (:func:`creds.costs.insertion_costs_batch`) covers
    every path and every path-minus-one-task of the batch.
    """
    items: list[tuple[AgentView, PathSchedule, None]] = []
    scheds: list[tuple[PathSchedule, list[PathSchedule]]] = []
    for a, path in zip(agents, paths, strict=True):
        full = schedule(prob, a, cost, path)
        minus = [schedule(prob, a, cost, path[:p] + path[p + 1:]) for p in range(len(path))]
        scheds.append((full, minus))
        items.append((a, full, None))
        items.extend((a, s, None) for s in minus)
    res = insertion_costs_batch(prob, cost, items)
    out: list[_Route] = []
    k = 0
    for a, path, (full, minus) in zip(agents, paths, scheds, strict=True):
        L = len(path)
        ins = np.full((L + 1, n), _INF)
        eta = np.zeros((L + 1, n), dtype=np.int64)
        cand = a.candidates
        if len(cand):
            for row in range(L + 1):
                C, e = res[k + row]
                ins[row, cand] = C
                eta[row, cand] = e
        k += L + 1
        if L:
            idx = np.arange(L)
            own = ins[1 + idx, path].copy()  # re-inserting a removed task is allowed
            ins[:, path] = _INF  # a task already in the path cannot be inserted again
            ins[1 + idx, path] = own
        ins[~np.isfinite(ins)] = _INF  # nan from an infeasible schedule: never a move
        fig = float(full.cost)
        rem = [fig - float(s.cost) if math.isfinite(s.cost) else -_INF for s in minus]
        rev = (0.0, 0, 0)
        if two_opt and 3 <= L <= TWO_OPT_MAX:
            for p in range(L - 1):
                for q in range(p + 1, L):
                    new = path[:p] + path[p:q + 1][::-1] + path[q + 1:]
                    c = float(schedule(prob, a, cost, new).cost)
                    if fig - c > rev[0]:
                        rev = (fig - c, p, q)
        out.append(_Route(path=list(path), figure=fig, rem=rem, ins=ins[0], eta=eta[0],
                          ins_minus=ins[1:], eta_minus=eta[1:], rev=rev))
    return out


def _insert(path: list[int], pos: int, j: int) -> list[int]:
    return path[:pos] + [j] + path[pos:]


def _without(path: list[int], p: int) -> list[int]:
    return path[:p] + path[p + 1:]


# a candidate: (key, kind, resources, spec); key sorts best first
_Cand = tuple[tuple[Any, ...], str, tuple[int, ...], tuple[Any, ...]]


def _candidates(routes: list[_Route], adj: npt.NDArray[np.bool_], unassigned: list[int],
                enabled: frozenset[str], eps: float, m: int) -> list[_Cand]:
    """Every UAV's improving moves, the best one per (UAVs involved, fire claimed)."""
    uav_r: list[int] = []
    pos_r: list[int] = []
    fire_r: list[int] = []
    rem_l: list[float] = []
    for i, rt in enumerate(routes):
        for p, j in enumerate(rt.path):
            uav_r.append(i)
            pos_r.append(p)
            fire_r.append(j)
            rem_l.append(rt.rem[p])
    R = len(uav_r)
    best: dict[tuple[tuple[int, ...], int], _Cand] = {}

    def offer(dcount: int, gain: float, kind: str, uavs: tuple[int, ...], fires: tuple[int, ...],
              claim: int, spec: tuple[Any, ...]) -> None:
        key = (-dcount, -gain, MOVES.index(kind), uavs, fires)
        g = (uavs, claim)
        cur = best.get(g)
        if cur is None or key < cur[0]:
            res = uavs + ((m + claim,) if claim >= 0 else ())
            best[g] = (key, kind, res, spec)

    ins_f = np.vstack([rt.ins for rt in routes])  # (m, n)
    if R:
        ins_m = np.vstack([rt.ins_minus for rt in routes if rt.path])  # (R, n)
        ur = np.array(uav_r)
        fr = np.array(fire_r)
        rem = np.array(rem_l)
        ar = np.arange(R)
        with np.errstate(invalid="ignore"):
            if "reorder" in enabled:
                d = rem - ins_m[ar, fr]
                for r in np.flatnonzero(d > eps).tolist():
                    offer(0, float(d[r]), "reorder", (uav_r[r],), (fire_r[r],), -1, ("reloc", uav_r[r], pos_r[r]))
            if "move" in enabled:
                G = rem[:, None] - ins_f[:, fr].T  # (R, m): give fire r to UAV k
                G[~adj[ur]] = -_INF
                for r, k in np.argwhere(G > eps).tolist():
                    i = uav_r[r]
                    offer(0, float(G[r, k]), "move", (min(i, k), max(i, k)), (fire_r[r],), -1,
                          ("move", i, pos_r[r], k))
            if "swap" in enabled:
                A = ins_m[:, fr]  # A[r1, r2]: insert fire r2 into route r1 minus fire r1
                S = rem[:, None] + rem[None, :] - A - A.T
                ok = adj[ur][:, ur] & (ur[:, None] < ur[None, :])
                S[~ok] = -_INF
                for r1, r2 in np.argwhere(S > eps).tolist():
                    offer(0, float(S[r1, r2]), "swap", (uav_r[r1], uav_r[r2]),
                          (fire_r[r1], fire_r[r2]), -1, ("swap", uav_r[r1], pos_r[r1], uav_r[r2], pos_r[r2]))
    if unassigned:
        U = np.array(unassigned)
        if "insert" in enabled:
            for k, ui in np.argwhere(np.isfinite(ins_f[:, U])).tolist():
                u = unassigned[ui]
                offer(1, -float(ins_f[k, u]), "insert", (k,), (u,), u, ("ins", k, u))
        if R and ("replace" in enabled or "eject" in enabled):
            with np.errstate(invalid="ignore"):
                Ru = rem[:, None] - ins_m[:, U]  # (R, |U|): route r drops its fire, takes u
            if "replace" in enabled:
                for r, ui in np.argwhere(Ru > eps).tolist():
                    u = unassigned[ui]
                    offer(0, float(Ru[r, ui]), "replace", (uav_r[r],), (fire_r[r], u), u,
                          ("repl", uav_r[r], pos_r[r], u))
            if "eject" in enabled:
                fin = np.isfinite(Ru)
                for r, ui in np.argwhere(fin).tolist():
                    i = uav_r[r]
                    gk = Ru[r, ui] - ins_f[:, fire_r[r]]
                    gk[~adj[i]] = -_INF
                    for k in np.flatnonzero(np.isfinite(gk)).tolist():
                        u = unassigned[ui]
                        offer(1, float(gk[k]), "eject", (min(i, k), max(i, k)), (fire_r[r], u),
                              u, ("eject", i, pos_r[r], u, k))
    if "reorder" in enabled:
        for i, rt in enumerate(routes):
            g, p, q = rt.rev
            if g > eps:
                offer(0, g, "reorder", (i,), (rt.path[p], rt.path[q]), -1, ("rev", i, p, q))
    return sorted(best.values(), key=lambda c: c[0])


def _match(cands: list[_Cand], m: int) -> tuple[list[_Cand], int, int]:
    """Locally dominant matching, repeated until no free UAV has a mutual proposal.

    A candidate is executed when it is the best remaining proposal of every
    resource it uses (its UAVs, and the unassigned fire it claims). Returns the
    chosen candidates (in key order), the proposals sent (one per free UAV per
    step whose best move involves a partner) and the matching steps.
    """
    avail = cands
    used: set[int] = set()
    chosen: list[_Cand] = []
    proposals = steps = 0
    while True:
        avail = [c for c in avail if not used.intersection(c[2])]
        if not avail:
            break
        steps += 1
        top: dict[int, _Cand] = {}
        for c in avail:
            for r in c[2]:
                top.setdefault(r, c)
        # a free UAV whose best move involves a partner proposes it to that partner
        proposals += sum(1 for r, c in top.items() if r < m and len(c[0][3]) == 2)
        for c in avail:
            if all(top[r] is c for r in c[2]) and not used.intersection(c[2]):
                chosen.append(c)
                used.update(c[2])
    chosen.sort(key=lambda c: c[0])
    return chosen, proposals, steps


def _apply(spec: tuple[Any, ...], routes: list[_Route]) -> dict[int, list[int]]:
    """The new paths of the UAVs a move changes."""
    kind = spec[0]
    if kind == "reloc":
        _, i, p = spec
        rt = routes[i]
        j = rt.path[p]
        return {i: _insert(_without(rt.path, p), int(rt.eta_minus[p, j]), j)}
    if kind == "rev":
        _, i, p, q = spec
        path = routes[i].path
        return {i: path[:p] + path[p:q + 1][::-1] + path[q + 1:]}
    if kind == "move":
        _, i, p, k = spec
        j = routes[i].path[p]
        return {i: _without(routes[i].path, p), k: _insert(routes[k].path, int(routes[k].eta[j]), j)}
    if kind == "swap":
        _, i, p, k, q = spec
        ri, rk = routes[i], routes[k]
        a, b = ri.path[p], rk.path[q]
        return {i: _insert(_without(ri.path, p), int(ri.eta_minus[p, b]), b),
                k: _insert(_without(rk.path, q), int(rk.eta_minus[q, a]), a)}
    if kind == "ins":
        _, k, u = spec
        return {k: _insert(routes[k].path, int(routes[k].eta[u]), u)}
    if kind == "repl":
        _, i, p, u = spec
        ri = routes[i]
        return {i: _insert(_without(ri.path, p), int(ri.eta_minus[p, u]), u)}
    if kind == "eject":
        _, i, p, u, k = spec
        ri, rk = routes[i], routes[k]
        a = ri.path[p]
        return {i: _insert(_without(ri.path, p), int(ri.eta_minus[p, u]), u),
                k: _insert(rk.path, int(rk.eta[a]), a)}
    raise AssertionError(kind)  # pragma: no cover


def _feasible_prefix(prob: Problem, agent: AgentView, cost: PathCost, path: list[int]) -> list[int]:
    """``path`` without the tasks the evaluator would skip (kept in order; normally all kept)."""
    kept: list[int] = []
    for j in path:
        if schedule(prob, agent, cost, [*kept, j]).feasible:
            kept.append(j)
    return kept


@dataclass
class ExchangeRun:
    """The outcome of :func:`plan_exchange`: the plan, CREDS' plan and the statistics."""

    plan: Plan
    creds_plan: Plan
    info: dict[str, Any]


def _adjacency(instance: Instance, graph: nx.Graph | None, comm_range: float | None,
               state: MissionState | None) -> tuple[npt.NDArray[np.bool_], str]:
    """The communication graph exactly as :func:`creds.planner.plan_creds` builds it."""
    m = instance.n_uavs
    if comm_range is not None:
        positions = instance.uav_xy if state is None else state.positions
        return (comm.adjacency(comm.range_limited(positions, float(comm_range)), m),
                f"range({float(comm_range):g} m)")
    return comm.adjacency(graph, m, instance.uav_ids), "complete" if graph is None else "custom"


def plan_exchange(
    instance: Instance,
    *,
    state: MissionState | None = None,
    observed: npt.ArrayLike | None = None,
    graph: nx.Graph | None = None,
    comm_range: float | None = None,
    max_rounds: int = MAX_ROUNDS,
    moves: str | tuple[str, ...] | list[str] | None = None,
    objective: str = "area",
    time_limit: float | None = None,
    **creds_options: Any,
) -> ExchangeRun:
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
        Move types allowed (default: all of :data:`MOVES`); a comma-separated
        string or a sequence.
    objective
        ``"area"`` (moves scored by :class:`creds.costs.AreaCost`) or
        ``"sum_start"`` (:class:`creds.costs.SumStartCost`); ``"makespan"``,
        which is not additive along a path, is improved through the area.
    time_limit
        Wall-clock budget (s) for CREDS and the rounds together.
    **creds_options
        Options of :func:`creds.planner.plan_creds` (``cost``, ``rules``,
        ``w1``, ``w2``, ``max_iter``, ``bundle``, ``max_bundle``).

    Returns
    -------
    ExchangeRun
        ``info`` holds CREDS' statistics under ``"creds"`` and the exchange's
        under ``"exchange"`` (``rounds``, ``moves`` per type, ``messages`` and
        ``bytes`` per kind and in total, ``converged``, ``trace`` = (count,
        figure) after each round, starting with CREDS', and ``pairs`` = the UAV
        pairs that executed a move in each round).

    Raises
    ------
    ValueError
        On an invalid option value.
    """
    started = time.perf_counter()
    check_objective(objective)
    if isinstance(max_rounds, bool) or not isinstance(max_rounds, (int, np.integer)) \
            or max_rounds < 0:
        raise ValueError(f"max_rounds must be a non-negative integer, got {max_rounds!r}")
    if moves is None:
        enabled = frozenset(MOVES)
    else:
        names = [x.strip() for x in moves.split(",")] if isinstance(moves, str) else list(moves)
        bad = sorted(set(names) - set(MOVES))
        if bad:
            raise ValueError(f"unknown move(s) {', '.join(map(str, bad))}; valid: {', '.join(MOVES)}")
        enabled = frozenset(names)
    unknown = sorted(set(creds_options) - set(CREDS_OPTIONS))
    if unknown:
        raise ValueError(f"unknown option(s) {', '.join(unknown)}; valid: {', '.join(OPTIONS)}")
    run = plan_creds(instance, graph=graph, comm_range=comm_range, state=state,
                     observed=observed, time_limit=time_limit, **creds_options)
    cost: PathCost = SumStartCost() if objective == "sum_start" else AreaCost()
    prob = build_problem(instance, cost, state, observed)
    adj, graph_kind = _adjacency(instance, graph, comm_range, state)
    m, n = instance.n_uavs, instance.n_fires
    agents = prob.agents
    paths: list[list[int]] = []
    for a, r in zip(agents, run.plan.routes, strict=True):
        p = list(r[1:]) if a.locked is not None and r and r[0] == a.locked else list(r)
        paths.append(_feasible_prefix(prob, a, cost, p))
    locked_ok = sum(1 for a in agents if a.locked is not None and a.locked_feasible)
    observable = np.zeros(n, dtype=bool)
    for a in agents:
        observable[a.candidates] = True
    routed = {j for p in paths for j in p}
    unassigned = sorted(j for j in np.flatnonzero(observable).tolist() if j not in routed)
    deg = adj.sum(axis=1).astype(int).tolist()
    comps = comm.components(adj)
    comp_links = [0] * m
    for c in comps:
        links = sum(deg[i] for i in c)
        for i in c:
            comp_links[i] = links
    nbrs = [np.flatnonzero(adj[i]).tolist() for i in range(m)]

    routes: list[_Route] = [None] * m  # type: ignore[list-item]
    changed = set(range(m))
    figures = [float(schedule(prob, a, cost, p).cost) for a, p in zip(agents, paths, strict=True)]

    def totals() -> tuple[int, float]:
        return locked_ok + sum(len(p) for p in paths), float(sum(figures))

    trace = [totals()]
    eps = 1e-9 * max(1.0, abs(trace[0][1]))
    counts = dict.fromkeys(MOVES, 0)
    msg = dict.fromkeys(("route", "offer", "proposal", "accept", "claim"), 0)
    byt = dict.fromkeys(msg, 0)
    pair_log: list[list[list[int]]] = []
    rejected = 0
    rounds = 0
    converged: bool = False
    time_hit = False
    two_opt = "reorder" in enabled
    while rounds < max_rounds:
        if time_limit is not None and time.perf_counter() - started > time_limit:
            time_hit = True
            break
        rounds += 1
        ch = sorted(changed)
        for i, t in zip(ch, _tables(prob, cost, [agents[i] for i in ch], [paths[i] for i in ch],
                                    n, two_opt), strict=True):
            routes[i] = t
        for i in ch:
            msg["route"] += deg[i]
            byt["route"] += deg[i] * (HEADER_BYTES + (IDX_BYTES + FLOAT_BYTES) * len(paths[i]))
        for s in range(m):
            for r in nbrs[s]:
                if s in changed or r in changed:
                    msg["offer"] += 1
                    byt["offer"] += HEADER_BYTES + FLOAT_BYTES * len(paths[s]) * (1 + len(paths[r]))
        cands = _candidates(routes, adj, unassigned, enabled, eps, m)
        if not cands:
            converged = True
            pair_log.append([])
            trace.append(totals())
            break
        chosen, props, _steps = _match(cands, m)
        msg["proposal"] += props
        byt["proposal"] += props * PROPOSAL_BYTES
        changed = set()
        executed: list[list[int]] = []
        for key, kind, _res, spec in chosen:
            new = _apply(spec, routes)
            scheds = {i: schedule(prob, agents[i], cost, p) for i, p in new.items()}
            dcount = sum(len(p) - len(paths[i]) for i, p in new.items())
            dfig = sum(figures[i] - float(s.cost) for i, s in scheds.items())
            if not all(s.feasible for s in scheds.values()) or dcount < 0 or \
                    (dcount == 0 and not dfig > 0.5 * eps):
                rejected += 1  # rounding made the move no better: not executed
                continue
            before = {j for i in new for j in paths[i]}
            after = {j for p in new.values() for j in p}
            for j in sorted(after - before):
                unassigned.remove(j)
                msg["claim"] += comp_links[next(iter(new))]
                byt["claim"] += comp_links[next(iter(new))] * CLAIM_BYTES
            for j in sorted(before - after):
                unassigned.append(j)
            unassigned.sort()
            for i, p in new.items():
                paths[i] = p
                figures[i] = float(scheds[i].cost)
                changed.add(i)
            counts[kind if kind in MOVES else "reorder"] += 1
            if len(new) == 2:
                executed.append(sorted(new))
                msg["accept"] += 1
                byt["accept"] += ACCEPT_BYTES
            _ = key
        pair_log.append(executed)
        trace.append(totals())
        if not changed:
            converged = True  # the only improving moves were rounding noise
            break
    out_routes = [([a.locked] if a.locked is not None else []) + p
                  for a, p in zip(agents, paths, strict=True)]
    exchange_info: dict[str, Any] = {
        "rounds": rounds, "max_rounds": int(max_rounds), "converged": bool(converged),
        "time_limit_hit": time_hit, "graph": graph_kind, "objective_cost": cost.name,
        "moves": counts, "rejected": rejected,
        "messages": int(sum(msg.values())), "bytes": int(sum(byt.values())),
        "messages_by_kind": msg, "bytes_by_kind": byt,
        "trace": [[int(c), float(f)] for c, f in trace], "pairs": pair_log,
        "unassigned_observable": len(unassigned), "fallback": False,
    }
    info: dict[str, Any] = {
        "iterations": int(run.info.get("iterations", 0)) + rounds,
        "converged": bool(run.info.get("converged", False)) and bool(converged),
        "creds": run.info, "exchange": exchange_info,
    }
    return ExchangeRun(plan=Plan(out_routes), creds_plan=run.plan, info=info)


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
    and ``max_rounds``, ``moves``); anything else is a ``ValueError``.
    Deterministic: ``seed`` is accepted and unused. The plan is re-scored by
    the evaluator; if it were lexicographically worse than CREDS' plan (it
    never should be), CREDS' plan is returned and
    ``info["exchange"]["fallback"]`` is true.
    """
    check_objective(objective)
    unknown = sorted(set(options) - set(OPTIONS))
    if unknown:
        raise ValueError(f"unknown option(s) {', '.join(unknown)}; valid: {', '.join(OPTIONS)}")
    started = time.perf_counter()
    run = plan_exchange(instance, state=state, observed=observed, objective=objective,
                        time_limit=time_limit, **options)
    plan = run.plan
    if plan != run.creds_plan:
        mine = objective_key(evaluate(instance, plan, state), objective)
        theirs = objective_key(evaluate(instance, run.creds_plan, state), objective)
        if mine > theirs:
            plan = run.creds_plan
            run.info["exchange"]["fallback"] = True
    return make_result(instance, plan, "creds-exchange", Status.FEASIBLE, started=started,
                       objective=objective, info=run.info, state=state)


__all__ = ["MAX_ROUNDS", "MOVES", "OPTIONS", "ExchangeRun", "plan_exchange", "solve"]
