"""The consensus rounds: the paper's rules (Algorithm 2) and CBBA's rule table with timestamps.

The rules are documented in :mod:`creds.consensus`; every UAV's beliefs are a
row of the winning bids ``Y``, the winners ``Z`` and (CBBA) the timestamps.
"""

from __future__ import annotations

import math

from .registry import NONE, BoolArray, FloatArray, IntArray, kernel


@kernel
def _count_changed(Y: FloatArray, Z: IntArray, Ys: FloatArray, Zs: IntArray,
                   changed_rows: BoolArray) -> int:
    """(UAV, task) entries whose winner or bid differs from the round's start; per-row flags."""
    m, n = Y.shape
    total = 0
    for i in range(m):
        row = 0
        for j in range(n):
            if Z[i, j] != Zs[i, j] or Y[i, j] != Ys[i, j]:
                row += 1
        changed_rows[i] = row > 0
        total += row
    return total


@kernel
def paper_round(Y: FloatArray, Z: IntArray, Ys: FloatArray, Zs: IntArray, indptr: IntArray,
                indices: IntArray, changed_rows: BoolArray) -> int:
    """One synchronous round of the paper's rules (Algorithm 2), in place.

    Every UAV sends the row it held at the start of the round (copied into
    ``Ys``, ``Zs``) to its neighbours (``indices[indptr[k]:indptr[k + 1]]``
    for sender ``k``); receivers apply the senders' messages in increasing
    sender order. Rule, for each task: adopt the sender's own claim if the
    receiver believed the sender, believed nobody, or the bid is better
    (equal bids: lower UAV index); else, if the receiver believed the sender
    and the sender no longer claims it, reset. Returns the number of
    (UAV, task) entries whose winner or bid changed; sets ``changed_rows``.
    """
    m, n = Y.shape
    Ys[:, :] = Y
    Zs[:, :] = Z
    for k in range(m):
        for p in range(indptr[k], indptr[k + 1]):
            r = indices[p]
            for j in range(n):
                zk = Zs[k, j]
                zr = Z[r, j]
                claim = zk == k
                mine = zr == k
                if claim:
                    yk = Ys[k, j]
                    yr = Y[r, j]
                    if mine or zr == NONE or yk < yr or (yk == yr and k < zr):
                        Y[r, j] = yk
                        Z[r, j] = zk
                elif mine:
                    Y[r, j] = math.inf
                    Z[r, j] = NONE
    return _count_changed(Y, Z, Ys, Zs, changed_rows)


@kernel
def cbba_round(Y: FloatArray, Z: IntArray, S: FloatArray, Ys: FloatArray, Zs: IntArray,
               Ss: FloatArray, indptr: IntArray, indices: IntArray, rnd: float,
               changed_rows: BoolArray) -> int:
    """One synchronous round of CBBA's rule table with timestamps, in place.

    Table 1 of Choi, Brunet and How (2009), min-bid form (``creds.consensus``).
    ``S[i, k]`` is the round of the latest information UAV ``i`` holds that
    originated from ``k``; its last column (index ``m``) stands for "no
    winner" and stays ``-inf``. Every UAV sends the rows it held at the start
    of the round (copied into ``Ys``, ``Zs``, ``Ss``; its own timestamp set
    to ``rnd``); receivers apply the senders in increasing order: per task,
    update (adopt the sender's bid and winner), reset (no winner) or leave;
    then ``S[i] = max(S[i], S_k)`` and ``S[i, k] = rnd``. Returns the number
    of (UAV, task) entries whose winner or bid changed; sets ``changed_rows``.
    """
    m, n = Y.shape
    Ys[:, :] = Y
    Zs[:, :] = Z
    Ss[:, :] = S
    for k in range(m):
        Ss[k, k] = rnd
    for k in range(m):
        for p in range(indptr[k], indptr[k + 1]):
            i = indices[p]
            for j in range(n):
                zk = Zs[k, j]
                zi = Z[i, j]
                yk = Ys[k, j]
                yi = Y[i, j]
                ck = m if zk == NONE else zk
                ci = m if zi == NONE else zi
                s_k_zk = Ss[k, ck]
                s_i_zk = S[i, ck]
                newer_zk = s_k_zk > s_i_zk
                newer_zi = Ss[k, ci] > S[i, ci]
                beat = yk < yi or (yk == yi and math.isfinite(yk) and zk < zi)
                upd = False
                rst = False
                zi_other = zi != i and zi != k and zi != NONE
                if zk == k:  # 1. the sender claims the task itself
                    if zi == i:
                        upd = beat
                    elif zi == k or zi == NONE:
                        upd = True
                    else:
                        upd = newer_zi or beat
                elif zk == i:  # 2. the sender thinks the receiver won
                    if zi == k:
                        rst = True
                    elif zi_other:
                        rst = newer_zi
                elif zk != NONE:  # 3. the sender thinks a third UAV won
                    if zi == i:
                        upd = newer_zk and beat
                    elif zi == k:
                        upd = newer_zk
                        rst = not newer_zk
                    elif zi_other:
                        if zi == zk:
                            upd = newer_zk
                        else:
                            upd = (newer_zk and newer_zi) or (newer_zk and beat)
                            rst = (not upd) and newer_zi and s_i_zk > s_k_zk
                    else:
                        upd = newer_zk
                else:  # 4. the sender knows no winner
                    if zi == k:
                        upd = True
                    elif zi_other:
                        upd = newer_zi
                if upd:
                    Y[i, j] = yk
                    Z[i, j] = zk
                elif rst:
                    Y[i, j] = math.inf
                    Z[i, j] = NONE
            for c in range(m):
                if Ss[k, c] > S[i, c]:
                    S[i, c] = Ss[k, c]
            S[i, k] = rnd
    return _count_changed(Y, Z, Ys, Zs, changed_rows)
