"""creds-exchange: CREDS' plan, then rounds of decentralized improvement between linked UAVs.

:func:`plan_exchange` starts from the plan of :func:`creds.planner.plan_creds`
(same graph, observations and mission state) and runs synchronous *rounds*
over the same communication graph. In a round every UAV evaluates the moves
that touch its own route and at most **one** neighbour's: ``insert``,
``eject``, ``pair_insert`` (an unassigned fire taken by the exact
re-optimisation of two routes), ``pair`` (the exact re-optimisation of two
routes holding at most ``pair_exact`` fires together, default 12), ``move``,
``swap``, ``cross``, ``chain`` (off by default), ``replace`` and ``reorder``;
and the moves over **two links** (three UAVs, each fire handed to a linked
UAV): ``eject_chain``, ``relay`` and ``cycle``, and ``pair_insert`` when it
hands one fire on (:mod:`creds.exchange.moves`). A move is executed only if
every UAV it involves agrees (a locally dominant matching by gain).

**Starts.** On a connected graph the rounds run from ``starts`` plans of
CREDS (default 3: CREDS as configured, then with the area cost and full
bundles, then the sum-of-starts cost and full bundles:
:data:`~creds.exchange.planner.START_VARIANTS`), and the team keeps the
lexicographically best result (each UAV floods its route's count and figure
per start: :func:`creds.exchange.messages.selection`). On a graph of several
components only the first start runs.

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

**Which pairs.** Every hand-over of a fire is between two UAVs linked in the
graph (a move of three UAVs hands fires over two links, ``i`` to ``k`` and
``k`` to ``l``, or round a triangle); UAVs that are not linked never hand a
fire to each other. Under partial
observability a UAV receives only fires it observes (its candidates); locked
tasks (``state.locked``) stay first in their route and are never moved; done
fires are never planned.

**Guarantees** (tested in ``tests/creds/test_exchange.py``), for the rounds
of every start: conflict-free after every round (each fire in at most one
route); every routed fire stays feasible (every executed move is re-scored
in full and kept only if feasible and strictly improving, otherwise
reverted); the lexicographic objective strictly improves in every round
that executes a move and never gets worse; every move runs over links of
the graph and no UAV is in two moves of a round; at most ``max_rounds``
rounds per start (default :data:`MAX_ROUNDS`); deterministic (ties by move
type, then UAV index, then fire index; between starts, to the earlier). The
plan kept is never worse than the first start's, hence than CREDS' as
configured. The registry result is re-scored by the evaluator; if it were
ever lexicographically worse than the CREDS plan its rounds started from,
that plan is returned (``info["exchange"]["fallback"]``).

**Messages** (``info["exchange"]``, per round and kind: ``route``, ``offer``,
``relay``, ``proposal``, ``accept``, ``claim``; sizes in bytes with the field
sizes of :mod:`creds.comm`; ``info["starts"]`` per start and
``info["selection"]``): :mod:`creds.exchange.messages`.

Modules: :mod:`~creds.exchange.planner` (the starts, :func:`solve`),
:mod:`~creds.exchange.rounds` (the rounds from one start),
:mod:`~creds.exchange.moves` (candidate scan, pair moves, matching),
:mod:`~creds.exchange.chains` (the moves over two links),
:mod:`~creds.exchange.inserts` (pair insertions),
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
