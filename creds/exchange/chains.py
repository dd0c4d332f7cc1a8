"""Ejection chains: an unassigned fire taken by a UAV whose fire is passed on along two links.

The ``eject_chain`` move (:mod:`creds.exchange.moves`) of UAVs ``i``, ``k``
and ``l``, ``k`` linked to ``i`` and ``l`` to ``k``: ``i`` takes an
unassigned fire ``u`` and gives one of its fires ``a`` to ``k``, which gives
one of its own fires ``b`` to ``l`` (each insertion at its best position:
``i``'s path without ``a``, ``k``'s without ``b``, ``l``'s whole path). One
more fire saved, where ``eject`` (``a`` straight to a neighbour) has no room.
All three costs are read off the move tables of
:func:`creds.exchange.scoring.tables` (what ``k`` tells ``i`` is, per fire
``a`` of ``i``, its best way to take ``a`` and pass one fire on to a
neighbour other than ``i``: the ``relay`` message of
:mod:`creds.exchange.messages`), in one compiled pass (:func:`chain_scan`).
"""

from __future__ import annotations

import numpy as np

from .jit import kernel, warm_up


@kernel
def chain_scan(ur, fr, rem, ins_f, ins_m, adj, U, first, lens):  # type: ignore[no-untyped-def]
    """The best feasible ejection chain per (unassigned fire, first UAV, second UAV).

    Row ``r`` is task ``r`` of the concatenated paths (UAV ``ur[r]``, fire
    ``fr[r]``, removal saving ``rem[r]``, insertion row ``ins_m[r]`` of its
    path without it); ``ins_f[k]`` is UAV ``k``'s insertion row; ``U`` the
    unassigned fires; UAV ``k``'s tasks are rows ``first[k]`` to ``first[k] +
    lens[k] - 1``. Returns ``(rows, costs)``: per chain ``(x, ra, rb, l)``
    (``U[x]`` into the path of ``ur[ra]`` without its task ``ra``, that task
    into the path of ``ur[rb]`` without ``rb``, task ``rb`` into ``l``'s path)
    and its figure increase, for every ``(x, ur[ra], ur[rb])`` that has one
    (the least; ties to the first found).
    """
    R = len(ur)
    m = ins_f.shape[0]
    nu = len(U)
    # the two best receivers of every task: linked to its UAV (not the UAV itself)
    l1 = np.full(R, -1, dtype=np.int64)
    l2 = np.full(R, -1, dtype=np.int64)
    c1 = np.full(R, np.inf)
    c2 = np.full(R, np.inf)
    for r in range(R):
        k = ur[r]
        for w in range(m):
            if w == k or not adj[k, w]:
                continue
            c = ins_f[w, fr[r]]
            if c < c1[r]:
                l2[r], c2[r] = l1[r], c1[r]
                l1[r], c1[r] = w, c
            elif c < c2[r]:
                l2[r], c2[r] = w, c
    best = np.full((nu, m, m), np.inf)
    arg = np.full((nu, m, m, 3), -1, dtype=np.int64)
    cnt = 0
    for x in range(nu):
        u = U[x]
        for ra in range(R):
            i = ur[ra]
            ca = ins_m[ra, u] - rem[ra]
            if not ca < np.inf:
                continue
            a = fr[ra]
            for k in range(m):
                if k == i or not adj[i, k]:
                    continue
                for rb in range(first[k], first[k] + lens[k]):
                    cb = ins_m[rb, a] - rem[rb]
                    if not cb < np.inf:
                        continue
                    if l1[rb] == i:
                        w, cl = l2[rb], c2[rb]
                    else:
                        w, cl = l1[rb], c1[rb]
                    if w < 0 or not cl < np.inf:
                        continue
                    tot = ca + cb + cl
                    if tot < best[x, i, k]:
                        if best[x, i, k] == np.inf:
                            cnt += 1
                        best[x, i, k] = tot
                        arg[x, i, k, 0], arg[x, i, k, 1], arg[x, i, k, 2] = ra, rb, w
    rows = np.empty((cnt, 4), dtype=np.int64)
    costs = np.empty(cnt)
    c = 0
    for x in range(nu):
        for i in range(m):
            for k in range(m):
                if best[x, i, k] < np.inf:
                    rows[c, 0] = x
                    rows[c, 1], rows[c, 2], rows[c, 3] = arg[x, i, k, 0], arg[x, i, k, 1], \
                        arg[x, i, k, 2]
                    costs[c] = best[x, i, k]
                    c += 1
    return rows, costs


@kernel
def transfer_scan(ur, fr, rem, ins_f, ins_m, adj, first, lens, eps, cycles):  # type: ignore[no-untyped-def]
    """The best improving transfer chain and cycle per (first, second, third UAV).

    Rows as for :func:`chain_scan`. A chain gives task ``ra`` of UAV ``i`` to
    ``k`` (linked), into ``k``'s path without its task ``rb``, which goes to
    ``l`` (linked to ``k``, not ``i``) at its best position; a cycle (with
    ``cycles``) also gives task ``rc`` of ``l`` to ``i`` (linked to ``l``), into
    ``i``'s path without ``ra``, and puts ``rb`` into ``l``'s path without
    ``rc``. Only partial moves that already gain more than ``eps`` (``ra`` out,
    ``rb`` out, ``ra`` into ``k``) are extended. Returns ``(rows, gains)``:
    per move ``(ra, rb, rc, l)`` (``rc = -1`` for a chain) with a gain above
    ``eps``, the best one per ``(i, k, l)`` (ties to the first found).
    """
    R = len(ur)
    m = ins_f.shape[0]
    best = np.full((m, m, m), eps)
    arg = np.full((m, m, m, 3), -1, dtype=np.int64)
    cnt = 0
    for ra in range(R):
        i = ur[ra]
        a = fr[ra]
        for k in range(m):
            if k == i or not adj[i, k]:
                continue
            for rb in range(first[k], first[k] + lens[k]):
                g2 = rem[ra] + rem[rb] - ins_m[rb, a]
                if not g2 > eps:
                    continue
                b = fr[rb]
                for w in range(m):
                    if w == i or w == k or not adj[k, w]:
                        continue
                    g = g2 - ins_f[w, b]
                    if g > best[i, k, w]:
                        if arg[i, k, w, 0] < 0:
                            cnt += 1
                        best[i, k, w] = g
                        arg[i, k, w, 0], arg[i, k, w, 1], arg[i, k, w, 2] = ra, rb, -1
                    if not cycles or not adj[w, i]:
                        continue
                    for rc in range(first[w], first[w] + lens[w]):
                        g = g2 + rem[rc] - ins_m[rc, b] - ins_m[ra, fr[rc]]
                        if g > best[i, k, w]:
                            if arg[i, k, w, 0] < 0:
                                cnt += 1
                            best[i, k, w] = g
                            arg[i, k, w, 0], arg[i, k, w, 1], arg[i, k, w, 2] = ra, rb, rc
    rows = np.empty((cnt, 4), dtype=np.int64)
    gains = np.empty(cnt)
    c = 0
    for i in range(m):
        for k in range(m):
            for w in range(m):
                if arg[i, k, w, 0] >= 0:
                    rows[c, 0], rows[c, 1], rows[c, 2] = arg[i, k, w, 0], arg[i, k, w, 1], \
                        arg[i, k, w, 2]
                    rows[c, 3] = w
                    gains[c] = best[i, k, w]
                    c += 1
    return rows, gains


@warm_up
def _warm() -> None:
    ur = np.array([0, 1], dtype=np.int64)
    rows = np.ones((2, 3))
    chain_scan(ur, np.array([0, 1], dtype=np.int64), np.zeros(2), np.ones((3, 3)), rows,
               np.ones((3, 3), dtype=bool), np.array([2], dtype=np.int64),
               np.array([0, 1, 2], dtype=np.int64), np.array([1, 1, 0], dtype=np.int64))
    transfer_scan(ur, np.array([0, 1], dtype=np.int64), np.zeros(2), np.ones((3, 3)), rows,
                  np.ones((3, 3), dtype=bool), np.array([0, 1, 2], dtype=np.int64),
                  np.array([1, 1, 0], dtype=np.int64), 0.0, True)
