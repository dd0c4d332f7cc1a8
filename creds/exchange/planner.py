"""The exchange planner: CREDS' plans (the starts), the rounds from each, the best kept.

:func:`plan_exchange` runs CREDS for each start (:data:`START_VARIANTS`), the
rounds from its plan (:func:`creds.exchange.rounds.exchange_rounds`: the
moves and the agreement, :mod:`creds.exchange.moves`; their scores,
:mod:`creds.exchange.scoring`; the messages, :mod:`creds.exchange.messages`)
and keeps the best result; :func:`solve` is the registry's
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
from ..costs import build_problem, get_cost
from ..planner import OPTIONS as CREDS_OPTIONS
from ..planner import plan_creds
from ..planner_run import PlannerRun
from .jit import load
from .messages import selection
from .moves import DEFAULT_MOVES, MOVES
from .pair_dp import PAIR_EXACT, Splits
from .rounds import exchange_rounds
from .scoring import Scorer, scored_by

if TYPE_CHECKING:  # networkx is imported only where a graph is built (as in creds.comm)
    import networkx as nx

#: Options of the exchange phase (besides those of :func:`creds.planner.plan_creds`).
EXCHANGE_OPTIONS = ("max_rounds", "moves", "pair_exact", "pair_partners", "starts")
#: Options accepted by :func:`solve`.
OPTIONS = (*CREDS_OPTIONS, *EXCHANGE_OPTIONS)
#: Default round cap. Every round that executes a move strictly improves the
#: lexicographic objective, so the loop ends anyway; the cap bounds the time.
MAX_ROUNDS = 100
#: Default number of best-scored idle neighbours a UAV ranks for the pair moves (a pair is
#: tried when each of its two UAVs ranks the other).
PAIR_PARTNERS = 4
#: The CREDS options of each start, in order (``starts``): CREDS as configured, then with
#: these costs and bundle modes in place of the configured ones.
START_VARIANTS: tuple[dict[str, str], ...] = (
    {}, {"cost": "area", "bundle": "full"}, {"cost": "sum_start", "bundle": "full"},
    {"cost": "baseline"})
#: Default number of starts (the first ones of :data:`START_VARIANTS`).
STARTS = 3
#: Above this many fires :func:`solve` defaults to the lighter exchange of before the
#: multi-UAV moves (:data:`LARGE_DEFAULTS`: one start, pairs of at most 10 fires, 2
#: partners, the two-UAV moves): the full default took over 10 minutes on a 50x500
#: instance, the lighter one about 2 s. Options given explicitly are kept.
LARGE_FIRES = 100
LARGE_DEFAULTS: dict[str, Any] = {"starts": 1, "pair_exact": 10, "pair_partners": 2,
                                  "moves": "insert,eject,pair,move,swap,cross,replace,reorder"}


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


def _check_starts(starts: int) -> None:
    """``ValueError`` unless ``starts`` is an integer in ``1..len(START_VARIANTS)``."""
    if isinstance(starts, bool) or not isinstance(starts, (int, np.integer)) \
            or not 1 <= starts <= len(START_VARIANTS):
        raise ValueError(f"starts must be an integer in 1..{len(START_VARIANTS)}, got {starts!r}")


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
    starts: int = STARTS,
    objective: str | Objective = "area",
    time_limit: float | None = None,
    record: bool = False,
    **creds_options: Any,
) -> PlannerRun:
    """CREDS, then synchronous rounds of exchange between linked UAVs, from each start.

    Parameters
    ----------
    instance
        The problem.
    state, observed, graph, comm_range
        As for :func:`creds.planner.plan_creds` (the exchange uses the same
        communication graph and observations).
    max_rounds
        Round cap per start (default :data:`MAX_ROUNDS`); ``0`` returns the best
        of the starts' CREDS plans.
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
        score (default :data:`PAIR_PARTNERS`; the same rule for ``tails``,
        ``cross`` and ``chain`` on larger pairs, where enabled); ``pair_exact``
        also bounds the ``tails`` and ``pair_insert`` programmes.
    starts
        On a connected graph, the rounds run from this many CREDS plans (the
        first ones of :data:`START_VARIANTS`, default :data:`STARTS`) and the
        lexicographically best result is kept (ties to the earlier start);
        on a graph of several components, from the first only.
    **creds_options
        Options of :func:`creds.planner.plan_creds` (``cost``, ``rules``,
        ``w1``, ``w2``, ``max_iter``, ``bundle``, ``max_bundle``).

    Returns
    -------
    PlannerRun
        ``info`` holds, for the start kept, CREDS' statistics under ``"creds"``,
        with the routes of CREDS' plan the rounds started from
        (``info["creds"]["routes"]``, fire indices per UAV), and the exchange's
        under ``"exchange"`` (``start``, ``rounds``, ``moves`` per type,
        ``messages`` and ``bytes`` per kind and in total, ``converged``,
        ``trace`` = (count, figure) after each round, starting with CREDS',
        ``pairs`` = the UAV pairs that executed a move in each round and
        ``chains`` = the links of each move of three UAVs executed in each
        round); ``"starts"``, per start, its options, result, rounds,
        iterations, messages and bytes (CREDS' and the exchange's), and
        ``"selection"`` the messages that pick the best start. The top-level
        ``iterations``, ``messages`` and ``bytes`` sum the starts and the
        selection.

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
    _check_starts(starts)
    cost = get_cost(scored.name)
    prob = build_problem(instance, cost, state, observed)
    adj, graph_kind = _adjacency(instance, graph, comm_range, state)
    ev = Scorer(prob, scored)
    n_starts = starts if len(comm.components(adj)) <= 1 else 1
    best: tuple[tuple[int, float], list[list[int]], dict[str, Any], PlannerRun, int] | None = None
    summary: list[dict[str, Any]] = []
    splits = Splits()  # the pair programmes, shared by the starts
    for s in range(n_starts):
        left = None if time_limit is None else time_limit - (time.perf_counter() - started)
        if s and left is not None and left <= 0:
            break  # the budget is spent: the starts run so far
        opts = {**creds_options, **START_VARIANTS[s]}
        run = plan_creds(instance, graph=graph, comm_range=comm_range, state=state,
                         observed=observed, time_limit=left if s else time_limit, **opts)
        routes, ex = exchange_rounds(ev, prob, cost, run.plan, adj, enabled,
                                     max_rounds=max_rounds, pair_exact=pair_exact,
                                     pair_partners=pair_partners, time_limit=time_limit,
                                     started=started, record=record, splits=splits)
        count, fig = ex["trace"][-1]
        summary.append({"creds_options": START_VARIANTS[s], "mitigated": int(count),
                        "figure": float(fig), "rounds": ex["rounds"],
                        "iterations": int(run.info.get("iterations", 0)) + ex["rounds"],
                        "converged": bool(run.info.get("converged", False))
                        and bool(ex["converged"]),
                        # CREDS' consensus messages and bytes plus the exchange's
                        "messages": int(run.info.get("messages", 0)) + ex["messages"],
                        "bytes": int(run.info.get("bytes", 0)) + ex["bytes"]})
        key = (-int(count), float(fig))
        if best is None or key < best[0]:  # ties to the earlier start
            best = (key, routes, ex, run, s)
    assert best is not None
    _key, routes, ex, run, chosen = best
    ex["graph"] = graph_kind
    ex["start"] = chosen
    sel = selection(adj, len(summary))
    info: dict[str, Any] = {
        "iterations": sum(x["iterations"] for x in summary) + sel["rounds"],
        "converged": all(x["converged"] for x in summary),
        "messages": sum(x["messages"] for x in summary) + sel["messages"],
        "bytes": sum(x["bytes"] for x in summary) + sel["bytes"],
        "creds": {**run.info, "routes": [list(r) for r in run.plan.routes]},
        "exchange": ex,
        "starts": summary,
        "selection": sel,
    }
    return PlannerRun(Plan(routes), info)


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
    """creds-exchange: CREDS, then decentralized moves between linked UAVs, from each start.

    ``options`` are :data:`OPTIONS` (those of :func:`creds.planner.plan_creds`
    and ``max_rounds``, ``moves``, ``pair_exact``, ``pair_partners``,
    ``starts``); anything else is a ``ValueError``, as is an objective the
    exchange does not support (:func:`creds.exchange.scoring.scored_by`).
    Deterministic: ``seed`` is accepted and unused. The plan is re-scored by
    the evaluator; if it were lexicographically worse than the CREDS plan its
    rounds started from (it never should be), that plan is returned and
    ``info["exchange"]["fallback"]`` is true.
    """
    scored_by(objective)
    check_options(options, OPTIONS)
    options, graph_name = comm.with_named_graph(options, instance.n_uavs)
    creds_kernels.prepare(instance.n_uavs * instance.n_fires)  # before the clock, as above
    load()
    started = time.perf_counter()
    if instance.n_fires > LARGE_FIRES:
        options = {**LARGE_DEFAULTS, **options}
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


__all__ = ["EXCHANGE_OPTIONS", "LARGE_DEFAULTS", "LARGE_FIRES", "MAX_ROUNDS", "OPTIONS",
           "PAIR_EXACT", "PAIR_PARTNERS", "STARTS", "START_VARIANTS", "plan_exchange", "solve"]
