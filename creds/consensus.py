"""Conflict-aware consensus (the paper's Algorithm 2) and the full CBBA rule table.

Each UAV ``i`` holds a row of the winning bids ``Y[i]`` (lowest known bid per
task, ``inf`` if none), of the winners ``Z[i]`` (UAV index, :data:`NONE` if
none) and, for the CBBA table, of timestamps ``S[i, k]`` (round at which ``i``
last received information that originated from ``k``, directly or relayed).

One *synchronous round*: every UAV sends the rows it holds at the start of the
round to its neighbours; every receiver applies the rules to the messages of
its neighbours, in increasing sender index, starting from its own row. A
receiver never sees a row that it did not receive, so information crosses the
graph one hop per round (no central shortcut).

Bids are costs (lower is better). Ties are broken by the lower UAV index, so
every UAV resolves a tie the same way and the outcome is deterministic.

Two rule sets:

``paper``
    Algorithm 2 of the paper, for a complete graph: adopt a sender's own
    claim if the receiver believed that sender, believed nobody, or the bid is
    better; otherwise, if the receiver believed the sender and the sender no
    longer claims the task, reset.
``cbba``
    Table 1 of Choi, Brunet and How (2009), "Consensus-Based Decentralized
    Auctions for Robust Task Allocation", with timestamps, so that information
    relayed over several hops (a third UAV's claim, a release) is handled
    correctly on any connected graph.

Both run as compiled kernels (:func:`creds.kernels.paper_round`,
:func:`creds.kernels.cbba_round`), task by task in the order described.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from . import kernels

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
BoolArray = npt.NDArray[np.bool_]

#: "No winner" in ``Z``.
NONE = -1
RULES = ("paper", "cbba")


def better(y1: npt.ArrayLike, a1: npt.ArrayLike, y2: npt.ArrayLike, a2: npt.ArrayLike) -> BoolArray:
    """Whether bid ``y1`` of UAV ``a1`` beats bid ``y2`` of UAV ``a2`` (lower bid, then lower index).

    A finite bid always beats ``inf``; ``inf`` never beats anything.
    """
    y1, y2 = np.asarray(y1), np.asarray(y2)
    return (y1 < y2) | ((y1 == y2) & np.isfinite(y1) & (np.asarray(a1) < np.asarray(a2)))


class Beliefs:
    """The per-UAV winning bids, winners and timestamps of ``m`` UAVs over ``n`` tasks.

    Row ``i`` belongs to UAV ``i``: it is written only by UAV ``i``'s own
    bundle phase and by the messages it receives. The timestamps are only
    maintained (and used) by the ``cbba`` rules.
    """

    def __init__(self, m: int, n: int):
        self.m, self.n = m, n
        self.Y = np.full((m, n), np.inf)
        self.Z = np.full((m, n), NONE, dtype=np.int64)
        # timestamps, one extra column so that S[:, NONE] (the last column) is a
        # harmless -inf for "no winner"
        self.S = np.full((m, m + 1), -np.inf)
        np.fill_diagonal(self.S[:, :m], 0.0)
        #: rows changed by the last consensus round (all True before the first)
        self.changed_rows = np.ones(m, dtype=bool)

    def copy(self) -> Beliefs:
        """A deep copy."""
        out = Beliefs.__new__(Beliefs)
        out.m, out.n = self.m, self.n
        out.Y, out.Z, out.S = self.Y.copy(), self.Z.copy(), self.S.copy()
        out.changed_rows = self.changed_rows.copy()
        return out

    def agree(self, members: list[int] | None = None) -> bool:
        """Whether the UAVs in ``members`` (all by default) hold the same winners."""
        Z = self.Z if members is None else self.Z[members]
        return bool(np.all(Z == Z[0]))


def consensus_round(beliefs: Beliefs, adj: BoolArray, rnd: int, rules: str = "paper") -> int:
    """Run one synchronous message round in place; return the number of changed entries.

    An entry is one (UAV, task) pair whose winner or winning bid changed.

    Parameters
    ----------
    beliefs
        The UAVs' rows; updated in place.
    adj
        ``(m, m)`` boolean adjacency (symmetric, no self loops).
    rnd
        Round number (the timestamp of the messages sent this round).
    rules
        ``"paper"`` or ``"cbba"`` (see the module docstring).
    """
    if rules not in RULES:
        raise ValueError(f"unknown consensus rules {rules!r}; choose one of {', '.join(RULES)}")
    indptr, indices = csr(adj)
    rows = np.zeros(beliefs.m, dtype=bool)
    Y, Z = beliefs.Y, beliefs.Z
    if rules == "cbba":
        S = beliefs.S
        out = kernels.cbba_round(Y, Z, S, np.empty_like(Y), np.empty_like(Z), np.empty_like(S),
                                 indptr, indices, float(rnd), rows)
    else:
        out = kernels.paper_round(Y, Z, np.empty_like(Y), np.empty_like(Z), indptr, indices,
                                  rows)
    beliefs.changed_rows = rows
    return int(out)


_CSR: dict[tuple[int, bytes], tuple[IntArray, IntArray]] = {}


def csr(adj: BoolArray) -> tuple[IntArray, IntArray]:
    """Receivers of every sender (column ``k`` of ``adj``), ascending, as CSR arrays.

    Cached per adjacency matrix: a planner calls it once per consensus round.
    The arrays are shared; callers do not modify them.
    """
    m = len(adj)
    key = (m, np.packbits(adj).tobytes())
    hit = _CSR.get(key)
    if hit is not None:
        return hit
    lists = [np.flatnonzero(adj[:, k]) for k in range(m)]
    indptr = np.zeros(m + 1, dtype=np.int64)
    indptr[1:] = np.cumsum([len(x) for x in lists])
    indices = np.concatenate(lists).astype(np.int64) if m else np.zeros(0, dtype=np.int64)
    if len(_CSR) > 256:
        _CSR.clear()
    _CSR[key] = (indptr, indices)
    return indptr, indices
