"""The one plan evaluator that scores every method (``docs/design.md``, plan semantics)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from . import physics
from .errors import SolutionError
from .instance import Instance
from .plan import Plan
from .state import MissionState

FIGURES = ("mitigated", "success", "area", "sum_start", "makespan", "quench_time", "fer")


@dataclass(frozen=True, eq=False)
class Evaluation:
    """Per-fire schedule and the figures of a plan.

    Per-fire arrays have one entry per fire of the instance; ``nan`` where the
    fire is not mitigated. ``fire_uav`` is the UAV whose route holds the fire
    (``-1`` if unrouted), also for a routed fire that is missed: read it with
    ``fire_missed``. ``fire_done`` marks fires excluded by a mid-mission
    state (already quenched or being quenched).

    Figures (``docs/design.md``): ``mitigated`` (fires started strictly before
    their deadline), ``success`` (every fire not done is mitigated), ``area``
    (sum of areas at start, m^2), ``sum_start`` (s), ``makespan`` (last
    completion, absolute s; the state's clock if nothing is mitigated),
    ``quench_time`` (sum, s), ``fer`` (fire expansion ratio of the mitigated
    fires; 0 when none is mitigated).
    """

    plan: Plan
    fire_uav: npt.NDArray[np.int64]
    fire_start: npt.NDArray[np.float64]
    fire_completion: npt.NDArray[np.float64]
    fire_area_start: npt.NDArray[np.float64]
    fire_quench_time: npt.NDArray[np.float64]
    fire_missed: npt.NDArray[np.bool_]
    fire_done: npt.NDArray[np.bool_]
    mitigated: int
    success: bool
    area: float
    sum_start: float
    makespan: float
    quench_time: float
    fer: float

    def figures(self) -> dict[str, Any]:
        """The figures as a JSON-ready dict, keys in :data:`FIGURES` order."""
        return {
            "mitigated": int(self.mitigated),
            "success": bool(self.success),
            "area": float(self.area),
            "sum_start": float(self.sum_start),
            "makespan": float(self.makespan),
            "quench_time": float(self.quench_time),
            "fer": float(self.fer),
        }

    @property
    def n_missed(self) -> int:
        """Fires neither mitigated nor done."""
        return int(np.sum(self.fire_missed))

    def schedule(self, instance: Instance) -> list[dict[str, Any]]:
        """Per-fire rows ``{id, uav, start, completion, area_start, quench_time, missed}``."""
        rows = []
        for j, fid in enumerate(instance.fire_ids):
            i = int(self.fire_uav[j])
            rows.append(
                {
                    "id": fid,
                    "uav": instance.uav_ids[i] if i >= 0 else None,
                    "start": _fin(self.fire_start[j]),
                    "completion": _fin(self.fire_completion[j]),
                    "area_start": _fin(self.fire_area_start[j]),
                    "quench_time": _fin(self.fire_quench_time[j]),
                    "missed": bool(self.fire_missed[j]),
                    "done": bool(self.fire_done[j]),
                }
            )
        return rows


def _fin(x: float) -> float | None:
    return None if not math.isfinite(x) else float(x)


def expansion_ratio(area: float, initial_area: float, n_mitigated: int) -> float:
    """The fire expansion ratio (FER): ``(area - initial_area) / initial_area``.

    ``area`` is the summed area of the mitigated fires at their start and
    ``initial_area`` the sum of their areas at ignition; ``0`` when nothing is
    mitigated (or the initial area is 0). The one definition, used by
    :func:`evaluate` and the mission's figures.
    """
    return float((area - initial_area) / initial_area) if n_mitigated and initial_area > 0 else 0.0


def evaluate(instance: Instance, plan: Plan, state: MissionState | None = None) -> Evaluation:
    """Score ``plan`` on ``instance``, optionally from a mid-mission ``state``.

    Semantics (``docs/design.md``): UAV ``i`` leaves its position (start, or the
    state's) at time 0 (or its ready time) and flies straight at ``v_i`` from
    fire centre to fire centre. The start of mitigation of the next fire is the
    completion of the previous one plus travel time, and no earlier than the
    fire's ignition. A fire whose start is not strictly before its deadline for
    that UAV is missed: skipped, with no travel and no time. Unrouted fires are
    missed too.

    Raises
    ------
    SolutionError
        If the plan does not fit the instance (wrong number of routes, unknown
        or repeated fire, a fire already done, a locked task not first).
    """
    plan.validate(instance)
    n = instance.n_fires
    sc = instance.scalars
    if state is None:
        ready = [0.0] * instance.n_uavs
        pos = sc["uav_xy"]
        clock, done_set = 0.0, frozenset[int]()
    else:
        state.validate(instance)
        for i, rt in enumerate(plan.routes):
            lock = state.locked[i]
            if lock is not None and (not rt or rt[0] != lock):
                raise SolutionError(
                    f"route of {instance.uav_ids[i]!r} must start with its locked fire "
                    f"{instance.fire_ids[lock]!r}",
                    field="routes",
                )
            for j in rt:
                if j in state.done:
                    raise SolutionError(
                        f"fire {instance.fire_ids[j]!r} is already done", field="routes"
                    )
        ready = state.ready_times.tolist()
        pos = state.positions.tolist()
        clock, done_set = state.time, state.done
    nan = math.nan
    uav = [-1] * n
    start = [nan] * n
    completion = [nan] * n
    area_start = [nan] * n
    qtime = [nan] * n
    fxs, fys, r0s, ss, t0s = sc["fx"], sc["fy"], sc["r0"], sc["s"], sc["t0"]
    quench = physics.quench_time_coef
    radius = physics.radius_scalar
    start_time, in_time = physics.start_time, physics.in_time
    for i, route in enumerate(plan.routes):
        t = ready[i]
        px, py = pos[i]
        v = sc["speed"][i]
        q = sc["quench_rate"][i]
        dl = sc["deadlines"][i]
        rcs = sc["critical_radius"][i]
        coefs = sc["quench_coef"][i]
        for j in route:
            uav[j] = i
            fx, fy = fxs[j], fys[j]
            t0 = t0s[j]
            ts = start_time(t + math.hypot(fx - px, fy - py) / v, t0)
            if not in_time(ts, dl[j]):
                continue  # missed: skipped, the UAV stays where it is
            s = ss[j]
            r = radius(r0s[j], s, t0, ts)
            tq = quench(r, rcs[j], coefs[j], q, s)
            start[j] = ts
            area_start[j] = math.pi * r * r
            qtime[j] = tq
            completion[j] = t = ts + tq
            px, py = fx, fy
    fire_uav = np.array(uav, dtype=np.int64)
    start_a = np.array(start)
    completion_a = np.array(completion)
    area_a = np.array(area_start)
    qtime_a = np.array(qtime)
    done = np.zeros(n, dtype=bool)
    if done_set:
        done[list(done_set)] = True
    mit = np.isfinite(start_a)
    missed = ~mit & ~done
    n_mit = int(np.count_nonzero(mit))
    area = float(area_a[mit].sum())
    fer = expansion_ratio(area, float(instance.initial_area[mit].sum()), n_mit)
    return Evaluation(
        plan=plan,
        fire_uav=fire_uav,
        fire_start=start_a,
        fire_completion=completion_a,
        fire_area_start=area_a,
        fire_quench_time=qtime_a,
        fire_missed=missed,
        fire_done=done,
        mitigated=n_mit,
        success=bool(not missed.any()),
        area=area,
        sum_start=float(start_a[mit].sum()),
        makespan=float(completion_a[mit].max()) if n_mit else float(clock),
        quench_time=float(qtime_a[mit].sum()),
        fer=fer,
    )
