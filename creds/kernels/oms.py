"""The OMS search's steps (:mod:`creds.mission.oms`): heat felt, levels, Lévy flights, the gradient.

The temperature model is :class:`creds.mission.oms.TemperatureField`'s; the
radius of a fire is :func:`instances.physics.radius_scalar`, compiled
(:mod:`creds.kernels.physics`).
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from .physics import _radius
from .registry import BoolArray, FloatArray, IntArray, kernel


@kernel
def search_heat(pos: FloatArray, idx: IntArray, known: BoolArray, status: npt.NDArray[np.int8],
                t0: FloatArray, fxy: FloatArray, r0: FloatArray, spread: FloatArray,
                r_start: FloatArray, t: float, ambient: float, rise: float, length: float,
                threshold: float, margin: float, temp: FloatArray, exact: BoolArray,
                blind: BoolArray, cj: IntArray, radii: FloatArray,
                arg: FloatArray) -> tuple[int, int]:
    """What the OMS needs to know of the heat felt by the searching UAVs ``idx`` at ``t``.

    The temperature model is :class:`creds.mission.oms.TemperatureField`'s. The fires
    that emit heat are those ignited (``t0[j] <= t``) and not out
    (``status[j] != 2``): their indices go to ``cj[:ncj]``, in index order,
    and their radii to ``radii[:ncj]``: the radius now
    (:func:`instances.physics.radius_scalar`), or ``r_start[j]`` while being
    quenched (``status[j] == 1``). Such a fire heats UAV ``i`` unless ``i``
    knows it. For row ``k`` (UAV ``idx[k]`` at ``pos[idx[k]]``):

    * ``blind[k]``: every fire that is not out is known to the UAV (ignited
      or not), so it can detect nothing new;
    * ``arg[k * ncj + c]`` (a C-ordered ``(k, ncj)`` block at the start of
      ``arg``): the exponent ``-max(dist - radius, 0) / length`` of fire
      ``cj[c]``'s heat term, ``-inf`` where the UAV knows it (a term of 0):
      ``rise * numpy.exp(arg)`` is the reference's masked heat matrix
      (:meth:`creds.mission.oms.TemperatureField.heat`) bit for bit;
    * ``temp[k]``: the temperature, summed here with the C library's ``exp``;
    * ``exact[k]``: ``temp[k]`` is within ``margin`` of ``threshold`` or
      above it, so the caller must compute the reference from ``arg`` (numpy's
      ``exp``, whose last bit may differ from the C library's, and its pairwise
      sum). Below that, the UAV is cold with either and only that fact is
      used (:func:`creds.mission.oms.oms_step`).

    Returns ``(rows with exact set, ncj)``.
    """
    n = fxy.shape[0]
    ncj = 0
    for j in range(n):
        if status[j] != 2 and t0[j] <= t:
            cj[ncj] = j
            radii[ncj] = r_start[j] if status[j] == 1 else _radius(r0[j], spread[j], t0[j], t)
            ncj += 1
    n_exact = 0
    for k in range(idx.shape[0]):
        i = idx[k]
        x = pos[i, 0]
        y = pos[i, 1]
        sees = False
        for j in range(n):
            if status[j] != 2 and not known[i, j]:
                sees = True
                break
        s = 0.0
        row = k * ncj
        for c in range(ncj):
            j = cj[c]
            if known[i, j]:
                arg[row + c] = -math.inf
                continue
            dx = x - fxy[j, 0]
            dy = y - fxy[j, 1]
            gap = max(math.sqrt(dx * dx + dy * dy) - radii[c], 0.0)
            a = -gap / length
            arg[row + c] = a
            s += rise * math.exp(a)
        blind[k] = not sees
        temp[k] = ambient + s
        exact[k] = temp[k] >= threshold - margin
        if exact[k]:
            n_exact += 1
    return n_exact, ncj


@kernel
def oms_levels(temp: FloatArray, uavs: IntArray, last_temp: FloatArray,
               prev_level: npt.NDArray[np.int8], remaining: FloatArray, threshold: float,
               level: npt.NDArray[np.int8], need: BoolArray) -> npt.NDArray[np.int64]:
    """The OMS level of each searching UAV, and which Lévy searchers need a new flight.

    :func:`creds.mission.oms.oms_step`'s rule: at or above ``threshold`` a UAV
    exploits, with DDB (2) if the temperature rose since its last step
    (``temp > last_temp``, the last one known) and Brownian search (1)
    otherwise; below it flies Lévy (0), and needs a new flight when the
    current one is used up (``remaining <= 1e-9``) or it was not flying Lévy.
    Returns the counts of rows per level, then of rows needing a flight.
    """
    counts = np.zeros(4, dtype=np.int64)
    for k in range(uavs.shape[0]):
        u = uavs[k]
        need[k] = False
        if temp[k] >= threshold:
            last = last_temp[u]
            lv = 2 if (math.isfinite(last) and temp[k] > last) else 1
        else:
            lv = 0
            if remaining[u] <= 1e-9 or prev_level[u] != 0:
                need[k] = True
                counts[3] += 1
        level[k] = lv
        counts[lv] += 1
    return counts


@kernel
def oms_finish(pos: FloatArray, new: FloatArray, step: FloatArray, uavs: IntArray,
               level: npt.NDArray[np.int8], temp: FloatArray, heading: FloatArray,
               remaining: FloatArray, state_level: npt.NDArray[np.int8], last_temp: FloatArray,
               width: float, height: float) -> None:
    """End an OMS step: Lévy searchers fly on along their flight, every UAV stays in the area.

    A Lévy row flies ``d = min(step, remaining)`` along its heading (its
    remaining length shrinks by ``d``); rows of the other levels already
    hold their new position in ``new``. Every position is clipped to
    ``[0, width] x [0, height]``, and the UAVs' levels and last temperatures
    are recorded (:func:`creds.mission.oms.oms_step`).
    """
    for k in range(uavs.shape[0]):
        u = uavs[k]
        if level[k] == 0:
            d = min(step[k], remaining[u])
            new[k, 0] = pos[k, 0] + heading[u, 0] * d
            new[k, 1] = pos[k, 1] + heading[u, 1] * d
            remaining[u] -= d
        new[k, 0] = min(max(new[k, 0], 0.0), width)
        new[k, 1] = min(max(new[k, 1], 0.0), height)
        state_level[u] = level[k]
        last_temp[u] = temp[k]


@kernel
def _room(x: float, y: float, hx: float, hy: float, width: float, height: float) -> float:
    tx = (width - x) / hx if hx > 0 else (-x / hx if hx < 0 else math.inf)
    ty = (height - y) / hy if hy > 0 else (-y / hy if hy < 0 else math.inf)
    return max(min(tx, ty), 0.0)


@kernel
def boundary_room(pos: FloatArray, heading: FloatArray, width: float, height: float,
                  out: FloatArray) -> None:
    """:func:`creds.mission.oms.distance_to_boundary`: from ``pos`` along unit ``heading`` to the border."""
    for k in range(pos.shape[0]):
        out[k] = _room(pos[k, 0], pos[k, 1], heading[k, 0], heading[k, 1], width, height)


@kernel
def _reflect(x: float, y: float, hx: float, hy: float, levy_min: float, width: float,
             height: float) -> tuple[float, float, float]:
    """A Lévy heading off a near wall, and its room to the border (:func:`creds.mission.oms.new_flights`).

    With less than ``levy_min`` of room along ``(hx, hy)``, each component
    that points into a wall closer than ``levy_min`` is reversed. Returns the
    heading and the distance along it to the border.
    """
    room = _room(x, y, hx, hy, width, height)
    if room < levy_min:
        if x < levy_min and hx < 0:
            hx = -hx
        if x > width - levy_min and hx > 0:
            hx = -hx
        if y < levy_min and hy < 0:
            hy = -hy
        if y > height - levy_min and hy > 0:
            hy = -hy
        room = _room(x, y, hx, hy, width, height)
    return hx, hy, room


@kernel
def flights_finish(pos: FloatArray, head: FloatArray, length: FloatArray, uavs: IntArray,
                   levy_min: float, width: float, height: float, heading: FloatArray,
                   remaining: FloatArray, level: npt.NDArray[np.int8]) -> None:
    """Record new Lévy flights (:func:`creds.mission.oms.new_flights`) of heading ``head`` and length ``length``.

    Headings are reflected off near walls (:func:`_reflect`); the flight is
    cut where it would leave the area.
    """
    for k in range(uavs.shape[0]):
        hx, hy, room = _reflect(pos[k, 0], pos[k, 1], head[k, 0], head[k, 1], levy_min, width,
                                height)
        u = uavs[k]
        heading[u, 0] = hx
        heading[u, 1] = hy
        remaining[u] = min(length[k], room)
        level[u] = 0


@kernel
def levy_chain(x: float, y: float, hx: FloatArray, hy: FloatArray, length: FloatArray,
               levy_min: float, width: float, height: float, out: FloatArray) -> None:
    """Waypoints of consecutive Lévy flights from ``(x, y)`` (:func:`creds.mission.oms.levy_walk`).

    Flight ``k`` has heading ``(hx[k], hy[k])``, reflected off near walls
    (:func:`_reflect`), and length ``length[k]``, cut at the border. ``out``
    ``(len + 1, 2)`` receives the start and each flight's end.
    """
    out[0, 0] = x
    out[0, 1] = y
    for k in range(length.shape[0]):
        ax, ay, room = _reflect(x, y, hx[k], hy[k], levy_min, width, height)
        d = min(length[k], room)
        x = min(max(x + ax * d, 0.0), width)
        y = min(max(y + ay * d, 0.0), height)
        out[k + 1, 0] = x
        out[k + 1, 1] = y


@kernel
def field_gradient(pos: FloatArray, centres: FloatArray, radii: FloatArray, heat: FloatArray,
                   length: float, out: FloatArray) -> None:
    """:meth:`creds.mission.oms.TemperatureField.gradient` from its masked heat matrix ``heat``.

    Row ``k``: ``sum_c coef[k, c] (pos[k] - centres[c])`` with ``coef =
    -heat / (length * dist)`` outside the fire (``dist > radius``), else 0;
    summed in fire order, as numpy's ``einsum`` does (``tests/creds/test_kernels.py``).
    """
    for k in range(pos.shape[0]):
        g0 = 0.0
        g1 = 0.0
        for c in range(centres.shape[0]):
            dx = pos[k, 0] - centres[c, 0]
            dy = pos[k, 1] - centres[c, 1]
            dist = math.sqrt(dx * dx + dy * dy)
            coef = 0.0
            if dist > radii[c]:
                coef = -heat[k, c] / (length * (dist if dist > 0 else 1.0))
            g0 += coef * dx
            g1 += coef * dy
        out[k, 0] = g0
        out[k, 1] = g1
