"""Closed-loop mission simulation: search, detect, replan, fly, quench, search again.

:func:`simulate` runs one mission of a UAV team on an :class:`~instances.Instance`
with a planner of :data:`PLANNERS` or any callable with the registry's signature
(every method of :mod:`analysis.registry`) and returns a :class:`MissionResult` with the mission metrics and a
per-step trace.

Model
-----
* **UAV modes.** ``search`` (OMS, :mod:`creds.mission.oms`, partial observability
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
  by the timing rule (:func:`instances.physics.start_time`: on arrival at
  ``t + d / v_i``, never before ``t0_j``); a start not strictly before
  ``tau_d_ij`` (:func:`instances.physics.in_time`) is a miss, and the UAV
  skips ``j`` (no travel, no time).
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
  kept) and, depending on ``sharing`` (:mod:`creds.mission.sharing`), what the others
  told it: ``"none"`` (the default) shares nothing (the paper's ``D_i``,
  what ``creds paper`` runs), ``"graph"`` floods each detection at once over
  the communication graph (links between UAVs closer than ``comm_range``;
  ``None``: a complete graph), ``"hops"`` relays detections one link per
  ``hop_dt`` tick over the range-limited graph, ``"bids"`` makes every fire
  some UAV's route holds known to the whole team (the consensus messages
  carry the bids).
* **Conflicts.** A UAV that arrives at a fire another UAV has started (two
  components of a disconnected graph can plan the same fire) goes on with
  its route (a ``taken`` event).
* **End.** The mission succeeds when every fire of the instance (pop-ups
  included) has been quenched. It fails when a fire is lost, i.e. the clock
  reaches ``max_i tau_d_ij`` (every UAV's deadline) and nobody has started
  quenching it (the failed fire and time are recorded), or when ``horizon``
  passes first. With ``stop_on_loss=False`` the mission goes on after a loss
  (the lost fire keeps growing, unplanned) until the others are quenched.

Metrics (:class:`MissionResult`): ``success``, ``completion_time`` (clock when
the last fire was quenched; ``nan`` unless success), ``quench_time`` (sum of
quench durations), ``fer`` (the fire expansion ratio over started fires,
:func:`instances.evaluate.expansion_ratio`), ``area``, ``n_replans`` (planner calls after the initial one),
per-replan consensus ``iterations`` and ``converged`` when the planner reports
them in ``Result.info``, ``distance`` (total metres flown), ``search_time``
(total UAV-seconds in search), ``failed_fire`` and ``failed_time``, per-fire
detection / start / completion times, the event log and the :class:`Trace`.

This module holds the event loop (:class:`_Sim`: routes, quench, replanning,
the loop) and :func:`simulate`; :mod:`creds.mission` lists the others.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
import numpy.typing as npt

from instances import Instance, MissionState, Result, check_objective, physics
from instances.evaluate import expansion_ratio

from .. import kernels
from .oms import OMSParams, OMSState
from .results import (
    ACTIVE,
    IDLE,
    LOST,
    OUT,
    QUENCH,
    QUENCHING,
    SEARCH,
    TRAVEL,
    MissionResult,
    Replan,
    Trace,
)
from .search_loop import SearchLoop
from .sensing import Sensing
from .sharing import SHARING, Sharing

kernels.warm_up("mission")  # motion, sensing and OMS kernels: no mission pays for loading them

FloatArray = npt.NDArray[np.float64]

OBSERVABILITY = ("full", "partial")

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


class _Sim(SearchLoop, Sensing, Sharing):
    """The event loop behind :func:`simulate` (one object per mission)."""

    def __init__(self, inst: Instance, plan_fn: Callable[..., Result], observability: str,
                 sharing: str, comm_range: float | None, seed: int, objective: str,
                 horizon: float, dt: float, oms: OMSParams, stop_on_loss: bool,
                 time_limit: float | None, planner_options: Mapping[str, Any],
                 hop_dt: float | None = None, belief: Instance | None = None):
        self.inst = inst
        self.belief = inst if belief is None else belief  # the instance the planner is given
        self.hop_dt = dt if hop_dt is None else hop_dt
        self.deliveries: list[tuple[float, int, int, int]] = []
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
        self._k_r0 = np.require(inst.radius, dtype=np.float64, requirements=("C", "W"))
        self._k_spread = np.require(inst.spread_rate, dtype=np.float64, requirements=("C", "W"))
        self._idx_buf = np.empty(m, dtype=np.int64)
        self.deadlines = inst.deadlines
        latest = self.deadlines.max(axis=0) if n else np.zeros(0)
        self.lost_at = np.maximum(latest, self.t0)  # not the timing rule: lost at its latest deadline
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
        self.status = np.full(n, ACTIVE, dtype=np.int8)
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

    # ------------------------------------------------------------------ routes
    def dispatch(self, i: int, t: float, p: FloatArray) -> None:
        """UAV ``i`` at ``p``, free at ``t``: leave for the next feasible fire of its route."""
        route = self.routes[i]
        px, py = float(p[0]), float(p[1])
        v = float(self.v[i])
        while route:
            j = route.pop(0)
            if self.status[j] != ACTIVE:
                continue
            fx, fy = float(self.fxy[j, 0]), float(self.fxy[j, 1])
            ts = physics.start_time(t + math.hypot(fx - px, fy - py) / v, float(self.t0[j]))
            if not physics.in_time(ts, float(self.deadlines[i, j])):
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
        self.status[j] = QUENCHING
        self.start[j] = t
        self.r_start[j] = r
        self.completion[j] = t + tq
        self.fire_uav[j] = i
        self._set_segment(i, t, self.fxy[j].copy(), self.fxy[j].copy(), t + tq, QUENCH)
        self.events.append((t, "start", i, j))

    # ---------------------------------------------------------------- planning
    def replan(self, t: float, trigger: tuple[int, ...]) -> None:
        m = self.m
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
        done = np.flatnonzero((self.status == QUENCHING) | (self.status == OUT))
        state = MissionState(t, pos, ready, frozenset(done.tolist()), tuple(locked))
        observed = self.known & (self.status == ACTIVE)[None, :]
        for i, lk in enumerate(locked):
            if lk is not None:
                observed[i, lk] = True
        started = time.perf_counter()
        kwargs: dict[str, Any] = dict(self.options)
        if self.time_limit is not None:
            kwargs["time_limit"] = self.time_limit
        res = self.plan_fn(self.belief, state=state, observed=observed, seed=self.seed,
                           objective=self.objective, **kwargs)
        runtime = time.perf_counter() - started
        routes = res.plan.routes
        self._check(routes, locked, observed, done)
        self.learn_bids(t, routes)
        info = res.info or {}
        iters = None if info.get("iterations") is None else int(info["iterations"])
        conv = info.get("converged")
        msgs, nbytes = info.get("messages"), info.get("bytes")
        self.replans.append(Replan(t, trigger, routes, int(observed.any(axis=0).sum()), iters,
                                   None if conv is None else bool(conv), runtime, str(res.status),
                                   None if msgs is None else int(msgs),
                                   None if nbytes is None else int(nbytes)))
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
            t_loss, t_seg = kernels.next_times(self.status, self.lost_at, self.s1, ACTIVE)
            t_det, pairs = self.next_detection(t)
            t_hop = self.next_relay(t)
            t_next = min(t_loss, t_seg, t_det, t_hop)
            if t_next >= self.horizon:
                return self.horizon
            t = t_next
            if t_loss <= t:
                lost = np.flatnonzero((self.status == ACTIVE) & (self.lost_at <= t))
                for j in lost.tolist():
                    self.status[j] = LOST
                    self.n_open -= 1
                    self.events.append((t, "lost", -1, j))
                    if self.failed is None:
                        self.failed = (j, t)
                if self.stop_on_loss:
                    return t
            k = kernels.ended(self.s1, t, self._idx_buf)
            for i in self._idx_buf[:k].tolist():
                if self.mode[i] == TRAVEL:
                    j = int(self.target[i])
                    if self.status[j] == ACTIVE:
                        self.start_quench(i, float(self.s1[i]))
                    else:  # another UAV (planning in another component) got there first
                        self.events.append((t, "taken", i, j))
                        self.dispatch(i, t, self.fxy[j].copy())
                elif self.mode[i] == QUENCH:
                    j = int(self.target[i])
                    self.status[j] = OUT
                    self.n_open -= 1
                    self.events.append((t, "complete", i, j))
                    self.dispatch(i, t, self.fxy[j].copy())
            if t_hop <= t:
                self.relay(t)  # before this instant's detections: those go at the next tick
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
        radii = np.where(tt < self.t0[None, :], np.nan, grow)  # not the timing rule: no fire before ignition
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
    sharing: str = "none",
    comm_range: float | None = None,
    horizon: float = 7200.0,
    dt: float = 1.0,
    oms: OMSParams | None = None,
    stop_on_loss: bool = True,
    record_trace: bool = True,
    trace_dt: float | None = None,
    time_limit: float | None = None,
    planner_options: Mapping[str, Any] | None = None,
    hop_dt: float | None = None,
    belief_spread_rate: float | None = None,
    report_messages: bool = False,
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
        Detection sharing under partial observability (:mod:`creds.mission.sharing`):
        ``"graph"`` floods each detection at once over the communication graph
        (links between UAVs closer than ``comm_range`` m; ``None`` = complete
        graph); ``"none"`` keeps it local (the paper's ``D_i``); ``"hops"``
        relays it one link per ``hop_dt`` tick. ``comm_range`` is not passed to
        the planner: give the planner its graph in ``planner_options``
        (``comm_range=`` for CREDS and CBBA), as ``creds paper`` does.
    horizon
        Mission time limit (s).
    dt
        Search step (s); searching UAVs move on the clock ``k dt``.
    oms
        Search parameters (:class:`creds.mission.oms.OMSParams`).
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
    hop_dt
        Time of one relay hop under ``sharing="hops"`` (s; default ``dt``).
    belief_spread_rate
        The spread rate (m/s) the planner believes: it is given
        ``instance.replace(spread_rate=...)`` (every fire at this rate) while
        the world grows at the instance's rates (robustness studies).
    report_messages
        Add the planner's ``messages`` and ``bytes`` (summed over its calls)
        and the number of relayed detections to :meth:`MissionResult.metrics`.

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
    if hop_dt is not None and not (hop_dt > 0 and math.isfinite(hop_dt)):
        raise ValueError(f"hop_dt must be a positive number, got {hop_dt!r}")
    belief = None
    if belief_spread_rate is not None:
        if not (belief_spread_rate > 0 and math.isfinite(belief_spread_rate)):
            raise ValueError(f"belief_spread_rate must be a positive number, got {belief_spread_rate!r}")
        belief = instance.replace(spread_rate=np.full(instance.n_fires, float(belief_spread_rate)))
    check_objective(objective)
    name, fn = _resolve(planner if planner is not None else default_planner())
    started = time.perf_counter()
    sim = _Sim(instance, fn, observability, sharing, comm_range, int(seed), objective, float(horizon),
               float(dt), oms or OMSParams(), stop_on_loss, time_limit, planner_options or {},
               None if hop_dt is None else float(hop_dt), belief)
    end = sim.run()
    sim.finish(end)
    sim.events.append((end, "end", -1, -1))
    inst = instance
    out = sim.status == OUT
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
    area = float(a_start.sum())
    n_started = int(started_mask.sum())
    fer = expansion_ratio(area, float(inst.initial_area[started_mask].sum()), n_started)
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
        mitigated=n_started,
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
        fire_lost=sim.status == LOST,
        events=tuple(sim.events),
        segments=tuple(np.array(h, dtype=float).reshape(-1, 8) for h in sim.hist),
        trace=trace,
        runtime_s=time.perf_counter() - started,
        deliveries=tuple(sim.deliveries),
        params={"horizon": float(horizon), "dt": float(dt), "comm_range": comm_range,
                "stop_on_loss": bool(stop_on_loss), "time_limit": time_limit,
                **({"hop_dt": sim.hop_dt} if sharing == "hops" else {}),
                **({"belief_spread_rate": float(belief_spread_rate)}
                   if belief_spread_rate is not None else {}),
                **({"report_messages": True} if report_messages else {}),
                "planner_options": dict(planner_options or {})},
    )

