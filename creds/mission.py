"""Closed-loop mission simulation: search, detect, replan, fly, quench, search again.

:func:`simulate` runs one mission of a UAV team on an :class:`~instances.Instance`
with a planner of :data:`PLANNERS` or any callable with the registry's signature
(every method of :mod:`analysis.registry`) and returns a :class:`MissionResult` with the mission metrics and a
per-step trace.

Model
-----
* **UAV modes.** ``search`` (OMS, :mod:`creds.oms`, partial observability
  only), ``travel`` (straight line at ``v_i`` to a fire centre), ``quench``
  (hovering at the centre) and ``idle`` (nothing to do and nothing to find:
  full observability with an empty route).
* **Exact events.** Travel and quench are exact events: a UAV leaving at ``t``
  from ``p`` arrives at ``t + |c_j - p| / v_i``; a quench starting at radius
  ``r`` ends ``physics.quench_time_from_radius(r, q_i, s_j)`` later, and the
  radius in between follows :func:`instances.physics.radius_during_quench`.
  Search moves on a fixed global clock (multiples of ``dt``), so all searching
  UAVs step together; detections along any straight leg (search, travel, or
  hovering) are computed exactly, at the instant the fire centre enters the
  sensing disc.
* **Fires** grow by :mod:`instances.physics`; pop-up fires exist only from
  their ignition time (before it they can be neither sensed nor planned).
* **Routes** are executed with the evaluator's semantics (``docs/design.md``): on
  leaving for the next fire ``j`` of its route, UAV ``i`` computes its start
  ``max(t + d / v_i, t0_j)``; a start not strictly before ``tau_d_ij`` is a
  miss, and the UAV skips ``j`` (no travel, no time).
* **Locking and replanning.** Once a UAV has started travelling to a fire,
  that task is locked (the paper). The team replans whenever a fire that is
  not yet started becomes newly known to some UAV (a detection under partial
  observability, an ignition under full observability). The planner gets a
  :class:`~instances.MissionState` (positions, ready times, fires done or
  being quenched, locked tasks) and the observed mask ``known & not started``;
  its routes replace the remaining routes. With full observability and no
  pop-up fires no event ever adds knowledge, so the initial plan is executed
  unchanged and the simulated schedule equals :func:`instances.evaluate`'s.
* **Observability.** ``full``: every ignited fire is known to every UAV.
  ``partial``: UAV ``i`` knows the fires whose centre has come within
  ``r_sen_i`` of it since their ignition (the paper's ``D_i``; knowledge is
  kept). Detections are shared at the instant they happen, by flooding over
  the communication graph: with ``sharing="graph"`` every UAV connected to
  the detecting UAV by a chain of links learns the fire, a link joining two
  UAVs closer than ``comm_range`` (``None``: every pair, a complete graph);
  with ``sharing="none"`` a UAV plans only on its own detections.
* **End.** The mission succeeds when every fire of the instance (pop-ups
  included) has been quenched. It fails when a fire is lost, i.e. the clock
  reaches ``max_i tau_d_ij`` (every UAV's deadline) and nobody has started
  quenching it (the failed fire and time are recorded), or when ``horizon``
  passes first. With ``stop_on_loss=False`` the mission goes on after a loss
  (the lost fire keeps growing, unplanned) until the others are quenched.

Metrics (:class:`MissionResult`): ``success``, ``completion_time`` (clock when
the last fire was quenched; ``nan`` unless success), ``quench_time`` (sum of
quench durations), ``fer`` (the evaluator's fire expansion ratio over started
fires), ``area``, ``n_replans`` (planner calls after the initial one),
per-replan consensus ``iterations`` and ``converged`` when the planner reports
them in ``Result.info``, ``distance`` (total metres flown), ``search_time``
(total UAV-seconds in search), ``failed_fire`` and ``failed_time``, per-fire
detection / start / completion times, the event log and the :class:`Trace`.
"""

from __future__ import annotations

import bisect
import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from instances import Instance, MissionState, Plan, Result, check_objective, physics

from . import kernels
from .oms import LEVEL_NAMES, LEVY, OMSParams, OMSState, levy_walk, oms_step

FloatArray = npt.NDArray[np.float64]

#: UAV modes, as stored in :attr:`Trace.modes`.
IDLE, SEARCH, TRAVEL, QUENCH = 0, 1, 2, 3
MODE_NAMES = ("idle", "search", "travel", "quench")

# fire status
_ACTIVE, _QUENCHING, _OUT, _LOST = 0, 1, 2, 3

OBSERVABILITY = ("full", "partial")
SHARING = ("graph", "none")
_INFO_ITER_KEYS = ("iterations", "consensus_iterations", "n_iterations")


@dataclass(frozen=True, eq=False)
class Trace:
    """The mission sampled on a regular clock, for plots and animations.

    Attributes
    ----------
    times
        ``(k,)`` sample times (s): ``0, trace_dt, 2 trace_dt, ...`` and the end.
    positions
        ``(k, m, 2)`` UAV positions (m).
    modes
        ``(k, m)`` UAV modes, codes into :data:`MODE_NAMES`.
    levels
        ``(k, m)`` OMS level while searching (codes into
        :data:`creds.oms.LEVEL_NAMES`), ``-1`` otherwise.
    radii
        ``(k, n)`` fire radii (m): ``nan`` before ignition, ``0`` once out.
    known
        ``(k, n)`` whether some UAV knows the fire.
    """

    times: FloatArray
    positions: FloatArray
    modes: npt.NDArray[np.int8]
    levels: npt.NDArray[np.int8]
    radii: FloatArray
    known: npt.NDArray[np.bool_]

    def to_dict(self, instance: Instance) -> dict[str, Any]:
        """JSON-ready trace (``nan`` as ``null``)."""
        return {
            "times": _list(self.times),
            "uavs": list(instance.uav_ids),
            "fires": list(instance.fire_ids),
            "positions": np.round(self.positions, 3).tolist(),
            "modes": [[MODE_NAMES[c] for c in row] for row in self.modes],
            "levels": [[LEVEL_NAMES[c] if c >= 0 else None for c in row] for row in self.levels],
            "radii": [_list(np.round(row, 4)) for row in self.radii],
            "known": self.known.tolist(),
        }


@dataclass(frozen=True, eq=False)
class Replan:
    """One planner call of the mission.

    Attributes
    ----------
    time
        Clock of the call (s).
    trigger
        Indices of the fires whose discovery (or ignition, under full
        observability) caused it; for the first call, the fires known then.
    routes
        The plan's routes (fire indices) as returned, locked tasks first.
    n_known
        Fires known to some UAV and not yet started, handed to the planner.
    iterations, converged
        Consensus iterations and convergence, from ``Result.info`` when reported.
    runtime_s
        Wall time of the planner call.
    status
        The planner's status.
    """

    time: float
    trigger: tuple[int, ...]
    routes: tuple[tuple[int, ...], ...]
    n_known: int
    iterations: int | None
    converged: bool | None
    runtime_s: float
    status: str

    def to_dict(self, instance: Instance) -> dict[str, Any]:
        """JSON-ready record with ids instead of indices."""
        return {
            "time": float(self.time),
            "trigger": [instance.fire_ids[j] for j in self.trigger],
            "routes": Plan(self.routes).to_ids(instance),
            "n_known": int(self.n_known),
            "iterations": self.iterations,
            "converged": self.converged,
            "runtime_s": float(self.runtime_s),
            "status": self.status,
        }


@dataclass(frozen=True, eq=False)
class MissionResult:
    """Outcome of one simulated mission (picklable; see the module docstring).

    Per-fire arrays are indexed like the instance's fires; ``nan`` / ``-1``
    where the event did not happen. ``events`` holds ``(time, kind, uav,
    fire)`` tuples (``-1`` where not applicable); kinds are ``detect``,
    ``ignite``, ``replan``, ``depart``, ``start``, ``complete``, ``skip``,
    ``lost``, ``end``. ``segments[i]`` is UAV ``i``'s exact piecewise-linear
    motion, rows ``(t0, t1, x0, y0, x1, y1, mode, oms_level)``.
    """

    instance_name: str
    instance_hash: str
    planner: str
    observability: str
    sharing: str
    seed: int
    objective: str
    success: bool
    reason: str  # "all_quenched", "fire_lost" or "horizon"
    completion_time: float
    end_time: float
    quench_time: float
    fer: float
    area: float
    mitigated: int
    n_fires: int
    n_replans: int
    replans: tuple[Replan, ...]
    distance: float
    search_time: float
    uav_distance: FloatArray
    uav_search_time: FloatArray
    uav_quench_time: FloatArray
    failed_fire: str | None
    failed_time: float
    fire_detect: FloatArray
    fire_start: FloatArray
    fire_completion: FloatArray
    fire_uav: npt.NDArray[np.int64]
    fire_lost: npt.NDArray[np.bool_]
    events: tuple[tuple[float, str, int, int], ...]
    segments: tuple[FloatArray, ...] = ()
    trace: Trace | None = None
    runtime_s: float = 0.0
    params: dict[str, Any] = field(default_factory=dict)

    @property
    def plans(self) -> list[Plan]:
        """The plan of every planner call, in order."""
        return [Plan(r.routes) for r in self.replans]

    @property
    def iterations(self) -> list[int | None]:
        """Consensus iterations per planner call (``None`` where not reported)."""
        return [r.iterations for r in self.replans]

    @property
    def converged(self) -> list[bool | None]:
        """Convergence per planner call (``None`` where not reported)."""
        return [r.converged for r in self.replans]

    def metrics(self) -> dict[str, Any]:
        """The scalar metrics, JSON-ready (``nan`` as ``None``)."""
        return {
            "instance": self.instance_name,
            "planner": self.planner,
            "observability": self.observability,
            "sharing": self.sharing,
            "seed": int(self.seed),
            "objective": self.objective,
            "success": bool(self.success),
            "reason": self.reason,
            "completion_time": _num(self.completion_time),
            "end_time": float(self.end_time),
            "quench_time": float(self.quench_time),
            "fer": float(self.fer),
            "area": float(self.area),
            "mitigated": int(self.mitigated),
            "n_fires": int(self.n_fires),
            "n_replans": int(self.n_replans),
            "iterations": self.iterations,
            "converged": self.converged,
            "distance": float(self.distance),
            "search_time": float(self.search_time),
            "failed_fire": self.failed_fire,
            "failed_time": _num(self.failed_time),
        }

    def to_dict(self, instance: Instance, *, trace: bool = True) -> dict[str, Any]:
        """Metrics at top level, then per-UAV and per-fire detail, replans, events and ``trace``."""
        doc: dict[str, Any] = {"format": "creds-mission/1", "instance_hash": self.instance_hash}
        doc.update(self.metrics())
        doc["uavs"] = [
            {"id": uid, "distance": float(self.uav_distance[i]),
             "search_time": float(self.uav_search_time[i]),
             "quench_time": float(self.uav_quench_time[i])}
            for i, uid in enumerate(instance.uav_ids)
        ]
        doc["fires"] = [
            {"id": fid, "uav": instance.uav_ids[self.fire_uav[j]] if self.fire_uav[j] >= 0 else None,
             "detect": _num(self.fire_detect[j]), "start": _num(self.fire_start[j]),
             "completion": _num(self.fire_completion[j]), "lost": bool(self.fire_lost[j])}
            for j, fid in enumerate(instance.fire_ids)
        ]
        doc["replans"] = [r.to_dict(instance) for r in self.replans]
        doc["events"] = [
            {"time": float(t), "kind": k,
             "uav": instance.uav_ids[i] if i >= 0 else None,
             "fire": instance.fire_ids[j] if j >= 0 else None}
            for t, k, i, j in self.events
        ]
        doc["params"] = dict(self.params)
        doc["runtime_s"] = float(self.runtime_s)
        if trace and self.trace is not None:
            doc["trace"] = self.trace.to_dict(instance)
        return doc


def _num(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def _list(a: FloatArray) -> list[float | None]:
    return [float(x) if math.isfinite(x) else None for x in np.asarray(a, dtype=float)]


#: The planners of this package by name. Every registered method (exact solvers and
#: plug-ins included) is reached through :mod:`analysis.registry`: pass its
#: ``get(name)`` as the planner.
PLANNERS = {
    "creds": "creds.planner:solve_creds",
    "baseline": "creds.planner:solve_baseline",
    "greedy": "creds.greedy:solve",
    "edf": "creds.edf:solve",
}


def _resolve(planner: str | Callable[..., Result]) -> tuple[str, Callable[..., Result]]:
    if callable(planner):
        return getattr(planner, "__name__", "custom"), planner
    name = str(planner)
    if name not in PLANNERS:
        raise KeyError(f"unknown planner {name!r}; creds.mission knows {', '.join(PLANNERS)} "
                       "(pass any other method as a callable, e.g. analysis.registry.get(name))")
    import importlib

    module, func = PLANNERS[name].split(":")
    return name, getattr(importlib.import_module(module), func)


def default_planner() -> str:
    """``"creds"``, the paper's planner."""
    return "creds"


class _Sim:
    """The event loop behind :func:`simulate` (one object per mission)."""

    def __init__(self, inst: Instance, plan_fn: Callable[..., Result], observability: str,
                 sharing: str, comm_range: float | None, seed: int, objective: str,
                 horizon: float, dt: float, oms: OMSParams, stop_on_loss: bool,
                 time_limit: float | None, planner_options: Mapping[str, Any]):
        self.inst = inst
        self.plan_fn = plan_fn
        self.partial = observability == "partial"
        self.sharing = sharing
        self.comm_range = comm_range
        self.seed = seed
        self.objective = objective
        self.horizon = horizon
        self.dt = dt
        self.oms = oms
        self.stop_on_loss = stop_on_loss
        self.time_limit = time_limit
        self.options = dict(planner_options)
        self.rng = np.random.default_rng(np.random.SeedSequence([int(seed), 0x0315]))
        m, n = inst.n_uavs, inst.n_fires
        self.m, self.n = m, n
        self.v = inst.speed.astype(float)
        self.q = inst.quench_rate.astype(float)
        self.rsen = inst.sensing_radius.astype(float)
        self.fxy = inst.fire_xy.astype(float)
        self.t0 = inst.ignition_time.astype(float)
        self.deadlines = inst.deadlines
        self.lost_at = np.maximum(self.deadlines.max(axis=0), self.t0) if n else np.zeros(0)
        # UAV state
        self.mode = np.full(m, IDLE, dtype=np.int8)
        self.target = np.full(m, -1, dtype=np.int64)
        self.routes: list[list[int]] = [[] for _ in range(m)]
        self.p0 = inst.uav_xy.astype(float).copy()
        self.p1 = self.p0.copy()
        self.s0 = np.zeros(m)
        self.s1 = np.zeros(m)  # segment end (arrival, completion, search tick; inf when idle)
        self.hist: list[list[list[float]]] = [[] for _ in range(m)]  # t0 t1 x0 y0 x1 y1 mode level
        self.oms_state = OMSState(m)
        self.blind: dict[int, list[list[float]]] = {}  # pure Lévy walks: rows t0 t1 x0 y0 x1 y1
        self.blind_t0: dict[int, list[float]] = {}
        # fire state
        self.status = np.full(n, _ACTIVE, dtype=np.int8)
        self.n_open = n  # fires neither out nor lost
        self.known = np.zeros((m, n), dtype=bool)
        self.detect = np.full(n, np.nan)
        self.start = np.full(n, np.nan)
        self.completion = np.full(n, np.nan)
        self.r_start = np.full(n, np.nan)
        self.fire_uav = np.full(n, -1, dtype=np.int64)
        self.known_since = np.full(n, np.inf)
        self.events: list[tuple[float, str, int, int]] = []
        self.replans: list[Replan] = []
        self.failed: tuple[int, float] | None = None
        self.pending: set[int] = set()

    # ----------------------------------------------------------------- motion
    def positions(self, t: float) -> FloatArray:
        """Positions of all UAVs at ``t`` (within their current segments)."""
        pos = np.empty((self.m, 2))
        kernels.segment_positions(self.p0, self.p1, self.s0, self.s1, float(t), pos)
        for i in self.blind:
            pos[i] = self._blind_pos(i, t)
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

    # ------------------------------------------------------------------ routes
    def dispatch(self, i: int, t: float, p: FloatArray) -> None:
        """UAV ``i`` at ``p``, free at ``t``: leave for the next feasible fire of its route."""
        route = self.routes[i]
        px, py = float(p[0]), float(p[1])
        v = float(self.v[i])
        while route:
            j = route.pop(0)
            if self.status[j] != _ACTIVE:
                continue
            fx, fy = float(self.fxy[j, 0]), float(self.fxy[j, 1])
            arrive = t + math.hypot(fx - px, fy - py) / v
            ts = max(arrive, float(self.t0[j]))
            if not ts < self.deadlines[i, j]:
                self.events.append((t, "skip", i, j))
                continue
            self.target[i] = j
            self._set_segment(i, t, np.array([px, py]), self.fxy[j].copy(), ts, TRAVEL)
            self.events.append((t, "depart", i, j))
            return
        self.target[i] = -1
        if self.partial:
            self.mode[i] = SEARCH
            self._set_segment(i, t, np.array([px, py]), np.array([px, py]), t, SEARCH)
        else:
            self._set_segment(i, t, np.array([px, py]), np.array([px, py]), math.inf, IDLE)

    def start_quench(self, i: int, t: float) -> None:
        j = int(self.target[i])
        r = float(physics.radius_at(self.inst.radius[j], self.inst.spread_rate[j], self.t0[j], t))
        tq = float(physics.quench_time_from_radius(r, self.q[i], self.inst.spread_rate[j]))
        self.status[j] = _QUENCHING
        self.start[j] = t
        self.r_start[j] = r
        self.completion[j] = t + tq
        self.fire_uav[j] = i
        self._set_segment(i, t, self.fxy[j].copy(), self.fxy[j].copy(), t + tq, QUENCH)
        self.events.append((t, "start", i, j))

    # --------------------------------------------------------------- sensing
    def next_detection(self, t: float) -> tuple[float, npt.NDArray[np.bool_]]:
        """Earliest time ``>= t`` some UAV senses a fire it does not know, and the pairs then."""
        n = self.n
        if n == 0:
            return math.inf, np.zeros((self.m, 0), dtype=bool)
        if not self.partial:
            unk = (self.status == _ACTIVE) & ~self.known[0]
            times = np.where(unk, np.maximum(self.t0, t), np.inf)
            tau = float(times.min())
            pairs = np.broadcast_to(times <= tau, (self.m, n)) if math.isfinite(tau) else None
            return tau, (pairs if pairs is not None else np.zeros((self.m, n), dtype=bool))
        cand = ~self.known & (self.status != _OUT)[None, :]
        if not cand.any():
            return math.inf, np.zeros((self.m, n), dtype=bool)
        pos = self.positions(t)
        times = np.empty((self.m, n))
        tau = kernels.detection_times(pos, self.p0, self.p1, self.s0, self.s1, self.fxy,
                                      self.rsen, self.t0, cand, float(t), times)
        if not math.isfinite(tau):
            return math.inf, np.zeros((self.m, n), dtype=bool)
        return tau, times <= tau + 1e-9

    def learn(self, t: float, pairs: npt.NDArray[np.bool_]) -> None:
        """Record the detections ``pairs`` at ``t`` and share them (see the module docstring)."""
        if not self.partial:
            new = np.flatnonzero(pairs[0] & ~self.known[0])
            self.known[:, new] = True
            for jn in new.tolist():
                self.detect[jn] = t
                self.events.append((t, "ignite", -1, jn))
                if self.status[jn] == _ACTIVE:
                    self.pending.add(jn)
            return
        ii, jj = np.nonzero(pairs & ~self.known)
        if ii.size == 0:
            return
        comp = self._components(t) if self.sharing == "graph" else None
        for i, j in zip(ii.tolist(), jj.tolist(), strict=True):
            if self.known[i, j]:
                continue
            self.events.append((t, "detect", i, j))
            if not math.isfinite(self.detect[j]):
                self.detect[j] = t
            if comp is None:
                self.known[i, j] = True
            else:
                self.known[comp == comp[i], j] = True
            if self.status[j] == _ACTIVE:
                self.pending.add(j)

    def _components(self, t: float) -> npt.NDArray[np.int64]:
        """Connected components of the communication graph at ``t``."""
        comp = np.zeros(self.m, dtype=np.int64)
        if self.comm_range is None or self.m <= 1:
            return comp
        pos = self.positions(t)
        d = np.linalg.norm(pos[:, None, :] - pos[None, :, :], axis=-1)
        adj = d <= self.comm_range
        comp[:] = -1
        c = 0
        for s in range(self.m):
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

    # ---------------------------------------------------------------- planning
    def replan(self, t: float, trigger: tuple[int, ...]) -> None:
        inst, m = self.inst, self.m
        pos = self.positions(t)
        ready = np.full(m, t)
        locked: list[int | None] = [None] * m
        for i in range(m):
            if self.mode[i] == QUENCH:
                j = int(self.target[i])
                pos[i] = self.fxy[j]
                ready[i] = self.completion[j]
            elif self.mode[i] == TRAVEL:
                locked[i] = int(self.target[i])
        done = np.flatnonzero((self.status == _QUENCHING) | (self.status == _OUT))
        state = MissionState(t, pos, ready, frozenset(done.tolist()), tuple(locked))
        observed = self.known & (self.status == _ACTIVE)[None, :]
        for i, lk in enumerate(locked):
            if lk is not None:
                observed[i, lk] = True
        started = time.perf_counter()
        kwargs: dict[str, Any] = dict(self.options)
        if self.time_limit is not None:
            kwargs["time_limit"] = self.time_limit
        res = self.plan_fn(inst, state=state, observed=observed, seed=self.seed,
                           objective=self.objective, **kwargs)
        runtime = time.perf_counter() - started
        routes = res.plan.routes
        self._check(routes, locked, observed, done)
        info = res.info or {}
        iters = next((int(info[k]) for k in _INFO_ITER_KEYS if info.get(k) is not None), None)
        conv = info.get("converged")
        self.replans.append(Replan(t, trigger, routes, int(observed.any(axis=0).sum()), iters,
                                   None if conv is None else bool(conv), runtime, str(res.status)))
        self.events.append((t, "replan", -1, -1))
        for i in range(m):
            r = list(routes[i])
            if self.mode[i] == TRAVEL:
                self.routes[i] = r[1:]
            else:
                self.routes[i] = r
                if self.mode[i] in (SEARCH, IDLE) and r:
                    self.oms_state.reset([i])
                    self.dispatch(i, t, pos[i])

    def _check(self, routes: tuple[tuple[int, ...], ...], locked: list[int | None],
               observed: npt.NDArray[np.bool_], done: npt.NDArray[np.int64]) -> None:
        if len(routes) != self.m:
            raise ValueError(f"planner returned {len(routes)} routes for {self.m} UAVs")
        done_set = set(done.tolist())
        for i, r in enumerate(routes):
            if locked[i] is not None and (not r or r[0] != locked[i]):
                raise ValueError(f"planner moved the locked task of UAV {self.inst.uav_ids[i]}")
            for j in r:
                if j in done_set or not observed[i, j]:
                    raise ValueError(
                        f"planner routed fire {self.inst.fire_ids[j]} to UAV {self.inst.uav_ids[i]}, "
                        "which is done or not observed by it")

    # -------------------------------------------------------------- searching
    def search_steps(self, t: float) -> None:
        """Give every searching UAV whose step has ended its next OMS step.

        A UAV that can sense something (some fire, ignited or not, is neither
        out nor known to it) steps to the next tick of the ``dt`` clock. A
        *blind* UAV, which knows every fire that is or will be burning, feels
        ambient temperature everywhere and can detect nothing new, so its
        search is a pure Lévy walk (:func:`creds.oms.levy_walk`, the law of
        level 1), generated lazily and never an event.
        """
        idx = np.flatnonzero((self.mode == SEARCH) & (self.s1 <= t))
        if idx.size == 0:
            return
        pos_all = self.positions(t)
        unknown = ~self.known[idx] & (self.status != _OUT)[None, :]
        blind = ~unknown.any(axis=1)
        if blind.any():
            for i in idx[blind].tolist():
                self._start_blind(i, t, pos_all[i].copy())
            idx = idx[~blind]
            if idx.size == 0:
                return
        tick = (math.floor(t / self.dt + 1e-9) + 1) * self.dt
        if tick > self.horizon:
            tick = self.horizon
        span = tick - t
        pos = pos_all[idx]
        if span <= 0:
            for k, i in enumerate(idx.tolist()):
                self._set_segment(i, t, pos[k], pos[k], t, SEARCH)
            return
        cj = np.flatnonzero((self.status != _OUT) & (self.t0 <= t))
        radii = self._radii_now(t, cj)
        mask = ~self.known[np.ix_(idx, cj)]
        new, level = oms_step(self.oms_state, idx, pos, self.v[idx] * span, self.rng, self.oms,
                              self.inst.width, self.inst.height, self.fxy[cj], radii, mask)
        for k, i in enumerate(idx.tolist()):
            self._set_segment(i, t, pos[k], new[k], tick, SEARCH, int(level[k]))

    def _radii_now(self, t: float, js: npt.NDArray[np.int64]) -> FloatArray:
        inst = self.inst
        r = physics.radius_at(inst.radius[js], inst.spread_rate[js], self.t0[js], t)
        q = self.status[js] == _QUENCHING
        if np.any(q):  # heat model only: a fire being quenched radiates as at its start
            r = np.where(q, self.r_start[js], r)
        return r  # type: ignore[no-any-return]

    # --------------------------------------------------------------- the loop
    def run(self) -> float:
        t = 0.0
        # initial knowledge and plan
        tau, pairs = self.next_detection_initial()
        if tau <= 0.0:
            self.learn(0.0, pairs)
        for i in range(self.m):
            self.dispatch(i, 0.0, self.p0[i].copy())
        if self.pending:
            trig = tuple(sorted(self.pending))
            self.pending.clear()
            self.replan(0.0, trig)
        self.search_steps(0.0)
        while True:
            if self.finished():
                return t
            active = self.status == _ACTIVE
            t_loss = float(self.lost_at[active].min()) if active.any() else math.inf
            t_seg = float(self.s1.min()) if self.m else math.inf
            t_det, pairs = self.next_detection(t)
            t_next = min(t_loss, t_seg, t_det)
            if t_next >= self.horizon:
                return self.horizon
            t = t_next
            if t_loss <= t:
                lost = np.flatnonzero(active & (self.lost_at <= t))
                for j in lost.tolist():
                    self.status[j] = _LOST
                    self.n_open -= 1
                    self.events.append((t, "lost", -1, j))
                    if self.failed is None:
                        self.failed = (j, t)
                if self.stop_on_loss:
                    return t
            for i in np.flatnonzero(self.s1 <= t).tolist():
                if self.mode[i] == TRAVEL:
                    self.start_quench(i, float(self.s1[i]))
                elif self.mode[i] == QUENCH:
                    j = int(self.target[i])
                    self.status[j] = _OUT
                    self.n_open -= 1
                    self.events.append((t, "complete", i, j))
                    self.dispatch(i, t, self.fxy[j].copy())
            if t_det <= t:
                self.learn(t, pairs)
            if self.finished():
                return t
            if self.pending:
                trig = tuple(sorted(self.pending))
                self.pending.clear()
                self.replan(t, trig)
            self.search_steps(t)

    def finished(self) -> bool:
        """Every fire is out (or lost, when the mission goes on after a loss)."""
        return self.n_open == 0

    def next_detection_initial(self) -> tuple[float, npt.NDArray[np.bool_]]:
        """Detections at time 0 from the start positions (UAVs not yet moving)."""
        self.s0[:] = 0.0
        self.s1[:] = 0.0
        return self.next_detection(0.0)

    # ---------------------------------------------------------------- results
    def trace(self, end: float, trace_dt: float) -> Trace:
        inst, m = self.inst, self.m
        times = np.arange(0.0, end, trace_dt)
        times = np.append(times, end) if (times.size == 0 or times[-1] < end) else times
        k = times.size
        positions = np.empty((k, m, 2))
        modes = np.empty((k, m), dtype=np.int8)
        levels = np.empty((k, m), dtype=np.int8)
        for i in range(m):
            h = np.array(self.hist[i], dtype=float).reshape(-1, 8)
            idx = np.clip(np.searchsorted(h[:, 0], times, side="right") - 1, 0, len(h) - 1)
            seg = h[idx]
            span = seg[:, 1] - seg[:, 0]
            with np.errstate(invalid="ignore", divide="ignore"):
                frac = np.where(np.isfinite(span) & (span > 0), (times - seg[:, 0]) / span, 0.0)
            frac = np.clip(frac, 0.0, 1.0)
            positions[:, i, :] = seg[:, 2:4] + (seg[:, 4:6] - seg[:, 2:4]) * frac[:, None]
            modes[:, i] = seg[:, 6].astype(np.int8)
            levels[:, i] = np.where(seg[:, 6] == SEARCH, seg[:, 7], -1).astype(np.int8)
        tt = times[:, None]
        grow = physics.radius_at(inst.radius[None, :], inst.spread_rate[None, :], self.t0[None, :], tt)
        radii = np.where(tt < self.t0[None, :], np.nan, grow)
        started = np.isfinite(self.start)
        if started.any():
            js = np.flatnonzero(started)
            q = self.q[self.fire_uav[js]]
            el = np.clip(tt - self.start[None, js], 0.0, None)
            rq = physics.radius_during_quench(np.broadcast_to(self.r_start[js], el.shape),
                                              np.broadcast_to(q, el.shape),
                                              np.broadcast_to(inst.spread_rate[js], el.shape), el)
            during = tt >= self.start[None, js]
            out = tt >= self.completion[None, js]
            radii[:, js] = np.where(out, 0.0, np.where(during, rq, radii[:, js]))
        known = tt >= np.where(np.isfinite(self.detect), self.detect, np.inf)[None, :]
        return Trace(times, positions, modes, levels, radii, known)

    def uav_totals(self, end: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        dist = np.zeros(self.m)
        search = np.zeros(self.m)
        quench = np.zeros(self.m)
        for i in range(self.m):
            for s in self.hist[i]:
                t1 = min(s[1], end)
                if t1 <= s[0]:
                    continue
                dur = t1 - s[0]
                full = s[1] - s[0]
                frac = dur / full if math.isfinite(full) and full > 0 else 0.0
                dist[i] += math.hypot(s[4] - s[2], s[5] - s[3]) * frac
                if s[6] == SEARCH:
                    search[i] += dur
                elif s[6] == QUENCH:
                    quench[i] += dur
        return dist, search, quench


def simulate(
    instance: Instance,
    planner: str | Callable[..., Result] | None = None,
    observability: str = "full",
    seed: int = 0,
    *,
    objective: str = "area",
    sharing: str = "graph",
    comm_range: float | None = None,
    horizon: float = 7200.0,
    dt: float = 1.0,
    oms: OMSParams | None = None,
    stop_on_loss: bool = True,
    record_trace: bool = True,
    trace_dt: float | None = None,
    time_limit: float | None = None,
    planner_options: Mapping[str, Any] | None = None,
) -> MissionResult:
    """Simulate one closed-loop mission (model in the module docstring).

    Parameters
    ----------
    instance
        The ground truth: UAVs, fires (pop-ups included), area.
    planner
        A name of :data:`PLANNERS` (``creds``, ``baseline``, ``greedy``,
        ``edf``) or a callable with the registry signature (any registered
        method: ``analysis.registry.get(name)``). Default: :func:`default_planner`.
    observability
        ``"full"`` or ``"partial"``.
    seed
        Seeds the search (and is passed to the planner): same seed, same mission.
    objective
        Objective handed to the planner.
    sharing, comm_range
        Detection sharing under partial observability: ``"graph"`` floods each
        detection over the communication graph (links between UAVs closer than
        ``comm_range`` m; ``None`` = complete graph); ``"none"`` keeps it local.
    horizon
        Mission time limit (s).
    dt
        Search step (s); searching UAVs move on the clock ``k dt``.
    oms
        Search parameters (:class:`creds.oms.OMSParams`).
    stop_on_loss
        End the mission at the first lost fire (default) or keep going.
    record_trace
        Build the sampled :class:`Trace` (off for large campaigns).
    trace_dt
        Trace sampling step (s); default ``max(dt, 1)``.
    time_limit
        Per-call time limit handed to the planner (exact methods).
    planner_options
        Extra keyword options for the planner.

    Returns
    -------
    MissionResult
        Metrics, per-fire times, replans, events and the trace.

    Raises
    ------
    ValueError
        Unknown observability or sharing, non-positive ``dt`` or ``horizon``,
        or a planner that breaks the plan contract (moves a locked task,
        routes a done or unobserved fire).
    KeyError, ImportError
        Unknown or unavailable planner name.
    """
    if observability not in OBSERVABILITY:
        raise ValueError(f"observability must be one of {', '.join(OBSERVABILITY)}, got {observability!r}")
    if sharing not in SHARING:
        raise ValueError(f"sharing must be one of {', '.join(SHARING)}, got {sharing!r}")
    if not (dt > 0 and math.isfinite(dt)):
        raise ValueError(f"dt must be a positive number, got {dt!r}")
    if not horizon > 0:
        raise ValueError(f"horizon must be positive, got {horizon!r}")
    if comm_range is not None and not comm_range >= 0:
        raise ValueError(f"comm_range must be non-negative, got {comm_range!r}")
    check_objective(objective)
    name, fn = _resolve(planner if planner is not None else default_planner())
    started = time.perf_counter()
    sim = _Sim(instance, fn, observability, sharing, comm_range, int(seed), objective, float(horizon),
               float(dt), oms or OMSParams(), stop_on_loss, time_limit, planner_options or {})
    end = sim.run()
    sim.finish(end)
    sim.events.append((end, "end", -1, -1))
    inst = instance
    out = sim.status == _OUT
    n = inst.n_fires
    success = bool(np.all(out)) if n else True
    if success:
        reason = "all_quenched"
    elif sim.failed is not None:
        reason = "fire_lost"
    else:
        reason = "horizon"
    started_mask = np.isfinite(sim.start)
    completion = np.where(out, sim.completion, np.nan)
    qdur = np.where(out, sim.completion - sim.start, np.nan)
    a_start = np.pi * sim.r_start[started_mask] ** 2
    a0 = inst.initial_area[started_mask].sum()
    area = float(a_start.sum())
    fer = float((area - a0) / a0) if started_mask.any() and a0 > 0 else 0.0
    dist, search, quench = sim.uav_totals(end)
    trace = sim.trace(end, trace_dt or max(dt, 1.0)) if record_trace else None
    failed_fire = inst.fire_ids[sim.failed[0]] if sim.failed is not None else None
    return MissionResult(
        instance_name=inst.name,
        instance_hash=inst.content_hash,
        planner=name,
        observability=observability,
        sharing=sharing if observability == "partial" else "full",
        seed=int(seed),
        objective=objective,
        success=success,
        reason=reason,
        completion_time=float(np.nanmax(completion)) if success and n else (0.0 if success else math.nan),
        end_time=float(end),
        quench_time=float(np.nansum(qdur)) if out.any() else 0.0,
        fer=fer,
        area=area,
        mitigated=int(started_mask.sum()),
        n_fires=n,
        n_replans=max(len(sim.replans) - 1, 0),
        replans=tuple(sim.replans),
        distance=float(dist.sum()),
        search_time=float(search.sum()),
        uav_distance=dist,
        uav_search_time=search,
        uav_quench_time=quench,
        failed_fire=failed_fire,
        failed_time=sim.failed[1] if sim.failed is not None else math.nan,
        fire_detect=sim.detect,
        fire_start=sim.start,
        fire_completion=sim.completion,
        fire_uav=sim.fire_uav,
        fire_lost=sim.status == _LOST,
        events=tuple(sim.events),
        segments=tuple(np.array(h, dtype=float).reshape(-1, 8) for h in sim.hist),
        trace=trace,
        runtime_s=time.perf_counter() - started,
        params={"horizon": float(horizon), "dt": float(dt), "comm_range": comm_range,
                "stop_on_loss": bool(stop_on_loss), "time_limit": time_limit,
                "planner_options": dict(planner_options or {})},
    )
