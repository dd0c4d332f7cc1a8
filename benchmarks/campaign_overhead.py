"""Overhead of the campaign machinery per run, and the paper study's time and memory.

Two workloads:

* ``edf`` on 2x5 instances (``--runs``, a near-instant method), so that what
  is measured is the machinery: ``store`` (committing one row, median),
  ``inline`` (``jobs=1``), ``pool`` (2 local processes) and ``dask`` (a
  ``distributed.LocalCluster`` of 2 worker processes): runs per second of the
  whole campaign, start-up included, and the **overhead per run**, i.e.
  ``(wall x workers - sum of the methods' own run times) / runs``: what a run
  costs beyond its method (task and row pickling, instance parsing and
  hashing, the store's commits, worker start-up spread over the runs);
* ``--study``: the CREDS paper's 2,400-mission study grid
  (:func:`analysis.paper.study_tasks` with 100 runs, CREDS and the baseline:
  FO and PO with the paper's per-UAV ``D_i``) run by
  :func:`analysis.campaign.run_campaign` with 2 jobs into a fresh store, as
  ``creds paper`` runs it (``--study-runs`` to shrink it; ``--study-po
  shared`` for PO with every detection shared at once, the study's PO
  before per-UAV sharing). Reported:
  wall time, the summed mission run times, the overhead per run, and the peak
  resident memory of this process and of the largest worker
  (``getrusage``).

Usage::

    .venv/bin/python benchmarks/campaign_overhead.py [--runs 400] [--repeats 3] [--study]

Prints one JSON document. On a shared 2-core machine the figures are noisy:
the load average is printed with them.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import statistics
import tempfile
import time
from pathlib import Path
from typing import Any

from analysis.campaign import build_tasks, run_campaign, run_task
from analysis.store import ResultsStore
from instances import generators


def _measure(tasks: list[Any], path: Path, workers: int, **kw: Any) -> dict[str, float]:
    rows: list[dict[str, Any]] = []
    with ResultsStore(path) as st:
        t0 = time.perf_counter()
        s = run_campaign(tasks, st, on_row=rows.append, **kw)
        wall = time.perf_counter() - t0
    own = sum(float(r.get("runtime_s") or 0.0) for r in rows)
    return {"runs": s.done, "wall_s": wall, "runs_per_s": s.done / wall,
            "method_s": own, "overhead_ms_per_run": 1e3 * (wall * workers - own) / max(s.done, 1)}


def _median_row(vals: list[dict[str, float]]) -> dict[str, float]:
    return {k: statistics.median(v[k] for v in vals) for k in vals[0]}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=400)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--study", action="store_true", help="also run the 2,400-mission study")
    ap.add_argument("--study-runs", type=int, default=100, help="runs per study cell")
    ap.add_argument("--study-po", choices=("d_i", "shared"), default="d_i",
                    help="PO of the study: the paper's per-UAV D_i (creds paper's default) "
                         "or every detection shared at once with the whole team (the "
                         "study's PO before per-UAV sharing)")
    ap.add_argument("--no-dask", action="store_true")
    args = ap.parse_args()
    insts = [(generators.uniform(2, 5, seed=s), "bench") for s in range(args.runs // 4)]
    tasks = build_tasks(insts, ["edf"], [0, 1, 2, 3])
    out: dict[str, Any] = {"machine": f"{platform.machine()}, {os.cpu_count()} CPUs",
                           "python": platform.python_version(), "runs": len(tasks),
                           "load_before": os.getloadavg()}
    rows = [run_task(t) for t in tasks]
    with tempfile.TemporaryDirectory() as tmp:
        with ResultsStore(Path(tmp) / "s.db") as st:
            times = []
            for r in rows:
                t0 = time.perf_counter()
                st.add(r)
                times.append(time.perf_counter() - t0)
        out["store_commit_ms_median"] = 1e3 * statistics.median(times)

        def rate(workers: int, **kw: Any) -> dict[str, float]:
            vals = [_measure(tasks, Path(tmp) / f"r{k}-{workers}-{time.time_ns()}.db", workers,
                             **kw) for k in range(args.repeats)]
            return _median_row(vals)

        out["edf_inline"] = rate(1, jobs=1)
        out["edf_pool2"] = rate(2, jobs=2)
        if not args.no_dask:
            try:
                from distributed import LocalCluster

                with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
                    out["edf_dask2"] = rate(2, scheduler=cluster.scheduler_address)
            except ImportError:
                out["edf_dask2"] = None
        if args.study:
            from analysis.paper import study_tasks

            if args.study_po == "d_i":
                study = study_tasks(args.study_runs, methods=("baseline", "creds"))
            else:  # PO with every detection flooded at once to the team (POG)
                study = [t for t in study_tasks(args.study_runs, methods=("baseline", "creds"),
                                                shared_runs=args.study_runs)
                         if "-PO-" not in t.group]
            out["study"] = _measure(study, Path(tmp) / "study.db", 2, jobs=2)
            out["study"]["missions"] = len(study)
            out["study"]["po"] = args.study_po
    out["peak_rss_mib_self"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    out["peak_rss_mib_largest_worker"] = (
        resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024)
    out["load_after"] = os.getloadavg()
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
