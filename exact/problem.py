"""The problem an exact backend solves: the prepared free fires, their physics, and the wall-clock budget.

Every backend works on a :class:`Prepared` problem: the fires that can still be
planned (not done, not locked), per UAV the origin (position and time from
which its free route starts), travel times, deadlines, the observability mask
and the fires that UAV could possibly start before their deadline. Its timing
is the evaluator's rule (:func:`instances.physics.start_time`,
:func:`~instances.physics.in_time`) and its figures are those of its
objective (:mod:`instances.objectives`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, cast

import numpy as np
import numpy.typing as npt

from instances import Instance, MissionState, Plan, objectives, physics
from instances.objectives import Objective

from .progress import Progress

#: Margin (s) by which the MILP and CP-SAT models require a start before the
#: deadline (the continuous semantics is strict: ``start < deadline``). The
#: enumeration and route backends use the strict inequality itself.
DEADLINE_EPS = 1e-6

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]


def scalar_term(obj: Objective) -> Callable[[float, float, float], float]:
    """``obj``'s per-fire term on one fire's start, area at start and completion (floats).

    A term is elementwise (:data:`instances.objectives.Term`), so it takes
    floats as it takes arrays.
    """
    term = cast(Callable[[float, float, float], Any], obj.term)
    return lambda start, area, completion: float(term(start, area, completion))


class Budget:
    """Wall-clock budget measured from construction (``None`` = unlimited)."""

    def __init__(self, time_limit: float | None, started: float | None = None):
        if time_limit is not None and not (time_limit > 0 and math.isfinite(time_limit)):
            raise ValueError(f"time_limit must be a positive finite number, got {time_limit!r}")
        self.started = time.perf_counter() if started is None else started
        self.limit = time_limit

    def elapsed(self) -> float:
        """Seconds since the start."""
        return time.perf_counter() - self.started

    def remaining(self) -> float:
        """Seconds left (``inf`` when unlimited, never negative)."""
        if self.limit is None:
            return math.inf
        return max(0.0, self.limit - self.elapsed())

    def fraction(self, f: float) -> float | None:
        """``f`` times the remaining seconds (at least 0.05 s), ``None`` when unlimited."""
        if self.limit is None:
            return None
        return max(0.05, f * self.remaining())

    def expired(self, reserve: float = 0.0) -> bool:
        """Whether less than ``reserve`` seconds remain."""
        return self.remaining() <= reserve


@dataclass
class Prepared:
    """The static problem a backend solves, in *local* fire indices ``0..nf-1``.

    Attributes
    ----------
    instance, objective
        The instance and the objective name (:attr:`obj` is its object).
    free
        Global indices of the plannable fires (local index ``k`` is ``free[k]``).
    origin_t, origin_xy
        Per UAV, the time and position from which its free route starts (the
        state's ready time and position, or the locked fire's completion).
    travel0
        ``(m, nf)`` flight times from each origin to each free fire (s).
    travel
        ``(m, nf, nf)`` flight times between free fires (s).
    t0, radius, spread
        Per free fire: ignition time, initial radius, spread rate.
    deadline
        ``(m, nf)`` absolute deadlines (s).
    earliest
        ``(m, nf)`` earliest possible start, ``start_time(origin_t + travel0, t0)``.
    allowed
        ``(m, nf)``: observed by the UAV and startable strictly before the deadline.
    prefix
        Per UAV, the locked fire (global index) that must open its route, or ``()``.
    base_count, base
        The locked fires' count and figure (:meth:`instances.objectives.Objective.base`:
        for a maximum such as the makespan, at least the state's clock).
    progress
        The callbacks the backend reports its incumbents and bounds to.
    """

    instance: Instance
    objective: str
    free: list[int]
    origin_t: FloatArray
    origin_xy: FloatArray
    travel0: FloatArray
    travel: FloatArray
    t0: FloatArray
    radius: FloatArray
    spread: FloatArray
    deadline: FloatArray
    earliest: FloatArray
    allowed: BoolArray
    prefix: list[tuple[int, ...]]
    base_count: int
    base: float
    state: MissionState | None
    progress: Progress = field(default_factory=Progress)

    @property
    def obj(self) -> Objective:
        """The objective's object."""
        return objectives.get(self.objective)

    @property
    def offset(self) -> float:
        """What the locked fires add to every plan's figure: :attr:`base` for a sum, else 0."""
        return self.base if self.obj.additive else 0.0

    @property
    def m(self) -> int:
        """Number of UAVs."""
        return self.instance.n_uavs

    @property
    def nf(self) -> int:
        """Number of free fires."""
        return len(self.free)

    # ----------------------------------------------------------- physics
    def quench(self, i: int | npt.ArrayLike, k: int | npt.ArrayLike, ts: npt.ArrayLike) -> Any:
        """Quench time of free fire(s) ``k`` by UAV(s) ``i`` starting at ``ts`` (vectorised)."""
        k = np.asarray(k)
        r = physics.radius_at(self.radius[k], self.spread[k], self.t0[k], ts)
        return physics.quench_time_from_radius(r, self.instance.quench_rate[np.asarray(i)],
                                               self.spread[k])

    def area(self, k: int | npt.ArrayLike, ts: npt.ArrayLike) -> Any:
        """Area of free fire(s) ``k`` at start time ``ts`` (vectorised)."""
        k = np.asarray(k)
        r = physics.radius_at(self.radius[k], self.spread[k], self.t0[k], ts)
        return np.pi * r * r

    def radius_of(self, k: int, ts: float) -> float:
        """Radius of free fire ``k`` at time ``ts`` (:func:`instances.physics.radius_scalar`)."""
        return physics.radius_scalar(float(self.radius[k]), float(self.spread[k]),
                                     float(self.t0[k]), ts)

    def quench_slope(self, i: int, k: int, ts: float) -> float:
        """Derivative of the quench time in the start time, ``rho / (1 - rho)``."""
        if float(self.spread[k]) == 0.0:
            return 0.0
        rho = self.radius_of(k, ts) / float(self.instance.critical_radius[i, self.free[k]])
        return rho / (1.0 - rho)

    def area_slope(self, k: int, ts: float) -> float:
        """Derivative of the area at start in the start time, ``2 pi r s`` (for ``ts >= t0``)."""
        return 2.0 * math.pi * self.radius_of(k, ts) * float(self.spread[k])

    def term(self, i: int, k: int, ts: float) -> tuple[float, float]:
        """``(objective term, completion)`` of free fire ``k`` started by UAV ``i`` at ``ts``."""
        r = self.radius_of(k, ts)
        done = ts + float(physics.quench_time_from_radius(r, self.instance.quench_rate[i],
                                                          self.spread[k]))
        return scalar_term(self.obj)(ts, math.pi * r * r, done), done

    # ----------------------------------------------------------- plans
    def to_plan(self, local_routes: Sequence[Sequence[int]]) -> Plan:
        """A :class:`Plan` from per-UAV routes of local indices, locked fires first."""
        return Plan([tuple(self.prefix[i]) + tuple(self.free[k] for k in r)
                     for i, r in enumerate(local_routes)])

    def empty_plan(self) -> Plan:
        """The plan with only the locked fires (always valid)."""
        return self.to_plan([()] * self.m)

    def figure_of(self, result_or_eval: Any) -> float:
        """The objective figure of an evaluation."""
        return self.obj.value(result_or_eval)

    def route_schedule(self, i: int, route: Sequence[int]) -> tuple[list[float], bool]:
        """True start times (earliest starts) of a local route, and whether all are mitigated.

        Stops at the first fire that cannot start strictly before its deadline.
        """
        t = float(self.origin_t[i])
        prev = -1
        starts: list[float] = []
        for k in route:
            fly = self.travel0[i, k] if prev < 0 else self.travel[i, prev, k]
            ts = physics.start_time(t + float(fly), float(self.t0[k]))
            if not physics.in_time(ts, float(self.deadline[i, k])):
                return starts, False
            starts.append(ts)
            t = ts + float(self.quench(i, k, ts))
            prev = k
        return starts, True


def _observed_mask(inst: Instance, observed: npt.ArrayLike | None) -> BoolArray:
    m, n = inst.n_uavs, inst.n_fires
    if observed is None:
        return np.ones((m, n), dtype=bool)
    mask = np.asarray(observed, dtype=bool)
    if mask.shape != (m, n):
        raise ValueError(f"observed must have shape ({m}, {n}), got {mask.shape}")
    return mask


def prepare(
    instance: Instance,
    objective: str,
    state: MissionState | None = None,
    observed: npt.ArrayLike | None = None,
    progress: Progress | None = None,
) -> Prepared:
    """Validate the arguments and build the :class:`Prepared` problem.

    Raises
    ------
    ValueError
        Unknown objective, or an observability mask of the wrong shape.
    """
    obj = objectives.get(objective)
    inst = instance
    m, n = inst.n_uavs, inst.n_fires
    mask = _observed_mask(inst, observed)
    if state is not None:
        state.validate(inst)
    st = state or MissionState.initial(inst)
    origin_t = st.ready_times.astype(float).copy()
    origin_xy = st.positions.astype(float).copy()
    excluded = set(st.done)
    prefix: list[tuple[int, ...]] = []
    base_count = 0
    base = 0.0 if obj.additive else float(st.time)
    for i, lock in enumerate(st.locked):
        if lock is None:
            prefix.append(())
            continue
        prefix.append((lock,))
        excluded.add(lock)
        fly = math.dist(origin_xy[i], inst.fire_xy[lock]) / inst.speed[i]
        ts = physics.start_time(float(origin_t[i] + fly), float(inst.ignition_time[lock]))
        if physics.in_time(ts, float(inst.deadlines[i, lock])):
            r = float(physics.radius_at(inst.radius[lock], inst.spread_rate[lock],
                                        inst.ignition_time[lock], ts))
            tq = float(physics.quench_time_from_radius(r, inst.quench_rate[i],
                                                       inst.spread_rate[lock]))
            base_count += 1
            base = obj.join(base, scalar_term(obj)(ts, math.pi * r * r, ts + tq))
            origin_t[i] = ts + tq
            origin_xy[i] = inst.fire_xy[lock]
    free = [j for j in range(n) if j not in excluded]
    fidx = np.array(free, dtype=int)
    fxy = inst.fire_xy[fidx] if free else np.zeros((0, 2))
    v = inst.speed
    d0 = np.linalg.norm(origin_xy[:, None, :] - fxy[None, :, :], axis=-1) if free else np.zeros((m, 0))
    travel0 = d0 / v[:, None]
    dff = inst.fire_fire_distance[np.ix_(fidx, fidx)] if free else np.zeros((0, 0))
    travel = dff[None, :, :] / v[:, None, None]
    t0 = inst.ignition_time[fidx].astype(float) if free else np.zeros(0)
    deadline = inst.deadlines[:, fidx] if free else np.zeros((m, 0))
    earliest = physics.start_times(origin_t[:, None] + travel0, t0[None, :])
    allowed = (mask[:, fidx] & physics.in_times(earliest, deadline) if free
               else np.zeros((m, 0), dtype=bool))
    return Prepared(
        instance=inst, objective=obj.name, free=free, origin_t=origin_t, origin_xy=origin_xy,
        travel0=travel0, travel=travel, t0=t0,
        radius=inst.radius[fidx].astype(float) if free else np.zeros(0),
        spread=inst.spread_rate[fidx].astype(float) if free else np.zeros(0),
        deadline=np.asarray(deadline, dtype=float), earliest=earliest,
        allowed=np.asarray(allowed, dtype=bool), prefix=prefix, base_count=base_count,
        base=base, state=state, progress=progress or Progress(),
    )
