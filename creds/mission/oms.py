"""Oxyrrhis Marina-inspired search (OMS) for UAVs with no fire to fly to.

After Harikumar, Senthilnath and Sundaram, "Multi-UAV Oxyrrhis Marina-Inspired
Search and Dynamic Formation Control for Forest Firefighting", IEEE T-ASE
16(2), 2019, as used by the CREDS paper's search phase: a UAV with an empty
path measures the temperature and its gradient and switches between three
levels,

1. **Lévy flight** (exploration) while the temperature is below a threshold:
   straight flights with power-law lengths, ``p(l) ~ l^-mu`` on
   ``[l_min, l_max]``, ``mu`` near 2, in uniform random headings, each
   flight truncated where it would leave the mission area;
2. **Brownian search** (exploitation) when the temperature is at or above the
   threshold: a fresh uniform heading every step, step length
   ``|N(0, 1)| * brownian_scale * v dt`` capped at ``v dt``;
3. **directionally driven Brownian (DDB) search** when, above the threshold,
   the temperature rose over the last step (positive gradient along the way
   flown): a step of ``ddb_scale * v dt`` (smaller) along the measured
   temperature gradient, its heading perturbed by ``N(0, ddb_angle^2)``.

Temperature field (:class:`TemperatureField`). The original paper uses a
heat-source model of the fire; CREDS does not say which. This module uses a
documented, deliberately simple one: every ignited, not yet extinguished fire
``j`` of current radius ``r_j`` raises the temperature at a point ``p`` by
``dT * exp(-max(|p - c_j| - r_j, 0) / L)`` over ambient ``T_a``, so

``T(p) = T_a + dT * sum_j exp(-max(|p - c_j| - r_j, 0) / L)``

(defaults ``T_a = 300 K``, ``dT = 600 K`` at the fire front, decay length
``L = 100 m``). The default threshold ``T_a + 10 K`` is crossed about
``L ln(dT / 10) = 409 m`` from a single fire's front, beyond the paper's
300 m sensing radius, so a UAV that feels warmth switches to local search and
climbs the gradient until its camera detects the fire. A UAV discounts the
fires it already knows (it knows where they are and how big they are, so it
can subtract their predicted heat); only unknown fires attract it.

Every step is drawn from the :class:`numpy.random.Generator` passed in, so a
seeded simulation is reproducible. Positions are always kept inside
``[0, width] x [0, height]``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from .. import kernels

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]

#: Search levels, as stored in :attr:`OMSState.level`.
LEVY, BROWNIAN, DDB = 0, 1, 2
LEVEL_NAMES = ("levy", "brownian", "ddb")


@dataclass(frozen=True)
class TemperatureField:
    """Temperature over the mission area from the fires (see the module docstring).

    Parameters
    ----------
    ambient
        Ambient temperature ``T_a`` (K).
    rise
        Temperature rise ``dT`` at a fire front (K).
    length
        Decay length ``L`` of the rise with distance from the front (m).
    """

    ambient: float = 300.0
    rise: float = 600.0
    length: float = 100.0

    def _terms(self, points: FloatArray, centres: FloatArray, radii: FloatArray,
               mask: BoolArray | None) -> tuple[FloatArray, FloatArray, FloatArray]:
        diff = points[:, None, :] - centres[None, :, :]
        dist = np.sqrt(np.einsum("kjd,kjd->kj", diff, diff))
        gap = np.maximum(dist - radii[None, :], 0.0)
        heat = self.rise * np.exp(-gap / self.length)
        if mask is not None:
            heat = np.where(mask, heat, 0.0)
        return diff, dist, heat

    def heat(self, points: npt.ArrayLike, centres: npt.ArrayLike, radii: npt.ArrayLike,
             mask: npt.ArrayLike | None = None) -> FloatArray:
        """Heat terms ``(k, n)``: the rise from each fire at each point, 0 where ``mask`` is False."""
        p, c, r, mk = _prep(points, centres, radii, mask)
        return self._terms(p, c, r, mk)[2]

    def temperature(self, points: npt.ArrayLike, centres: npt.ArrayLike, radii: npt.ArrayLike,
                    mask: npt.ArrayLike | None = None) -> FloatArray:
        """Temperature (K) at ``points`` ``(k, 2)`` from fires ``centres`` ``(n, 2)``, ``radii`` ``(n,)``.

        ``mask`` ``(k, n)`` selects, per point, the fires that count (all if omitted).
        """
        p, c, r, mk = _prep(points, centres, radii, mask)
        if c.shape[0] == 0:
            return np.full(p.shape[0], self.ambient)
        _, _, heat = self._terms(p, c, r, mk)
        return self.ambient + heat.sum(axis=1)  # type: ignore[no-any-return]

    def gradient(self, points: npt.ArrayLike, centres: npt.ArrayLike, radii: npt.ArrayLike,
                 mask: npt.ArrayLike | None = None) -> FloatArray:
        """Temperature gradient (K/m), ``(k, 2)``; zero inside a fire."""
        p, c, r, mk = _prep(points, centres, radii, mask)
        if c.shape[0] == 0:
            return np.zeros_like(p)
        diff, dist, heat = self._terms(p, c, r, mk)
        outside = dist > r[None, :]
        with np.errstate(invalid="ignore", divide="ignore"):
            coef = np.where(outside, -heat / (self.length * np.where(dist > 0, dist, 1.0)), 0.0)
        return np.einsum("kj,kjd->kd", coef, diff)  # type: ignore[no-any-return]

    def reach(self, threshold: float) -> float:
        """Distance from a lone fire's front at which the temperature equals ``threshold`` (m)."""
        excess = threshold - self.ambient
        if excess <= 0:
            return math.inf
        if excess >= self.rise:
            return 0.0
        return self.length * math.log(self.rise / excess)


def _prep(points: npt.ArrayLike, centres: npt.ArrayLike, radii: npt.ArrayLike,
          mask: npt.ArrayLike | None) -> tuple[FloatArray, FloatArray, FloatArray, BoolArray | None]:
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    c = np.asarray(centres, dtype=float).reshape(-1, 2)
    r = np.asarray(radii, dtype=float).reshape(-1)
    mk = None if mask is None else np.asarray(mask, dtype=bool).reshape(p.shape[0], c.shape[0])
    return p, c, r, mk


@dataclass(frozen=True)
class OMSParams:
    """Parameters of the search (see the module docstring).

    Parameters
    ----------
    field
        The temperature model.
    threshold
        Temperature (K) at and above which the UAV exploits (Brownian / DDB).
    levy_exponent
        ``mu`` of the Lévy step-length density ``l^-mu`` (``1 < mu <= 3``).
    levy_min
        Shortest Lévy flight ``l_min`` (m).
    levy_max
        Longest Lévy flight before truncation to the area (m); ``None``: the
        diagonal of the area.
    brownian_scale
        Brownian step ``|N(0,1)| * brownian_scale * v dt``, capped at ``v dt``.
    ddb_scale
        DDB step as a fraction of ``v dt`` (``< 1``: the smaller step).
    ddb_angle
        Standard deviation of the DDB heading noise (rad).
    """

    field: TemperatureField = TemperatureField()
    threshold: float = 310.0
    levy_exponent: float = 2.0
    levy_min: float = 20.0
    levy_max: float | None = None
    brownian_scale: float = 0.6
    ddb_scale: float = 0.5
    ddb_angle: float = 0.35

    def __post_init__(self) -> None:
        if not 1.0 < self.levy_exponent <= 3.0:
            raise ValueError(f"levy_exponent must be in (1, 3], got {self.levy_exponent}")
        if self.levy_min <= 0:
            raise ValueError(f"levy_min must be positive, got {self.levy_min}")
        if not 0.0 < self.ddb_scale <= 1.0:
            raise ValueError(f"ddb_scale must be in (0, 1], got {self.ddb_scale}")
        if self.brownian_scale <= 0:
            raise ValueError(f"brownian_scale must be positive, got {self.brownian_scale}")


def levy_lengths(rng: np.random.Generator, size: int, exponent: float, l_min: float,
                 l_max: float) -> FloatArray:
    """Lévy step lengths with density ``~ l^-exponent`` truncated to ``[l_min, l_max]``.

    Inverse-CDF sampling of the truncated Pareto law (exact, no rejection).
    """
    u = rng.random(size)
    a = exponent - 1.0
    if l_max <= l_min:
        return np.full(size, float(l_min))
    tail = (l_min / l_max) ** a  # P(L > l_max) of the untruncated law
    return l_min * (1.0 - u * (1.0 - tail)) ** (-1.0 / a)  # type: ignore[no-any-return]


def distance_to_boundary(pos: FloatArray, heading: FloatArray, width: float,
                         height: float) -> FloatArray:
    """Distance from ``pos`` ``(k, 2)`` along unit ``heading`` ``(k, 2)`` to the area's border."""
    out = np.empty(len(pos))
    kernels.boundary_room(np.ascontiguousarray(pos, dtype=float),
                          np.ascontiguousarray(heading, dtype=float), float(width), float(height),
                          out)
    return out


class OMSState:
    """Per-UAV search memory: level, current Lévy heading and remaining length, last temperature.

    Parameters
    ----------
    n_uavs
        Team size.
    """

    def __init__(self, n_uavs: int):
        self.level = np.full(n_uavs, LEVY, dtype=np.int8)
        self.heading = np.zeros((n_uavs, 2))
        self.remaining = np.zeros(n_uavs)  # metres left of the current Lévy flight
        self.last_temp = np.full(n_uavs, np.nan)

    def reset(self, uavs: npt.ArrayLike) -> None:
        """Forget the search memory of ``uavs`` (they left search to fly to a fire)."""
        idx = np.asarray(uavs, dtype=int)
        self.remaining[idx] = 0.0
        self.last_temp[idx] = np.nan
        self.level[idx] = LEVY


def _unit(ang: FloatArray) -> FloatArray:
    """Unit vectors ``(k, 2)`` of headings ``ang`` (numpy's cos and sin, on contiguous arrays)."""
    out = np.empty((ang.size, 2))
    out[:, 0] = np.cos(ang)
    out[:, 1] = np.sin(ang)
    return out


def new_flights(state: OMSState, uavs: npt.NDArray[np.int64], positions: FloatArray,
                rng: np.random.Generator, params: OMSParams, width: float, height: float) -> None:
    """Draw a new Lévy flight (heading, length truncated to the area) for each of ``uavs``.

    Headings are uniform; a UAV closer than ``levy_min`` to a wall has the
    components of its heading that point into that wall reversed, so flights
    never degenerate at the border. Lengths follow :func:`levy_lengths`, then
    are cut where the flight would leave the area.
    """
    l_max = params.levy_max if params.levy_max is not None else math.hypot(width, height)
    ang = rng.uniform(0.0, 2.0 * math.pi, size=uavs.size)
    head = _unit(ang)
    length = levy_lengths(rng, uavs.size, params.levy_exponent, params.levy_min, l_max)
    # wall reflection, truncation to the area, the state: kernels.flights_finish
    kernels.flights_finish(np.ascontiguousarray(positions, dtype=float).reshape(-1, 2), head,
                           length, np.ascontiguousarray(uavs, dtype=np.int64),
                           float(params.levy_min), float(width), float(height), state.heading,
                           state.remaining, state.level)


def oms_step(
    state: OMSState,
    uavs: npt.NDArray[np.int64],
    positions: FloatArray,
    step: FloatArray,
    rng: np.random.Generator,
    params: OMSParams,
    width: float,
    height: float,
    centres: FloatArray,
    radii: FloatArray,
    mask: BoolArray | None,
    temp: FloatArray | None = None,
    heat: FloatArray | None = None,
) -> tuple[FloatArray, npt.NDArray[np.int8]]:
    """One search step for the UAVs ``uavs`` (indices into ``state``).

    Parameters
    ----------
    state
        Search memory, updated in place.
    uavs
        ``(k,)`` indices of the searching UAVs.
    positions
        ``(k, 2)`` their positions (inside the area).
    step
        ``(k,)`` the most each may fly this step, ``v_i * dt`` (m).
    rng
        Random generator (the only source of randomness).
    params
        Search parameters.
    width, height
        The mission area.
    centres, radii
        Fires that emit heat now (ignited, not out): centres ``(n, 2)`` and radii ``(n,)``.
    mask
        ``(k, n)``: which of those fires each UAV does *not* know (only these attract it).
    temp
        ``(k,)`` the temperatures at ``positions``, if the caller has them
        (:func:`creds.kernels.search_heat`); else computed here. Only two
        facts are read of a temperature below ``params.threshold``: that it
        is below and finite (then a later hot step is rising whatever its
        value), so a caller may give any finite value below the threshold
        for a UAV it has proven cold, and ``centres``, ``radii`` and ``mask``
        are read only for UAVs at or above the threshold.
    heat
        ``(k, n)`` the masked heat terms of ``centres`` at ``positions``
        (:meth:`TemperatureField.heat`), if the caller has them: the DDB
        gradient is then computed from them (:func:`creds.kernels.field_gradient`,
        the same bits as :meth:`TemperatureField.gradient`) and ``mask`` is
        not read. Rows of UAVs below the threshold are not read.

    Returns
    -------
    new_positions, levels
        ``(k, 2)`` positions after the step, inside the area, at most ``step``
        away; ``(k,)`` the level used (:data:`LEVY`, :data:`BROWNIAN`, :data:`DDB`).
    """
    k = len(uavs)
    uavs = np.asarray(uavs, dtype=np.int64)
    pos = np.ascontiguousarray(positions, dtype=float).reshape(k, 2)
    step = np.ascontiguousarray(step, dtype=float)
    if temp is None:
        temp = params.field.temperature(pos, centres, radii, mask)
    temp = np.ascontiguousarray(temp, dtype=float)
    level = np.empty(k, dtype=np.int8)
    need = np.empty(k, dtype=np.bool_)
    _, n_br, n_dd, n_need = kernels.oms_levels(temp, uavs, state.last_temp, state.level,
                                               state.remaining, float(params.threshold),
                                               level, need).tolist()
    new = pos.copy()

    # --- level 1: Lévy flight; a new one where needed (the flight itself: oms_finish)
    if n_need:
        rows = np.flatnonzero(need)
        new_flights(state, uavs[rows], pos[rows], rng, params, width, height)

    # --- level 2: Brownian exploitation
    if n_br:
        br = np.flatnonzero(level == BROWNIAN)
        ang = rng.uniform(0.0, 2.0 * math.pi, size=br.size)
        d = np.minimum(np.abs(rng.standard_normal(br.size)) * params.brownian_scale, 1.0) * step[br]
        new[br] = pos[br] + _unit(ang) * d[:, None]
        state.remaining[uavs[br]] = 0.0

    # --- level 3: directionally driven Brownian along the measured gradient
    if n_dd:
        dd = np.flatnonzero(level == DDB)
        if heat is not None:
            g = np.empty((dd.size, 2))
            kernels.field_gradient(pos[dd], centres, radii, heat[dd], params.field.length, g)
        else:
            assert mask is not None, "oms_step needs mask or heat for a DDB step"
            g = params.field.gradient(pos[dd], centres, radii, mask[dd])
        base = np.arctan2(g[:, 1], g[:, 0])
        ang = base + params.ddb_angle * rng.standard_normal(dd.size)
        d = params.ddb_scale * step[dd]
        new[dd] = pos[dd] + _unit(ang) * d[:, None]
        state.remaining[uavs[dd]] = 0.0

    kernels.oms_finish(pos, new, step, uavs, level, temp, state.heading, state.remaining,
                       state.level, state.last_temp, float(width), float(height))
    return new, level


def levy_walk(rng: np.random.Generator, start: tuple[float, float], n_flights: int,
              params: OMSParams, width: float, height: float) -> list[tuple[float, float]]:
    """Waypoints of ``n_flights`` consecutive Lévy flights from ``start`` (pure level-1 search).

    The same law as the flights of :func:`oms_step` (:func:`new_flights`:
    uniform heading, reversed near a wall, truncated power-law length, cut
    at the border, :func:`creds.kernels.levy_chain`), drawn in one batch: this is
    what a UAV that can detect nothing new (ambient temperature everywhere)
    flies, and the simulation uses it to move such UAVs without stepping.
    Returns ``n_flights + 1`` points, ``start`` first.
    """
    l_max = params.levy_max if params.levy_max is not None else math.hypot(width, height)
    ang = rng.uniform(0.0, 2.0 * math.pi, size=n_flights).tolist()
    lengths = levy_lengths(rng, n_flights, params.levy_exponent, params.levy_min, l_max)
    hx = np.array([math.cos(a) for a in ang])  # the C library's cos and sin, per flight
    hy = np.array([math.sin(a) for a in ang])
    out = np.empty((n_flights + 1, 2))
    kernels.levy_chain(float(start[0]), float(start[1]), hx, hy, lengths,
                       float(params.levy_min), float(width), float(height), out)
    return [(float(px), float(py)) for px, py in out.tolist()]
