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
feasible (every executed move is re-scheduled in full, with the arithmetic of
:func:`creds.costs.schedule` compiled, and kept only if feasible and
strictly improving, otherwise reverted); the lexicographic objective strictly
improves in every round that executes a move and never gets worse; at most
``max_rounds`` rounds (default :data:`MAX_ROUNDS`); deterministic (ties by move
type, then UAV index, then fire index). The registry result is re-scored by the
evaluator; if it were ever lexicographically worse than CREDS' plan, CREDS'
plan is returned (``info["exchange"]["fallback"]``).

**Messages** (``info["exchange"]``, per round, sizes in bytes with the field
sizes of :mod:`creds.comm`: an index is 4, a float 8, a message header 8 =
sender and round; the top-level ``info["messages"]`` / ``info["bytes"]`` add
CREDS' consensus messages to the exchange's):

* ``route``: a UAV whose route changed (every UAV in round 1) sends its route
  and the removal saving of each task to each neighbour: ``8 + 12 L``;
* ``offer``: on every directed link with a changed endpoint, the receiver of
  a route answers with its insertion cost of each of the sender's fires into
  its own route and into its route without each of its own fires:
  ``8 + 8 L_s (1 + L_r)``;
* ``proposal``: a UAV's best pair move, to the partner (``40``: header, type,
  two fires, partner, count gain, figure gain), once per matching step in
  which it is free and has one;
* ``accept``: the partner's agreement to an executed pair move (``16``:
  header, proposal id, partner);
* ``claim``: a UAV taking an unassigned fire floods its claim through its
  connected component (one message per directed link of the component,
  ``16`` each: header, fire, claimer), as CREDS' consensus would.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from functools import cached_property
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
    evaluate,
    make_result,
    objective_key,
)
from instances.physics import quench_time_coef, radius_scalar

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
from .kernels import _PRUNE_WORK
from .kernels import jit_quench as _quench  # the compiled physics: imports numba
from .kernels import jit_radius as _radius
from .planner import OPTIONS as CREDS_OPTIONS
from .planner import plan_creds

if TYPE_CHECKING:  # networkx is imported only where a graph is built (as in creds.comm)
    import networkx as nx

#: Options of the exchange phase (besides those of :func:`creds.planner.plan_creds`).
EXCHANGE_OPTIONS = ("max_rounds", "moves", "pair_exact", "pair_partners")
#: Options accepted by :func:`solve`.
OPTIONS = (*CREDS_OPTIONS, *EXCHANGE_OPTIONS)
#: Move types, in tie-break order.
MOVES = ("insert", "eject", "pair", "move", "swap", "cross", "chain", "replace", "reorder")
#: Move types allowed by default: all but ``chain`` (2-3 consecutive fires to the other route of
#: a pair too large for ``pair``). It changed no area plan (lib:paper, the plan_speed instances
#: 5x25 to 20x100, random 8x40) and one sum_start plan in 200 runs, at about 3 % of a 5x25 plan's
#: time; ``moves=`` still enables it.
DEFAULT_MOVES = tuple(x for x in MOVES if x != "chain")
#: Default round cap. Every round that executes a move strictly improves the
#: lexicographic objective, so the loop ends anyway; the cap bounds the time.
MAX_ROUNDS = 100
#: Default largest number of fires two routes may hold together for the exact ``pair`` move.
PAIR_EXACT = 10
#: Default number of best-scored idle neighbours a UAV ranks for the pair moves (a pair is
#: tried when each of its two UAVs ranks the other).
PAIR_PARTNERS = 2
#: Sizes (bytes) of the exchange's messages, from the field sizes of :mod:`creds.comm`
#: (index 4, float 8, header 8): a proposal (header, type, two fires, partner, count
#: gain, figure gain), an accept (header, proposal id), a claim (header, fire).
IDX_BYTES, FLOAT_BYTES, HEADER_BYTES = comm.IDX_BYTES, comm.FLOAT_BYTES, comm.HEADER_BYTES
PROPOSAL_BYTES = HEADER_BYTES + 4 * IDX_BYTES + 2 * FLOAT_BYTES
ACCEPT_BYTES = HEADER_BYTES + 2 * IDX_BYTES
CLAIM_BYTES = HEADER_BYTES + 2 * IDX_BYTES
#: Largest route length for which a UAV also tries every 2-opt segment reversal.
TWO_OPT_MAX = 12

_INF = math.inf

try:
    from numba import njit
except ImportError:  # pragma: no cover - numba is a dependency of the kernels

    def njit(*_args: Any, **_kwargs: Any) -> Any:  # type: ignore[no-redef]
        """Without numba the pair programme runs as plain Python (slow, same result)."""
        return lambda fn: fn
#: Pareto labels kept per (subset, last fire) state of the pair programme; a state that
#: would need more replaces its worst label (then the programme is no longer exact).
KMAX = 8
#: ``best_other`` of :func:`_subset_dp` when the other UAV's exact best is not known yet.
_NO_BEST = np.empty(0)
#: Work arrays of the pair programme per (fire count, side), kept across calls and plans:
#: a fresh array of a few MiB costs its page faults on every plan. Every call resets what
#: it reads (a plan's result never depends on an earlier call).
_WORK: dict[int, tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]] = {}


def _work(f: int, side: int) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]:
    """The pair programme's work arrays for ``f`` fires and one side (one set per side: the
    parents are read after both sides ran)."""
    slot = 2 * f + side
    if slot not in _WORK:
        ns = f << f
        _WORK[slot] = (np.empty((ns, KMAX, 3)), np.zeros(ns, dtype=np.int64))
    return _WORK[slot]

@njit(cache=True)
def _subset_dp(f, d0, D, ign, r0, sp, dl, crit, coef, qv, v, t0, base,  # type: ignore[no-untyped-def]
               allowed, area, cap, rest, lo_other, base_other, best_other, lab, cnt):
    """Exact best figure per subset of ``f`` fires for one UAV of a pair (label-setting).

    States are (subset mask, last fire) with Pareto labels (start of the last fire, which
    orders them as their free time does, and figure);
    masks are processed in increasing order, a topological order of the
    subsets. Every fire must end up with this UAV or the other one, so a
    label is dropped when a fire outside its subset can be done by neither
    (this UAV cannot start it in time even next, the other not at all:
    ``lo_other = inf``), or when its figure plus a lower bound of the rest
    reaches ``cap``: the larger of ``rest[mask]`` (given per mask) and
    ``base_other`` plus, per fire left, the lesser of ``lo_other`` and its
    term if this UAV flew to it next. When the other UAV's exact best per
    subset is known (``best_other``, empty if not), a label is also dropped
    when no split of the fires left beats ``cap``: for every subset ``S`` of
    them the other UAV does (it must do those this UAV cannot start in time
    even next), the figure is at least ``best_other[S]`` plus, per fire this
    UAV keeps, its term if flown to next (a later start only grows it; the
    flight times obey the triangle inequality). Returns the best figure per
    mask (``inf`` if none), the best label per mask and the labels (their
    parents, ``lab[state, label, 2]``, rebuild the paths).
    """
    # lab: (>= f 2^f states, KMAX, 3) work array, one record per label: start of its last fire
    # (its free time is that plus the fire's quench time, computed when it is expanded), figure and
    # parent (state * KMAX + label, -1 for the origin; an integer held exactly as a float),
    # side by side so that a state's labels share a cache line; cnt: labels per state, all
    # zero on entry and on return (a state is cleared once its labels are expanded, so no
    # call pays for clearing all of them); live: states with labels per mask
    live = np.zeros(1 << f, dtype=np.int64)
    best = np.full(1 << f, np.inf)
    bref = np.full(1 << f, -1, dtype=np.int64)
    best[0] = base
    tsb = np.empty(f)
    # flight times, divided once (the same numbers as dividing in the loop)
    tt0 = np.empty(f)
    tt = np.empty((f, f))
    for a in range(f):
        tt0[a] = d0[a] / v
        for b in range(f):
            tt[a, b] = D[a, b] / v
    trm = np.empty(f)
    split = best_other.shape[0] > 0
    full = (1 << f) - 1
    sub = np.empty(1 << f)  # sum of trm over a subset of the fires left (split bound)
    low = np.zeros(1 << f, dtype=np.int64)  # index of a subset's lowest fire
    for s in range(2, 1 << f):
        low[s] = 0 if s & 1 else low[s >> 1] + 1
    for mask in range(1 << f):
        if mask and not live[mask]:
            continue
        for last in range(-1, f):
            if last < 0:
                if mask != 0:
                    continue
                nl = 1
                sid = -1
            else:
                if not (mask >> last) & 1:
                    continue
                sid = mask * f + last
                nl = cnt[sid]
                if nl == 0:
                    continue
                cnt[sid] = 0  # its labels stay readable in lab (the paths are rebuilt from it)
                for x in range(nl):
                    if lab[sid, x, 1] < best[mask]:
                        best[mask] = lab[sid, x, 1]
                        bref[mask] = sid * KMAX + x
            for x in range(nl):
                if last < 0:
                    t = t0
                    acc = base
                    par = -1
                else:
                    # a label holds its last fire's start: its free time (the same number the
                    # label's creation would have stored) computed only for expanded labels
                    t = lab[sid, x, 0]
                    t += _quench(_radius(r0[last], sp[last], ign[last], t), crit[last],
                                 coef[last], qv[last], sp[last])
                    acc = lab[sid, x, 1]
                    par = sid * KMAX + x
                lbsum = base_other
                dead = False
                ttl = tt0 if last < 0 else tt[last]
                left = full ^ mask
                while left:  # the fires outside mask
                    b = low[left]
                    left &= left - 1
                    trm[b] = np.inf
                    if allowed[b]:
                        ts = t + ttl[b]
                        if ts < ign[b]:
                            ts = ign[b]
                        if ts < dl[b]:
                            r = _radius(r0[b], sp[b], ign[b], ts)
                            tsb[b] = ts
                            trm[b] = math.pi * r * r if area else ts
                    cb = trm[b] if trm[b] < lo_other[b] else lo_other[b]
                    if cb == np.inf:
                        dead = True
                        break
                    lbsum += cb
                if dead or acc + lbsum >= cap:
                    continue
                if split and not _split_bound(f, mask, trm, best_other, cap - acc, sub,
                                              low) < cap - acc:
                    continue
                left = full ^ mask
                while left:
                    b = low[left]
                    left &= left - 1
                    if trm[b] == np.inf:
                        continue
                    nacc = acc + trm[b]
                    cb = trm[b] if trm[b] < lo_other[b] else lo_other[b]
                    m2 = mask | (1 << b)
                    if nacc + lbsum - cb >= cap or nacc + rest[m2] >= cap:
                        continue
                    # the labels of a state share their last fire b, and its free time grows
                    # with its start: the start orders them as the free time does
                    nt = tsb[b]
                    s2 = m2 * f + b
                    c = cnt[s2]
                    dom = False
                    for y in range(c):
                        if lab[s2, y, 0] <= nt and lab[s2, y, 1] <= nacc:
                            dom = True
                            break
                    if dom:
                        continue
                    w = 0
                    for y in range(c):
                        if not (nt <= lab[s2, y, 0] and nacc <= lab[s2, y, 1]):
                            if w < y:
                                lab[s2, w, 0] = lab[s2, y, 0]
                                lab[s2, w, 1] = lab[s2, y, 1]
                                lab[s2, w, 2] = lab[s2, y, 2]
                            w += 1
                    if w < KMAX:
                        lab[s2, w, 0] = nt
                        lab[s2, w, 1] = nacc
                        lab[s2, w, 2] = par
                        w += 1
                    else:  # full: replace the label with the largest figure (rare; not exact)
                        worst = 0
                        for y in range(w):
                            if lab[s2, y, 1] > lab[s2, worst, 1]:
                                worst = y
                        if nacc < lab[s2, worst, 1]:
                            lab[s2, worst, 0] = nt
                            lab[s2, worst, 1] = nacc
                            lab[s2, worst, 2] = par
                    if c == 0:
                        live[m2] += 1
                    cnt[s2] = w
    return best, bref, lab


@njit(cache=True)
def _split_bound(f, mask, trm, best_other, lim, sub, low):  # type: ignore[no-untyped-def]
    """A lower bound of what the fires outside ``mask`` add to a label of the pair programme.

    The other UAV does exactly a subset ``S`` of them (at least those with
    ``trm = inf``, which this UAV cannot start in time even next), at least
    ``best_other[S]`` (its exact best, base included); this UAV the others,
    each at least ``trm`` (its term if flown to next). Returns the least of
    these sums over ``S``, or the first one below ``lim`` (the label is kept
    anyway); ``lim = -inf`` gives the least. ``sub`` and ``low`` are work
    arrays of ``2 ** f`` entries (``low[s]``: index of the lowest fire of ``s``).
    """
    need = 0
    fin = 0
    tot = 0.0
    for b in range(f):
        if not (mask >> b) & 1:
            if trm[b] == np.inf:
                need |= 1 << b
            else:
                fin |= 1 << b
                tot += trm[b]
    least = best_other[need] + tot
    if least < lim:
        return least
    sub[0] = 0.0
    s = (0 - fin) & fin
    while s:  # the non-empty subsets of `fin`, in increasing order
        sub[s] = sub[s & (s - 1)] + trm[low[s]]
        val = best_other[s | need] + (tot - sub[s])
        if val < least:
            least = val
            if least < lim:
                return least
        s = (s - fin) & fin
    return least


@njit(cache=True)
def _nb_rest(f, lbs):  # type: ignore[no-untyped-def]
    """``rest[mask]``: the sum of ``lbs`` over the fires outside ``mask``."""
    rest = np.empty(1 << f)
    rest[0] = 0.0
    for mask in range(1, 1 << f):
        low = mask & -mask
        b = 0
        while (low >> b) != 1:
            b += 1
        rest[mask] = rest[mask ^ low] + lbs[b]
    total = rest[(1 << f) - 1]
    for mask in range(1 << f):
        rest[mask] = total - rest[mask]
    return rest


@njit(cache=True)
def _nb_gbound(f, best_other, lo):  # type: ignore[no-untyped-def]
    """``g[R]``: least of ``best_other[S] + sum(lo over R - S)`` over the subsets ``S`` of ``R``.

    A lower bound of what the fires ``R`` cost when the other UAV does some of
    them (exactly, ``best_other``) and this UAV the rest (at least ``lo`` each).
    """
    g = best_other.copy()
    for R in range(1, 1 << f):
        x = R
        b = 0
        while x:
            if x & 1:
                v = g[R ^ (1 << b)] + lo[b]
                if v < g[R]:
                    g[R] = v
            x >>= 1
            b += 1
    return g


@njit(cache=True)
def _nb_pair(K, cm, lo, t0s, bases, area, i, k, fa, cap, lab0, cnt0, lab1,  # type: ignore[no-untyped-def]
             cnt1):
    """The pair programme of UAVs ``i`` and ``k`` over the fires ``fa`` (:meth:`_Eval.pair_exact`).

    ``k`` first: a label of ``k`` is dropped when its figure, plus ``i``'s base
    and a lower bound of every fire ``k`` has not done yet, cannot beat
    ``cap``. Then ``i``, bounded by ``k``'s exact best over what ``i`` leaves
    to it: ``g[R]`` (:func:`_nb_gbound`) is the least of ``k``'s best over
    ``S`` plus ``i``'s per-fire bounds ``lo`` over ``R - S`` (``S`` within
    ``R``), so ``g[full]`` plus ``i``'s base bounds every split; if even that
    cannot beat ``cap``, ``i``'s programme cannot find a better one and is
    skipped (exact). Returns ``(mask, total, ref_i, ref_k)``: ``i``'s subset of
    the best split, its total and the best labels per subset of each side (in
    ``lab1`` for ``i``, ``lab0`` for ``k``), or ``mask = -1`` if no split beats
    ``cap``.
    """
    Dall, d0all, dlall, critall, coefall, qmall, ignall, r0all, spall, v = K
    f = len(fa)
    full = (1 << f) - 1
    D = np.empty((f, f))
    for a in range(f):
        for b in range(f):
            D[a, b] = Dall[fa[a], fa[b]]
    ign = ignall[fa]
    r0 = r0all[fa]
    sp = spall[fa]
    lo_i = lo[i][fa]
    lo_k = lo[k][fa]
    lbs = np.empty(f)
    for b in range(f):
        x = lo_i[b] if lo_i[b] < lo_k[b] else lo_k[b]
        lbs[b] = x if x < np.inf else 0.0
    none = np.empty(0, dtype=np.int64)
    rest = _nb_rest(f, lbs) + bases[i]
    bk, refk, _ = _subset_dp(f, d0all[k][fa], D, ign, r0, sp, dlall[k][fa], critall[k][fa],
                             coefall[k][fa], qmall[k][fa], v[k], t0s[k], bases[k], cm[k][fa],
                             area, cap, rest, lo_i, bases[i], _NO_BEST, lab0, cnt0)
    g = _nb_gbound(f, bk, lo_i)
    if not g[full] + bases[i] < cap:
        return -1, np.inf, none, none
    for mask in range(1 << f):
        rest[mask] = g[full - mask]
    bi, refi, _ = _subset_dp(f, d0all[i][fa], D, ign, r0, sp, dlall[i][fa], critall[i][fa],
                             coefall[i][fa], qmall[i][fa], v[i], t0s[i], bases[i], cm[i][fa],
                             area, cap, rest, lo_k, bases[k], bk, lab1, cnt1)
    best = 0
    tbest = np.inf
    for mask in range(1 << f):
        tot = bi[mask] + bk[full - mask]
        if tot < tbest:
            tbest = tot
            best = mask
    if not tbest < cap:
        return -1, np.inf, none, none
    return best, tbest, refi, refk


@njit(cache=True)
def _nb_run(K, u, t, last, acc, seq, L, area):  # type: ignore[no-untyped-def]
    """Figure after flying ``seq[:L]`` from ``last`` (free at ``t``, figure ``acc``); inf if late."""
    return _nb_runc(K, u, t, last, acc, seq, L, area, np.inf)


@njit(cache=True)
def _nb_runc(K, u, t, last, acc, seq, L, area, cap):  # type: ignore[no-untyped-def]
    """:func:`_nb_run`, also ``inf`` as soon as an area figure exceeds ``cap`` (area terms are
    non-negative: the figure can only grow); the last task's quench time is not computed (never
    read)."""
    D, d0, dl, crit, coef, qm, ign, r0, sp, v = K
    vu = v[u]
    for x in range(L):
        j = seq[x]
        d = d0[u, j] if last < 0 else D[last, j]
        ts = t + d / vu
        if ts < ign[j]:
            ts = ign[j]
        if not ts < dl[u, j]:
            return np.inf
        r = _radius(r0[j], sp[j], ign[j], ts)
        if area:
            acc += math.pi * r * r
            if acc > cap:
                return np.inf
        else:
            acc += ts
        if x + 1 < L:
            t = ts + _quench(r, crit[u, j], coef[u, j], qm[u, j], sp[j])
        last = j
    return acc


@njit(cache=True)
def _above(x, best):  # type: ignore[no-untyped-def]
    """A figure above which ``x - figure`` cannot exceed ``best`` (with a rounding margin)."""
    return (x - best) + 1e-9 * (abs(x) + abs(best))


@njit(cache=True)
def _nb_tables(K, cm, u, path, t0, base, area, ins, eta, rem, bef, accs):  # type: ignore[no-untyped-def]
    """Insertion tables of one path (the work of ``insertion_costs`` on it and on every
    path-minus-one-task), in one compiled pass.

    Row 0 is the path, row ``1 + p`` the path without ``path[p]``: ``ins[row, j]``
    is the least figure increase of inserting fire ``j`` (``inf`` if no position
    keeps the path feasible, if ``UAV u`` may not take ``j`` (``cm``) or ``j``
    is already in the row's path) and ``eta[row, j]`` its position (ties to the
    earliest). ``rem[p]`` is the figure saved by removing ``path[p]``; ``bef``
    and ``accs`` the free time and figure before each position of the path.
    """
    D, d0, dl, crit, coef, qm, ign, r0, sp, v = K
    vu = v[u]
    L = len(path)
    n = ins.shape[1]
    inpath = np.zeros(n, dtype=np.bool_)
    pos = np.full(n, -1, dtype=np.int64)  # position of a fire in the path
    for x in range(L):
        inpath[path[x]] = True
        pos[path[x]] = x
    # flight times of UAV u from every path fire to every fire (TR), from every fire to every
    # path fire (TC) and from the origin (T0), divided once per call: the same numbers the
    # loops divided before (every flight of the tables starts or ends at a path fire)
    TR = np.empty((L, n))
    TC = np.empty((n, L))
    T0 = np.empty(n)
    for b in range(n):
        T0[b] = d0[u, b] / vu
        for x in range(L):
            TR[x, b] = D[path[x], b] / vu
            TC[b, x] = D[b, path[x]] / vu
    sub = np.empty(L + 1, dtype=np.int64)
    tb = np.empty(L + 1)
    ab = np.empty(L + 1)
    sts = np.empty(L + 1)  # start of each task of the row's path
    waited = np.zeros(L + 1, dtype=np.bool_)  # it waited for its ignition
    # over the tasks from position e up to the next one that waited (where a delay may be
    # absorbed): sum of s r and s^2 (an area delayed by d grows by pi (2 s r d + s^2 d^2)),
    # number of tasks, least slack to the deadline
    sA = np.zeros(L + 2)
    sB = np.zeros(L + 2)
    sN = np.zeros(L + 2)
    slk = np.full(L + 2, np.inf)
    lat = np.full(L + 1, np.inf)
    # the positions of one insertion, ordered by their lower bound: bound, position, figure and
    # free time after the inserted fire
    plb = np.empty(L + 1)
    pe = np.empty(L + 1, dtype=np.int64)
    pacc = np.empty(L + 1)
    pt = np.empty(L + 1)
    fig_full = 0.0
    for row in range(L + 1):
        Ls = 0
        for x in range(L):
            if row == 0 or x != row - 1:
                sub[Ls] = path[x]
                Ls += 1
        # prefix states of the row's path
        t, acc, last = t0, base, -1
        tb[0] = t
        ab[0] = acc
        for x in range(Ls):
            j = sub[x]
            ts = t + (T0[j] if last < 0 else TC[last, pos[j]])
            waited[x] = ts < ign[j]
            if ts < ign[j]:
                ts = ign[j]
            if not ts < dl[u, j]:
                acc = np.inf
            r = _radius(r0[j], sp[j], ign[j], ts)
            t = ts + _quench(r, crit[u, j], coef[u, j], qm[u, j], sp[j])
            if area:
                acc += math.pi * r * r
            else:
                acc += ts
            last = j
            tb[x + 1] = t
            ab[x + 1] = acc
            sts[x] = ts
        for x in range(Ls - 1, -1, -1):
            j = sub[x]
            r = _radius(r0[j], sp[j], ign[j], sts[x])
            nxt = x + 1 < Ls and not waited[x + 1]
            sA[x] = sp[j] * r + (sA[x + 1] if nxt else 0.0)
            sB[x] = sp[j] * sp[j] + (sB[x + 1] if nxt else 0.0)
            sN[x] = 1.0 + (sN[x + 1] if nxt else 0.0)
            sl = dl[u, j] - sts[x]
            if nxt and slk[x + 1] < sl:
                sl = slk[x + 1]
            slk[x] = sl
        # lat[x]: the row's tasks x.. stay feasible iff task x starts before lat[x] (an upper
        # estimate by bisection, as creds.kernels.insertion does): an insertion that makes
        # the next task start later than that is infeasible and not propagated
        # (computed only where it saves work, as in the shared kernel)
        lat[:] = np.inf
        top = -1
        if Ls >= 2 and n * Ls > _PRUNE_WORK:
            lat[Ls - 1] = dl[u, sub[Ls - 1]]
            top = Ls - 2
        for x in range(top, -1, -1):
            j = sub[x]
            target = lat[x + 1] - TC[j, pos[sub[x + 1]]]
            lo = sts[x]
            hi = dl[u, j]
            for _ in range(40):  # hi stays an upper bound: fewer steps only prune less
                mid = 0.5 * (lo + hi)
                rm = _radius(r0[j], sp[j], ign[j], mid)
                if mid + _quench(rm, crit[u, j], coef[u, j], qm[u, j], sp[j]) < target:
                    lo = mid
                else:
                    hi = mid
            lat[x] = hi
        fig = ab[Ls]
        if row == 0:
            fig_full = fig
            bef[:L + 1] = tb[:L + 1]
            accs[:L + 1] = ab[:L + 1]
        else:
            rem[row - 1] = fig_full - fig if fig < np.inf else -np.inf
        for j in range(n):
            ins[row, j] = np.inf
            eta[row, j] = 0
            if not cm[u, j] or fig == np.inf:
                continue
            if inpath[j] and not (row > 0 and j == path[row - 1]):
                continue
            # first a lower bound of every position (best-independent); then the positions in
            # increasing order of their bound, each evaluated in full only while its bound can
            # still beat (or, earlier, tie) the best so far: the same best position (ties to the
            # earliest) as in position order, found with fewer full evaluations
            npos = 0
            for e in range(Ls + 1):
                # sub[:e] + [j] + sub[e:], evaluated from the state before position e
                t = tb[e]
                acc = ab[e]
                last = sub[e - 1] if e > 0 else -1
                # the inserted fire first
                ts = t + (T0[j] if last < 0 else TR[pos[last], j])
                if ts < ign[j]:
                    ts = ign[j]
                if not ts < dl[u, j]:
                    continue
                r = _radius(r0[j], sp[j], ign[j], ts)
                if area:
                    acc += math.pi * r * r
                else:
                    acc += ts
                lb = acc + (ab[Ls] - ab[e])  # the rest of the path only gets later
                t = ts  # at the end of the path: its free time is never read (no quench)
                if e < Ls:
                    # the next task is delayed by dd, and so is every task after it up to one
                    # that waited for its ignition: prune on its deadline slack and on the
                    # least growth of their areas (both exact bounds, with a rounding margin);
                    # first without the inserted fire's quench time (an earlier next start,
                    # rounding is monotone: what it prunes, the true start prunes too), so
                    # that a pruned position costs no quench
                    nx = sub[e]
                    tf = TC[j, pos[nx]]
                    ns = ts + tf
                    if ns > lat[e] + 1e-6:
                        continue
                    if (ign[nx] if ns < ign[nx] else ns) - sts[e] > slk[e] + 1e-9:
                        continue
                    t = ts + _quench(r, crit[u, j], coef[u, j], qm[u, j], sp[j])
                    ns = t + tf
                    if ns > lat[e] + 1e-6:
                        continue
                    if ns < ign[nx]:
                        ns = ign[nx]
                    dd = ns - sts[e]
                    if dd > 0.0:
                        if dd > slk[e] + 1e-9:
                            continue
                        if area:
                            grow = math.pi * dd * (2.0 * sA[e] + dd * sB[e])
                        else:
                            grow = dd * sN[e]
                        lg = acc + (ab[Ls] - ab[e]) + grow * (1.0 - 1e-12)
                        if lg > lb:
                            lb = lg
                # insert position e into the order by (bound, position)
                y = npos
                while y > 0 and plb[y - 1] > lb:
                    plb[y] = plb[y - 1]
                    pe[y] = pe[y - 1]
                    pacc[y] = pacc[y - 1]
                    pt[y] = pt[y - 1]
                    y -= 1
                plb[y] = lb
                pe[y] = e
                pacc[y] = acc
                pt[y] = t
                npos += 1
            best = np.inf
            be = 0
            for y in range(npos):
                e = pe[y]
                if plb[y] > best:
                    break  # every later bound is at least as large
                if plb[y] == best and e > be:
                    continue
                acc = pacc[y]
                t = pt[y]
                last = j
                ok = True
                for x in range(e, Ls):
                    jj = sub[x]
                    ts = t + (T0[jj] if last < 0 else TC[last, pos[jj]])
                    if ts < ign[jj]:
                        ts = ign[jj]
                    if not ts < dl[u, jj]:
                        ok = False
                        break
                    r = _radius(r0[jj], sp[jj], ign[jj], ts)
                    if area:
                        acc += math.pi * r * r
                    else:
                        acc += ts
                    if acc > best or (acc == best and e > be):
                        ok = False
                        break
                    if x + 1 < Ls:  # the last task's free time is never read
                        t = ts + _quench(r, crit[u, jj], coef[u, jj], qm[u, jj], sp[jj])
                    last = jj
                if ok and (acc < best or (acc == best and e < be)):
                    best = acc
                    be = e
            if best < np.inf:
                ins[row, j] = best - fig
                eta[row, j] = be
    return fig_full


@njit(cache=True)
def _nb_reorder(K, u, path, L, before, accs, area, out):  # type: ignore[no-untyped-def]
    """Best 2-opt reversal or or-opt (segment of 2-3 tasks elsewhere) of one path, into ``out``."""
    fig = accs[L]
    best = 0.0
    buf = np.empty(max(L, 1), dtype=np.int64)
    for p in range(L - 1):
        last = path[p - 1] if p > 0 else -1
        for q in range(p + 1, L):
            n = 0
            for x in range(q, p - 1, -1):
                buf[n] = path[x]
                n += 1
            for x in range(q + 1, L):
                buf[n] = path[x]
                n += 1
            g = fig - _nb_runc(K, u, before[p], last, accs[p], buf, n, area, _above(fig, best))
            if g > best:
                best = g
                out[:p] = path[:p]
                out[p:L] = buf[:n]
    new = np.empty(max(L, 1), dtype=np.int64)
    for c in (2, 3):
        for p in range(L - c + 1):
            for e in range(L - c + 1):
                if e == p:
                    continue
                # new = rest[:e] + seg + rest[e:], rest = path without path[p:p + c]
                n = 0
                r = 0  # index into rest
                for x in range(L - c + 1):
                    if x == e:
                        for y in range(c):
                            new[n] = path[p + y]
                            n += 1
                    if x < L - c:
                        new[n] = path[r if r < p else r + c]
                        n += 1
                        r += 1
                f0 = min(e, p)
                last = path[f0 - 1] if f0 > 0 else -1
                g = fig - _nb_runc(K, u, before[f0], last, accs[f0], new[f0:], L - f0, area,
                                   _above(fig, best))
                if g > best:
                    best = g
                    out[:L] = new[:L]
    return best


@njit(cache=True)
def _nb_cross(K, cm, i, k, Pi, bi, ai, Pk, bk, ak, area, eps):  # type: ignore[no-untyped-def]
    """Best exchange of route tails: ``Pi[:p] + Pk[q:]`` and ``Pk[:q] + Pi[p:]``; (gain, p, q)."""
    Li, Lk = len(Pi), len(Pk)
    fi, fk = ai[Li], ak[Lk]
    ok_k = np.ones(Li + 1, dtype=np.bool_)  # UAV k observes all of Pi[p:]
    for p in range(Li - 1, -1, -1):
        ok_k[p] = ok_k[p + 1] and cm[k, Pi[p]]
    ok_i = np.ones(Lk + 1, dtype=np.bool_)
    for q in range(Lk - 1, -1, -1):
        ok_i[q] = ok_i[q + 1] and cm[i, Pk[q]]
    best, bp, bq = eps, -1, -1
    for p in range(Li + 1):
        if not ok_k[p]:
            continue
        for q in range(Lk + 1):
            if not ok_i[q] or (p == Li and q == Lk):
                continue
            nk = _nb_run(K, k, bk[q], Pk[q - 1] if q > 0 else -1, ak[q], Pi[p:], Li - p, area)
            if nk == np.inf:
                continue
            ni = _nb_runc(K, i, bi[p], Pi[p - 1] if p > 0 else -1, ai[p], Pk[q:], Lk - q, area,
                          _above(fi + fk - nk, best))
            g = fi + fk - nk - ni
            if g > best:
                best, bp, bq = g, p, q
    return best, bp, bq


@njit(cache=True)
def _nb_chain(K, cm, a, b, Pa, ba, aa, Pb, bb, ab, area, eps):  # type: ignore[no-untyped-def]
    """Best move of 2-3 consecutive fires of ``Pa`` into ``Pb``; (gain, c, p, e)."""
    La, Lb = len(Pa), len(Pb)
    fa, fb = aa[La], ab[Lb]
    best, bc, bp, be = eps, 0, -1, -1
    buf = np.empty(Lb + 3, dtype=np.int64)
    for c in (2, 3):
        for p in range(La - c + 1):
            ok = True
            for y in range(c):
                if not cm[b, Pa[p + y]]:
                    ok = False
            if not ok:
                continue
            saved = fa - _nb_runc(K, a, ba[p], Pa[p - 1] if p > 0 else -1, aa[p], Pa[p + c:],
                                  La - p - c, area, _above(fa, best))
            if not saved > best:
                continue
            for e in range(Lb + 1):
                n = 0
                for y in range(c):
                    buf[n] = Pa[p + y]
                    n += 1
                for x in range(e, Lb):
                    buf[n] = Pb[x]
                    n += 1
                g = saved - (_nb_runc(K, b, bb[e], Pb[e - 1] if e > 0 else -1, ab[e], buf, n,
                                      area, _above(saved + fb, best)) - fb)
                if g > best:
                    best, bc, bp, be = g, c, p, e
    return best, bc, bp, be


@dataclass
class _Route:
    """One UAV's plannable path with its cached move tables."""

    path: list[int]
    figure: float
    rem: npt.NDArray[np.float64]  # rem[p]: figure saved by removing path[p]
    ins: npt.NDArray[np.float64]  # (n,) marginal cost of inserting each fire (inf if not allowed)
    eta: npt.NDArray[np.int64]  # (n,) its best position
    ins_minus: npt.NDArray[np.float64]  # (L, n): the same into path without path[p]
    eta_minus: npt.NDArray[np.int64]
    rev: tuple[float, list[int]]  # best 2-opt / or-opt re-order of the path: (gain, new path)
    arr: npt.NDArray[np.int64]  # the path as an array (for the kernels)
    bef: npt.NDArray[np.float64]  # time free before each task (relative), and after the last
    accs: npt.NDArray[np.float64]  # figure of the tasks before each position (locked included)


class _Eval:
    """Scalar figure of a path suffix, on plain Python floats (same arithmetic as ``schedule``).

    Built from the public fields of :class:`creds.costs.Problem` and
    :class:`creds.costs.AgentView`. Used to score the multi-fire moves
    (``cross``, ``chain``, re-orders) from cached prefix states; every
    executed move is re-checked with :func:`creds.costs.schedule`.
    """

    def __init__(self, prob: Problem, cost: PathCost):
        self.prob = prob
        self.area = not isinstance(cost, SumStartCost)
        self.v = [a.speed for a in prob.agents]
        kp = prob.kp
        self.q = [a.quench_rate for a in prob.agents]
        qm = np.repeat(np.asarray(self.q, dtype=float)[:, None], prob.n_fires, axis=1)
        self.t0 = [a.origin_time for a in prob.agents]
        self.base = [float(a.base[0]) if len(a.base) else 0.0 for a in prob.agents]
        self.t0_arr = np.array(self.t0, dtype=float)
        self.base_arr = np.array(self.base, dtype=float)
        self.np_D = np.asarray(prob.dist, dtype=float)
        self.np_fire = np.array([prob.ign, prob.r0, prob.s], dtype=float)  # (3, n)
        self.np_uav = np.array([[a.origin_dist for a in prob.agents],
                                [a.deadline for a in prob.agents], kp.crit, kp.coef, qm],
                               dtype=float)  # (5, m, n)
        self.cand_mask = np.zeros((len(prob.agents), prob.n_fires), dtype=bool)
        for a in prob.agents:
            self.cand_mask[a.i, a.candidates] = True
        u = self.np_uav
        self.K = (self.np_D, np.ascontiguousarray(u[0]), np.ascontiguousarray(u[1]),
                  np.ascontiguousarray(u[2]), np.ascontiguousarray(u[3]),
                  np.ascontiguousarray(u[4]), np.ascontiguousarray(self.np_fire[0]),
                  np.ascontiguousarray(self.np_fire[1]), np.ascontiguousarray(self.np_fire[2]),
                  np.array(self.v, dtype=float))
        # lower(i, j) for every UAV and fire, as an array (the same arithmetic)
        with np.errstate(invalid="ignore"):
            ts = np.maximum(np.asarray(self.t0)[:, None] + self.np_uav[0] / self.K[9][:, None],
                            self.np_fire[0][None, :])
            r = self.np_fire[1] + self.np_fire[2] * np.maximum(ts - self.np_fire[0], 0.0)
            lo = math.pi * r * r if self.area else ts
        self.lo = np.where(self.cand_mask & (ts < self.np_uav[1]), lo, _INF)

    # the plain-float copies of the scalar rules (states, lower; tests), made on first use:
    # a plan reads only the arrays above
    @cached_property
    def D(self) -> list[list[float]]:  # noqa: N802  (the distance matrix, as in the kernels)
        return np.asarray(self.prob.dist, dtype=float).tolist()  # type: ignore[no-any-return]

    @cached_property
    def ign(self) -> list[float]:
        return self.prob.ign.tolist()  # type: ignore[no-any-return]

    @cached_property
    def r0(self) -> list[float]:
        return self.prob.r0.tolist()  # type: ignore[no-any-return]

    @cached_property
    def s(self) -> list[float]:
        return self.prob.s.tolist()  # type: ignore[no-any-return]

    @cached_property
    def d0(self) -> list[list[float]]:
        return [a.origin_dist.tolist() for a in self.prob.agents]

    @cached_property
    def dl(self) -> list[list[float]]:
        return [a.deadline.tolist() for a in self.prob.agents]

    @cached_property
    def crit(self) -> list[list[float]]:
        # the physics of the shared kernels (instances.physics, compiled in creds.kernels):
        # radius_scalar and quench_time_coef with the critical radius and r_c / s
        return self.prob.kp.crit.tolist()  # type: ignore[no-any-return]

    @cached_property
    def coef(self) -> list[list[float]]:
        return self.prob.kp.coef.tolist()  # type: ignore[no-any-return]

    @cached_property
    def cand(self) -> list[set[int]]:
        return [set(a.candidates.tolist()) for a in self.prob.agents]

    def pair_exact(self, i: int, k: int, Pi: list[int], Pk: list[int], cur: float,
                   eps: float) -> tuple[float, list[int], list[int]] | None:
        """The exact best re-split and re-order of the fires of two paths (same fires, all kept).

        Every split of the fires between UAVs ``i`` and ``k`` and every order
        (:func:`_subset_dp` for each UAV, then the best complementary pair of
        subsets). Returns ``(gain, path_i, path_k)`` if it beats ``cur`` by more
        than ``eps``.
        """
        fires = Pi + Pk
        f = len(fires)
        if f == 0:
            return None
        (lab0, cnt0), (lab1, cnt1) = _work(f, 0), _work(f, 1)
        # the programme of the UAV run second is bounded by the other's exact best: run the
        # slower UAV first (it reaches fewer subsets in time), the faster one second
        a, b = (k, i) if self.v[k] > self.v[i] else (i, k)
        best, tot, refa, refb = _nb_pair(self.K, self.cand_mask, self.lo, self.t0_arr,
                                         self.base_arr, self.area, a, b,
                                         np.array(fires, dtype=np.int64), cur - eps,
                                         lab0, cnt0, lab1, cnt1)
        if best < 0:
            return None

        def path(mask: int, ref: npt.NDArray[np.int64], lab: npt.NDArray[np.float64]) -> list[int]:
            seq: list[int] = []
            x = int(ref[mask])
            while x >= 0:
                sid = x // KMAX
                seq.append(fires[sid % f])
                x = int(lab[sid, x % KMAX, 2])
            return seq[::-1]

        pa, pb = path(int(best), refa, lab1), path((1 << f) - 1 - int(best), refb, lab0)
        return (cur - float(tot), pa, pb) if a == i else (cur - float(tot), pb, pa)

    def figure(self, i: int, path: list[int]) -> float:
        """The figure of UAV ``i`` flying ``path`` (``inf`` if a task starts too late):
        :func:`creds.costs.schedule`'s cost, bit for bit, compiled."""
        return float(_nb_run(self.K, i, float(self.t0[i]), -1, float(self.base[i]),
                             np.array(path, dtype=np.int64), len(path), self.area))

    def states(self, i: int, path: list[int]) -> tuple[list[float], list[float]]:
        """Free time and figure before each position of a feasible path (and after its end)."""
        v, crit, coef, q = self.v[i], self.crit[i], self.coef[i], self.q[i]
        ign, r0, sp, area = self.ign, self.r0, self.s, self.area
        t, acc = self.t0[i], self.base[i]
        before, accs = [t], [acc]
        row = self.d0[i]
        for j in path:
            ts = t + row[j] / v
            if ts < ign[j]:
                ts = ign[j]
            r = radius_scalar(r0[j], sp[j], ign[j], ts)
            t = ts + quench_time_coef(r, crit[j], coef[j], q, sp[j])
            acc += math.pi * r * r if area else ts
            row = self.D[j]
            before.append(t)
            accs.append(acc)
        return before, accs

    def lower(self, i: int, j: int) -> float:
        """A lower bound of fire ``j``'s term on UAV ``i``'s path (flown to first, from its origin).

        ``inf`` if UAV ``i`` may not take ``j`` or cannot start it in time even so.
        """
        if not self.cand_mask[i, j]:
            return _INF
        ts = self.t0[i] + self.d0[i][j] / self.v[i]
        if ts < self.ign[j]:
            ts = self.ign[j]
        if not ts < self.dl[i][j]:
            return _INF
        r = radius_scalar(self.r0[j], self.s[j], self.ign[j], ts)
        return math.pi * r * r if self.area else ts


def _tables(ev: _Eval, agents: list[AgentView], paths: list[list[int]], n: int,
            reorder: bool) -> list[_Route]:
    """Removal savings, insertion tables and best re-order of the given UAVs' paths.

    One compiled pass per path (:func:`_nb_tables`); ``_tables_reference``
    computes the same tables with the shared kernels (the tests compare them).
    """
    out: list[_Route] = []
    for a, path in zip(agents, paths, strict=True):
        L = len(path)
        i = a.i
        ins = np.empty((L + 1, n))
        eta = np.empty((L + 1, n), dtype=np.int64)
        rem = np.empty(L)
        bef = np.empty(L + 1)
        accs = np.empty(L + 1)
        arr = np.array(path, dtype=np.int64)
        fig = float(_nb_tables(ev.K, ev.cand_mask, i, arr, float(ev.t0[i]), float(ev.base[i]),
                               ev.area, ins, eta, rem, bef, accs))
        rt = _Route(path=list(path), figure=fig, rem=rem, ins=ins[0], eta=eta[0],
                    ins_minus=ins[1:], eta_minus=eta[1:], rev=(0.0, []), arr=arr, bef=bef,
                    accs=accs)
        if reorder and 3 <= L <= TWO_OPT_MAX:
            rt.rev = _best_reorder(ev, i, rt)
        out.append(rt)
    return out


def _tables_reference(prob: Problem, cost: PathCost, ev: _Eval, agents: list[AgentView],
                      paths: list[list[int]], n: int, reorder: bool) -> list[_Route]:
    """:func:`_tables` computed with the shared kernels (tests only).

    One batched call of :func:`creds.costs.insertion_costs_batch` covers every
    path and every path-minus-one-task of the batch.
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
        before, accs = ev.states(a.i, path)
        rt = _Route(path=list(path), figure=fig, rem=np.array(rem, dtype=float), ins=ins[0],
                    eta=eta[0], ins_minus=ins[1:], eta_minus=eta[1:], rev=(0.0, []),
                    arr=np.array(path, dtype=np.int64), bef=np.array(before),
                    accs=np.array(accs))
        if reorder:
            rt.rev = _best_reorder(ev, a.i, rt)
        out.append(rt)
    return out


def _best_reorder(ev: _Eval, i: int, rt: _Route) -> tuple[float, list[int]]:
    """Best 2-opt reversal or or-opt move (segment of 2 or 3 tasks elsewhere) of one path."""
    L = len(rt.path)
    if L < 3 or L > TWO_OPT_MAX:
        return (0.0, [])
    out = np.empty(L, dtype=np.int64)
    g = float(_nb_reorder(ev.K, i, rt.arr, L, rt.bef, rt.accs, ev.area, out))
    return (g, out.tolist()) if g > 0 else (0.0, [])


_PairMove = tuple[float, str, tuple[int, ...], dict[int, list[int]]]


def _pair_moves(ev: _Eval, routes: list[_Route], i: int, k: int, eps: float,
                enabled: frozenset[str], pair_exact: int) -> list[_PairMove]:
    """The costlier moves of the linked pair ``i < k``: ``(gain, kind, fires, new paths)``.

    ``pair`` (the exact re-split and re-order of the two routes' fires) when
    they hold at most ``pair_exact`` fires together (it subsumes every other
    move of the pair); otherwise the best ``cross`` (exchange of route tails)
    and ``chain`` (2-3 consecutive fires to the other route) moves.
    """
    ri, rk = routes[i], routes[k]
    Pi, Pk = ri.path, rk.path
    out: list[_PairMove] = []
    if "pair" in enabled and 0 < len(Pi) + len(Pk) <= pair_exact:
        res = ev.pair_exact(i, k, Pi, Pk, float(ri.accs[-1]) + float(rk.accs[-1]), eps)
        if res is not None:
            g, ni, nk = res
            out.append((g, "pair", tuple(sorted(Pi + Pk)), {i: ni, k: nk}))
        return out
    if "cross" in enabled and (Pi or Pk):
        g, p, q = _nb_cross(ev.K, ev.cand_mask, i, k, ri.arr, ri.bef, ri.accs, rk.arr, rk.bef,
                            rk.accs, ev.area, eps)
        if p >= 0:
            out.append((float(g), "cross", tuple(sorted(Pi[p:] + Pk[q:])),
                        {i: Pi[:p] + Pk[q:], k: Pk[:q] + Pi[p:]}))
    if "chain" in enabled:
        for a, b in ((i, k), (k, i)):
            ra, rb = routes[a], routes[b]
            g, c, p, e = _nb_chain(ev.K, ev.cand_mask, a, b, ra.arr, ra.bef, ra.accs, rb.arr,
                                   rb.bef, rb.accs, ev.area, eps)
            if p >= 0:
                seg = ra.path[p:p + c]
                out.append((float(g), "chain", tuple(sorted(seg)),
                            {a: ra.path[:p] + ra.path[p + c:],
                             b: rb.path[:e] + seg + rb.path[e:]}))
    return out


def _insert(path: list[int], pos: int, j: int) -> list[int]:
    return path[:pos] + [j] + path[pos:]


def _without(path: list[int], p: int) -> list[int]:
    return path[:p] + path[p + 1:]


# a candidate: (key, kind, resources, spec); key sorts best first
_Cand = tuple[tuple[Any, ...], str, tuple[int, ...], tuple[Any, ...]]


def _candidates(routes: list[_Route], adj: npt.NDArray[np.bool_], unassigned: list[int],
                enabled: frozenset[str], eps: float, m: int,
                pair_moves: dict[tuple[int, int], list[tuple[float, str, tuple[int, ...],
                                                             dict[int, list[int]]]]]
                ) -> tuple[list[_Cand], npt.NDArray[np.float64]]:
    """Every UAV's improving moves, the best one per (UAVs involved, fire claimed).

    Also returns ``score[i, k]``: the best gain of a single ``move`` or ``swap``
    between linked UAVs ``i`` and ``k`` (negative if none improves; ``-inf``
    if none is feasible), which ranks the partners for the costlier pair moves.
    """
    score = np.full((m, m), -_INF)
    # the tasks of all paths in a row: UAV, fire, removal saving, position (the offsets below)
    lens = [len(rt.path) for rt in routes]
    R = sum(lens)
    if R:
        uav_a = np.repeat(np.arange(m, dtype=np.int64), lens)
        fire_a = np.concatenate([rt.arr for rt in routes])
        rem_a = np.concatenate([rt.rem for rt in routes])
    else:
        uav_a = fire_a = np.empty(0, dtype=np.int64)
        rem_a = np.empty(0)
    uav_r: list[int] = uav_a.tolist()
    fire_r: list[int] = fire_a.tolist()
    first = [0] * m  # index of each UAV's first task
    for i in range(1, m):
        first[i] = first[i - 1] + lens[i - 1]
    pos_r = [r - first[u] for r, u in enumerate(uav_r)]
    best: dict[tuple[tuple[int, ...], int], _Cand] = {}

    def offer(dcount: int, gain: float, kind: str, uavs: tuple[int, ...], fires: tuple[int, ...],
              claim: int, spec: tuple[Any, ...]) -> None:
        _offer(best, m, dcount, gain, kind, uavs, fires, claim, spec)

    ins_f = np.vstack([rt.ins for rt in routes])  # (m, n)
    ins_m = np.vstack([rt.ins_minus for rt in routes if rt.path]) if R else np.empty((0, ins_f.shape[1]))
    flags = sum(1 << b for b, kind in enumerate(_SCAN_KINDS) if kind in enabled)
    codes, rows, gains = _nb_scan(uav_a, fire_a, rem_a, ins_f, ins_m, adj,
                                  np.array(unassigned, dtype=np.int64), float(eps), flags, score)
    for c, (r, x, k), g in zip(codes.tolist(), rows.tolist(), gains.tolist(), strict=True):
        if c == 0:
            offer(0, g, "reorder", (uav_r[r],), (fire_r[r],), -1, ("reloc", uav_r[r], pos_r[r]))
        elif c == 1:
            i = uav_r[r]
            offer(0, g, "move", (min(i, k), max(i, k)), (fire_r[r],), -1, ("move", i, pos_r[r], k))
        elif c == 2:
            offer(0, g, "swap", (uav_r[r], uav_r[x]), (fire_r[r], fire_r[x]), -1,
                  ("swap", uav_r[r], pos_r[r], uav_r[x], pos_r[x]))
        elif c == 3:
            u = unassigned[x]
            offer(1, g, "insert", (k,), (u,), u, ("ins", k, u))
        elif c == 4:
            u = unassigned[x]
            offer(0, g, "replace", (uav_r[r],), (fire_r[r], u), u, ("repl", uav_r[r], pos_r[r], u))
        else:
            i = uav_r[r]
            u = unassigned[x]
            offer(1, g, "eject", (min(i, k), max(i, k)), (fire_r[r], u), u,
                  ("eject", i, pos_r[r], u, k))
    if "reorder" in enabled:
        for i, rt in enumerate(routes):
            g, newpath = rt.rev
            if g > eps:
                offer(0, g, "reorder", (i,), (), -1, ("paths", {i: newpath}))
    for (i, k), lst in pair_moves.items():
        for g, kind, fires, newpaths in lst:
            offer(0, g, kind, (i, k), fires, -1, ("paths", newpaths))
    score = np.maximum(score, score.T)
    return sorted(best.values(), key=lambda c: c[0]), score


#: The move kinds :func:`_nb_scan` looks for, by their flag bit (``reorder``: relocations).
_SCAN_KINDS = ("reorder", "move", "swap", "insert", "replace", "eject")


@njit(cache=True)
def _nb_scan(ur, fr, rem, ins_f, ins_m, adj, U, eps, flags, score):  # type: ignore[no-untyped-def]
    """The improving single-fire moves of every UAV, from the move tables, in one pass.

    Row ``r`` is task ``r`` of the concatenated paths (UAV ``ur[r]``, fire
    ``fr[r]``, removal saving ``rem[r]``, insertion row ``ins_m[r]`` of its path
    without it); ``ins_f[k]`` is UAV ``k``'s insertion row, ``U`` the unassigned
    fires. The gains are the numbers the array expressions of
    :func:`_candidates` gave (same operations, same order). Returns ``(code,
    (r, x, k), gain)`` per move: 0 relocation of ``r`` (``reorder``), 1 move of
    ``r`` to ``k``, 2 swap of ``r`` and ``x``, 3 insert of ``U[x]`` by ``k``, 4
    replace of ``r`` by ``U[x]``, 5 eject (``r`` to ``k``, ``U[x]`` in its
    place); ``flags`` holds the bits of :data:`_SCAN_KINDS` allowed. Also raises
    ``score[i, k]`` to the best ``move`` / ``swap`` gain between linked ``i`` and
    ``k`` (before the symmetric maximum).
    """
    R = len(ur)
    m = ins_f.shape[0]
    nu = len(U)
    cnt = 0
    codes = np.empty(0, dtype=np.int64)
    rows = np.empty((0, 3), dtype=np.int64)
    gains = np.empty(0)
    for rep in range(2):  # count, then fill
        if rep == 1:
            codes = np.empty(cnt, dtype=np.int64)
            rows = np.empty((cnt, 3), dtype=np.int64)
            gains = np.empty(cnt)
        cnt = 0
        if flags & 1:
            for r in range(R):
                d = rem[r] - ins_m[r, fr[r]]
                if d > eps:
                    if rep:
                        codes[cnt] = 0
                        rows[cnt, 0], rows[cnt, 1], rows[cnt, 2] = r, 0, 0
                        gains[cnt] = d
                    cnt += 1
        if flags & 2:
            for r in range(R):
                i = ur[r]
                for k in range(m):
                    g = rem[r] - ins_f[k, fr[r]] if adj[i, k] else -np.inf
                    if rep == 0 and g > score[i, k]:
                        score[i, k] = g
                    if g > eps:
                        if rep:
                            codes[cnt] = 1
                            rows[cnt, 0], rows[cnt, 1], rows[cnt, 2] = r, 0, k
                            gains[cnt] = g
                        cnt += 1
        if flags & 4:
            for r1 in range(R):
                i = ur[r1]
                for r2 in range(R):
                    k = ur[r2]
                    if adj[i, k] and i < k:
                        g = rem[r1] + rem[r2] - ins_m[r1, fr[r2]] - ins_m[r2, fr[r1]]
                    else:
                        g = -np.inf
                    if rep == 0 and g > score[i, k]:
                        score[i, k] = g
                    if g > eps:
                        if rep:
                            codes[cnt] = 2
                            rows[cnt, 0], rows[cnt, 1], rows[cnt, 2] = r1, r2, 0
                            gains[cnt] = g
                        cnt += 1
        if flags & 8:
            for k in range(m):
                for x in range(nu):
                    c = ins_f[k, U[x]]
                    if c < np.inf:
                        if rep:
                            codes[cnt] = 3
                            rows[cnt, 0], rows[cnt, 1], rows[cnt, 2] = 0, x, k
                            gains[cnt] = -c
                        cnt += 1
        if flags & 48:
            for r in range(R):
                i = ur[r]
                for x in range(nu):
                    ru = rem[r] - ins_m[r, U[x]]
                    if flags & 16 and ru > eps:
                        if rep:
                            codes[cnt] = 4
                            rows[cnt, 0], rows[cnt, 1], rows[cnt, 2] = r, x, 0
                            gains[cnt] = ru
                        cnt += 1
                    if flags & 32 and -np.inf < ru < np.inf:
                        for k in range(m):
                            g = ru - ins_f[k, fr[r]] if adj[i, k] else -np.inf
                            if -np.inf < g < np.inf:
                                if rep:
                                    codes[cnt] = 5
                                    rows[cnt, 0], rows[cnt, 1], rows[cnt, 2] = r, x, k
                                    gains[cnt] = g
                                cnt += 1
    return codes, rows, gains


def _offer(best: dict[tuple[tuple[int, ...], int], _Cand], m: int, dcount: int, gain: float,
           kind: str, uavs: tuple[int, ...], fires: tuple[int, ...], claim: int,
           spec: tuple[Any, ...]) -> None:
    """Keep a move in ``best`` if it is the best so far of its (UAVs involved, fire claimed)."""
    key = (-dcount, -gain, MOVES.index(kind), uavs, fires)
    g = (uavs, claim)
    cur = best.get(g)
    if cur is None or key < cur[0]:
        res = uavs + ((m + claim,) if claim >= 0 else ())
        best[g] = (key, kind, res, spec)


def _pair_candidates(pair_moves: dict[tuple[int, int], list[_PairMove]], m: int) -> list[_Cand]:
    """The pair moves as candidates (the best one per UAV pair), as :func:`_candidates` offers them."""
    best: dict[tuple[tuple[int, ...], int], _Cand] = {}
    for (i, k), lst in pair_moves.items():
        for g, kind, fires, newpaths in lst:
            _offer(best, m, 0, g, kind, (i, k), fires, -1, ("paths", newpaths))
    return list(best.values())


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
    if kind == "paths":
        return {i: list(p) for i, p in spec[1].items()}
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
    pair_exact: int = PAIR_EXACT,
    pair_partners: int = PAIR_PARTNERS,
    moves: str | tuple[str, ...] | list[str] | None = None,
    objective: str = "area",
    time_limit: float | None = None,
    record: bool = False,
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
        Move types allowed (default :data:`DEFAULT_MOVES`: all of :data:`MOVES`
        but ``chain``); a comma-separated string or a sequence.
    objective
        ``"area"`` (moves scored by :class:`creds.costs.AreaCost`) or
        ``"sum_start"`` (:class:`creds.costs.SumStartCost`); ``"makespan"``,
        which is not additive along a path, is improved through the area.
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
    ev = _Eval(prob, cost)
    paths: list[list[int]] = []
    figures: list[float] = []
    for a, r in zip(agents, run.plan.routes, strict=True):
        p = list(r[1:]) if a.locked is not None and r and r[0] == a.locked else list(r)
        fig = ev.figure(a.i, p)  # schedule's cost (inf: infeasible), compiled
        kept, fig = (p, fig) if fig < _INF else _feasible_prefix(prob, a, cost, p)
        paths.append(kept)
        figures.append(fig)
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

    def totals() -> tuple[int, float]:
        return locked_ok + sum(len(p) for p in paths), float(sum(figures))

    trace = [totals()]
    history: list[list[list[int]]] = [_routes(agents, paths)] if record else []
    eps = 1e-9 * max(1.0, abs(trace[0][1]))
    counts = dict.fromkeys(MOVES, 0)
    msg = dict.fromkeys(("route", "offer", "proposal", "accept", "claim"), 0)
    byt = dict.fromkeys(msg, 0)
    pair_log: list[list[list[int]]] = []
    rejected = 0
    rounds = 0
    converged: bool = False
    time_hit = False
    reorder = "reorder" in enabled
    links = [(i, k) for i in range(m) for k in nbrs[i] if i < k]
    pair_evals = 0
    pair_cache: dict[tuple[int, int, tuple[int, ...], tuple[int, ...]], list[_PairMove]] = {}
    pair_kinds = enabled & {"cross", "chain", "pair"}
    while rounds < max_rounds:
        if time_limit is not None and time.perf_counter() - started > time_limit:
            time_hit = True
            break
        rounds += 1
        ch = sorted(changed)
        for i, t in zip(ch, _tables(ev, [agents[i] for i in ch], [paths[i] for i in ch], n,
                                    reorder), strict=True):
            routes[i] = t
        for i in ch:
            msg["route"] += deg[i]
            byt["route"] += deg[i] * (HEADER_BYTES + (IDX_BYTES + FLOAT_BYTES) * len(paths[i]))
        # an offer on every directed link (s, r) with a changed endpoint: 8 + 8 L_s (1 + L_r)
        for s in ch:
            ls = len(paths[s])
            for r in nbrs[s]:
                if r < s and r in changed:
                    continue  # the link's two offers were counted from r
                lr = len(paths[r])
                msg["offer"] += 2
                byt["offer"] += 2 * HEADER_BYTES + FLOAT_BYTES * (ls * (1 + lr) + lr * (1 + ls))
        cands, score = _candidates(routes, adj, unassigned, enabled, eps, m, {})
        if pair_kinds:
            # the costlier pair moves, only between UAVs with no cheap move left that rank
            # each other among their `pair_partners` best-scored idle neighbours
            busy = {u for c in cands for u in c[0][3]}
            extra: dict[tuple[int, int], list[_PairMove]] = {}
            sc = score.tolist()
            top: dict[int, set[int]] = {}
            for i in range(m):
                if i in busy:
                    continue
                row = sc[i]
                ranked = sorted((-row[w], w) for w in nbrs[i] if w not in busy)
                top[i] = {w for _s, w in ranked[:pair_partners]}
            chosen_links = {(i, k) for i, ws in top.items() for k in ws if i < k and i in top[k]}
            for i, k in sorted(chosen_links):
                ck = (i, k, tuple(paths[i]), tuple(paths[k]))
                if ck not in pair_cache:
                    pair_cache[ck] = _pair_moves(ev, routes, i, k, eps, pair_kinds, pair_exact)
                    pair_evals += 1
                extra[(i, k)] = pair_cache[ck]
            if extra:
                cands = sorted(cands + _pair_candidates(extra, m), key=lambda c: c[0])
        if not cands:
            converged = True
            pair_log.append([])
            trace.append(totals())
            if record:
                history.append(_routes(agents, paths))
            break
        chosen, props, _steps = _match(cands, m)
        msg["proposal"] += props
        byt["proposal"] += props * PROPOSAL_BYTES
        changed = set()
        executed: list[list[int]] = []
        for key, kind, _res, spec in chosen:
            new = _apply(spec, routes)
            # each new path re-scored in full (inf if a task starts too late): the compiled
            # _nb_run, the very arithmetic and figure of creds.costs.schedule
            # (test_path_figure_is_schedules_cost) without its Python overhead
            figs = {i: ev.figure(i, p) for i, p in new.items()}
            dcount = sum(len(p) - len(paths[i]) for i, p in new.items())
            dfig = sum(figures[i] - fg for i, fg in figs.items())
            if not all(fg < _INF for fg in figs.values()) or dcount < 0 or \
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
                msg["claim"] += comp_links[next(iter(new))]
                byt["claim"] += comp_links[next(iter(new))] * CLAIM_BYTES
            for j in sorted(before - after):
                unassigned.append(j)
            unassigned.sort()
            for i, p in new.items():
                paths[i] = p
                figures[i] = figs[i]
                changed.add(i)
            counts[kind if kind in MOVES else "reorder"] += 1
            if len(new) == 2:
                executed.append(sorted(new))
                msg["accept"] += 1
                byt["accept"] += ACCEPT_BYTES
            _ = key
        pair_log.append(executed)
        trace.append(totals())
        if record:
            history.append(_routes(agents, paths))
        if not changed:
            converged = True  # the only improving moves were rounding noise
            break
    out_routes = _routes(agents, paths)
    exchange_info: dict[str, Any] = {
        "rounds": rounds, "max_rounds": int(max_rounds), "converged": bool(converged),
        "time_limit_hit": time_hit, "graph": graph_kind, "objective_cost": cost.name,
        "moves": counts, "rejected": rejected, "pair_evaluations": pair_evals,
        "messages": int(sum(msg.values())), "bytes": int(sum(byt.values())),
        "messages_by_kind": msg, "bytes_by_kind": byt,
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
    check_options(options, OPTIONS)
    options, graph_name = comm.with_named_graph(options, instance.n_uavs)
    started = time.perf_counter()
    run = plan_exchange(instance, state=state, observed=observed, objective=objective,
                        time_limit=time_limit, **options)
    if graph_name is not None:
        run.info["exchange"]["graph"] = run.info["creds"]["graph"] = graph_name
    plan = run.plan
    if plan != run.creds_plan:
        mine = objective_key(evaluate(instance, plan, state), objective)
        theirs = objective_key(evaluate(instance, run.creds_plan, state), objective)
        if mine > theirs:
            plan = run.creds_plan
            run.info["exchange"]["fallback"] = True
    return make_result(instance, plan, "creds-exchange", Status.FEASIBLE, started=started,
                       objective=objective, info=run.info, state=state)


def _warm_up() -> None:
    """Load the compiled move kernels (from numba's on-disk cache) with the types a plan uses.

    Run at import, as :mod:`creds.planner` loads its kernels, so that no
    planning call (and no reported ``runtime_s``) pays for it: one 5x25
    paper instance exercises every kernel of the default moves, and one
    direct call the optional ``chain`` move's. The pair programme's work arrays
    for the default ``pair_exact`` (about 8 MiB) are allocated and touched
    here too, so that a fresh process's first plan does not pay their page
    faults.
    """
    from instances import generators

    for f in range(1, PAIR_EXACT + 1):  # the default's work arrays, their pages touched
        for side in (0, 1):
            _work(f, side)[0].fill(0.0)
    inst = generators.paper(25, "heterogeneous", 0)
    plan_exchange(inst)
    cost = AreaCost()
    ev = _Eval(build_problem(inst, cost), cost)
    path, states = np.arange(3, dtype=np.int64), np.zeros(4)
    _nb_chain(ev.K, ev.cand_mask, 0, 1, path, states, states, path, states, states, ev.area, 0.0)


_warm_up()

__all__ = ["DEFAULT_MOVES", "MAX_ROUNDS", "MOVES", "OPTIONS", "ExchangeRun", "plan_exchange",
           "solve"]
