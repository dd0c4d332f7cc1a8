"""Executing a campaign: the tasks not yet stored, on local processes or a Dask cluster, each row committed."""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing as mp
import os
import signal
import threading
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import Any

from analysis.store import ResultsStore

from .rows import lost_row, run_task, version
from .scheduler import run_dask
from .tasks import Task, refuse_duplicates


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
    mine = version()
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
    refuse_duplicates(tasks)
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
                run_dask(todo, scheduler, sink)
            elif jobs <= 1:
                for t in todo:
                    sink(run_task(t))
            else:
                _run_pool(todo, jobs, sink)
    except KeyboardInterrupt:
        summary.interrupted = True
    summary.elapsed_s = time.perf_counter() - t0
    return summary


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
    """Run ``todo`` on ``jobs`` spawned local processes, each row to ``sink`` as it ends."""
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
                row = lost_row(futures[fut], exc)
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
            rate = self.done / max(time.perf_counter() - self.t0, 1e-9)  # not the timing rule: a stopwatch
            self._progress.update(self._task, advance=1, failed=self.failed,
                                  rate=f"{rate:.2f} runs/s")

    def __exit__(self, *exc: object) -> None:
        if self._progress is not None:
            self._progress.__exit__(None, None, None)
