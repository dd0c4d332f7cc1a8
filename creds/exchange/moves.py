"""Moves and matching: the candidate scan over the move tables, the pair moves, the agreement.

In a round every UAV evaluates the moves that touch its own route and at
most **one** linked neighbour's, but for ``eject_chain``, ``relay``,
``cycle`` and a ``pair_insert`` that hands a fire on, which also touch one
neighbour of theirs (three UAVs, every fire handed over a link;
:data:`MOVES`, in tie-break order):

* ``insert``   -- take an unassigned fire it observes (one more fire saved);
* ``eject``    -- take an unassigned fire and give one of its own fires to a
  neighbour to make room (one more fire saved);
* ``eject_chain`` -- take an unassigned fire, give one of its own fires to a
  neighbour, which gives one of its own to one of *its* neighbours (an
  ejection chain over two links, three UAVs: :mod:`creds.exchange.chains`;
  one more fire saved);
* ``pair_insert`` -- the exact re-optimisation of the two routes with an
  unassigned fire added, one of their fires handed to a third UAV if need be
  (:mod:`creds.exchange.inserts`; one more fire saved);
* ``pair``     -- the exact re-optimisation of the two routes (every split of
  their fires and every order: :mod:`creds.exchange.pair_dp`), when they hold
  at most ``pair_exact`` fires together;
* ``tails``    -- the same for the last ``pair_exact`` fires of the two routes
  together (their first fires kept), for a pair too large for ``pair``;
* ``move``     -- give one of its fires to a neighbour (best position there);
* ``swap``     -- exchange one of its fires with one of the neighbour's (each
  inserted at its best position in the other route);
* ``cross``    -- exchange the tails of the two routes (2-opt*), for a pair
  too large for ``pair``;
* ``chain``    -- give 2-3 consecutive fires to the neighbour (best position),
  for a pair too large for ``pair``; not in :data:`DEFAULT_MOVES`;
* ``relay``    -- give one of its fires to a neighbour, which gives one of its
  own to one of its neighbours (two links, three UAVs);
* ``cycle``    -- the same, the third UAV giving one of its fires back to the
  first (three UAVs linked in a triangle);
* ``replace``  -- drop one of its fires for an unassigned one (less area at
  the same count; the dropped fire becomes unassigned);
* ``reorder``  -- re-insert one of its own fires at the best position of its
  own route, reverse a segment of it (2-opt) or move 2-3 consecutive fires
  elsewhere in it (or-opt).

The single-fire moves are read off the routes' tables
(:func:`creds.exchange.scoring.tables`) in one compiled scan
(:func:`candidates`); the multi-fire ones are scored by the kernels
(:func:`pair_moves`).

**Agreement.** A move is executed only if every UAV it involves agrees. Each
UAV proposes its best improving move to its partner(s); a move is executed when
it is the best proposal of every UAV it touches (a locally dominant matching,
repeated within the round until no free UAV has a mutual proposal:
:func:`match`). That is the greedy matching by gain: the UAVs executing
moves in one round are disjoint and an unassigned fire is taken by at most
one UAV, so the moves of a round do not interact and each keeps the gain it
was scored with. Ties go by move type, then UAV index, then fire index.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from . import chains, kernels, pair_dp
from .jit import kernel, warm_up
from .scoring import Route, Scorer

#: Move types, in tie-break order.
MOVES = ("insert", "eject", "eject_chain", "pair_insert", "pair", "tails", "move", "swap",
         "cross", "chain", "relay", "cycle", "replace", "reorder")
#: Move types allowed by default: all but ``chain``, which rarely improves a plan once the
#: ``move`` and ``swap`` moves ran and costs time (docs/planner.md, "creds-exchange").
DEFAULT_MOVES = tuple(x for x in MOVES if x != "chain")

#: A pair move: (gain, kind, fires it moves, new paths of the two UAVs).
PairMove = tuple[float, str, tuple[int, ...], dict[int, list[int]]]
#: A candidate move: (key, kind, resources, spec); the key sorts best first.
Candidate = tuple[tuple[Any, ...], str, tuple[int, ...], tuple[Any, ...]]
#: The move kinds :func:`scan` looks for, by their flag bit (``reorder``: relocations).
_SCAN_KINDS = ("reorder", "move", "swap", "insert", "replace", "eject")


def pair_moves(ev: Scorer, routes: list[Route], i: int, k: int, eps: float,
               enabled: frozenset[str], pair_exact: int, splits: pair_dp.Splits) -> list[PairMove]:
    """The costlier moves of the linked pair ``i < k``: ``(gain, kind, fires, new paths)``.

    ``pair`` (the exact re-split and re-order of the two routes' fires) when
    they hold at most ``pair_exact`` fires together (it subsumes every other
    move of the pair); otherwise the best ``tails`` (the exact re-split and
    re-order of the two routes' last ``pair_exact`` fires together, taken from
    the two routes as :func:`creds.exchange.pair_dp.tail_splits` says, the
    first fires kept: :func:`creds.exchange.pair_dp.tail_split`), ``cross`` (exchange of route
    tails) and ``chain`` (2-3 consecutive fires to the other route) moves.
    """
    ri, rk = routes[i], routes[k]
    Pi, Pk = ri.path, rk.path
    out: list[PairMove] = []
    if "pair" in enabled and 0 < len(Pi) + len(Pk) <= pair_exact:
        cur = float(ri.accs[-1]) + float(rk.accs[-1])
        res = splits.best(ev, i, k, Pi, Pk, cur - eps)
        if res is not None:
            tot, ni, nk = res
            out.append((cur - tot, "pair", tuple(sorted(Pi + Pk)), {i: ni, k: nk}))
        return out
    if "tails" in enabled and pair_exact > 0:
        cur = float(ri.accs[-1]) + float(rk.accs[-1])
        need = eps  # each programme is bounded by the best tails found so far
        best: PairMove | None = None
        for p, q in pair_dp.tail_splits(len(Pi), len(Pk), pair_exact):
            res = splits.tails(ev, i, k, ri, rk, p, q, cur - need)
            if res is not None:
                tot, ni, nk = res
                need = cur - tot
                best = (need, "tails", tuple(sorted(Pi[p:] + Pk[q:])), {i: ni, k: nk})
        if best is not None:
            out.append(best)
    if "cross" in enabled and (Pi or Pk):
        g, p, q = kernels.cross_gain(ev.K, ev.cand_mask, i, k, ri.arr, ri.bef, ri.accs, rk.arr,
                                     rk.bef, rk.accs, ev.area, eps)
        if p >= 0:
            out.append((float(g), "cross", tuple(sorted(Pi[p:] + Pk[q:])),
                        {i: Pi[:p] + Pk[q:], k: Pk[:q] + Pi[p:]}))
    if "chain" in enabled:
        for a, b in ((i, k), (k, i)):
            ra, rb = routes[a], routes[b]
            g, c, p, e = kernels.chain_gain(ev.K, ev.cand_mask, a, b, ra.arr, ra.bef, ra.accs,
                                            rb.arr, rb.bef, rb.accs, ev.area, eps)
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


def candidates(routes: list[Route], adj: npt.NDArray[np.bool_], unassigned: list[int],
               enabled: frozenset[str], eps: float, m: int
               ) -> tuple[list[Candidate], npt.NDArray[np.float64]]:
    """Every UAV's improving single-fire moves and re-orders, the best one per (UAVs
    involved, fire claimed), best first.

    Also returns ``score[i, k]``: the best gain of a single ``move`` or ``swap``
    between linked UAVs ``i`` and ``k`` (negative if none improves; ``-inf``
    if none is feasible), which ranks the partners for the costlier pair moves.
    """
    score = np.full((m, m), -np.inf)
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
    best: dict[tuple[tuple[int, ...], int], Candidate] = {}

    def offer(dcount: int, gain: float, kind: str, uavs: tuple[int, ...], fires: tuple[int, ...],
              claim: int, spec: tuple[Any, ...]) -> None:
        _offer(best, m, dcount, gain, kind, uavs, fires, claim, spec)

    ins_f = np.vstack([rt.ins for rt in routes])  # (m, n)
    ins_m = (np.vstack([rt.ins_minus for rt in routes if rt.path]) if R
             else np.empty((0, ins_f.shape[1])))
    flags = sum(1 << b for b, kind in enumerate(_SCAN_KINDS) if kind in enabled)
    codes, rows, gains = scan(uav_a, fire_a, rem_a, ins_f, ins_m, adj,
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
    if "eject_chain" in enabled and unassigned and R:
        ch_rows, ch_costs = chains.chain_scan(uav_a, fire_a, rem_a, ins_f, ins_m, adj,
                                              np.array(unassigned, dtype=np.int64),
                                              np.array(first, dtype=np.int64),
                                              np.array(lens, dtype=np.int64))
        for (x, ra, rb, w), c in zip(ch_rows.tolist(), ch_costs.tolist(), strict=True):
            i, k, u = uav_r[ra], uav_r[rb], unassigned[x]
            offer(1, -c, "eject_chain", tuple(sorted((i, k, w))), (fire_r[ra], fire_r[rb], u),
                  u, ("echain", i, pos_r[ra], u, k, pos_r[rb], w))
    if ("relay" in enabled or "cycle" in enabled) and R:
        tr_rows, tr_gains = chains.transfer_scan(uav_a, fire_a, rem_a, ins_f, ins_m, adj,
                                                 np.array(first, dtype=np.int64),
                                                 np.array(lens, dtype=np.int64), float(eps),
                                                 "cycle" in enabled)
        for (ra, rb, rc, w), g in zip(tr_rows.tolist(), tr_gains.tolist(), strict=True):
            i, k = uav_r[ra], uav_r[rb]
            if rc < 0:
                if "relay" in enabled:
                    offer(0, g, "relay", tuple(sorted((i, k, w))), (fire_r[ra], fire_r[rb]), -1,
                          ("relay", i, pos_r[ra], k, pos_r[rb], w))
            elif "cycle" in enabled:
                offer(0, g, "cycle", tuple(sorted((i, k, w))),
                      (fire_r[ra], fire_r[rb], fire_r[rc]), -1,
                      ("cycle", i, pos_r[ra], k, pos_r[rb], w, pos_r[rc]))
    if "reorder" in enabled:
        for i, rt in enumerate(routes):
            g, newpath = rt.rev
            if g > eps:
                offer(0, g, "reorder", (i,), (), -1, ("paths", {i: newpath}))
    score = np.maximum(score, score.T)
    return sorted(best.values(), key=lambda c: c[0]), score


@kernel
def scan(ur, fr, rem, ins_f, ins_m, adj, U, eps, flags, score):  # type: ignore[no-untyped-def]
    """The improving single-fire moves of every UAV, from the move tables, in one pass.

    Row ``r`` is task ``r`` of the concatenated paths (UAV ``ur[r]``, fire
    ``fr[r]``, removal saving ``rem[r]``, insertion row ``ins_m[r]`` of its path
    without it); ``ins_f[k]`` is UAV ``k``'s insertion row, ``U`` the unassigned
    fires; a gain is the removal saving(s) less the insertion cost(s). Returns ``(code,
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


def _offer(best: dict[tuple[tuple[int, ...], int], Candidate], m: int, dcount: int, gain: float,
           kind: str, uavs: tuple[int, ...], fires: tuple[int, ...], claim: int,
           spec: tuple[Any, ...]) -> None:
    """Keep a move in ``best`` if it is the best so far of its (UAVs involved, fire claimed)."""
    key = (-dcount, -gain, MOVES.index(kind), uavs, fires)
    g = (uavs, claim)
    cur = best.get(g)
    if cur is None or key < cur[0]:
        res = uavs + ((m + claim,) if claim >= 0 else ())
        best[g] = (key, kind, res, spec)


def pair_candidates(pair_moves: dict[tuple[int, int], list[PairMove]], m: int) -> list[Candidate]:
    """The pair moves as candidates (the best one per UAV pair), keyed as :func:`candidates`
    keys its moves."""
    best: dict[tuple[tuple[int, ...], int], Candidate] = {}
    for (i, k), lst in pair_moves.items():
        for g, kind, fires, newpaths in lst:
            _offer(best, m, 0, g, kind, (i, k), fires, -1, ("paths", newpaths))
    return list(best.values())


def insert_candidates(moves: list[tuple[float, tuple[int, ...], int, dict[int, list[int]],
                                         list[list[int]]]], m: int) -> list[Candidate]:
    """The pair insertions (:func:`creds.exchange.inserts.insert_moves`) as candidates (the best
    one per UAVs involved and fire claimed), keyed as :func:`candidates` keys its moves."""
    best: dict[tuple[tuple[int, ...], int], Candidate] = {}
    for g, fires, u, newpaths, lk in moves:
        _offer(best, m, 1, g, "pair_insert", tuple(sorted(newpaths)), fires, u,
               ("paths", newpaths, lk))
    return list(best.values())


def match(cands: list[Candidate], m: int) -> tuple[list[Candidate], int]:
    """Locally dominant matching, repeated until no free UAV has a mutual proposal.

    A candidate is executed when it is the best remaining proposal of every
    resource it uses (its UAVs, and the unassigned fire it claims). Returns the
    chosen candidates (in key order) and the proposals sent (one per free UAV
    per step whose best move involves a partner).
    """
    avail = cands
    used: set[int] = set()
    chosen: list[Candidate] = []
    proposals = 0
    while True:
        avail = [c for c in avail if not used.intersection(c[2])]
        if not avail:
            break
        top: dict[int, Candidate] = {}
        for c in avail:
            for r in c[2]:
                top.setdefault(r, c)
        # a free UAV whose best move involves a partner proposes it to that partner
        proposals += sum(1 for r, c in top.items() if r < m and len(c[0][3]) >= 2)
        for c in avail:
            if all(top[r] is c for r in c[2]) and not used.intersection(c[2]):
                chosen.append(c)
                used.update(c[2])
    chosen.sort(key=lambda c: c[0])
    return chosen, proposals


def apply(spec: tuple[Any, ...], routes: list[Route]) -> dict[int, list[int]]:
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
        return {i: _without(routes[i].path, p),
                k: _insert(routes[k].path, int(routes[k].eta[j]), j)}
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
    if kind == "echain":
        _, i, p, u, k, q, w = spec
        ri, rk, rw = routes[i], routes[k], routes[w]
        a, b = ri.path[p], rk.path[q]
        return {i: _insert(_without(ri.path, p), int(ri.eta_minus[p, u]), u),
                k: _insert(_without(rk.path, q), int(rk.eta_minus[q, a]), a),
                w: _insert(rw.path, int(rw.eta[b]), b)}
    if kind == "relay":
        _, i, p, k, q, w = spec
        ri, rk, rw = routes[i], routes[k], routes[w]
        a, b = ri.path[p], rk.path[q]
        return {i: _without(ri.path, p),
                k: _insert(_without(rk.path, q), int(rk.eta_minus[q, a]), a),
                w: _insert(rw.path, int(rw.eta[b]), b)}
    if kind == "cycle":
        _, i, p, k, q, w, s = spec
        ri, rk, rw = routes[i], routes[k], routes[w]
        a, b, c = ri.path[p], rk.path[q], rw.path[s]
        return {i: _insert(_without(ri.path, p), int(ri.eta_minus[p, c]), c),
                k: _insert(_without(rk.path, q), int(rk.eta_minus[q, a]), a),
                w: _insert(_without(rw.path, s), int(rw.eta_minus[s, b]), b)}
    raise AssertionError(kind)  # pragma: no cover


def links(spec: tuple[Any, ...]) -> list[list[int]]:
    """The links a move of three UAVs runs over (``eject_chain``: ``i``-``k``, ``k``-``l``)."""
    if spec[0] == "paths":
        return [list(x) for x in spec[2]]
    if spec[0] == "echain":
        return [[spec[1], spec[4]], [spec[4], spec[6]]]
    if spec[0] == "relay":
        return [[spec[1], spec[3]], [spec[3], spec[5]]]
    if spec[0] == "cycle":
        return [[spec[1], spec[3]], [spec[3], spec[5]], [spec[5], spec[1]]]
    raise AssertionError(spec[0])  # pragma: no cover


@warm_up
def _warm() -> None:
    fires = np.arange(3, dtype=np.int64)
    rows = np.ones((3, 3))
    scan(fires, fires, np.zeros(3), rows, rows.copy(), np.ones((2, 2), dtype=bool),
         np.empty(0, dtype=np.int64), 0.0, 63, np.zeros((2, 2)))
