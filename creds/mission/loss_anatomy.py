"""Why a mission lost a fire: the loss anatomy, read from the mission's own record.

:func:`loss_anatomy` classifies every fire a :class:`~creds.mission.results.MissionResult`
lost into one primary reason, the first of :data:`REASONS` that applies:

``never_detected``
    No UAV knew the fire before it was lost (partial observability: the
    search did not find it in time).
``known_too_late``
    Some UAV knew it, but no UAV that knew it could have started it before
    its own deadline even by dropping every queued task at the moment it
    learnt of it (keeping only the quench or the locked flight it was on).
    ``other_could`` tells whether a UAV that did *not* know it could have.
``never_planned``
    A UAV that knew it could have started it in time, but no replan from
    then on routed it to anybody: the planner preferred other fires (or
    found it infeasible behind the ones it kept).
``dropped``
    Some replan routed it, and a later replan (the last one before the
    loss) did not.
``skipped``
    It was in the last plan, and its UAV skipped it on leaving for it: the
    start would not have been strictly before that UAV's deadline (the tasks
    before it took too long).
``queued``
    It was in the last plan but its UAV had not left for it when it was lost
    (still busy with tasks before it).

With each reason, the time margins: ``known_at`` (first time any UAV knew
it), ``lost_at``, ``slack`` (the best, over the UAVs that knew it, of
deadline minus earliest possible start at the time each learnt of it; > 0
means some knower could still have made it) and ``slack_any`` (the same
over every UAV, knowing or not, at ``known_at``, or at 0 for a fire never
detected).

The classifier needs nothing but the result and its instance: detections and
receptions from ``events``, positions and modes from ``segments``, routes from
``replans``; the deadlines are the instance's (``Instance.deadlines``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from instances import physics

from .results import QUENCH, TRAVEL

if TYPE_CHECKING:
    from instances import Instance

    from .results import MissionResult

REASONS = ("never_detected", "known_too_late", "never_planned", "dropped", "skipped", "queued")


def _segment_at(seg: np.ndarray, t: float) -> tuple[int, np.ndarray | None]:
    """Index and row of the segment one UAV was on just before ``t``.

    A segment that starts at ``t`` itself is a decision taken at ``t`` (the plan
    made when the fire became known), so the UAV's state is read from the one
    before it; ``None`` when there is none (the start of the mission).
    """
    if seg.size == 0:
        return -1, None
    k = int(np.searchsorted(seg[:, 0], t, side="left")) - 1
    if k < 0:
        return -1, None
    return k, seg[k]


def earliest_start(result: MissionResult, instance: Instance, i: int, j: int, t: float) -> float:
    """Earliest time UAV ``i`` could start fire ``j`` if, at ``t``, it dropped its queue.

    It keeps what it cannot drop: a quench under way (free at its end, at that
    fire) or a flight under way (the task is locked: free once it has quenched
    that fire). Then it flies straight to ``j``; the start is not before
    ``j``'s ignition.
    """
    seg = result.segments[i] if i < len(result.segments) else np.zeros((0, 8))
    v = float(instance.speed[i])
    cx, cy = float(instance.fire_xy[j, 0]), float(instance.fire_xy[j, 1])
    k, row = _segment_at(np.asarray(seg), t)
    if row is None:
        px, py = (float(x) for x in instance.uav_xy[i])
        free = t
    elif float(row[1]) < t and int(row[6]) in (QUENCH, TRAVEL):
        # that segment had ended: the UAV was at its end, free (between two decisions)
        free, px, py = t, float(row[4]), float(row[5])
    else:
        t0, t1, x0, y0, x1, y1, mode = (float(x) for x in row[:7])
        if int(mode) == QUENCH:
            free, px, py = max(t, t1), x1, y1
        elif int(mode) == TRAVEL:
            free, px, py = max(t, t1), x1, y1
            if k + 1 < seg.shape[0] and int(seg[k + 1, 6]) == QUENCH:  # the locked fire's quench
                free = max(free, float(seg[k + 1, 1]))
        else:
            frac = 0.0 if t1 <= t0 or not math.isfinite(t1) else min(1.0, max(0.0, (t - t0) / (t1 - t0)))
            free, px, py = t, x0 + frac * (x1 - x0), y0 + frac * (y1 - y0)
    return physics.start_time(free + math.hypot(cx - px, cy - py) / v, float(instance.ignition_time[j]))


def knowledge(result: MissionResult, instance: Instance) -> np.ndarray:
    """``(m, n)`` first time each UAV knew each fire (``inf`` if never).

    Under full observability every UAV knows a fire from its ignition;
    under partial observability from its own ``detect`` or a ``receive``
    event (detections relayed by neighbours).
    """
    m, n = instance.n_uavs, instance.n_fires
    known = np.full((m, n), math.inf)
    if result.observability == "full":
        ign = np.asarray(instance.ignition_time, dtype=float)
        known[:, :] = np.maximum(ign, 0.0)[None, :]  # not the timing rule: FO knows a fire once ignited
        return known
    for t, kind, i, j in result.events:
        if kind in ("detect", "receive") and i >= 0 and j >= 0 and t < known[i, j]:
            known[i, j] = t
    if result.sharing == "graph":
        # a detection floods the whole (connected) team at once: the detector's time for all
        first = known.min(axis=0)
        known[:, :] = first[None, :]
    return known


def loss_anatomy(result: MissionResult, instance: Instance) -> list[dict[str, Any]]:
    """One record per lost fire: its primary reason (:data:`REASONS`) and time margins.

    Parameters
    ----------
    result
        A mission of :func:`creds.mission.simulate` on ``instance``.
    instance
        The mission's instance (the true one, whose deadlines decide losses).

    Returns
    -------
    list of dict
        ``fire`` (id), ``reason``, ``known_at``, ``lost_at``, ``slack``,
        ``slack_any``, ``other_could`` (``known_too_late`` only; else
        ``None``), ``planned_in`` (replans that routed it), ``knowers``
        (UAV ids that knew it before the loss).
    """
    lost = [j for j in range(instance.n_fires) if bool(result.fire_lost[j])]
    if not lost:
        return []
    lost_at = {j: t for t, kind, _i, j in result.events if kind == "lost"}
    skipped = {(i, j) for _t, kind, i, j in result.events if kind == "skip"}
    known = knowledge(result, instance)
    deadlines = np.asarray(instance.deadlines, dtype=float)
    out = []
    for j in lost:
        t_lost = float(lost_at.get(j, result.end_time))
        knowers = [i for i in range(instance.n_uavs) if known[i, j] < t_lost]
        t_known = min((float(known[i, j]) for i in knowers), default=math.inf)
        slack = max((float(deadlines[i, j] - earliest_start(result, instance, i, j, known[i, j]))
                     for i in knowers), default=-math.inf)
        t_ref = t_known if math.isfinite(t_known) else 0.0
        slack_any = max(float(deadlines[i, j] - earliest_start(result, instance, i, j, t_ref))
                        for i in range(instance.n_uavs))
        routed = [r for r in result.replans if r.time < t_lost and any(j in rt for rt in r.routes)]
        before = [r for r in result.replans if r.time < t_lost]
        last = before[-1] if before else None
        in_last = [i for i, rt in enumerate(last.routes) if j in rt] if last is not None else []
        other_could: bool | None = None
        if not knowers:
            reason = "never_detected"
        elif slack <= 0.0:
            reason = "known_too_late"
            others = [i for i in range(instance.n_uavs) if i not in knowers]
            other_could = any(
                deadlines[i, j] - earliest_start(result, instance, i, j, t_known) > 0.0
                for i in others)
        elif not routed:
            reason = "never_planned"
        elif not in_last:
            reason = "dropped"
        elif any((i, j) in skipped for i in in_last):
            reason = "skipped"
        else:
            reason = "queued"
        out.append({
            "fire": instance.fire_ids[j], "reason": reason,
            "known_at": _num(t_known), "lost_at": t_lost,
            "slack": _num(slack), "slack_any": _num(slack_any), "other_could": other_could,
            "planned_in": len(routed), "knowers": [instance.uav_ids[i] for i in knowers],
        })
    return out


def shares(reasons: Sequence[str]) -> dict[str, float]:
    """Share (%) of each reason of :data:`REASONS` among ``reasons`` (0 for an empty list)."""
    n = len(reasons)
    return {r: (100.0 * sum(x == r for x in reasons) / n if n else 0.0) for r in REASONS}


def _num(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None
