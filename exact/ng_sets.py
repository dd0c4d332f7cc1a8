"""Dynamic ng-sets: which routes are ng-routes, and what forbids the cycles an LP uses.

An ng-route of UAV ``i`` may revisit fire ``k`` only after ``k`` has left its
memory: the memory after fire ``j`` is ``(memory & ng[j]) | {j}``
(:func:`exact.labelling._price`). When the master LP of branch-and-price uses
a route ``.. k a b .. k ..``, adding ``k`` to the ng-sets of ``a, b, ..`` (the
fires between its two visits) keeps ``k`` in the memory, so the route is no
longer an ng-route and the relaxation is tighter (Roberti and Mingozzi's
dynamic ng-routes, 2014).
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from .fireset import Sets


def _bit(k: int) -> tuple[int, np.int64]:
    return k >> 6, np.left_shift(np.int64(1), np.int64(k & 63))


def is_ng_route(ng: Sets, r: tuple[int, ...]) -> bool:
    """Whether ``r`` is an ng-route of the ng-sets ``ng`` (no fire in its memory revisited)."""
    if len(set(r)) == len(r):
        return True
    mem = np.zeros(ng.shape[1], dtype=np.int64)
    for k in r:
        w, b = _bit(k)
        if mem[w] & b:
            return False
        mem = mem & ng[k]
        mem[w] |= b
    return True


def forbid_cycles(ng: Sets, columns: list[tuple[int, tuple[int, ...]]],
                  x: npt.NDArray[np.float64]) -> bool:
    """Add to ``ng`` (in place) what forbids the cycles of the columns with ``x > 0``.

    Returns whether any fire was added.
    """
    added = False
    for n, v in enumerate(x[: len(columns)]):
        r = columns[n][1]
        if v <= 1e-9 or len(set(r)) == len(r):
            continue
        seen: dict[int, int] = {}
        for q, k in enumerate(r):
            if k in seen:
                w, b = _bit(k)
                for j in r[seen[k] + 1:q]:
                    if not ng[j, w] & b:
                        ng[j, w] |= b
                        added = True
            seen[k] = q
    return added
