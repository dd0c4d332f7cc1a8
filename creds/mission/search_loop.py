"""Motion and search of the mission's UAVs: straight segments, OMS steps on the ``dt`` clock, blind Lévy walks.

:class:`SearchLoop` is the part of the mission's event loop
(:class:`creds.mission.simulation._Sim`) that moves the UAVs. Every UAV flies a
sequence of straight segments ``(t0, t1, p0, p1)``; the current one is held in
the arrays ``p0, p1, s0, s1`` (read by the compiled kernels
:func:`creds.kernels.segment_positions` and :func:`creds.kernels.detection_times`)
and every segment is appended to the history ``hist`` (rows ``t0 t1 x0 y0 x1 y1
mode level``).

Searching (partial observability, :mod:`creds.mission.oms`): a UAV that can still
sense something steps to the next tick of the global ``dt`` clock; a *blind*
UAV (it knows every fire that is or will be burning) flies a pure Lévy walk
that is generated lazily and never becomes an event.
"""

from __future__ import annotations

import bisect
import math

import numpy as np
import numpy.typing as npt

from instances import Instance

from .. import kernels
from .oms import LEVY, OMSParams, OMSState, levy_walk, oms_step
from .results import SEARCH

FloatArray = npt.NDArray[np.float64]

#: A UAV whose temperature, summed with the C library's ``exp``, is below the OMS
#: threshold by more than this (K) is cold with numpy's ``exp`` too (the two differ
#: by a few ulp a term, some 1e-10 K at 500 fires); nearer, the reference is computed.
HEAT_MARGIN = 1e-6
_NO_CENTRES = np.zeros((0, 2))
_NO_RADII = np.zeros(0)


class SearchLoop:
    """UAV motion and search (a mixin of the mission's event loop; state set by its ``__init__``)."""

    inst: Instance
    m: int
    n: int
    dt: float
    horizon: float
    oms: OMSParams
    oms_state: OMSState
    rng: np.random.Generator
    v: FloatArray
    fxy: FloatArray
    t0: FloatArray
    mode: npt.NDArray[np.int8]
    p0: FloatArray
    p1: FloatArray
    s0: FloatArray
    s1: FloatArray
    hist: list[list[list[float]]]
    blind: dict[int, list[list[float]]]
    blind_t0: dict[int, list[float]]
    status: npt.NDArray[np.int8]
    known: npt.NDArray[np.bool_]
    r_start: FloatArray
    _k_r0: FloatArray
    _idx_buf: npt.NDArray[np.int64]
    _k_spread: FloatArray

    def positions(self, t: float) -> FloatArray:
        """Positions of all UAVs at ``t`` (within their current segments)."""
        pos = self.segment_positions(t)
        for i in self.blind:
            pos[i] = self._blind_pos(i, t)
        return pos

    def segment_positions(self, t: float) -> FloatArray:
        """:meth:`positions`, except that a blind walker is left at its walk's start.

        For the hot callers that never read a blind walker's position: it
        neither steps (its segment never ends) nor can detect anything (it
        knows every fire that is not out). Its walk is still extended to
        ``t``, as :meth:`positions` does: the walk's flights are drawn from
        the mission's one random stream when first needed, so when they are
        drawn decides every later draw.
        """
        pos = np.empty((self.m, 2))
        kernels.segment_positions(self.p0, self.p1, self.s0, self.s1, float(t), pos)
        for i in self.blind:
            self._blind_extend(i, t)
        return pos

    # A *blind* searcher (see search_steps) flies a pure Lévy walk that cannot
    # change anything but its own position; its flights are generated lazily,
    # as far as some query needs, and never become events.
    def _blind_extend(self, i: int, t: float) -> list[list[float]]:
        rows = self.blind[i]
        v = float(self.v[i])
        while rows[-1][1] < t:
            x0, y0 = rows[-1][4], rows[-1][5]
            pts = levy_walk(self.rng, (x0, y0), 32, self.oms, self.inst.width, self.inst.height)
            tc = rows[-1][1]
            for (ax, ay), (bx, by) in zip(pts[:-1], pts[1:], strict=True):
                t1 = tc + math.hypot(bx - ax, by - ay) / v
                rows.append([tc, t1, ax, ay, bx, by])
                self.blind_t0[i].append(tc)
                tc = t1
        return rows

    def _blind_pos(self, i: int, t: float) -> FloatArray:
        rows = self._blind_extend(i, t)
        k = bisect.bisect_right(self.blind_t0[i], t) - 1
        t0, t1, x0, y0, x1, y1 = rows[max(k, 0)]
        f = (t - t0) / (t1 - t0) if t1 > t0 else 0.0
        f = min(max(f, 0.0), 1.0)
        return np.array([x0 + f * (x1 - x0), y0 + f * (y1 - y0)])

    def _blind_finish(self, i: int, t: float) -> None:
        """End UAV ``i``'s blind walk at ``t``: its flights up to ``t`` go to the history."""
        p = self._blind_pos(i, t)
        rows = self.blind.pop(i)
        del self.blind_t0[i]
        h = self.hist[i]
        for r in rows[1:]:
            if r[0] >= t:
                break
            if r[1] > t:
                r = [r[0], t, r[2], r[3], float(p[0]), float(p[1])]
            h.append([*r, SEARCH, LEVY])
        self.p0[i] = p
        self.p1[i] = p
        self.s0[i] = self.s1[i] = t

    def _start_blind(self, i: int, t: float, p: FloatArray) -> None:
        h = self.hist[i]
        if h and h[-1][1] > t:
            h[-1][1] = t
            h[-1][4], h[-1][5] = float(p[0]), float(p[1])
        self.blind[i] = [[t, t, float(p[0]), float(p[1]), float(p[0]), float(p[1])]]
        self.blind_t0[i] = [t]
        self.p0[i] = p
        self.p1[i] = p
        self.s0[i] = t
        self.s1[i] = math.inf
        self.mode[i] = SEARCH

    def finish(self, end: float) -> None:
        """Close every open walk at the end of the mission."""
        for i in list(self.blind):
            self._blind_finish(i, end)

    def _set_segment(self, i: int, t: float, p_from: FloatArray, p_to: FloatArray, t_end: float,
                     mode: int, level: int = -1) -> None:
        if i in self.blind:
            self._blind_finish(i, t)
        h = self.hist[i]
        if h and h[-1][1] > t:  # cut the current segment at t
            h[-1][1] = t
            h[-1][4], h[-1][5] = float(p_from[0]), float(p_from[1])
        self.p0[i] = p_from
        self.p1[i] = p_to
        self.s0[i] = t
        self.s1[i] = t_end
        self.mode[i] = mode
        h.append([t, t_end, float(p_from[0]), float(p_from[1]), float(p_to[0]), float(p_to[1]),
                  mode, level])

    def search_steps(self, t: float) -> None:
        """Give every searching UAV whose step has ended its next OMS step.

        A UAV that can sense something (some fire, ignited or not, is neither
        out nor known to it) steps to the next tick of the ``dt`` clock. A
        *blind* UAV, which knows every fire that is or will be burning, feels
        ambient temperature everywhere and can detect nothing new, so its
        search is a pure Lévy walk (:func:`creds.mission.oms.levy_walk`, the law of
        level 1), generated lazily and never an event.
        """
        idx = self._idx_buf
        k = kernels.stepping(self.mode, self.s1, float(t), SEARCH, idx)
        if k == 0:
            return
        idx = idx[:k].copy()
        pos_all = self.segment_positions(t)  # no UAV of idx is a blind walker (s1 = inf)
        k, n = idx.size, self.n
        temp = np.empty(k)
        exact = np.empty(k, dtype=np.bool_)
        blind = np.empty(k, dtype=np.bool_)
        cj = np.empty(n, dtype=np.int64)
        radii = np.empty(n)
        arg = np.empty(k * n)
        f = self.oms.field
        n_exact, ncj = kernels.search_heat(pos_all, idx, self.known, self.status, self.t0,
                                           self.fxy, self._k_r0, self._k_spread, self.r_start,
                                           float(t), f.ambient, f.rise, f.length,
                                           self.oms.threshold, HEAT_MARGIN, temp, exact, blind,
                                           cj, radii, arg)
        exps = arg[:k * ncj].reshape(k, ncj)  # C-ordered, as numpy's exp was given it
        if blind.any():
            for i in idx[blind].tolist():
                self._start_blind(i, t, pos_all[i].copy())
            keep = ~blind
            idx, temp, exact, exps = idx[keep], temp[keep], exact[keep], exps[keep]
            if idx.size == 0:
                return
            n_exact = int(exact.sum())
        tick = (math.floor(t / self.dt + 1e-9) + 1) * self.dt
        if tick > self.horizon:
            tick = self.horizon
        span = tick - t
        pos = pos_all[idx]
        if span <= 0:
            for k, i in enumerate(idx.tolist()):
                self._set_segment(i, t, pos[k], pos[k], t, SEARCH)
            return
        heat = None
        if n_exact:
            # near or above the threshold: the reference temperature (numpy's exp and sum, as
            # TemperatureField.temperature), and its heat terms for the DDB gradient
            heat = f.rise * np.exp(exps)
            hot = f.ambient + heat.sum(axis=1)
            temp[exact] = hot[exact]
            centres, radii = self.fxy[cj[:ncj]], radii[:ncj]
        else:  # every UAV is provably cold: no field is read
            centres, radii = _NO_CENTRES, _NO_RADII
        new, level = oms_step(self.oms_state, idx, pos, self.v[idx] * span, self.rng, self.oms,
                              self.inst.width, self.inst.height, centres, radii, None, temp,
                              heat)
        self._set_search_segments(idx, t, pos, new, tick, level)

    def _set_search_segments(self, idx: npt.NDArray[np.int64], t: float, pos: FloatArray,
                             new: FloatArray, tick: float, level: npt.NDArray[np.int8]) -> None:
        """:meth:`_set_segment` for the stepping searchers ``idx`` (none a blind walker) at once."""
        frm, to, lv = pos.tolist(), new.tolist(), level.tolist()
        for k, i in enumerate(idx.tolist()):
            h = self.hist[i]
            a, b = frm[k], to[k]
            if h and h[-1][1] > t:  # cut the current segment at t
                h[-1][1] = t
                h[-1][4], h[-1][5] = a[0], a[1]
            h.append([t, tick, a[0], a[1], b[0], b[1], SEARCH, lv[k]])
        kernels.set_segments(idx, pos, new, float(t), float(tick), SEARCH, self.p0, self.p1,
                             self.s0, self.s1, self.mode)
