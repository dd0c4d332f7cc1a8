"""How the registry runs an exact method: heuristic start plans and a hard time limit.

:func:`exact_method` wraps an exact backend (``routes``, ``cpsat``, ``milp``,
``enumerate`` or a plug-in of kind ``exact``) so that a call

1. first runs the heuristics :data:`~analysis.registry.START_HEURISTICS`
   (``greedy``, ``edf``, ``creds-exchange``, ``creds``, ``baseline``, ``cbba``) with
   the same ``objective``,
   ``seed``, ``state`` and ``observed``, and hands their plans to the backend
   as ``start_plans=[Plan, ...]`` (only if the caller passed none), with the
   ``on_incumbent`` and ``on_bound`` callbacks: every built-in exact
   backend's ``solve`` takes the three keywords and says so
   (:func:`exact.progress.reports_progress`); an exact plug-in that does not
   say so is called without them. The backend takes the best start plan as its
   first incumbent, so its plan is never lexicographically worse than a start
   plan's (and if it is, or the backend ignores them, the wrapper returns the
   better start plan under the backend's bound, or the trivial bound when it
   reports none; the fallback of a killed backend compares every start plan
   too). Their time counts inside the time limit: each is given what is left of
   :data:`HEURISTICS_SHARE` of it (at least :data:`MIN_SLICE_S`), and one is
   skipped only once the whole limit is spent (:func:`start_plans`;
   ``info["runner"]["start_plans"]`` gives each one's figures and seconds, or
   ``skipped``). The cheap ones come first (milliseconds even at 500 fires), so
   the plan is never worse than theirs at any limit; an anytime heuristic given
   the whole limit alone can do better than its share here, at a short limit on
   a large instance;
2. with a time limit ``L``, runs the backend in a forked child process
   (:func:`run_watched`) told the time that is left, and kills it if it is
   still running at ``L + KILL_SHARE * max(1 s, 5 % of L)`` after the call
   started (or after the origin given by :func:`budget_from`: ``creds
   solve`` counts from its own start). The call then returns the best plan
   it knows, re-scored by the evaluator: the best of the start plans and of
   the incumbents the child reported on the way (the backend's
   ``on_incumbent`` callback sends every better plan to the parent), with
   status ``time_limit`` and the last bound the child reported through
   ``on_bound`` (or the trivial bound of :mod:`exact.bounds` when it
   reported none). So the whole call is meant to return within
   ``L + max(1 s, 5 %)`` (:func:`overrun_allowance`);
   ``benchmarks/time_limits.py`` measures it.

Without a time limit, or where ``os.fork`` is missing, the backend runs in
this process. Ctrl-C kills the child and raises :class:`KeyboardInterrupt`
here (the child ignores SIGINT, the parent owns the interrupt). A child
that raises sends its exception back; it is raised here, so a bad option is
still a ``ValueError``. Set ``CREDS_NO_WATCHDOG=1`` to run backends in
process (debugging).
"""

from __future__ import annotations

import contextlib
import contextvars
import dataclasses
import math
import os
import pickle
import select
import signal
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from typing import Any

import numpy as np

from instances import Instance, MissionState, Plan, Result

#: Share of the allowance ``max(1 s, 5 %)`` after the limit at which the child is killed;
#: the rest is left for killing it and building the result.
KILL_SHARE = 0.25

#: Below this many seconds left after the heuristics, the backend is not started.
MIN_BACKEND_S = 0.05

#: Share of the time left at the call that the start heuristics are given (each runs while
#: the whole limit is not spent: :func:`start_plans`).
HEURISTICS_SHARE = 0.8

#: A start heuristic is not started with less than this many seconds left of the whole
#: limit (loading a compiled planner's kernels alone takes a few tenths of a second).
MIN_HEURISTIC_S = 0.25

#: Least time limit a start heuristic is given (an anytime heuristic returns its plan at
#: its limit, however short).
MIN_SLICE_S = 0.05


_ORIGIN: contextvars.ContextVar[float | None] = contextvars.ContextVar("creds_budget_origin",
                                                                      default=None)


@contextlib.contextmanager
def budget_from(started: float) -> Iterator[None]:
    """Count the time limits of exact methods called inside from ``started``.

    ``started`` is a :func:`time.perf_counter` reading taken before the call,
    e.g. when ``creds solve`` began (before reading the instance and importing
    the solver), so that the whole command, not only the method call, keeps
    within the limit plus :func:`overrun_allowance`.
    """
    token = _ORIGIN.set(started)
    try:
        yield
    finally:
        _ORIGIN.reset(token)


def overrun_allowance(limit: float) -> float:
    """The allowed overrun of a call with time limit ``limit``: ``max(1 s, 5 %)``."""
    return max(1.0, 0.05 * float(limit))


def check_time_limit(time_limit: Any) -> float | None:
    """``None`` or a positive finite number of seconds, else ``ValueError``."""
    if time_limit is None:
        return None
    try:
        t = float(time_limit)
    except (TypeError, ValueError):
        raise ValueError(f"time_limit must be a positive number of seconds, got {time_limit!r}") from None
    if not (t > 0 and math.isfinite(t)):
        raise ValueError(f"time_limit must be a positive finite number of seconds, got {time_limit!r}")
    return t


# ---------------------------------------------------------------- the watchdog
class _Killed(Exception):
    """The child was killed at its deadline (or died without an answer)."""


def _fork_available() -> bool:
    return hasattr(os, "fork") and not os.environ.get("CREDS_NO_WATCHDOG")


def _set_parent_death_signal() -> None:
    """Linux: have the kernel kill this child when its parent dies (best effort)."""
    if not sys.platform.startswith("linux"):
        return
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, int(signal.SIGKILL))  # PR_SET_PDEATHSIG
    except Exception:  # noqa: BLE001 - best effort
        pass


def _send(w: int, payload: tuple[str, Any]) -> None:
    """Write one frame (8-byte length, then the pickle) to the pipe."""
    try:
        data = pickle.dumps(payload, protocol=pickle.HIGHEST_PROTOCOL)
    except Exception as exc:  # noqa: BLE001 - an unpicklable answer
        data = pickle.dumps(("error", RuntimeError(f"{type(exc).__name__}: {exc}")))
    view = memoryview(len(data).to_bytes(8, "little") + data)
    while view:
        n = os.write(w, view)
        view = view[n:]


def _reporters(w: int) -> tuple[Callable[[Plan], None], Callable[[dict[str, Any]], None]]:
    """In the child: the backend's ``on_incumbent`` and ``on_bound``, which send to the parent.

    The parent keeps the last plan and the last bound it received; it
    re-scores every plan, and a plan it cannot use is ignored.
    """
    def on_incumbent(plan: Plan) -> None:
        _send(w, ("incumbent", plan))

    def on_bound(bound: dict[str, Any]) -> None:
        _send(w, ("bound", bound))

    return on_incumbent, on_bound


def _child(fn: Callable[..., Any], w: int) -> None:
    """Body of the forked child: ``fn(on_incumbent, on_bound)`` (each sends to the parent),
    then ``("ok", value)`` or ``("error", exc)``."""
    try:
        with contextlib.suppress(ValueError):  # forked from a thread that is not the main one
            signal.signal(signal.SIGINT, signal.SIG_IGN)
        _set_parent_death_signal()
        try:
            payload: tuple[str, Any] = ("ok", fn(*_reporters(w)))
        except BaseException as exc:  # noqa: BLE001 - everything goes back to the parent
            payload = ("error", exc)
        _send(w, payload)
        os.close(w)
    finally:
        os._exit(0)


def run_watched(fn: Callable[..., Any], deadline: float,
                incumbents: list[Any] | None = None,
                bounds: list[dict[str, Any]] | None = None,
                history: list[tuple[float, str, Any]] | None = None) -> Any:
    """Run ``fn(on_incumbent, on_bound)`` in a forked child and return its value, or raise :class:`_Killed`.

    ``deadline`` is a :func:`time.perf_counter` reading: if the child has not
    answered by then it is killed (SIGKILL). An exception raised by ``fn`` in
    the child is raised here. Plans and bounds the child reports on the way
    through the two callbacks are appended to ``incumbents`` and ``bounds``, and
    with the :func:`time.perf_counter` reading of their arrival to ``history``
    (``(time, "incumbent" or "bound", value)``).
    """
    r, w = os.pipe()
    sys.stdout.flush()
    sys.stderr.flush()
    pid = os.fork()
    if pid == 0:  # pragma: no cover - the child (coverage does not follow forks)
        os.close(r)
        _child(fn, w)
    os.close(w)
    buf = bytearray()
    final: tuple[str, Any] | None = None
    eof = False
    try:
        while final is None and not eof:
            left = deadline - time.perf_counter()
            if left <= 0:
                break
            ready, _, _ = select.select([r], [], [], min(left, 0.5))
            if not ready:
                continue
            chunk = os.read(r, 1 << 20)
            if not chunk:
                eof = True
            buf += chunk
            while len(buf) >= 8:
                size = int.from_bytes(buf[:8], "little")
                if len(buf) < 8 + size:
                    break
                kind, value = pickle.loads(bytes(buf[8:8 + size]))
                del buf[:8 + size]
                if history is not None and kind in ("incumbent", "bound"):
                    history.append((time.perf_counter(), kind, value))
                if kind == "incumbent":
                    if incumbents is not None:
                        incumbents.append(value)
                elif kind == "bound":
                    if bounds is not None:
                        bounds.append(value)
                else:
                    final = (kind, value)
    finally:
        if final is None:
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        os.close(r)
        _reap(pid)
    if final is None:
        raise _Killed("the child died without an answer" if eof else "killed at its deadline")
    if final[0] == "error":
        raise final[1]
    return final[1]


def _reap(pid: int) -> None:
    while True:
        try:
            os.waitpid(pid, 0)
            return
        except ChildProcessError:
            return
        except InterruptedError:
            continue
        except KeyboardInterrupt:  # a second Ctrl-C: still do not leave a zombie
            os.kill(pid, signal.SIGKILL)
            continue


# ---------------------------------------------------------------- start plans
def start_plans(instance: Instance, *, objective: str, seed: int, state: MissionState | None,
                observed: Any, time_limit: float | None,
                heuristics: Sequence[str] | None = None,
                hard_limit: float | None = None) -> tuple[list[tuple[str, Plan]], dict[str, Any]]:
    """The plans of the registered start heuristics, and what happened (for ``info``).

    They run in order, each with what is left of ``time_limit`` seconds (from
    this call), and at least :data:`MIN_SLICE_S`: an anytime heuristic returns
    its best plan at its limit, the others finish in milliseconds. One is
    skipped only once less than :data:`MIN_HEURISTIC_S` is left of ``hard_limit``
    seconds (the call's whole limit; default ``time_limit``), so a short share
    does not cost the fast ones their turn. A heuristic that is not registered or fails is skipped too (its
    error is in the returned info).
    """
    from . import registry

    out: list[tuple[str, Plan]] = []
    info: dict[str, Any] = {}
    began = time.perf_counter()
    hard = time_limit if hard_limit is None else hard_limit
    for h in registry.START_HEURISTICS if heuristics is None else heuristics:
        t = time.perf_counter()
        left = None
        if time_limit is not None:
            if hard is not None and hard - (t - began) < MIN_HEURISTIC_S:
                info[h] = {"skipped": "no time left"}
                continue
            left = max(MIN_SLICE_S, time_limit - (t - began))
        try:
            fn = registry.get(h)
            res = fn(instance, objective=objective, time_limit=left, seed=seed,
                     state=state, observed=observed)
        except Exception as exc:  # noqa: BLE001 - a start plan is optional
            info[h] = {"error": f"{type(exc).__name__}: {' '.join(str(exc).split())}"}
            continue
        out.append((h, res.plan))
        fig = res.figures
        info[h] = {"mitigated": int(fig["mitigated"]), objective: float(fig[objective]),
                   "runtime_s": time.perf_counter() - t}
    return out, info


def _fallback(name: str, instance: Instance, plans: Sequence[Plan], *, objective: str,
              state: MissionState | None, observed: Any, started: float,
              info: dict[str, Any], bound: dict[str, Any] | None = None) -> Result:
    """The best of ``plans`` (or the empty plan) under ``bound`` (the backend's last), else the trivial one.

    The figure part of ``bound`` holds for plans of at least its
    ``min_count`` fires, which the best plan mitigates when it is at least
    the incumbent the bound was reported with (it is: the incumbents come
    before the bound). Status ``time_limit``, or ``optimal`` in the rare case
    where the bound proves the plan optimal (:func:`exact.bounds.finish`
    decides).
    """
    from exact.bounds import finish, trivial_count_bound
    from exact.incumbent import best_start
    from exact.problem import prepare

    prep = prepare(instance, objective, state, observed)
    routes, key = best_start(prep, list(plans))
    count_ub, fig_lb = trivial_count_bound(prep), None
    if bound is not None:
        count_ub = min(count_ub, int(bound["mitigated"]))
        if -key[0] >= int(bound.get("min_count", 0)) and bound.get(objective) is not None:
            fig_lb = float(bound[objective])
    return finish(prep, prep.to_plan(routes), name, started=started, count_ub=count_ub,
                  fig_lb=fig_lb, optimal_claim=True, timed_out=True, info=info)


def _not_worse(name: str, instance: Instance, res: Result, plans: Sequence[Plan], *,
               objective: str, state: MissionState | None, observed: Any, started: float,
               run: dict[str, Any]) -> Result:
    """``res``, or the best start plan under ``res``'s bound if that plan is better.

    A backend that ignores ``start_plans`` may return a plan worse than a
    heuristic's. The bound of ``res`` stays valid for the better plan: it
    bounds every plan that mitigates at least ``res``'s count, and the better
    plan mitigates at least as many. A backend that reports no bound gets
    the trivial one (:func:`exact.bounds.finish`).
    """
    from exact.bounds import finish
    from exact.incumbent import best_start, local_routes, plan_key
    from exact.problem import prepare

    prep = prepare(instance, objective, state, observed)
    own = local_routes(prep, res.plan)
    routes, key = best_start(prep, list(plans), own)
    if own is not None and not key < plan_key(prep, own):
        return res
    bound = res.bound or {}
    fig_lb = bound.get(objective)
    run["replaced_by_start_plan"] = True
    return finish(prep, prep.to_plan(routes), name, started=started,
                  count_ub=int(bound.get("mitigated", prep.base_count + prep.nf)),
                  fig_lb=None if fig_lb is None else float(fig_lb), optimal_claim=True,
                  timed_out=str(res.status) == "time_limit",
                  info={**dict(res.info or {}), "runner": run})


#: Events of a backend's history kept in a result (:func:`_history`).
HISTORY_MAX = 2000


def _history(instance: Instance, objective: str, state: MissionState | None,
             events: list[tuple[float, str, Any]], origin: float) -> list[dict[str, Any]]:
    """The backend's incumbents and bounds over time (seconds from the call's origin).

    Each entry is ``{"t", "kind", "mitigated", objective}``: an incumbent's count and
    figure (re-scored by the evaluator; a plan it refuses is left out), or a bound's
    count bound and figure bound. The record of the primal and dual integrals; it
    survives the watchdog (the parent keeps what the child sent). Past
    :data:`HISTORY_MAX` events, evenly spaced ones are kept, the last one included.
    """
    if len(events) > HISTORY_MAX:
        keep = sorted({round(x) for x in np.linspace(0, len(events) - 1, HISTORY_MAX)})
        events = [events[i] for i in keep]
    from instances import evaluate, objectives

    obj = objectives.get(objective)
    out: list[dict[str, Any]] = []
    for t, kind, value in events:
        if kind == "incumbent":
            try:
                ev = evaluate(instance, value, state)
            except Exception:  # noqa: BLE001 - a plan the evaluator refuses is not recorded
                continue
            out.append({"t": t - origin, "kind": kind, "mitigated": int(ev.mitigated),
                        obj.name: float(obj.value(ev))})
        else:
            out.append({"t": t - origin, "kind": kind, "mitigated": value.get("mitigated"),
                        obj.name: value.get(obj.name)})
    return out


# ---------------------------------------------------------------- the wrapper
def exact_method(name: str, backend: Callable[..., Result]) -> Callable[..., Result]:
    """Wrap the exact backend ``backend`` as registry method ``name`` (module docstring)."""
    progress = bool(getattr(backend, "reports_progress", False))
    def method(instance: Instance, /, *, objective: str = "area", time_limit: float | None = None,
               seed: int = 0, state: MissionState | None = None, observed: Any = None,
               **options: Any) -> Result:
        started = time.perf_counter()
        origin = _ORIGIN.get()
        origin = started if origin is None or origin > started else origin
        limit = check_time_limit(time_limit)
        run: dict[str, Any] = {}
        if origin < started:
            run["budget_spent_before_call_s"] = started - origin
        if "start_plans" in options:
            plans: list[Plan] = list(options["start_plans"] or [])
        else:
            # at most HEURISTICS_SHARE of what is left: the backend (and a fallback) need the rest
            rest = None if limit is None else limit - (time.perf_counter() - origin)
            got, run["start_plans"] = start_plans(
                instance, objective=objective, seed=seed, state=state, observed=observed,
                time_limit=None if rest is None else HEURISTICS_SHARE * rest, hard_limit=rest)
            plans = [p for _, p in got]
            if progress:
                options["start_plans"] = plans
        run["heuristics_s"] = time.perf_counter() - started
        left = None if limit is None else limit - (time.perf_counter() - origin)

        def call(on_incumbent: Callable[[Plan], None] | None = None,
                 on_bound: Callable[[dict[str, Any]], None] | None = None) -> Result:
            callbacks = {"on_incumbent": on_incumbent, "on_bound": on_bound} if progress else {}
            return backend(instance, objective=objective, time_limit=left, seed=seed,
                           state=state, observed=observed, **callbacks, **options)

        events: list[tuple[float, str, Any]] = []
        if left is None or not _fork_available():
            run["watchdog"] = "off"
            res = call(lambda p: events.append((time.perf_counter(), "incumbent", p)),
                       lambda b: events.append((time.perf_counter(), "bound", dict(b))))
        elif left < MIN_BACKEND_S:
            run["watchdog"] = "no time left for the backend"
            run["fallback"] = True
            res = _fallback(name, instance, plans, objective=objective, state=state,
                            observed=observed, started=started, info={"runner": run})
        else:
            assert limit is not None
            deadline = origin + limit + KILL_SHARE * overrun_allowance(limit)
            seen: list[Plan] = []
            bounds: list[dict[str, Any]] = []
            try:
                res = run_watched(call, deadline, seen, bounds, events)
                run["watchdog"] = "finished"
                run["backend_runtime_s"] = float(res.runtime_s)
            except _Killed as exc:
                run["watchdog"] = str(exc)
                run["incumbents_reported"] = len(seen)
                run["bounds_reported"] = len(bounds)
                run["fallback"] = True
                res = _fallback(name, instance, plans + seen[-1:], objective=objective, state=state,
                                observed=observed, started=started, info={"runner": run},
                                bound=bounds[-1] if bounds else None)
        run["history"] = _history(instance, objective, state, events, origin)
        if plans and "fallback" not in run:  # also a backend that reports no bound
            res = _not_worse(name, instance, res, plans, objective=objective, state=state,
                             observed=observed, started=started, run=run)
        info = dict(res.info or {})
        info.setdefault("runner", run)
        return dataclasses.replace(res, runtime_s=time.perf_counter() - started, info=info)

    method.__name__ = method.__qualname__ = name
    method.__doc__ = backend.__doc__
    method.__wrapped__ = backend  # type: ignore[attr-defined]
    return method
