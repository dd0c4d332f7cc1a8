"""One run executed in a worker: :func:`run_task` and the store row of a static solve or a mission."""

from __future__ import annotations

import datetime as _dt
import socket
import time
import traceback
from pathlib import Path
from typing import Any

import numpy as np

from analysis.store import canonical_json
from instances import Instance, objectives
from instances.evaluate import FIGURES, expansion_ratio

from .tasks import Task


def observed_mask(instance: Instance) -> np.ndarray:
    """Partial observability at the start: UAV ``i`` sees fire ``j`` within its sensing radius."""
    return np.asarray(instance.uav_fire_distance <= instance.sensing_radius[:, None])


def run_task(task: Task) -> dict[str, Any]:
    """Execute one run and return its store row (never raises)."""
    row: dict[str, Any] = {
        "run_key": task.key, "instance_hash": task.instance_hash, "instance_name": task.instance_name,
        "instance_group": task.group, "n_uavs": task.n_uavs, "n_fires": task.n_fires,
        "method": task.method, "kind": task.kind, "params": canonical_json(task.params),
        "seed": task.seed, "objective": task.params.get("objective"),
        "host": socket.gethostname(), "toolkit_version": version(),
    }
    from creds import kernels

    if kernels.current_mode() == "auto" and kernels.active() != "numba":
        # every run of a campaign is timed on the compiled kernels (the lazy Python path
        # would time a process's first small plans apart from the rest); before the clock
        kernels.mode("numba")
    t0 = time.perf_counter()
    try:
        from analysis import registry

        inst = _instance(task)
        row["method_kind"] = registry.METHODS[task.method].kind if task.method in registry.METHODS else None
        if task.kind == "solve":
            row.update(_run_solve(inst, task))
        else:
            row.update(_run_mission(inst, task))
    except Exception as exc:  # noqa: BLE001 - a failed run is a stored row
        tb = traceback.extract_tb(exc.__traceback__)
        where = f" at {Path(tb[-1].filename).name}:{tb[-1].lineno}" if tb else ""
        row.update(status="error", error=f"{type(exc).__name__}: {' '.join(str(exc).split())}{where}",
                   runtime_s=time.perf_counter() - t0)
    row["finished_at"] = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
    return row


_INSTANCES: dict[str, Instance] = {}  # per process: the runs of one instance parse it once


def _instance(task: Task) -> Instance:
    """The task's instance, parsed and checked against its content hash (cached per process)."""
    inst = _INSTANCES.get(task.instance_hash)
    if inst is None:
        inst = Instance.from_dict(task.instance)
        if inst.content_hash != task.instance_hash:
            raise RuntimeError("instance document does not match its content hash")
        if len(_INSTANCES) >= 64:
            _INSTANCES.pop(next(iter(_INSTANCES)))
        _INSTANCES[task.instance_hash] = inst
    return inst


def _run_solve(inst: Instance, task: Task) -> dict[str, Any]:
    """The row of a static solve: the method's plan, scored by the evaluator, and its bound."""
    from analysis import registry

    fn = registry.get(task.method)
    p = task.params
    observed = observed_mask(inst) if p.get("observability") == "partial" else None
    kwargs: dict[str, Any] = dict(p.get("options") or {})
    if observed is not None:
        kwargs["observed"] = observed
    res = fn(inst, objective=p.get("objective", objectives.CANONICAL), time_limit=p.get("time_limit"),
             seed=task.seed, **kwargs)
    fig = res.figures
    bound = res.bound
    info = dict(res.info or {})
    return {
        "status": str(res.status), **{f: fig[f] for f in FIGURES},
        "completion_time": fig["makespan"],
        "bound": bound,
        "bound_mitigated": None if bound is None else bound.get("mitigated"),
        "bound_value": None if bound is None else bound.get(res.objective),
        "iterations": _num(info.get("iterations")),
        "converged": _flag(info.get("converged")),
        "runtime_s": float(res.runtime_s),
        "routes": res.plan.to_ids(inst),
        "info": info,
    }


def _run_mission(inst: Instance, task: Task) -> dict[str, Any]:
    """The row of a closed-loop mission (:func:`creds.mission.simulate`)."""
    from creds import mission  # lazy: only mission campaigns need the simulation

    p = task.params
    settings = dict(p.get("mission") or {})
    settings.setdefault("record_trace", False)
    from analysis import registry

    out = mission.simulate(inst, registry.get(task.method), p.get("observability", "full"), task.seed,
                           objective=p.get("objective", objectives.CANONICAL), time_limit=p.get("time_limit"),
                           planner_options=p.get("options") or None, **settings)
    return mission_row(inst, out)


def mission_figures(inst: Instance, out: Any) -> dict[str, Any]:
    """The evaluator's figures (:data:`instances.evaluate.FIGURES`) of an executed mission.

    The started fires are the mitigated ones: ``area`` is their area at the
    start (the mission's), ``fer`` the evaluator's
    :func:`~instances.evaluate.expansion_ratio` of it against their initial
    area, ``sum_start`` the ``sum_start`` objective's figure of their starts (a
    fire never started adds a zero term), ``makespan`` the end of the mission
    and ``quench_time`` its summed quench durations.
    """
    started = np.isfinite(out.fire_start)
    area = float(out.area)
    return {
        "mitigated": int(out.mitigated), "success": bool(out.success), "area": area,
        "sum_start": objectives.get("sum_start").total(np.where(started, out.fire_start, 0.0)),
        "makespan": float(out.end_time), "quench_time": float(out.quench_time),
        "fer": expansion_ratio(area, float(inst.initial_area[started].sum()), int(started.sum())),
    }


def mission_row(inst: Instance, out: Any) -> dict[str, Any]:
    """Store columns of a :class:`creds.mission.MissionResult`.

    ``completion_time`` is the clock when the last fire was quenched (``None``
    unless the mission succeeded), ``makespan`` the end of the mission;
    ``iterations`` is the mean consensus iterations over the planner calls that
    report them and ``converged`` whether all of them converged. The executed
    routes (each UAV's fires in order of start) are the stored solution.
    """
    met = out.metrics()
    its = [x for x in met.get("iterations") or [] if x is not None]
    conv = [x for x in met.get("converged") or [] if x is not None]
    routes: dict[str, list[str]] = {uid: [] for uid in inst.uav_ids}
    started = [j for j in range(inst.n_fires) if out.fire_uav[j] >= 0 and out.fire_start[j] == out.fire_start[j]]
    for j in sorted(started, key=lambda j: float(out.fire_start[j])):
        routes[inst.uav_ids[int(out.fire_uav[j])]].append(inst.fire_ids[j])
    info = {k: v for k, v in met.items() if k not in ("instance", "planner", "seed", "objective")}
    if not met["success"]:
        from creds.mission.loss_anatomy import loss_anatomy

        # why the mission failed (creds.mission.loss_anatomy): read by the paper's loss table
        info["losses"] = [{k: rec[k] for k in ("fire", "reason", "slack", "other_could")}
                          for rec in loss_anatomy(out, inst)]
    # messages and bytes of the planner calls (decentralized methods report them)
    info.setdefault("messages", getattr(out, "messages", None))
    info.setdefault("bytes", getattr(out, "bytes", None))
    return {
        "status": "feasible", **mission_figures(inst, out),
        "completion_time": met["completion_time"],
        "iterations": float(np.mean(its)) if its else None,
        "converged": all(conv) if conv else None,
        "runtime_s": float(out.runtime_s), "routes": routes, "info": info,
    }


def _num(x: Any) -> float | None:
    try:
        return None if x is None else float(x)
    except (TypeError, ValueError):
        return None


def _flag(x: Any) -> bool | None:
    return None if x is None else bool(x)


def version() -> str:
    """The toolkit's version, as every row records it."""
    from instances.result import toolkit_version

    return toolkit_version()


def lost_row(task: Task, exc: BaseException) -> dict[str, Any]:
    """The error row of a run whose worker was lost (it returned no row)."""
    row: dict[str, Any] = {
        "run_key": task.key, "instance_hash": task.instance_hash,
        "instance_name": task.instance_name, "instance_group": task.group,
        "n_uavs": task.n_uavs, "n_fires": task.n_fires, "method": task.method,
        "kind": task.kind, "params": canonical_json(task.params), "seed": task.seed,
        "objective": task.params.get("objective"),
    }
    row.update(status="error", error=f"worker lost: {type(exc).__name__}: {exc}",
               toolkit_version=version(), finished_at=_dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"))
    return row
