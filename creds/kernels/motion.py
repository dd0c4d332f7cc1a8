"""The mission's motion and sensing: straight segments, the events' clock, the first sensing times.

Used by the mission's event loop (:mod:`creds.mission`): the UAVs' current
segments are the arrays ``p0, p1, s0, s1`` (start and end positions and
times), their modes an ``int8`` array.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from .registry import BoolArray, FloatArray, IntArray, kernel


@kernel
def segment_positions(p0: FloatArray, p1: FloatArray, s0: FloatArray, s1: FloatArray, t: float,
                      out: FloatArray) -> None:
    """Positions at ``t`` of UAVs flying straight from ``p0`` (at ``s0``) to ``p1`` (at ``s1``).

    A UAV whose segment has no duration (or none ends: ``s1 = inf``) is at
    ``p0``; the fraction flown is clipped to ``[0, 1]``.
    """
    for i in range(p0.shape[0]):
        span = s1[i] - s0[i]
        f = 0.0
        if math.isfinite(s1[i]) and span > 0:
            f = (t - s0[i]) / span
            f = min(max(f, 0.0), 1.0)
        out[i, 0] = p0[i, 0] + (p1[i, 0] - p0[i, 0]) * f
        out[i, 1] = p0[i, 1] + (p1[i, 1] - p0[i, 1]) * f


@kernel
def open_unknown(known: BoolArray, status: npt.NDArray[np.int8], cand: BoolArray) -> int:
    """``cand[i, j]``: fire ``j`` is not out (``status != 2``) and UAV ``i`` does not know it; the count."""
    count = 0
    for i in range(known.shape[0]):
        for j in range(known.shape[1]):
            c = status[j] != 2 and not known[i, j]
            cand[i, j] = c
            if c:
                count += 1
    return count


@kernel
def detection_times(pos: FloatArray, p0: FloatArray, p1: FloatArray, s0: FloatArray,
                    s1: FloatArray, fxy: FloatArray, rsen: FloatArray, t0: FloatArray,
                    cand: BoolArray, t: float, times: FloatArray) -> float:
    """Earliest time ``>= t`` at which each UAV senses each candidate fire; the minimum.

    UAV ``i`` at ``pos[i]`` at ``t`` flies with constant velocity ``w_i`` until
    ``s1[i]``; it senses fire ``j`` (centre ``fxy[j]``, ignition ``t0[j]``)
    when within its sensing radius ``rsen[i]``: the first root ``s >= 0`` of
    ``|pos + s w - c|^2 = rsen^2`` (or ``s = 0`` if already inside), no
    earlier than the ignition and no later than the segment's end.
    ``times[i, j]`` is ``inf`` where that never happens or ``cand[i, j]`` is
    False.
    """
    m = pos.shape[0]
    n = fxy.shape[0]
    tau = math.inf
    for i in range(m):
        span = s1[i] - s0[i]
        w0 = 0.0
        w1 = 0.0
        if math.isfinite(s1[i]) and span > 0:
            w0 = (p1[i, 0] - p0[i, 0]) / span
            w1 = (p1[i, 1] - p0[i, 1]) / span
        ww = w0 * w0 + w1 * w1
        r2 = rsen[i] * rsen[i]
        still = ww <= 0
        end = s1[i] - t
        for j in range(n):
            if not cand[i, j]:
                times[i, j] = math.inf
                continue
            a0 = pos[i, 0] - fxy[j, 0]
            a1 = pos[i, 1] - fxy[j, 1]
            aa = a0 * a0 + a1 * a1
            aw = a0 * w0 + a1 * w1
            if still:
                inside = aa <= r2
                s_in = -math.inf if inside else math.inf
                s_out = math.inf if inside else -math.inf
            else:
                disc = aw * aw - ww * (aa - r2)
                sq = math.sqrt(max(disc, 0.0))
                if disc < 0:
                    s_in = math.inf
                else:
                    s_in = (-aw - sq) / ww
                s_out = (-aw + sq) / ww
            s_first = max(max(s_in, 0.0), t0[j] - t)  # not the timing rule: sensed once ignited
            s_end = min(s_out, end)
            if s_first <= s_end:
                tt = t + s_first
                times[i, j] = tt
                if tt < tau:
                    tau = tt
            else:
                times[i, j] = math.inf
    return tau


@kernel
def stepping(mode: npt.NDArray[np.int8], s1: FloatArray, t: float, search: int,
             idx: IntArray) -> int:
    """UAVs in mode ``search`` whose segment has ended by ``t`` go to ``idx[:k]``; returns ``k``."""
    k = 0
    for i in range(mode.shape[0]):
        if mode[i] == search and s1[i] <= t:
            idx[k] = i
            k += 1
    return k


@kernel
def next_times(status: npt.NDArray[np.int8], lost_at: FloatArray, s1: FloatArray,
               active: int) -> tuple[float, float]:
    """``(t_loss, t_seg)``: the earliest loss time of a fire in status ``active``, the earliest segment end."""
    t_loss = math.inf
    for j in range(status.shape[0]):
        if status[j] == active and lost_at[j] < t_loss:
            t_loss = lost_at[j]
    t_seg = math.inf
    for i in range(s1.shape[0]):
        if s1[i] < t_seg:
            t_seg = s1[i]
    return t_loss, t_seg


@kernel
def ended(s1: FloatArray, t: float, idx: IntArray) -> int:
    """UAVs whose segment has ended by ``t`` go to ``idx[:k]``; returns ``k``."""
    k = 0
    for i in range(s1.shape[0]):
        if s1[i] <= t:
            idx[k] = i
            k += 1
    return k


@kernel
def set_segments(idx: IntArray, frm: FloatArray, to: FloatArray, t: float, t_end: float,
                 code: int, p0: FloatArray, p1: FloatArray, s0: FloatArray, s1: FloatArray,
                 mode: npt.NDArray[np.int8]) -> None:
    """UAV ``idx[k]`` flies from ``frm[k]`` at ``t`` to ``to[k]`` at ``t_end``, in mode ``code``."""
    for k in range(idx.shape[0]):
        i = idx[k]
        p0[i, 0] = frm[k, 0]
        p0[i, 1] = frm[k, 1]
        p1[i, 0] = to[k, 0]
        p1[i, 1] = to[k, 1]
        s0[i] = t
        s1[i] = t_end
        mode[i] = code
