"""Cost of the scalability ceiling: an exact method on the scalability grid's instances, timed.

Runs the tasks ``creds paper --exact METHOD`` adds for the scalability figure
(:func:`analysis.paper.scalability_exact_tasks`: homogeneous 5-UAV team, 5 fires
per ratio, fire centres of set 1) through the campaign runner, one process,
into a temporary store: first the heuristics' static plans (their total time
is printed), then the exact solves, printing per instance the status, the
fires mitigated, the count bound, the wall time and the start heuristics'
time, then per ratio the proven count and the median and maximum time. The
load average (``os.getloadavg``) is printed before and after every run, since
the machine is shared.

Run::

    nice -n 5 .venv/bin/python benchmarks/scal_ceiling_cost.py --ratios 6 8 10 --runs 2
    nice -n 5 .venv/bin/python benchmarks/scal_ceiling_cost.py --ratios 1 2 3 4 5 --runs 1 \\
        --speeds 30 --quench 30

Results are also written as JSON to ``benchmarks/results/scal_ceiling_cost.json``
(``--out``), one object per instance and the settings. ``--estimate FILE ...``
runs nothing: it reads such files and estimates the wall time of the whole
grid's exact runs (7 configurations x 10 ratios x ``--grid-runs`` runs on
``--jobs`` workers) from the mean time per ratio over the measured instances
(ratios not measured: the time limit)::

    .venv/bin/python benchmarks/scal_ceiling_cost.py --estimate benchmarks/results/scal_ceiling_cost_*.json \\
        --grid-runs 20 --jobs 2
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import tempfile
import time
from pathlib import Path

from analysis.campaign import run_campaign
from analysis.paper import scalability_exact_tasks
from analysis.store import ResultsStore


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--ratios", type=int, nargs="+", default=[6, 8, 10])
    ap.add_argument("--runs", type=int, default=2, help="runs per point (the first ones)")
    ap.add_argument("--speeds", type=float, nargs="*", default=[], help="speeds at 20 m^2/s")
    ap.add_argument("--quench", type=float, nargs="*", default=[20.0], help="quench rates at 20 m/s")
    ap.add_argument("--method", default="routes")
    ap.add_argument("--limit", type=float, default=60.0, help="seconds per solve (the paper's default)")
    ap.add_argument("--out", default=str(Path(__file__).parent / "results" / "scal_ceiling_cost.json"))
    ap.add_argument("--estimate", nargs="+", default=None, metavar="FILE",
                    help="estimate the grid's wall time from these result files; run nothing")
    ap.add_argument("--grid-runs", type=int, default=20, help="with --estimate: runs per point")
    ap.add_argument("--jobs", type=int, default=2, help="with --estimate: parallel workers")
    a = ap.parse_args()
    if a.estimate:
        estimate(a.estimate, a.grid_runs, a.jobs, a.limit)
        return
    tasks = scalability_exact_tasks(a.runs, a.method, a.limit, ratios=a.ratios,
                                    quench_rates=a.quench, speeds=a.speeds)
    exact = [t for t in tasks if t.group.startswith("scal-exact-")]
    print(f"{len(exact)} exact solves, {a.method}, limit {a.limit:g} s, "
          f"{platform.node()} ({os.cpu_count()} CPUs)")
    rows = []
    with tempfile.TemporaryDirectory() as tmp, ResultsStore(Path(tmp) / "c.db") as st:
        static = [t for t in tasks if t not in exact]
        t0 = time.perf_counter()
        run_campaign(static, st, jobs=1, progress=False)
        static_s = time.perf_counter() - t0
        print(f"{len(static)} static plans of the heuristics: {static_s:.1f} s in all")
        for t in exact:
            load0 = os.getloadavg()[0]
            run_campaign([t], st, jobs=1, progress=False)
            r = st.dataframe().iloc[-1]
            run = json.loads(r["info"]).get("runner", {})
            row = {"group": t.group, "n_fires": int(r["n_fires"]), "status": r["status"],
                   "mitigated": int(r["mitigated"]), "bound_mitigated": float(r["bound_mitigated"]),
                   "runtime_s": round(float(r["runtime_s"]), 2), "load_before": load0,
                   "heuristics_s": round(float(run.get("heuristics_s", math.nan)), 2),
                   "watchdog": run.get("watchdog"),
                   "start_plans": {h: v.get("mitigated", next(iter(v.values())))
                                   for h, v in run.get("start_plans", {}).items()},
                   "load_after": os.getloadavg()[0], "instance": t.instance_name}
            rows.append(row)
            print(f"{row['group']} {row['n_fires']:3d} fires: {row['status']:10s} "
                  f"{row['mitigated']:3d} saved, bound {row['bound_mitigated']:5.1f}, "
                  f"{row['runtime_s']:6.1f} s, heuristics {row['heuristics_s']:5.1f} s, "
                  f"{row['watchdog']} (load {load0:.2f} -> {row['load_after']:.2f})",
                  flush=True)
    for n in sorted({r["n_fires"] for r in rows}):
        g = [r for r in rows if r["n_fires"] == n]
        ts = [r["runtime_s"] for r in g]
        counted = sum(r["mitigated"] >= math.floor(r["bound_mitigated"] + 1e-9) for r in g)
        print(f"{n} fires: {sum(r['status'] == 'optimal' for r in g)}/{len(g)} optimal, "
              f"count proven on {counted}, "
              f"median {statistics.median(ts):.1f} s, max {max(ts):.1f} s")
    Path(a.out).write_text(json.dumps({"settings": vars(a), "machine": platform.node(),
                                       "static_plans": len(static), "static_s": round(static_s, 1),
                                       "cpus": os.cpu_count(), "rows": rows}, indent=1) + "\n",
                           encoding="utf-8")


def estimate(files: list[str], grid_runs: int, jobs: int, limit: float) -> None:
    """Print the estimated wall time of the grid's exact runs from measured result files."""
    rows = [r for f in files for r in json.loads(Path(f).read_text(encoding="utf-8"))["rows"]]
    total = 0.0
    for ratio in range(1, 11):
        ts = [r["runtime_s"] for r in rows if r["n_fires"] == 5 * ratio]
        proven = sum(r["mitigated"] >= math.floor(r["bound_mitigated"] + 1e-9)
                     for r in rows if r["n_fires"] == 5 * ratio)
        mean = statistics.mean(ts) if ts else limit
        total += mean * 7 * grid_runs
        print(f"ratio {ratio:2d} ({5 * ratio} fires): {len(ts)} measured, count proven on {proven}, "
              f"mean {mean:.1f} s")
    print(f"{7 * 10 * grid_runs} exact solves: {total:.0f} s in one process, "
          f"about {total / jobs / 3600:.1f} h on {jobs} workers")


if __name__ == "__main__":
    main()
