"""Sharing of detections between the mission's UAVs (partial observability).

:class:`Sharing` is the part of the mission's event loop
(:class:`creds.mission.simulation._Sim`) that decides who learns a detection. The
communication graph at time ``t`` links two UAVs closer than ``comm_range``
metres at ``t`` (``None``: every pair, a complete graph), as
:func:`creds.comm.range_limited` does for the planner.

``sharing="none"``
    The paper's ``D_i``: a UAV knows only the fires it has detected itself
    (the planner's consensus still runs over its own graph; the study passes
    it the same ``comm_range``).
``sharing="graph"``
    Instant flooding: at the detection every UAV connected to the detector
    by a chain of links learns the fire at once (no time passes per hop).
``sharing="hops"``
    Relays hop by hop on a clock: at every tick ``k hop_dt`` (``hop_dt`` s,
    default the search step ``dt``) every UAV sends each active fire it knew
    *before the tick* to every neighbour linked to it *at the tick*; a
    receiver learns it at the tick (a ``receive`` event, a delivery
    ``(time, sender, receiver, fire)`` with the lowest-index sender). So a
    detection made at ``t`` reaches the detector's neighbours at the first
    tick after ``t``, their neighbours one tick later, and never crosses a
    missing link; a UAV out of everybody's range learns nothing until a link
    forms. Ticks run only while some active fire is known to some UAVs and
    not to others.
``sharing="bids"``
    A reading of the paper's consensus: a UAV knows its own detections
    (``D_i``) and every fire some UAV has bid on. The consensus messages
    carry each UAV's winning bids, so once a replan has put a fire on some
    UAV's route the whole team (the planner's communication graph, complete
    here) knows it from then on (a ``receive`` event at the replan); a fire
    nobody could fit on a route stays known to its detectors only. Such a
    fire, dropped from one route by a later replan, can then go to another
    UAV.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from .results import ACTIVE

FloatArray = npt.NDArray[np.float64]

#: Detection-sharing modes of :func:`creds.mission.simulate`.
SHARING = ("graph", "none", "hops", "bids")


def links(positions: FloatArray, comm_range: float | None) -> npt.NDArray[np.bool_]:
    """``(m, m)`` adjacency of UAVs closer than ``comm_range`` (no self loops; ``None``: complete)."""
    m = len(positions)
    if comm_range is None:
        adj = np.ones((m, m), dtype=bool)
    else:
        d = np.linalg.norm(positions[:, None, :] - positions[None, :, :], axis=-1)
        adj = d <= comm_range
    np.fill_diagonal(adj, False)
    return adj


def components(adj: npt.NDArray[np.bool_]) -> npt.NDArray[np.int64]:
    """Connected-component label of every UAV (labels ``0, 1, ...`` in order of first UAV)."""
    m = len(adj)
    comp = np.full(m, -1, dtype=np.int64)
    c = 0
    for s in range(m):
        if comp[s] >= 0:
            continue
        stack = [s]
        comp[s] = c
        while stack:
            u = stack.pop()
            for w in np.flatnonzero(adj[u] & (comp < 0)):
                comp[w] = c
                stack.append(int(w))
        c += 1
    return comp


class Sharing:
    """Who learns a detection (a mixin of the mission's event loop; state set by its ``__init__``)."""

    m: int
    sharing: str
    comm_range: float | None
    hop_dt: float
    known: npt.NDArray[np.bool_]
    status: npt.NDArray[np.int8]
    events: list[tuple[float, str, int, int]]
    pending: set[int]
    deliveries: list[tuple[float, int, int, int]]

    if TYPE_CHECKING:  # provided by the other mixins of the event loop
        def positions(self, t: float) -> FloatArray: ...  # creds.mission.search_loop.SearchLoop

    def learn_bids(self, t: float, routes: tuple[tuple[int, ...], ...]) -> None:
        """``sharing="bids"``: every UAV learns, at ``t``, each fire a UAV's route now holds."""
        if self.sharing != "bids":
            return
        planned = sorted({j for r in routes for j in r})
        for j in planned:
            for i in np.flatnonzero(~self.known[:, j]).tolist():
                self.known[i, j] = True
                self.events.append((t, "receive", i, j))

    def share(self, t: float, i: int, j: int) -> None:
        """UAV ``i`` detected fire ``j`` at ``t``: it knows ``j``, and so does its component under ``graph``."""
        if self.sharing == "graph":
            comp = self._components(t)
            self.known[comp == comp[i], j] = True
        else:
            self.known[i, j] = True

    def _components(self, t: float) -> npt.NDArray[np.int64]:
        """Connected components of the communication graph at ``t``."""
        if self.comm_range is None or self.m <= 1:
            return np.zeros(self.m, dtype=np.int64)
        return components(links(self.positions(t), self.comm_range))

    # ------------------------------------------------------- hop-by-hop relays
    def _relay_open(self) -> bool:
        """Some active fire is known to some UAVs and not to others."""
        act = self.status == ACTIVE
        if not act.any():
            return False
        k = self.known[:, act]
        return bool((k.any(axis=0) & ~k.all(axis=0)).any())

    def next_relay(self, t: float) -> float:
        """The next relay tick strictly after ``t`` (``inf`` unless ``sharing="hops"`` has work)."""
        if self.sharing != "hops" or self.m <= 1 or not self._relay_open():
            return math.inf
        return (math.floor(t / self.hop_dt + 1e-9) + 1) * self.hop_dt

    def relay(self, t: float) -> None:
        """One hop at tick ``t``: every UAV sends the active fires it knows to its neighbours."""
        act = np.flatnonzero(self.status == ACTIVE)
        if act.size == 0:
            return
        adj = links(self.positions(t), self.comm_range)
        before = self.known[:, act].copy()
        for r in range(self.m):
            senders = np.flatnonzero(adj[r])
            if senders.size == 0:
                continue
            heard = before[senders]
            new = heard.any(axis=0) & ~before[r]
            for k in np.flatnonzero(new).tolist():
                j = int(act[k])
                s = int(senders[int(np.argmax(heard[:, k]))])
                self.known[r, j] = True
                self.deliveries.append((t, s, r, j))
                self.events.append((t, "receive", r, j))
                self.pending.add(j)
