"""Campaigns: every run exactly once through kill + resume; Dask equals local; failures stored."""

from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from analysis.campaign import build_tasks, expand_instances, make_task, run_campaign, run_task
from analysis.store import ResultsStore
from instances import generators
from tests.paths import ROOT

from .conftest import heuristics

# Columns that must agree between two executions of the same run.
SAME = ("run_key", "instance_hash", "instance_name", "instance_group", "method", "kind", "params",
        "seed", "status", "mitigated", "success", "area", "sum_start", "makespan", "quench_time",
        "fer", "bound", "routes", "iterations", "converged", "error")


def _count(db: Path) -> int:
    try:
        con = sqlite3.connect(db, timeout=5)
        try:
            return int(con.execute("SELECT COUNT(*) FROM runs").fetchone()[0])
        finally:
            con.close()
    except sqlite3.DatabaseError:
        return 0


def _group_alive(pgid: int) -> bool:
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return False
    return True


def test_kill_then_resume_stores_every_run_exactly_once(set20: Path, tmp_path: Path) -> None:
    methods = heuristics(3)
    seeds = "0-5" if len(methods) >= 3 else "0-17"  # at least 360 runs
    db = tmp_path / "kill.db"
    cmd = [sys.executable, "-c", "from analysis.cli import run; run()", "benchmark", str(set20),
           "--methods", ",".join(methods), "--seeds", seeds, "--jobs", "2", "--db", str(db),
           "--no-progress"]
    proc = subprocess.Popen(cmd, start_new_session=True, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 60
        while _count(db) < 10 and time.monotonic() < deadline and proc.poll() is None:
            time.sleep(0.02)
        assert proc.poll() is None, "campaign ended before it could be killed"
        os.kill(proc.pid, signal.SIGKILL)  # the parent only: its workers must notice and exit
        proc.wait(10)
        stop = time.monotonic() + 10
        while _group_alive(proc.pid) and time.monotonic() < stop:
            time.sleep(0.1)
        assert not _group_alive(proc.pid), "orphaned workers outlived the killed campaign"
    finally:
        if _group_alive(proc.pid):
            os.killpg(proc.pid, signal.SIGKILL)
    landed = _count(db)
    tasks = build_tasks(expand_instances([str(set20)]), methods,
                        list(range(int(seeds.split("-")[1]) + 1)))
    assert 10 <= landed < len(tasks)
    with ResultsStore(db) as st:
        with pytest.raises(ValueError, match="--resume"):
            run_campaign(tasks, st, jobs=2)
    res = subprocess.run(cmd + ["--resume"], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    with ResultsStore(db) as st:
        keys = [r["run_key"] for r in st.rows()]
    assert len(keys) == len(set(keys)) == len(tasks)
    assert set(keys) == {t.key for t in tasks}


def test_dask_local_cluster_matches_local_pool(set20: Path, tmp_path: Path) -> None:
    distributed = pytest.importorskip("distributed")
    methods = heuristics(3)
    insts = expand_instances([str(set20)])[:8]
    tasks = build_tasks(insts, methods, [0, 1], observability=["full", "partial"])
    with ResultsStore(tmp_path / "local.db") as st:
        s1 = run_campaign(tasks, st, jobs=2)
        local = {r["run_key"]: r for r in st.rows()}
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        with ResultsStore(tmp_path / "dask.db") as st:
            s2 = run_campaign(tasks, st, scheduler=cluster.scheduler_address)
            remote = {r["run_key"]: r for r in st.rows()}
    assert s1.done == s2.done == len(tasks) and s1.failed == s2.failed == 0
    assert local.keys() == remote.keys()
    for k, row in local.items():
        assert {c: row[c] for c in SAME} == {c: remote[k][c] for c in SAME}


def test_failed_runs_are_stored_with_their_error(tmp_path: Path) -> None:
    inst = generators.uniform(2, 4, seed=1)
    bad = make_task(inst, "edf", options={"no_such_option": 1})
    good = make_task(inst, "edf")
    row = run_task(bad)
    assert row["status"] == "error" and "no_such_option" in row["error"]
    with ResultsStore(tmp_path / "f.db") as st:
        s = run_campaign([bad, good], st, jobs=1)
        assert (s.done, s.failed) == (2, 1)
        rows = {r["run_key"]: r for r in st.rows()}
    assert rows[good.key]["status"] == "feasible" and rows[good.key]["error"] is None
    assert rows[bad.key]["status"] == "error"


def test_key_independent_of_order_and_name(tmp_path: Path) -> None:
    inst = generators.uniform(2, 4, seed=1)
    renamed = inst.replace(name="another-name")
    a = make_task(inst, "edf", seed=3, time_limit=5.0)
    b = make_task(renamed, "edf", seed=3, time_limit=5)
    assert a.key == b.key
    tasks = build_tasks([(inst, "g")], ["edf"], [0, 1, 2])
    rev = build_tasks([(inst, "g")], ["edf"], [2, 1, 0])
    assert sorted(t.key for t in tasks) == sorted(t.key for t in rev)
    with pytest.raises(ValueError, match="same content"):  # names both instances
        build_tasks([(inst, "g"), (renamed, "g")], ["edf"], [0])
    with pytest.raises(KeyError):
        build_tasks([(inst, "g")], ["nope"], [0])


def test_partial_observability_changes_the_key_and_the_mask() -> None:
    inst = generators.uniform(3, 10, seed=4, sensing_radius=150.0)
    full, part = make_task(inst, "edf"), make_task(inst, "edf", observability="partial")
    assert full.key != part.key
    rf, rp = run_task(full), run_task(part)
    assert rp["mitigated"] <= rf["mitigated"] or rp["area"] != rf["area"]
    from analysis.campaign import observed_mask

    mask = observed_mask(inst)
    for uid, route in rp["routes"].items():
        i = inst.uav_index(uid)
        assert all(mask[i, inst.fire_index(f)] for f in route)


def test_ctrl_c_keeps_finished_runs_and_resume_completes(set20: Path, tmp_path: Path) -> None:
    methods = heuristics(3)
    db = tmp_path / "int.db"
    cmd = [sys.executable, "-c", "from analysis.cli import run; run()", "benchmark", str(set20),
           "--methods", ",".join(methods), "--seeds", "0-11", "--jobs", "2", "--db", str(db),
           "--no-progress"]
    proc = subprocess.Popen(cmd, start_new_session=True, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60
        while _count(db) < 10 and time.monotonic() < deadline and proc.poll() is None:
            time.sleep(0.02)
        assert proc.poll() is None, "campaign ended before it could be interrupted"
        os.killpg(proc.pid, signal.SIGINT)  # Ctrl-C reaches the whole foreground group
        _, err = proc.communicate(timeout=30)
    finally:
        if _group_alive(proc.pid):
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == 130, err
    assert "--resume" in err and "Traceback" not in err
    landed = _count(db)
    assert landed >= 10
    res = subprocess.run(cmd + ["--resume"], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert f"{landed} already stored" in res.stderr
    with ResultsStore(db) as st:
        keys = [r["run_key"] for r in st.rows()]
    assert len(keys) == len(set(keys)) == 20 * len(methods) * 12


def test_mission_campaign_rows(tmp_path: Path) -> None:
    insts = [(generators.paper(15, "heterogeneous", run=k), "p15") for k in range(2)]
    tasks = build_tasks(insts, ["edf"], [0], kinds=["mission", "solve"],
                        observability=["full", "partial"])
    with ResultsStore(tmp_path / "m.db") as st:
        s = run_campaign(tasks, st, jobs=1)
        rows = st.rows()
    assert s.done == 8 and s.failed == 0
    for r in rows:
        assert r["status"] == "feasible" and r["n_fires"] == 15
        if r["kind"] == "mission" and r["success"]:
            assert r["completion_time"] > 0 and sum(len(v) for v in r["routes"].values()) == 15
    # full observability, no pop-ups: the mission executes the static plan unchanged
    by = {(r["instance_hash"], r["kind"], r["params"]["observability"]): r for r in rows}
    for (h, kind, obs), r in by.items():
        if kind == "mission" and obs == "full":
            static = by[(h, "solve", "full")]
            assert r["routes"] == {k: v for k, v in static["routes"].items()}
            assert r["area"] == pytest.approx(static["area"], rel=1e-9)


def test_mission_figures_are_the_evaluator_figures_of_the_mission() -> None:
    """A mission row's figures: the mission's own, the FER by the evaluator's expansion ratio."""
    import numpy as np

    from analysis.campaign import mission_figures
    from creds.mission import simulate
    from instances.evaluate import FIGURES, expansion_ratio

    for k in range(3):
        inst = generators.paper(25, "homogeneous", run=k)
        out = simulate(inst, "edf", "partial", k, record_trace=False)
        fig = mission_figures(inst, out)
        assert tuple(fig) == FIGURES
        started = np.isfinite(out.fire_start)
        assert fig["sum_start"] == float(np.nansum(out.fire_start))
        assert fig["fer"] == out.fer == expansion_ratio(out.area, float(inst.initial_area[started].sum()),
                                                         int(started.sum()))
        assert (fig["mitigated"], fig["success"], fig["area"], fig["makespan"]) == (
            out.mitigated, out.success, out.area, out.end_time)


def test_campaign_runs_are_timed_on_the_compiled_kernels() -> None:
    """A campaign run switches a lazy process to the compiled kernels before its clock, so
    that a process's first small plans are not timed on the plain Python path."""
    import json
    import subprocess
    import sys

    code = """
import json
from creds import kernels
from analysis.campaign import make_task, run_task
from instances import library
before = kernels.active()
row = run_task(make_task(library.load("paper-example"), "creds"))
print(json.dumps({"before": before, "after": kernels.active(), "status": row["status"]}))
"""
    env = {k: v for k, v in __import__("os").environ.items() if k != "CREDS_KERNELS"}
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       cwd=ROOT, env=env, timeout=600)
    got = json.loads(p.stdout.strip().splitlines()[-1])
    assert got == {"before": "python", "after": "numba", "status": "feasible"}, p.stderr[-500:]
