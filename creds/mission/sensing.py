"""Sensing in the mission: when a UAV first has a fire within its sensing radius, and what it then knows.

:class:`Sensing` is the part of the mission's event loop
(:class:`creds.mission.simulation._Sim`) that finds detections and records them.

* ``full`` observability: every ignited fire is known to every UAV at its
  ignition (an ``ignite`` event).
* ``partial``: UAV ``i`` detects fire ``j`` at the first instant the centre of
  ``j`` (ignited, not out) comes within ``r_sen_i`` of ``i`` along its current
  straight segment (:func:`creds.kernels.detection_times`, exact); the
  detection is a ``detect`` event and goes into ``known[i, j]`` (the paper's
  ``D_i``: knowledge is kept). What the other UAVs learn of it is
  :mod:`creds.mission.sharing`'s business (:meth:`creds.mission.sharing.Sharing.share`).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from .. import kernels
from .results import ACTIVE

FloatArray = npt.NDArray[np.float64]


class Sensing:
    """Detections (a mixin of the mission's event loop; state set by its ``__init__``)."""

    m: int
    n: int
    partial: bool
    known: npt.NDArray[np.bool_]
    status: npt.NDArray[np.int8]
    t0: FloatArray
    detect: FloatArray
    fxy: FloatArray
    rsen: FloatArray
    p0: FloatArray
    p1: FloatArray
    s0: FloatArray
    s1: FloatArray
    events: list[tuple[float, str, int, int]]
    pending: set[int]

    if TYPE_CHECKING:  # provided by the other mixins of the event loop
        def positions(self, t: float) -> FloatArray: ...  # creds.mission.search_loop.SearchLoop

        def segment_positions(self, t: float) -> FloatArray: ...  # creds.mission.search_loop.SearchLoop

        def share(self, t: float, i: int, j: int) -> None: ...  # creds.mission.sharing.Sharing

    def next_detection(self, t: float) -> tuple[float, npt.NDArray[np.bool_]]:
        """Earliest time ``>= t`` some UAV senses a fire it does not know, and the pairs then."""
        n = self.n
        if n == 0:
            return math.inf, np.zeros((self.m, 0), dtype=bool)
        if not self.partial:
            unk = (self.status == ACTIVE) & ~self.known[0]
            times = np.where(unk, np.maximum(self.t0, t), np.inf)  # not the timing rule: known at ignition
            tau = float(times.min())
            pairs = np.broadcast_to(times <= tau, (self.m, n)) if math.isfinite(tau) else None
            return tau, (pairs if pairs is not None else np.zeros((self.m, n), dtype=bool))
        cand = np.empty((self.m, n), dtype=np.bool_)  # not out, not known to the UAV
        if not kernels.open_unknown(self.known, self.status, cand):
            return math.inf, np.zeros((self.m, n), dtype=bool)
        pos = self.segment_positions(t)  # a blind walker has no candidate
        times = np.empty((self.m, n))
        tau = kernels.detection_times(pos, self.p0, self.p1, self.s0, self.s1, self.fxy,
                                      self.rsen, self.t0, cand, float(t), times)
        if not math.isfinite(tau):
            return math.inf, np.zeros((self.m, n), dtype=bool)
        return tau, times <= tau + 1e-9

    def next_detection_initial(self) -> tuple[float, npt.NDArray[np.bool_]]:
        """Detections at time 0 from the start positions (UAVs not yet moving)."""
        self.s0[:] = 0.0
        self.s1[:] = 0.0
        return self.next_detection(0.0)

    def learn(self, t: float, pairs: npt.NDArray[np.bool_]) -> None:
        """Record the detections ``pairs`` at ``t`` and share them (:meth:`share`)."""
        if not self.partial:
            new = np.flatnonzero(pairs[0] & ~self.known[0])
            self.known[:, new] = True
            for jn in new.tolist():
                self.detect[jn] = t
                self.events.append((t, "ignite", -1, jn))
                if self.status[jn] == ACTIVE:
                    self.pending.add(jn)
            return
        ii, jj = np.nonzero(pairs & ~self.known)
        if ii.size == 0:
            return
        for i, j in zip(ii.tolist(), jj.tolist(), strict=True):
            if self.known[i, j]:  # learnt from a detection shared just before
                continue
            self.events.append((t, "detect", i, j))
            if not math.isfinite(self.detect[j]):
                self.detect[j] = t
            self.share(t, i, j)
            if self.status[j] == ACTIVE:
                self.pending.add(j)
