"""Fire physics: growth, critical size, deadlines and quench times.

All functions broadcast with numpy, so a ``(m, 1)`` array of UAV quench rates
against a ``(n,)`` array of fire parameters gives an ``(m, n)`` matrix.

The model (``docs/design.md``, from the CREDS paper):

* unquenched growth ``r(t) = r0 + s (t - t0)`` for ``t >= t0``;
* quenched by a UAV with area rate ``q``: ``da/dt = 2 sqrt(pi) s sqrt(a) - q``;
* critical radius ``r_c = q / (2 pi s)``, above which one UAV cannot win;
* deadline ``tau_d = t0 + (r_c - r0) / s``;
* quench time from radius ``r`` with ``rho = r / r_c < 1``:
  ``tau_q = (r_c / s) (-ln(1 - rho) - rho)``.

A fire with spread rate 0 never grows: no deadline (``inf``), quench time
``a / q``.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
FloatArray = npt.NDArray[np.float64]

_SERIES_RHO = 1e-2  # below this, -ln(1-rho)-rho is evaluated by its series
_SERIES_TERMS = 14


def radius_at(r0: ArrayLike, s: ArrayLike, t0: ArrayLike, t: ArrayLike) -> FloatArray:
    """Radius of an unquenched fire at absolute time ``t`` (m).

    Before ignition (``t < t0``) the radius is ``r0``: the fire appears with
    its initial radius at ``t0``.
    """
    r0, s, t0, t = (np.asarray(x, dtype=float) for x in (r0, s, t0, t))
    return r0 + s * np.maximum(t - t0, 0.0)


def radius_scalar(r0: float, s: float, t0: float, t: float) -> float:
    """:func:`radius_at` for Python floats (the evaluator's and the kernels' rule, same bits)."""
    return r0 + s * max(t - t0, 0.0)


def start_time(arrival: float, ignition: float) -> float:
    """The timing rule: mitigation starts on arrival, never before the fire's ignition.

    With :func:`in_time` this is the one statement of when a UAV starts on a
    fire (``docs/design.md``, plan semantics). The evaluator, the planners'
    kernels (compiled from this very function), the exact solvers and the
    mission's dispatch all call it. Plain float arithmetic: ``numba`` compiles
    it unchanged.
    """
    return ignition if arrival < ignition else arrival


def in_time(start: float, deadline: float) -> bool:
    """The deadline rule: a fire is mitigated only if its start is strictly before its deadline."""
    return start < deadline


def start_times(arrival: ArrayLike, ignition: ArrayLike) -> FloatArray:
    """:func:`start_time` for arrays (broadcasting); the same bits element by element."""
    return np.maximum(np.asarray(arrival, dtype=float), np.asarray(ignition, dtype=float))


def in_times(start: ArrayLike, deadline: ArrayLike) -> npt.NDArray[np.bool_]:
    """:func:`in_time` for arrays (broadcasting)."""
    return np.less(start, deadline)


def critical_radius(q: ArrayLike, s: ArrayLike) -> FloatArray:
    """Critical radius ``q / (2 pi s)`` (m); ``inf`` where ``s == 0``."""
    q, s = np.asarray(q, dtype=float), np.asarray(s, dtype=float)
    with np.errstate(divide="ignore"):
        return np.where(s > 0, q / (2.0 * np.pi * np.where(s > 0, s, 1.0)), np.inf)


def critical_area(q: ArrayLike, s: ArrayLike) -> FloatArray:
    """Critical area ``(q / (2 sqrt(pi) s))^2`` (m^2); ``inf`` where ``s == 0``."""
    return np.pi * critical_radius(q, s) ** 2


def deadline(r0: ArrayLike, s: ArrayLike, t0: ArrayLike, q: ArrayLike) -> FloatArray:
    """Absolute deadline ``t0 + (r_c - r0) / s`` (s); ``inf`` where ``s == 0``.

    Mitigation must *start strictly before* the deadline. A deadline at or
    before ``t0`` means the fire is too large for that UAV from the start.
    """
    r0, s, t0, q = (np.asarray(x, dtype=float) for x in (r0, s, t0, q))
    rc = critical_radius(q, s)
    safe_s = np.where(s > 0, s, 1.0)
    with np.errstate(invalid="ignore"):
        return np.where(s > 0, t0 + (rc - r0) / safe_s, np.inf)


def quench_time_coef(r: float, rc: float, coef: float, q: float, s: float) -> float:
    """Quench time from radius ``r`` (Python floats, s): *the* rule.

    ``coef * g(rho)`` with ``coef = rc / s`` (passed in so that a caller can
    compute it once per UAV and fire: the same number), ``rho = r / rc`` and
    ``g(rho) = -ln(1 - rho) - rho``; ``inf`` where ``r >= rc``; ``pi r^2 / q``
    where ``s == 0`` (``rc`` and ``coef`` unused). Below ``rho = 1e-2``, ``g``
    is its series ``sum_{k>=2} rho^k / k`` (14 terms, Horner form); above,
    ``-log1p(-rho) - rho`` with the C library's ``log1p``.

    :func:`quench_time_from_radius` performs the same operations on arrays
    (bit for bit), and the compiled kernels of :mod:`creds.kernels` compile
    this very function.
    """
    if not s > 0.0:
        return math.pi * (r * r) / q
    rho = r / rc
    if not rho < 1.0:
        return math.inf
    if rho < _SERIES_RHO:
        acc = 0.0
        for k in range(_SERIES_TERMS, 1, -1):
            acc = acc * rho + 1.0 / k
        g = acc * rho * rho
    else:
        g = -math.log1p(-rho) - rho
    return coef * g


def quench_time_scalar(r: float, q: float, s: float) -> float:
    """:func:`quench_time_from_radius` for Python floats (the evaluator's hot path)."""
    if not s > 0.0:
        return math.pi * (r * r) / q
    rc = q / (2.0 * math.pi * s)
    return quench_time_coef(r, rc, rc / s, q, s)


_LOG1P = np.frompyfunc(math.log1p, 1, 1)
_SCALARS = (float, int, np.floating, np.integer)


def _neg_log1m_minus(rho: FloatArray) -> FloatArray:
    """``g(rho)`` of :func:`quench_time_coef` on an array, bit for bit (same operations, C ``log1p``)."""
    out = np.empty_like(rho)
    small = rho < _SERIES_RHO
    if np.any(small):
        x = rho[small]
        acc = np.zeros_like(x)
        for k in range(_SERIES_TERMS, 1, -1):
            acc = acc * x + 1.0 / k
        out[small] = acc * x * x
    big = ~small
    if np.any(big):
        x = rho[big]
        out[big] = -np.asarray(_LOG1P(-x), dtype=float) - x
    return out


def quench_time_from_radius(r: ArrayLike, q: ArrayLike, s: ArrayLike) -> FloatArray:
    """Time for a UAV of area rate ``q`` to quench a fire of radius ``r`` (s).

    ``inf`` where ``r >= r_c`` (the UAV cannot win); ``pi r^2 / q`` where
    ``s == 0``. Three scalars take :func:`quench_time_scalar` (the same bits).
    """
    if isinstance(r, _SCALARS) and isinstance(q, _SCALARS) and isinstance(s, _SCALARS):
        return np.float64(quench_time_scalar(float(r), float(q), float(s)))  # type: ignore[return-value]
    r, q, s = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (r, q, s)))
    out = np.full(r.shape, np.inf)
    still = s == 0
    out[still] = np.pi * r[still] ** 2 / q[still]
    grow = ~still
    if np.any(grow):
        rc = q[grow] / (2.0 * np.pi * s[grow])
        rho = r[grow] / rc
        ok = rho < 1.0
        vals = np.full(rho.shape, np.inf)
        vals[ok] = (rc[ok] / s[grow][ok]) * _neg_log1m_minus(rho[ok])
        out[grow] = vals
    return out if out.ndim else out[()]


def quench_time(
    r0: ArrayLike, s: ArrayLike, t0: ArrayLike, q: ArrayLike, t_start: ArrayLike
) -> FloatArray:
    """Quench time when mitigation starts at absolute time ``t_start`` (s)."""
    return quench_time_from_radius(radius_at(r0, s, t0, t_start), q, s)


def radius_during_quench(
    r_start: ArrayLike, q: ArrayLike, s: ArrayLike, elapsed: ArrayLike
) -> FloatArray:
    """Radius of a fire ``elapsed`` seconds after a UAV started quenching it.

    The ODE is autonomous, so the time to shrink from ``r_start`` to ``r`` is
    ``T(r_start) - T(r)`` with ``T`` the quench time from a radius; this
    inverts ``T`` by vectorised bisection (60 halvings, exact to machine
    precision). Returns 0 once the fire is out.
    """
    r_start, q, s, elapsed = np.broadcast_arrays(
        *(np.asarray(x, dtype=float) for x in (r_start, q, s, elapsed))
    )
    target = quench_time_from_radius(r_start, q, s) - elapsed
    lo = np.zeros(r_start.shape)
    hi = r_start.copy()
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        tm = quench_time_from_radius(mid, q, s)
        below = tm < target
        lo = np.where(below, mid, lo)
        hi = np.where(below, hi, mid)
    out = np.where(target <= 0, 0.0, 0.5 * (lo + hi))
    out = np.where(elapsed <= 0, r_start, out)
    return out if out.ndim else out[()]
