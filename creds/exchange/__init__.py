"""creds-exchange: CREDS' plan, then rounds of decentralized pairwise improvement.

:func:`plan_exchange` starts from the plan of :func:`creds.planner.plan_creds`
(same graph, observations and mission state) and runs synchronous *rounds*
over the same communication graph. In a round every UAV evaluates the moves
that touch its own route and at most **one** neighbour's: ``insert``,
``eject``, ``pair`` (the exact re-optimisation of two routes holding at most
``pair_exact`` fires together, default 10), ``move``, ``swap``, ``cross``,
``chain`` (off by default), ``replace`` and ``reorder``
(:mod:`creds.exchange.moves`). A move is executed only if every UAV it
involves agrees (a locally dominant matching by gain).

**Scoring.** The moves are scored by the exchange's own compiled kernels
(:mod:`creds.exchange.kernels`: the figure of a path, each route's removal
savings and insertion tables, the multi-fire moves; :mod:`creds.exchange.pair_dp`:
the ``pair`` programme), which follow the timing, radius and quench rules of
:mod:`instances.physics`, compiled from those very functions, on the figure of
:class:`creds.costs.AreaCost` (``objective="area"``, and ``"makespan"``, which
is improved through the area) or :class:`creds.costs.SumStartCost`
(``"sum_start"``), with the planner's feasibility margin ``FEAS_TOL``
(:mod:`creds.exchange.scoring`). The objective is lexicographic: fires saved
first, then the figure. Every executed move is re-scored in full
(:meth:`creds.exchange.scoring.Scorer.figure`: the figure of
:func:`creds.costs.schedule`, bit for bit).

**Which pairs.** Only UAVs linked in the graph exchange; moves between UAVs
that are not linked are left out (no multi-hop relaying). Under partial
observability a UAV receives only fires it observes (its candidates); locked
tasks (``state.locked``) stay first in their route and are never moved; done
fires are never planned.

**Guarantees** (tested in ``tests/creds/test_exchange.py``): conflict-free after
every round (each fire in at most one route); every routed fire stays
feasible (every executed move is re-scored in full and kept only if feasible
and strictly improving, otherwise reverted); the lexicographic objective
strictly improves in every round that executes a move and never gets worse;
at most ``max_rounds`` rounds (default :data:`MAX_ROUNDS`); deterministic (ties
by move type, then UAV index, then fire index). The registry result is
re-scored by the evaluator; if it were ever lexicographically worse than
CREDS' plan, CREDS' plan is returned (``info["exchange"]["fallback"]``).

**Messages** (``info["exchange"]``, per round and kind: ``route``, ``offer``,
``proposal``, ``accept``, ``claim``; sizes in bytes with the field sizes of
:mod:`creds.comm`): :mod:`creds.exchange.messages`.

Modules: :mod:`~creds.exchange.planner` (the rounds, :func:`solve`),
:mod:`~creds.exchange.moves` (candidate scan, pair moves, matching),
:mod:`~creds.exchange.scoring` (route scoring), :mod:`~creds.exchange.kernels`
(path-score and move-table kernels), :mod:`~creds.exchange.pair_dp` (the pair
subset programme), :mod:`~creds.exchange.messages` (message accounting) and
:mod:`~creds.exchange.jit` (compilation on first use: importing the package
compiles and plans nothing).
"""

from .jit import load as load_kernels
from .moves import DEFAULT_MOVES, MOVES
from .pair_dp import PAIR_EXACT
from .planner import (
    EXCHANGE_OPTIONS,
    MAX_ROUNDS,
    OPTIONS,
    PAIR_PARTNERS,
    START_VARIANTS,
    STARTS,
    plan_exchange,
    solve,
)

__all__ = ["DEFAULT_MOVES", "EXCHANGE_OPTIONS", "MAX_ROUNDS", "MOVES", "OPTIONS", "PAIR_EXACT",
           "PAIR_PARTNERS", "STARTS", "START_VARIANTS", "load_kernels", "plan_exchange",
           "solve"]
