"""Campaigns: methods x instances x seeds, static solves and/or missions.

A campaign is a list of :class:`Task` (one per run). :func:`run_campaign`
executes the tasks that are not yet in the :class:`~analysis.store.ResultsStore`
and commits each row as soon as its run ends:

* locally on a process pool (``jobs`` worker processes; ``jobs=1`` runs in
  this process), with a rich progress bar (done, failed, rate, ETA);
* or on an existing Dask distributed cluster (``scheduler="tcp://HOST:PORT"``,
  or a :class:`distributed.Client`).

Workers never touch the store: they return rows, the parent writes them (one
writer). Interrupting the parent (Ctrl-C, or killing it) loses only the runs
that were in flight; ``resume=True`` skips every stored key.

A worker run never raises: a method that fails gives a row with
``status="error"`` and the error message, stored like any other.
"""

from __future__ import annotations

import concurrent.futures as cf
import datetime as _dt
import multiprocessing as mp
import os
import signal
import socket
import threading
import time
import traceback
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from instances import Instance, read_instance

from .store import ResultsStore, canonical_json, run_key

KINDS = ("solve", "mission")

#: Seconds within which a Dask scheduler must answer (:func:`check_scheduler`, the client).
SCHEDULER_TIMEOUT_S = 10.0
#: Seconds :func:`check_scheduler` waits for a first worker to connect to the scheduler.
SCHEDULER_WORKERS_WAIT_S = 10.0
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
              group: str | None = None, objective: str = "area", time_limit: float | None = None,
              observability: str = "full", options: Mapping[str, Any] | None = None,
              mission: Mapping[str, Any] | None = None) -> Task:
    """Build the task of one run (its key from the hash, method, kind, parameters and seed)."""
    if kind not in KINDS:
        raise ValueError(f"unknown run kind {kind!r}; choose one of {', '.join(KINDS)}")
    if observability not in OBSERVABILITY:
        raise ValueError(f"unknown observability {observability!r}; choose full or partial")
    from instances import check_objective

    check_objective(objective)
    tl = None if time_limit is None else float(time_limit)
    params: dict[str, Any] = {"objective": objective, "time_limit": tl,
                              "observability": observability, "options": dict(options or {})}
    if kind == "mission":
        params["mission"] = dict(mission or {})
        if observability == "partial":
            # the detection-sharing model is part of the setting, stated in the key: the
            # default changed from "graph" to the paper's "none" (D_i), and a store must
            # never mix the two under one key
            params["mission"].setdefault("sharing", "none")
    params = _roundtrip(params)
    h = instance.content_hash
    return Task(instance=instance.to_dict(), instance_hash=h, instance_name=instance.name,
                group=group if group is not None else str(instance.meta.get("group", "")),
                n_uavs=instance.n_uavs, n_fires=instance.n_fires, method=method, kind=kind,
                params=params, seed=int(seed), key=run_key(h, method, kind, params, seed))


def _roundtrip(params: Mapping[str, Any]) -> dict[str, Any]:
    import json

    return dict(json.loads(canonical_json(params)))


def build_tasks(instances: Iterable[tuple[Instance, str]], methods: Sequence[str],
                seeds: Sequence[int] = (0,), *, kinds: Sequence[str] = ("solve",),
                observability: Sequence[str] = ("full",), objective: str = "area",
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
    _refuse_duplicates(tasks)
    return tasks


def _refuse_duplicates(tasks: Sequence[Task]) -> None:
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


# -- instances from the command line -------------------------------------------------


def expand_instances(specs: Sequence[str], group: str | None = None) -> list[tuple[Instance, str]]:
    """Instances from files, folders of ``*.json`` (sets), ``lib:NAME`` (instance or set) and ``-``.

    ``-`` reads one instance from standard input.

    The group of an instance is ``group`` if given, else the name of the set
    folder it was found in (or of the file's folder).
    """
    from instances import library

    out: list[tuple[Instance, str]] = []
    if list(specs).count("-") > 1:
        raise ValueError("standard input ('-') can be read only once")
    for spec in specs:
        if spec == "-":
            from instances import read_instance_stream

            out.append((read_instance_stream(source="<stdin>"), group or "stdin"))
            continue
        if spec.startswith("lib:"):
            name = spec[4:].rstrip("/")
            cand = library.ROOT / name
            if cand.is_dir():
                out += _read_set(cand, group or cand.name, spec)
                continue
            out.append((library.load(name), group or "library"))
            continue
        p = Path(spec)
        if p.is_dir():
            out += _read_set(p, group or p.resolve().name, spec)
        else:
            out.append((read_instance(p), group or p.resolve().parent.name))
    return out


def _read_set(folder: Path, group: str, spec: str) -> list[tuple[Instance, str]]:
    """The instances of a set folder, checked against its ``index.csv`` when it has one.

    Parameters
    ----------
    folder
        The folder of ``*.json`` instance files.
    group
        Group label of its instances.
    spec
        The folder as the user named it (for messages).

    Returns
    -------
    list of (Instance, str)
        The instances in file-name order, each with ``group``.

    Raises
    ------
    ValueError
        The folder holds no ``*.json`` file, or its files and ``index.csv``
        disagree (a file the index does not list, a listed file that is
        missing, or a file whose content hash is not the one the index gives):
        one line naming the folder and the first such file.
    """
    paths = sorted(folder.glob("*.json"))
    index = folder / "index.csv"
    listed = _index_rows(index, spec) if index.is_file() else None
    if not paths:
        raise ValueError(f"{spec}: folder holds no instance files (*.json)")
    if listed is not None:
        names = {q.name for q in paths}
        extra = [q.name for q in paths if q.name not in listed]
        missing = sorted(set(listed) - names)
        if extra:
            raise ValueError(f"{spec}: files and index.csv disagree: {extra[0]} is not listed in "
                             f"index.csv ({len(extra)} such files; an interrupted or mixed set?)")
        if missing:
            raise ValueError(f"{spec}: files and index.csv disagree: index.csv lists {missing[0]}, "
                             f"which is missing ({len(missing)} such files)")
    out = []
    for q in paths:
        inst = read_instance(q)
        want = listed.get(q.name) if listed is not None else None
        if want and inst.content_hash != want:
            raise ValueError(f"{spec}: files and index.csv disagree: {q.name} does not have the "
                             "content hash index.csv gives (edited after the set was written?)")
        out.append((inst, group))
    return out


def _index_rows(index: Path, spec: str) -> dict[str, str]:
    """``file -> hash`` (``""`` when the index has no hash column) of a set's ``index.csv``."""
    import csv

    try:
        with open(index, newline="", encoding="utf-8") as fh:
            rows = list(csv.DictReader(fh))
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise ValueError(f"{spec}: cannot read index.csv ({exc})") from None
    out: dict[str, str] = {}
    for row in rows:
        name = (row.get("file") or "").strip()
        if not name:
            raise ValueError(f"{spec}: index.csv has a row without a file name "
                             "(expected a 'file' column)")
        out[name] = (row.get("hash") or "").strip()
    return out


# -- one run (executed in a worker) --------------------------------------------------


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
        "host": socket.gethostname(), "toolkit_version": _version(),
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
    from analysis import registry

    fn = registry.get(task.method)
    p = task.params
    observed = observed_mask(inst) if p.get("observability") == "partial" else None
    kwargs: dict[str, Any] = dict(p.get("options") or {})
    if observed is not None:
        kwargs["observed"] = observed
    res = fn(inst, objective=p.get("objective", "area"), time_limit=p.get("time_limit"),
             seed=task.seed, **kwargs)
    fig = res.figures
    bound = res.bound
    info = dict(res.info or {})
    return {
        "status": str(res.status),
        "mitigated": fig["mitigated"], "success": fig["success"], "area": fig["area"],
        "sum_start": fig["sum_start"], "makespan": fig["makespan"],
        "quench_time": fig["quench_time"], "fer": fig["fer"],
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
    from creds import mission  # lazy: only mission campaigns need the simulation

    p = task.params
    settings = dict(p.get("mission") or {})
    settings.setdefault("record_trace", False)
    from analysis import registry

    out = mission.simulate(inst, registry.get(task.method), p.get("observability", "full"), task.seed,
                           objective=p.get("objective", "area"), time_limit=p.get("time_limit"),
                           planner_options=p.get("options") or None, **settings)
    return mission_row(inst, out)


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

        # why the mission failed (creds.loss_anatomy): read by the paper's loss table
        info["losses"] = [{k: rec[k] for k in ("fire", "reason", "slack", "other_could")}
                          for rec in loss_anatomy(out, inst)]
    # messages and bytes of the planner calls (decentralized methods report them)
    info.setdefault("messages", getattr(out, "messages", None))
    info.setdefault("bytes", getattr(out, "bytes", None))
    return {
        "status": "feasible",
        "mitigated": met["mitigated"], "success": met["success"], "area": met["area"],
        "sum_start": float(np.nansum(out.fire_start)), "makespan": met["end_time"],
        "quench_time": met["quench_time"], "fer": met["fer"],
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


def _version() -> str:
    from instances.result import toolkit_version

    return toolkit_version()


# -- execution -------------------------------------------------------------------------


@dataclass
class CampaignSummary:
    """What a campaign did: tasks in total, already stored, run now, failed, interrupted."""

    total: int
    skipped: int
    done: int = 0
    failed: int = 0
    interrupted: bool = False
    elapsed_s: float = 0.0

    def line(self) -> str:
        """One human-readable line."""
        state = "interrupted" if self.interrupted else "finished"
        return (f"campaign {state}: {self.done} runs stored now ({self.failed} failed), "
                f"{self.skipped} already stored, {self.total} in the campaign, "
                f"{self.elapsed_s:.1f} s")


def pending(tasks: Sequence[Task], store: ResultsStore, *, resume: bool) -> list[Task]:
    """Tasks whose key is not in ``store``.

    Without ``resume``, finding some of them stored is an error (one line), so
    a campaign is never silently mixed with an earlier one. A store holding
    runs of another toolkit version is refused too (the version is part of
    every run key, so resuming would mix two versions' runs in one store).
    """
    check_version(store)
    stored = store.keys()
    todo = [t for t in tasks if t.key not in stored]
    if not resume and len(todo) < len(tasks):
        raise ValueError(f"{store.path}: {len(tasks) - len(todo)} of the {len(tasks)} runs are "
                         "already stored; pass --resume to skip them, or use another --db")
    return todo


def check_version(store: ResultsStore) -> None:
    """Refuse a store with runs of another toolkit version, or keyed without it (``ValueError``)."""
    mine = _version()
    other = {v: n for v, n in store.versions().items() if v != mine}
    if other:
        text = ", ".join(f"{n} of version {v}" for v, n in other.items())
        raise ValueError(f"{store.path}: holds runs made by another creds-toolkit version ({text}; "
                         f"this is {mine}); use another --db")
    if store.keys_carry_version() is False:
        raise ValueError(f"{store.path}: written before run keys carried the toolkit version; "
                         "resuming it would run every run again: use another --db")


def failure_groups(errors: Iterable[tuple[str, str, str]]) -> list[tuple[str, str, list[str]]]:
    """Failed runs grouped by ``(method, message)``: ``(method, message, instance names)``.

    The message is the error text with any trailing location kept, so runs that
    failed the same way, on many instances, read as one line.
    """
    groups: dict[tuple[str, str], list[str]] = {}
    for method, name, err in errors:
        groups.setdefault((method, err or "(no message)"), []).append(name)
    return [(m, e, names) for (m, e), names in sorted(groups.items(), key=lambda kv: -len(kv[1]))]


def run_campaign(tasks: Sequence[Task], store: ResultsStore, *, jobs: int = 1,
                 scheduler: Any = None, resume: bool = False, progress: bool | None = None,
                 on_row: Callable[[dict[str, Any]], None] | None = None) -> CampaignSummary:
    """Run every task not yet stored, committing each row when its run ends.

    Parameters
    ----------
    tasks
        From :func:`build_tasks`.
    store
        Where rows go (this process is its only writer).
    jobs
        Local worker processes (``1``: run in this process). Ignored with ``scheduler``.
    scheduler
        Dask scheduler address (``tcp://HOST:PORT``) or a ``distributed.Client``.
    resume
        Skip stored runs (else any stored run of the campaign is an error).
    progress
        Show a progress bar on stderr (default: when stderr is a terminal).
    on_row
        Called with each row after it is committed.
    """
    _refuse_duplicates(tasks)
    todo = pending(tasks, store, resume=resume)
    summary = CampaignSummary(total=len(tasks), skipped=len(tasks) - len(todo))
    t0 = time.perf_counter()
    bar = _Bar(len(todo), progress)

    docs = {t.instance_hash: t.instance for t in todo}

    def sink(row: dict[str, Any]) -> None:
        doc = docs.pop(row["instance_hash"], None)  # each instance document stored once
        if doc is not None:
            store.add_instance(row["instance_hash"], doc)
        if store.add(row):
            summary.done += 1
            if row["status"] == "error":
                summary.failed += 1
        bar.advance(row["status"] == "error")
        if on_row is not None:
            on_row(row)

    try:
        with bar:
            if not todo:
                pass
            elif scheduler is not None:
                _run_dask(todo, scheduler, sink)
            elif jobs <= 1:
                for t in todo:
                    sink(run_task(t))
            else:
                _run_pool(todo, jobs, sink)
    except KeyboardInterrupt:
        summary.interrupted = True
    summary.elapsed_s = time.perf_counter() - t0
    return summary


def check_scheduler(address: str, timeout: float | None = None,
                    workers_timeout: float | None = None) -> None:
    """Check that a Dask scheduler answers at ``address`` and has at least one worker.

    A plain TCP connection is not enough (an HTTP server accepts one, and a
    client then waits forever): the check speaks Dask's protocol, asks the
    scheduler for its identity within ``timeout`` seconds, then waits up to
    ``workers_timeout`` seconds for a worker to connect. No
    :class:`distributed.Client` is made, so a failed check leaves no client
    behind to wait in its finaliser.

    Parameters
    ----------
    address
        ``tcp://HOST:PORT`` (or ``tls://``, ``inproc://``...; a bare
        ``HOST:PORT`` is TCP).
    timeout
        Seconds for the scheduler to answer [default: :data:`SCHEDULER_TIMEOUT_S`].
    workers_timeout
        Seconds to wait for a first worker [default: :data:`SCHEDULER_WORKERS_WAIT_S`].

    Raises
    ------
    ValueError
        Malformed address, nothing answers there, what answers is not a Dask
        scheduler, or it has no worker in time (one line naming the address).
    """
    import asyncio

    timeout = SCHEDULER_TIMEOUT_S if timeout is None else float(timeout)
    wait = SCHEDULER_WORKERS_WAIT_S if workers_timeout is None else float(workers_timeout)
    scheme, sep, rest = address.partition("://")
    if not sep:
        scheme, rest = "tcp", address
    if scheme in ("tcp", "tls"):
        host, colon, port_text = rest.rstrip("/").rpartition(":")
        host = host.strip("[]")
        try:
            port = int(port_text)
            if not (colon and host and 0 < port < 65536):
                raise ValueError
        except ValueError:
            raise ValueError(f"scheduler address {address!r}: expected tcp://HOST:PORT") from None
        try:  # a refused connection is told at once, not after Dask's retries
            with socket.create_connection((host, port), timeout=timeout):
                pass
        except OSError as exc:
            why = (f"within {timeout:g} s" if isinstance(exc, TimeoutError)
                   else f"({exc.strerror or exc})")
            raise ValueError(f"scheduler {address}: cannot connect {why}") from None
    try:
        from distributed.comm import connect
    except ImportError:
        raise ValueError(f"scheduler {address}: --scheduler needs the 'distributed' package "
                         "(pip install distributed)") from None

    async def identity(comm: Any) -> dict[str, Any]:
        await asyncio.wait_for(comm.write({"op": "identity", "reply": True}), timeout)
        reply = await asyncio.wait_for(comm.read(), timeout)
        if not isinstance(reply, dict) or reply.get("type") != "Scheduler":
            raise TypeError("not a scheduler")
        return reply

    async def probe() -> str | None:
        try:
            comm = await asyncio.wait_for(connect(scheme + "://" + rest, timeout=timeout), timeout)
        except (OSError, asyncio.TimeoutError, ValueError, TypeError):
            return (f"scheduler {address}: no Dask scheduler answers within {timeout:g} s "
                    "(is something else listening on that port?)")
        try:
            try:
                reply = await identity(comm)
            except (OSError, asyncio.TimeoutError, ValueError, TypeError, KeyError):
                return (f"scheduler {address}: what answers there is not a Dask scheduler "
                        f"(no reply to its protocol within {timeout:g} s)")
            deadline = time.monotonic() + wait
            while not reply.get("workers") and not reply.get("n_workers"):
                if time.monotonic() >= deadline:
                    return (f"scheduler {address}: no workers connected within {wait:g} s "
                            "(start some with `dask worker " + address + "`)")
                await asyncio.sleep(0.2)
                reply = await identity(comm)
            return None
        finally:
            comm.abort()

    try:
        problem = asyncio.run(probe())
    except (OSError, asyncio.TimeoutError, ValueError, TypeError, KeyError) as exc:
        problem = f"scheduler {address}: the check failed ({type(exc).__name__}: {exc})"
    if problem is not None:
        raise ValueError(problem)


def _worker_init(parent: int) -> None:
    """Worker start-up: leave Ctrl-C to the parent; exit if the parent dies."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)

    def watch() -> None:
        while True:
            if os.getppid() != parent:
                os._exit(3)
            time.sleep(0.5)

    threading.Thread(target=watch, daemon=True, name="parent-watch").start()


def _run_pool(todo: Sequence[Task], jobs: int, sink: Callable[[dict[str, Any]], None]) -> None:
    ctx = mp.get_context("spawn")  # no fork of a threaded parent (the progress bar)
    ex = cf.ProcessPoolExecutor(max_workers=jobs, mp_context=ctx, initializer=_worker_init,
                                initargs=(os.getpid(),))
    futures: dict[cf.Future[dict[str, Any]], Task] = {}
    try:
        # the workers are started by the first submits: with SIGINT ignored meanwhile they
        # start with it ignored (a spawned interpreter keeps an ignored SIGINT), so a Ctrl-C
        # that reaches one still importing prints no traceback; the parent owns Ctrl-C
        previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
        try:
            futures = {ex.submit(run_task, t): t for t in todo}
        finally:
            signal.signal(signal.SIGINT, previous)
        for fut in cf.as_completed(futures):
            try:
                row = fut.result()
            except cf.process.BrokenProcessPool:
                raise RuntimeError("a worker process died (a crash in native code?); the "
                                   "finished runs are stored, rerun with --resume") from None
            except Exception as exc:  # noqa: BLE001 - the run could not be sent or returned
                row = _lost_row(futures[fut], exc)
            sink(row)
    except BaseException:
        # Interrupted: drop queued runs and stop the workers we started, by process id.
        procs = list(getattr(ex, "_processes", {}).values())
        ex.shutdown(wait=False, cancel_futures=True)
        for p in procs:
            if p.is_alive():
                p.terminate()
        raise
    ex.shutdown(wait=True)


def _run_dask(todo: Sequence[Task], scheduler: Any, sink: Callable[[dict[str, Any]], None]) -> None:
    from distributed import Client, as_completed

    own = not isinstance(scheduler, Client)
    client = Client(scheduler, set_as_default=False, timeout=SCHEDULER_TIMEOUT_S) if own else scheduler
    try:
        futs = [client.submit(run_task, t, key=f"creds-run-{t.key}", pure=False) for t in todo]
        by_key = {f.key: t for f, t in zip(futs, todo, strict=True)}
        try:
            for fut in as_completed(futs, loop=client.loop):
                try:
                    row = fut.result()
                except Exception as exc:  # noqa: BLE001 - worker lost beyond retries
                    row = _lost_row(by_key[fut.key], exc)
                sink(row)
        except BaseException:
            client.cancel(futs)
            raise
    finally:
        if own:
            client.close()


def _lost_row(task: Task, exc: BaseException) -> dict[str, Any]:
    row: dict[str, Any] = {
        "run_key": task.key, "instance_hash": task.instance_hash,
        "instance_name": task.instance_name, "instance_group": task.group,
        "n_uavs": task.n_uavs, "n_fires": task.n_fires, "method": task.method,
        "kind": task.kind, "params": canonical_json(task.params), "seed": task.seed,
        "objective": task.params.get("objective"),
    }
    row.update(status="error", error=f"worker lost: {type(exc).__name__}: {exc}",
               toolkit_version=_version(), finished_at=_dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"))
    return row


class _Bar:
    """Rich progress bar with done, failed, rate and ETA (no-op when disabled)."""

    def __init__(self, total: int, enabled: bool | None) -> None:
        import sys

        self.enabled = sys.stderr.isatty() if enabled is None else enabled
        self.total = total
        self.failed = 0
        self.done = 0
        self.t0 = time.perf_counter()
        self._progress: Any = None
        self._task: Any = None

    def __enter__(self) -> _Bar:
        if self.enabled:
            from rich.console import Console
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                Progress,
                TextColumn,
                TimeElapsedColumn,
                TimeRemainingColumn,
            )

            self._progress = Progress(
                TextColumn("runs"), BarColumn(), MofNCompleteColumn(),
                TextColumn("[red]failed {task.fields[failed]}"),
                TextColumn("{task.fields[rate]}"), TimeElapsedColumn(), TextColumn("ETA"),
                TimeRemainingColumn(), console=Console(stderr=True), transient=False)
            self._progress.__enter__()
            self._task = self._progress.add_task("runs", total=self.total, failed=0, rate="- runs/s")
        return self

    def advance(self, failed: bool) -> None:
        self.done += 1
        self.failed += int(failed)
        if self._progress is not None:
            rate = self.done / max(time.perf_counter() - self.t0, 1e-9)
            self._progress.update(self._task, advance=1, failed=self.failed,
                                  rate=f"{rate:.2f} runs/s")

    def __exit__(self, *exc: object) -> None:
        if self._progress is not None:
            self._progress.__exit__(None, None, None)
