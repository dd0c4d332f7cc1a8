"""What a simulated mission returns: :class:`MissionResult`, its :class:`Replan` records and :class:`Trace`.

Also the mode and fire-status codes shared by the mission modules
(:mod:`creds.mission`, :mod:`creds.mission.sensing`, :mod:`creds.mission.sharing`,
:mod:`creds.mission.search_loop`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from instances import Instance, Plan

from .oms import LEVEL_NAMES

FloatArray = npt.NDArray[np.float64]

#: UAV modes, as stored in :attr:`Trace.modes`.
IDLE, SEARCH, TRAVEL, QUENCH = 0, 1, 2, 3
MODE_NAMES = ("idle", "search", "travel", "quench")

#: Fire status codes of the event loop.
ACTIVE, QUENCHING, OUT, LOST = 0, 1, 2, 3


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
        :data:`creds.mission.oms.LEVEL_NAMES`), ``-1`` otherwise.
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
    messages, bytes
        Messages sent and their bytes, from ``Result.info`` when the planner
        reports them (the decentralized planners do).
    """

    time: float
    trigger: tuple[int, ...]
    routes: tuple[tuple[int, ...], ...]
    n_known: int
    iterations: int | None
    converged: bool | None
    runtime_s: float
    status: str
    messages: int | None = None
    bytes: int | None = None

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
            "messages": self.messages,
            "bytes": self.bytes,
        }


@dataclass(frozen=True, eq=False)
class MissionResult:
    """Outcome of one simulated mission (picklable; see the module docstring).

    Per-fire arrays are indexed like the instance's fires; ``nan`` / ``-1``
    where the event did not happen. ``events`` holds ``(time, kind, uav,
    fire)`` tuples (``-1`` where not applicable); kinds are ``detect``,
    ``ignite``, ``replan``, ``depart``, ``start``, ``complete``, ``skip``,
    ``lost``, ``end`` and, with detections relayed hop by hop
    (``sharing="hops"``), ``receive`` (the UAV learnt the fire from a
    neighbour); ``deliveries`` holds those relays as ``(time, sender,
    receiver, fire)``. ``segments[i]`` is UAV ``i``'s exact piecewise-linear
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
    deliveries: tuple[tuple[float, int, int, int], ...] = ()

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

    @property
    def messages(self) -> int | None:
        """Messages sent by the planner over the mission (``None`` if it reports none)."""
        vals = [r.messages for r in self.replans if r.messages is not None]
        return int(sum(vals)) if vals else None

    @property
    def bytes(self) -> int | None:
        """Bytes of those messages (``None`` if the planner reports none)."""
        vals = [r.bytes for r in self.replans if r.bytes is not None]
        return int(sum(vals)) if vals else None

    def metrics(self) -> dict[str, Any]:
        """The scalar metrics, JSON-ready (``nan`` as ``None``).

        With ``simulate(..., report_messages=True)`` also ``messages`` and
        ``bytes`` (the planner's, summed over its calls) and ``relays``
        (detections delivered by a neighbour).
        """
        out = self._metrics()
        if self.params.get("report_messages"):
            out["messages"] = self.messages
            out["bytes"] = self.bytes
            out["relays"] = len(self.deliveries)
        return out

    def _metrics(self) -> dict[str, Any]:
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

