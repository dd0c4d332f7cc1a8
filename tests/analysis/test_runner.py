"""The exact-method wrapper: heuristic start plans and the hard time limit (analysis.runner)."""

from __future__ import annotations

import os
import signal
import threading
import time
from pathlib import Path
from typing import Any

import pytest

from analysis import registry, runner
from exact.progress import reports_progress
from instances import Plan, evaluate, generators, make_result, objective_key
from instances.library import load

needs_fork = pytest.mark.skipif(not hasattr(os, "fork"), reason="the watchdog needs os.fork")


@pytest.fixture()
def exact_fake():
    """Register fake exact backends for one test; remove them afterwards."""
    added: list[str] = []

    def add(name: str, fn: Any, progress: bool = True) -> Any:
        if progress:  # it takes start_plans, on_incumbent and on_bound
            fn = reports_progress(fn)
        registry.register(name, fn, kind="exact")
        added.append(name)
        return registry.get(name)

    yield add
    for n in added:
        registry.unregister(n)


def _empty(instance: Any, objective: str, status: str = "time_limit") -> Any:
    return make_result(instance, Plan.empty(instance.n_uavs), "fake", status, objective=objective,
                       bound={"mitigated": instance.n_fires, objective: 0.0, "min_count": 0,
                              "count_proven": False})


def _best_heuristic_key(inst: Any, objective: str = "area") -> tuple[int, float]:
    keys = [objective_key(registry.get(h)(inst, objective=objective).evaluation, objective)
            for h in registry.START_HEURISTICS]
    return min(keys)


def test_start_plans_are_the_heuristics_plans(exact_fake) -> None:
    inst = generators.paper(12, n_uavs=3, run=1)
    got: dict[str, Any] = {}

    def backend(instance, *, objective="area", time_limit=None, seed=0, state=None,
                observed=None, start_plans=None, on_incumbent=None, on_bound=None):
        got["plans"] = start_plans
        return _empty(instance, objective)

    fn = exact_fake("fake_starts", backend)
    res = fn(inst, objective="sum_start", seed=3)
    expect = [registry.get(h)(inst, objective="sum_start", seed=3).plan
              for h in registry.START_HEURISTICS]
    assert got["plans"] == expect
    # the backend returned the empty plan: the call returns the best start plan instead,
    # under the backend's bound, never worse than a heuristic
    assert objective_key(res.evaluation, "sum_start") == _best_heuristic_key(inst, "sum_start")
    assert res.info["runner"]["replaced_by_start_plan"] is True
    assert res.bound["mitigated"] >= res.figures["mitigated"]


def test_callers_own_start_plans_are_kept(exact_fake) -> None:
    inst = load("paper-example")
    got: dict[str, Any] = {}

    def backend(instance, *, objective="area", time_limit=None, seed=0, state=None,
                observed=None, start_plans=None, on_incumbent=None, on_bound=None):
        got["plans"] = start_plans
        return _empty(instance, objective)

    fn = exact_fake("fake_own", backend)
    mine = [Plan.empty(inst.n_uavs)]
    fn(inst, start_plans=mine)
    assert got["plans"] is mine


def test_backend_without_start_plans_keyword_gets_none(exact_fake) -> None:
    inst = load("paper-example")

    def backend(instance, *, objective="area", time_limit=None, seed=0, state=None,
                observed=None):
        return _empty(instance, objective, "optimal")

    res = exact_fake("fake_nokw", backend, progress=False)(inst)
    # still never worse than a heuristic; an "optimal" contradicted by a better plan is dropped
    assert objective_key(res.evaluation) == _best_heuristic_key(inst)
    assert str(res.status) != "optimal" or res.bound["area"] >= res.figures["area"] * (1 - 1e-7)


@needs_fork
def test_watchdog_kills_a_backend_that_ignores_its_limit(exact_fake) -> None:
    inst = generators.paper(12, n_uavs=3, run=2)

    def backend(instance, *, objective="area", time_limit=None, seed=0, state=None,
                observed=None, start_plans=None, on_incumbent=None, on_bound=None):
        time.sleep(60)
        raise AssertionError("not reached")

    fn = exact_fake("fake_sleeper", backend)
    t = time.perf_counter()
    res = fn(inst, time_limit=1.0)
    wall = time.perf_counter() - t
    assert wall <= 1.0 + runner.overrun_allowance(1.0)
    assert str(res.status) == "time_limit"
    assert res.info["runner"]["watchdog"] == "killed at its deadline"
    assert objective_key(res.evaluation) == _best_heuristic_key(inst)
    # a valid (trivial) bound: above the count, below the figure
    assert res.bound["mitigated"] >= res.figures["mitigated"]
    assert res.bound["area"] <= res.figures["area"]
    assert res.runtime_s == pytest.approx(wall, abs=0.2)


@needs_fork
def test_watchdog_keeps_the_incumbent_and_the_bound_the_child_reported(exact_fake) -> None:
    from exact.bounds import trivial_figure_bound
    from exact.problem import prepare

    inst = generators.paper(12, n_uavs=3, run=2)
    plan = registry.get("edf")(inst).plan
    ev = evaluate(inst, plan)
    prep = prepare(inst, "area")
    # a bound between the trivial one and the plan's figure, at the plan's count
    trivial = trivial_figure_bound(prep, ev.mitigated)
    assert trivial < ev.area
    fig_lb = 0.5 * (trivial + ev.area)
    count_ub = int(ev.mitigated)

    def backend(instance, *, objective="area", time_limit=None, seed=0, state=None,
                observed=None, start_plans=None, on_incumbent=None, on_bound=None):
        on_incumbent(plan)  # how a backend reports a better plan
        on_bound({"mitigated": count_ub, "area": fig_lb, "min_count": int(ev.mitigated),
                  "count_proven": True})
        time.sleep(60)
        raise AssertionError("not reached")

    fn = exact_fake("fake_improver", backend)
    # the caller's only start plan is the empty one: what comes back is the child's plan
    res = fn(inst, time_limit=1.0, start_plans=[Plan.empty(inst.n_uavs)])
    assert res.info["runner"]["watchdog"] == "killed at its deadline"
    assert res.info["runner"]["incumbents_reported"] >= 1
    assert res.info["runner"]["bounds_reported"] == 1
    assert str(res.status) == "time_limit"
    assert res.figures["mitigated"] > 0
    assert objective_key(res.evaluation) == objective_key(ev)
    # the backend's last bound, not the trivial one
    assert res.bound["mitigated"] == count_ub and res.bound["count_proven"]
    assert res.bound["area"] == fig_lb
    # the history survives the kill: the plan re-scored, then the bound, in order of arrival
    hist = res.info["runner"]["history"]
    assert [h["kind"] for h in hist] == ["incumbent", "bound"]
    assert hist[0]["mitigated"] == ev.mitigated and hist[0]["area"] == pytest.approx(ev.area)
    assert hist[1]["mitigated"] == count_ub and hist[1]["area"] == fig_lb
    assert 0.0 <= hist[0]["t"] <= hist[1]["t"] <= res.runtime_s


def test_the_history_is_kept_without_the_watchdog_too(exact_fake) -> None:
    inst = generators.paper(12, n_uavs=3, run=2)
    plans = [registry.get(h)(inst).plan for h in ("edf", "greedy")]
    evs = [evaluate(inst, p) for p in plans]

    def backend(instance, *, objective="area", time_limit=None, seed=0, state=None,
                observed=None, start_plans=None, on_incumbent=None, on_bound=None):
        for p in plans:
            on_incumbent(p)
            time.sleep(0.01)
        on_incumbent(object())  # not a plan: left out of the history
        return _empty(instance, objective)

    fn = exact_fake("fake_history", backend)
    res = fn(inst, time_limit=None, start_plans=[Plan.empty(inst.n_uavs)])
    assert res.info["runner"]["watchdog"] == "off"
    hist = res.info["runner"]["history"]
    assert [(h["kind"], h["mitigated"]) for h in hist] == [("incumbent", e.mitigated) for e in evs]
    assert [h["area"] for h in hist] == pytest.approx([e.area for e in evs])
    assert hist[0]["t"] < hist[1]["t"]


def test_a_backends_incumbents_reach_the_callback() -> None:
    from exact import milp

    inst = load("paper-example")
    seen: list[Plan] = []
    bounds: list[dict[str, Any]] = []
    res = milp.solve(inst, time_limit=30.0, on_incumbent=seen.append, on_bound=bounds.append)
    keys = [objective_key(evaluate(inst, p)) for p in seen]
    assert keys and all(b < a for a, b in zip(keys, keys[1:], strict=False))  # each one better
    assert keys[-1] == objective_key(res.evaluation)
    assert bounds and bounds[-1]["mitigated"] == res.bound["mitigated"]


@needs_fork
def test_errors_in_the_child_are_raised_here(exact_fake) -> None:
    def backend(instance, *, objective="area", time_limit=None, seed=0, state=None,
                observed=None, start_plans=None, on_incumbent=None, on_bound=None, **options):
        raise ValueError(f"fake does not take option(s) {', '.join(options)}")

    fn = exact_fake("fake_raiser", backend)
    with pytest.raises(ValueError, match="nosuch"):
        fn(load("paper-example"), time_limit=5.0, nosuch=1)


@needs_fork
def test_ctrl_c_kills_the_child(exact_fake, tmp_path: Path) -> None:
    pidfile = tmp_path / "pid"

    def backend(instance, *, objective="area", time_limit=None, seed=0, state=None,
                observed=None, start_plans=None, on_incumbent=None, on_bound=None):
        pidfile.write_text(str(os.getpid()))
        time.sleep(60)
        raise AssertionError("not reached")

    fn = exact_fake("fake_interrupted", backend)
    if threading.current_thread() is not threading.main_thread():
        pytest.skip("signals go to the main thread")
    def interrupt_once_the_child_runs() -> None:
        # the start heuristics run first, in this process (a second or more on a loaded
        # machine): Ctrl-C is pressed once the child is running the backend
        end = time.perf_counter() + 20
        while not pidfile.exists() and time.perf_counter() < end:
            time.sleep(0.02)
        time.sleep(0.2)
        os.kill(os.getpid(), signal.SIGINT)

    timer = threading.Thread(target=interrupt_once_the_child_runs, daemon=True)
    t = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        fn(load("paper-example"), time_limit=30.0)
    timer.join()
    assert time.perf_counter() - t < 25
    pid = int(pidfile.read_text())
    with pytest.raises(ProcessLookupError):
        os.kill(pid, 0)  # killed and reaped


@needs_fork
@pytest.mark.parametrize("method", ["routes", "cpsat", "milp"])
def test_real_backends_within_the_allowance(method: str) -> None:
    inst = generators.paper(16, n_uavs=4, run=0)
    t = time.perf_counter()
    res = registry.get(method)(inst, time_limit=1.0)
    wall = time.perf_counter() - t
    assert wall <= 1.0 + runner.overrun_allowance(1.0)
    assert objective_key(res.evaluation) <= _best_heuristic_key(inst)
    ev = evaluate(inst, res.plan)
    assert ev.mitigated == res.figures["mitigated"]


def test_bad_time_limits_are_refused() -> None:
    for bad in (0, -1, float("nan"), float("inf"), "x"):
        with pytest.raises(ValueError, match="time_limit"):
            runner.check_time_limit(bad)
    assert runner.overrun_allowance(2) == 1.0
    assert runner.overrun_allowance(100) == 5.0


@needs_fork
@pytest.mark.parametrize("method", ["enumerate", "routes"])
def test_same_answer_with_and_without_the_watchdog(method: str, monkeypatch) -> None:
    inst = load("paper-example")
    fn = registry.get(method)
    a = fn(inst, time_limit=30.0, seed=1)
    monkeypatch.setenv("CREDS_NO_WATCHDOG", "1")
    b = fn(inst, time_limit=30.0, seed=1)
    assert a.info["runner"]["watchdog"] == "finished" and b.info["runner"]["watchdog"] == "off"
    assert (a.plan, str(a.status), a.bound) == (b.plan, str(b.status), b.bound)
    assert a.figures == b.figures


@needs_fork
def test_budget_counts_from_the_given_origin(exact_fake) -> None:
    inst = load("paper-example")

    def backend(instance, *, objective="area", time_limit=None, seed=0, state=None,
                observed=None, start_plans=None, on_incumbent=None, on_bound=None):
        time.sleep(60)
        raise AssertionError("not reached")

    fn = exact_fake("fake_budget", backend)
    origin = time.perf_counter()
    time.sleep(0.6)  # as creds solve spends importing the solver and reading the instance
    with runner.budget_from(origin):
        res = fn(inst, time_limit=1.0)
    assert time.perf_counter() - origin <= 1.0 + runner.overrun_allowance(1.0)
    assert res.info["runner"]["budget_spent_before_call_s"] >= 0.6
    assert str(res.status) == "time_limit"
