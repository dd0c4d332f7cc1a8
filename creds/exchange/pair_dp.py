"""The exact ``pair`` move: the pair subset programme (numba, compiled on first use).

:func:`best_split` re-splits and re-orders the fires of two linked UAVs'
routes exactly: every split of their fires between the two UAVs and every
order. :func:`subset_dp` is a label-setting programme over (subset of fires,
last fire) states for one UAV, with Pareto labels (start of the last fire,
figure); :func:`pair_programme` runs it for the slower UAV first, then for
the faster one bounded by the first one's exact best
(:func:`split_bound`), and returns the best complementary pair of subsets.
It only uses the two UAVs' data, and is exact unless a state needs more than
:data:`KMAX` labels. Starts follow the timing rule of
:mod:`instances.physics` (``start_time``, ``in_time``) and radii and quench
times its ``radius_scalar`` and ``quench_time_coef``, compiled from those
very functions (:mod:`creds.exchange.jit`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from instances import physics
from instances.physics import in_time, quench_time_coef, radius_scalar, start_time

from .jit import kernel, tiny_problem, warm_up

if TYPE_CHECKING:
    from .scoring import Route, Scorer

#: Default largest number of fires two routes may hold together for the exact ``pair`` move
#: (the planner's ``pair_exact``).
PAIR_EXACT = 12
#: Pareto labels kept per (subset, last fire) state of the pair programme; a state that
#: would need more replaces its worst label (then the programme is no longer exact).
KMAX = 8
#: ``best_other`` of :func:`subset_dp` when the other UAV's exact best is not known yet.
_NO_BEST = np.empty(0)
#: Work arrays of the pair programme per (fire count, side), kept across calls and plans:
#: a fresh array of a few MiB costs its page faults on every plan. Every call resets what
#: it reads (a plan's result never depends on an earlier call).
_WORK: dict[int, tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]] = {}


def work_arrays(f: int, side: int) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]:
    """The pair programme's work arrays for ``f`` fires and one side (one set per side: the
    parents are read after both sides ran)."""
    slot = 2 * f + side
    if slot not in _WORK:
        ns = f << f
        _WORK[slot] = (np.empty((ns, KMAX, 3)), np.zeros(ns, dtype=np.int64))
    return _WORK[slot]


def touch_work_arrays(fmax: int) -> None:
    """Allocate the work arrays for up to ``fmax`` fires and touch their pages (a fresh
    process's first plan then does not pay their page faults)."""
    for f in range(1, fmax + 1):
        for side in (0, 1):
            work_arrays(f, side)[0].fill(0.0)


def best_split(ev: Scorer, i: int, k: int, Pi: list[int], Pk: list[int], cur: float,
               eps: float) -> tuple[float, list[int], list[int]] | None:
    """The exact best re-split and re-order of the fires of two paths (same fires, all kept).

    Every split of the fires of UAVs ``i`` and ``k`` (paths ``Pi`` and
    ``Pk``, figure ``cur`` together) and every order (:func:`subset_dp` for
    each UAV, then the best complementary pair of subsets). Returns ``(gain,
    path_i, path_k)`` if it beats ``cur`` by more than ``eps``.
    """
    return _split(ev.K, ev.cand_mask, ev.lo, ev.t0_arr, ev.base_arr, ev.area, i, k, Pi + Pk,
                  cur, eps)


def tail_splits(Li: int, Lk: int, T: int) -> list[tuple[int, int]]:
    """The prefixes ``(p, q)`` kept of two routes of ``Li`` and ``Lk`` fires whose tails hold
    ``T`` fires together: the split in proportion to the routes' lengths and its two
    neighbours (as far as the routes allow)."""
    lo, hi = max(0, T - Lk), min(Li, T)
    if lo > hi:
        return []
    mid = min(hi, max(lo, round(Li * T / max(1, Li + Lk))))
    return [(Li - ti, Lk - (T - ti)) for ti in range(max(lo, mid - 1), min(hi, mid + 1) + 1)]


def _tail_arrays(ev: Scorer, i: int, k: int, ri: Route, rk: Route, p: int,
                 q: int) -> tuple[tuple[Any, ...], npt.NDArray[np.bool_], npt.NDArray[np.float64],
                                  npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """The kernel arrays of UAVs ``i`` and ``k`` (rows 0 and 1) starting where the prefixes
    ``ri.path[:p]`` and ``rk.path[:q]`` leave them: ``(K, cand_mask, lo, t0s, bases)``."""
    D, d0, dl, crit, coef, qm, ign, r0, sp, v = ev.K
    rows = [i, k]
    d0t = np.vstack([d0[u] if x == 0 else D[rt.path[x - 1]]
                     for u, rt, x in ((i, ri, p), (k, rk, q))])
    t0t = np.array([ri.bef[p], rk.bef[q]], dtype=float)
    vt = v[rows]
    dlt = dl[rows]
    cm = ev.cand_mask[rows]
    with np.errstate(invalid="ignore"):
        ts = physics.start_times(t0t[:, None] + d0t / vt[:, None], ign)
        r = physics.radius_at(r0, sp, ign, ts)
        lo = np.where(cm & physics.in_times(ts, dlt), np.pi * r * r if ev.area else ts, np.inf)
    K = (D, d0t, dlt, crit[rows], coef[rows], qm[rows], ign, r0, sp, vt)
    return K, cm, lo, t0t, np.array([ri.accs[p], rk.accs[q]], dtype=float)


def tail_split(ev: Scorer, i: int, k: int, ri: Route, rk: Route, p: int, q: int, cur: float,
               eps: float, extra: tuple[int, ...] = ()) -> tuple[float, list[int], list[int]] | None:
    """:func:`best_split` of the tails ``ri.path[p:]`` and ``rk.path[q:]`` of two routes and the
    fires ``extra``, each UAV starting where its kept prefix leaves it (its last fire, free time
    ``bef`` and figure ``accs`` of the route's tables): ``(gain, path_i, path_k)`` with the
    whole new paths."""
    K, cm, lo, t0t, bases = _tail_arrays(ev, i, k, ri, rk, p, q)
    res = _split(K, cm, lo, t0t, bases, ev.area, 0, 1, ri.path[p:] + rk.path[q:] + list(extra),
                 cur, eps)
    if res is None:
        return None
    g, ni, nk = res
    return g, ri.path[:p] + ni, rk.path[:q] + nk


def _split(K: tuple[Any, ...], cm: npt.NDArray[np.bool_], lo: npt.NDArray[np.float64],
           t0s: npt.NDArray[np.float64], bases: npt.NDArray[np.float64], area: bool, i: int,
           k: int, fires: list[int], cur: float,
           eps: float) -> tuple[float, list[int], list[int]] | None:
    """:func:`best_split` on the kernel arrays given (UAVs ``i`` and ``k`` their rows)."""
    f = len(fires)
    if f == 0:
        return None
    (lab0, cnt0), (lab1, cnt1) = work_arrays(f, 0), work_arrays(f, 1)
    # the programme of the UAV run second is bounded by the other's exact best: run the
    # slower UAV first (it reaches fewer subsets in time), the faster one second
    v = K[-1]
    a, b = (k, i) if v[k] > v[i] else (i, k)
    best, tot, refa, refb = pair_programme(K, cm, lo, t0s, bases, area, a, b,
                                           np.array(fires, dtype=np.int64), cur - eps, lab0,
                                           cnt0, lab1, cnt1)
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


class Splits:
    """The pair programmes of one planning call, kept across its rounds and starts.

    A programme's answer depends on the two UAVs, the prefixes they keep (none for the
    ``pair`` move) and the set of fires re-split only (every split and every order), so a
    bounded call that finds a split below its bound found the best one (kept with its figure,
    re-scored by :meth:`creds.exchange.scoring.Scorer.figure`), and one that finds none proves
    every split at least its bound (kept as a lower bound; ``inf``: no split is feasible).
    """

    def __init__(self) -> None:
        self.exact: dict[tuple[Any, ...], tuple[float, list[int], list[int]]] = {}
        self.lower: dict[tuple[Any, ...], float] = {}
        self.calls = 0  # programmes run (not answered from what is kept)

    def best(self, ev: Scorer, i: int, k: int, Pi: list[int], Pk: list[int], bound: float, *,
             check: bool = False) -> tuple[float, list[int], list[int]] | None:
        """The best split of the fires ``Pi + Pk`` between ``i`` and ``k``, ``(figure, path_i,
        path_k)``, if its figure is below ``bound`` (else ``None``). ``check``: first decide
        feasibility with :func:`split_feasible` (cheaper where most sets are infeasible)."""
        return self._answer(ev, i, k, (i, k, (), (), tuple(sorted(Pi + Pk))), bound, check,
                            lambda: (ev.K, ev.cand_mask, ev.t0_arr, i, k, Pi + Pk),
                            lambda b: best_split(ev, i, k, Pi, Pk, b, 0.0))

    def tails(self, ev: Scorer, i: int, k: int, ri: Route, rk: Route, p: int, q: int,
              bound: float, extra: tuple[int, ...] = (), *,
              check: bool = False) -> tuple[float, list[int], list[int]] | None:
        """:meth:`best` for :func:`tail_split` (the tails from ``p`` and ``q`` and ``extra``);
        the paths are the whole new paths."""
        fires = ri.path[p:] + rk.path[q:] + list(extra)
        key = (i, k, tuple(ri.path[:p]), tuple(rk.path[:q]), tuple(sorted(fires)))

        def arrays() -> tuple[Any, ...]:
            K, cm, _lo, t0t, _b = _tail_arrays(ev, i, k, ri, rk, p, q)
            return K, cm, t0t, 0, 1, fires

        return self._answer(ev, i, k, key, bound, check, arrays,
                            lambda b: tail_split(ev, i, k, ri, rk, p, q, b, 0.0, extra))

    def _answer(self, ev: Scorer, i: int, k: int, key: tuple[Any, ...], bound: float,
                check: bool, arrays: Callable[[], tuple[Any, ...]],
                run: Callable[[float], tuple[float, list[int], list[int]] | None]
                ) -> tuple[float, list[int], list[int]] | None:
        hit = self.exact.get(key)
        if hit is not None:
            return hit if hit[0] < bound else None
        if self.lower.get(key, -np.inf) >= bound:
            return None
        if check:
            K, cm, t0s, a, b, fires = arrays()
            if not split_feasible(K, cm, t0s, a, b, np.array(fires, dtype=np.int64)):
                self.lower[key] = np.inf
                return None
        self.calls += 1
        res = run(bound)
        if res is None:
            self.lower[key] = max(bound, self.lower.get(key, -np.inf))
            return None
        _g, ni, nk = res
        out = (ev.figure(i, ni) + ev.figure(k, nk), ni, nk)
        self.exact[key] = out
        return out if out[0] < bound else None


@kernel
def subset_dp(f, d0, D, ign, r0, sp, dl, crit, coef, qv, v, t0, base,  # type: ignore[no-untyped-def]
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
                    t += quench_time_coef(radius_scalar(r0[last], sp[last], ign[last], t),
                                          crit[last], coef[last], qv[last], sp[last])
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
                        ts = start_time(t + ttl[b], ign[b])
                        if in_time(ts, dl[b]):
                            r = radius_scalar(r0[b], sp[b], ign[b], ts)
                            tsb[b] = ts
                            trm[b] = math.pi * r * r if area else ts
                    cb = trm[b] if trm[b] < lo_other[b] else lo_other[b]
                    if cb == np.inf:
                        dead = True
                        break
                    lbsum += cb
                if dead or acc + lbsum >= cap:
                    continue
                if split and not split_bound(f, mask, trm, best_other, cap - acc, sub,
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


@kernel
def split_bound(f, mask, trm, best_other, lim, sub, low):  # type: ignore[no-untyped-def]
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


@kernel
def _rest_bounds(f, lbs):  # type: ignore[no-untyped-def]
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


@kernel
def _split_bounds(f, best_other, lo):  # type: ignore[no-untyped-def]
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


@kernel
def pair_programme(K, cm, lo, t0s, bases, area, i, k, fa,  # type: ignore[no-untyped-def]
                   cap, lab0, cnt0, lab1, cnt1):
    """The pair programme of UAVs ``i`` and ``k`` over the fires ``fa`` (:func:`best_split`).

    ``k`` first: a label of ``k`` is dropped when its figure, plus ``i``'s base
    and a lower bound of every fire ``k`` has not done yet, cannot beat
    ``cap``. Then ``i``, bounded by ``k``'s exact best over what ``i`` leaves
    to it: ``g[R]`` (:func:`_split_bounds`) is the least of ``k``'s best over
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
    rest = _rest_bounds(f, lbs) + bases[i]
    bk, refk, _ = subset_dp(f, d0all[k][fa], D, ign, r0, sp, dlall[k][fa], critall[k][fa],
                            coefall[k][fa], qmall[k][fa], v[k], t0s[k], bases[k], cm[k][fa],
                            area, cap, rest, lo_i, bases[i], _NO_BEST, lab0, cnt0)
    g = _split_bounds(f, bk, lo_i)
    if not g[full] + bases[i] < cap:
        return -1, np.inf, none, none
    for mask in range(1 << f):
        rest[mask] = g[full - mask]
    bi, refi, _ = subset_dp(f, d0all[i][fa], D, ign, r0, sp, dlall[i][fa], critall[i][fa],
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


@kernel
def split_feasible(K, cm, t0s, i, k, fa):  # type: ignore[no-untyped-def]
    """Whether UAVs ``i`` and ``k`` can split the fires ``fa`` between them, every fire started
    in time (the feasibility of :func:`creds.exchange.pair_dp.best_split`, exact).

    A label-setting programme per UAV over (subset, last fire) with one label, the earliest
    start of the last fire: a fire's quench time grows with its start, so a later start is
    never needed for feasibility. The fires UAV ``i`` can do form a family closed under
    subsets; the split exists iff some subset ``i`` can do leaves a set ``k`` can do.
    """
    D, d0, dl, crit, coef, qm, ign, r0, sp, v = K
    f = len(fa)
    full = (1 << f) - 1
    ok = np.zeros((2, 1 << f), dtype=np.bool_)
    T = np.empty((1 << f, f))
    for side in range(2):
        u = i if side == 0 else k
        vu = v[u]
        T.fill(np.inf)
        ok[side, 0] = True
        for b in range(f):
            fb = fa[b]
            if cm[u, fb]:
                ts = start_time(t0s[u] + d0[u, fb] / vu, ign[fb])
                if in_time(ts, dl[u, fb]):
                    T[1 << b, b] = ts
        for mask in range(1, full + 1):
            for last in range(f):
                ts = T[mask, last]
                if ts == np.inf:
                    continue
                if not ok[side, mask]:
                    ok[side, mask] = True
                    if side == 1 and ok[0, full ^ mask]:
                        return True  # a split found
                fl = fa[last]
                t = ts + quench_time_coef(radius_scalar(r0[fl], sp[fl], ign[fl], ts), crit[u, fl],
                                          coef[u, fl], qm[u, fl], sp[fl])
                for b in range(f):
                    if (mask >> b) & 1:
                        continue
                    fb = fa[b]
                    if not cm[u, fb]:
                        continue
                    t2 = start_time(t + D[fl, fb] / vu, ign[fb])
                    m2 = mask | (1 << b)
                    if in_time(t2, dl[u, fb]) and t2 < T[m2, b]:
                        T[m2, b] = t2
    return bool(ok[0, full])  # k doing nothing (the only mask it reaches without a label)


@warm_up
def _warm() -> None:
    """The pair programme once, and the work arrays for :data:`PAIR_EXACT` fires touched."""
    touch_work_arrays(PAIR_EXACT)
    K, cm = tiny_problem()
    (lab0, cnt0), (lab1, cnt1) = work_arrays(2, 0), work_arrays(2, 1)
    pair_programme(K, cm, np.ones((2, 3)), np.zeros(2), np.zeros(2), True, 0, 1,
                   np.arange(2, dtype=np.int64), np.inf, lab0, cnt0, lab1, cnt1)
    split_feasible(K, cm, np.zeros(2), 0, 1, np.arange(3, dtype=np.int64))
