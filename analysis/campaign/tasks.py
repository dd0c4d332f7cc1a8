"""The runs of a campaign: :class:`Task` (one run, its key) and the builders of task lists."""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from analysis.store import canonical_json, run_key
from instances import Instance, objectives

KINDS = ("solve", "mission")
OBSERVABILITY = ("full", "partial")


@dataclass(frozen=True)
class Task:
    """One run of a campaign (picklable; carries the instance document).

    ``params`` are the run's parameters that enter its key: ``objective``,
    ``time_limit``, ``observability`` and method ``options`` (and, for
    missions, the mission settings).
    """

    instance: dict[str, Any] = field(repr=False, compare=False)
    instance_hash: str
    instance_name: str
    group: str
    n_uavs: int
    n_fires: int
    method: str
    kind: str
    params: dict[str, Any] = field(compare=False)
    seed: int
    key: str


def make_task(instance: Instance, method: str, *, kind: str = "solve", seed: int = 0,
              group: str | None = None, objective: str = objectives.CANONICAL, time_limit: float | None = None,
              observability: str = "full", options: Mapping[str, Any] | None = None,
              mission: Mapping[str, Any] | None = None) -> Task:
    """Build the task of one run (its key from the hash, method, kind, parameters and seed)."""
    if kind not in KINDS:
        raise ValueError(f"unknown run kind {kind!r}; choose one of {', '.join(KINDS)}")
    if observability not in OBSERVABILITY:
        raise ValueError(f"unknown observability {observability!r}; choose full or partial")
    tl = None if time_limit is None else float(time_limit)
    params: dict[str, Any] = {"objective": objectives.get(objective).name, "time_limit": tl,
                              "observability": observability, "options": dict(options or {})}
    if kind == "mission":
        params["mission"] = dict(mission or {})
        if observability == "partial":
            # the detection-sharing model is part of the setting, stated in the key (the
            # paper's "none", D_i, unless given): a store never holds two models under one key
            params["mission"].setdefault("sharing", "none")
    params = _roundtrip(params)
    h = instance.content_hash
    return Task(instance=instance.to_dict(), instance_hash=h, instance_name=instance.name,
                group=group if group is not None else str(instance.meta.get("group", "")),
                n_uavs=instance.n_uavs, n_fires=instance.n_fires, method=method, kind=kind,
                params=params, seed=int(seed), key=run_key(h, method, kind, params, seed))


def _roundtrip(params: Mapping[str, Any]) -> dict[str, Any]:
    """``params`` as a stored run reads them back (canonical JSON and back)."""
    return dict(json.loads(canonical_json(params)))


def build_tasks(instances: Iterable[tuple[Instance, str]], methods: Sequence[str],
                seeds: Sequence[int] = (0,), *, kinds: Sequence[str] = ("solve",),
                observability: Sequence[str] = ("full",), objective: str = objectives.CANONICAL,
                time_limit: float | None = None,
                options: Mapping[str, Mapping[str, Any]] | None = None,
                mission: Mapping[str, Any] | None = None) -> list[Task]:
    """The cross product instances x methods x kinds x observability x seeds.

    ``instances`` yields ``(instance, group)`` pairs; ``options`` maps a method
    name to its options. Methods are checked against the registry first, so an
    unknown or unavailable method fails before any run starts.
    """
    from analysis import registry

    for m in methods:
        registry.get(m)  # KeyError / ImportError, one line each
    tasks = []
    for inst, group in instances:
        for m in methods:
            for kind in kinds:
                for obs in observability:
                    for s in seeds:
                        tasks.append(make_task(inst, m, kind=kind, seed=s, group=group,
                                               objective=objective, time_limit=time_limit,
                                               observability=obs,
                                               options=(options or {}).get(m), mission=mission))
    refuse_duplicates(tasks)
    return tasks


def refuse_duplicates(tasks: Sequence[Task]) -> None:
    """Refuse a campaign that names one run twice, naming the two instances (``ValueError``).

    Two runs are the same run when their instances have the same content (the
    key holds the content hash, not the name): a set with two files of
    identical content would store one result for both.
    """
    seen: dict[str, Task] = {}
    for t in tasks:
        first = seen.setdefault(t.key, t)
        if first is not t:
            if first.instance_name != t.instance_name or first.group != t.group:
                raise ValueError(
                    f"instances {first.instance_name!r} ({first.group or 'no group'}) and "
                    f"{t.instance_name!r} ({t.group or 'no group'}) have the same content: a "
                    "campaign stores one run per content, method, setting and seed; remove one "
                    "of the two files")
            raise ValueError(f"the campaign names the run of {t.instance_name!r} with {t.method} "
                             "twice (same instance, method, setting and seed)")
