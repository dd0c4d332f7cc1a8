"""Plan time and peak memory of the CREDS planner (and its peers) against problem size.

Sizes (UAVs x fires): 5x25, 10x50, 20x100, 50x500. Each size keeps the
density of the paper's critical case (5 UAVs and 25 fires per km^2): the
square's side is ``1000 * sqrt(m / 5)`` m. Teams repeat the paper's
heterogeneous pattern (26/26, 26/26, 16/16, 16/16, 16/16 m/s, m^2/s); fires
have radii 5-15 m and spread ``--spread-rate`` (default: the paper preset,
``instances.generators.PAPER_SPREAD_RATE``) (``instances.generators.uniform``).

For every size and method, ``--instances`` instances (seeds 0..) are planned
``--repeats`` times each. Reported, as medians over all those runs:

* ``plan ms``: the method's own ``Result.runtime_s`` (planning only: the
  wall time up to the plan, before the shared evaluator re-scores it);
* ``cpu ms``: process CPU time of the whole registry call (evaluator
  included), less sensitive to other jobs on a shared machine;
* ``call ms``: wall time of the whole registry call.

Peak memory is measured in one separate run per instance with
``tracemalloc`` (numpy allocations included), reported as the maximum.
Targets, for every method: 5x25 at most 1.5 ms median, 20x100 at
most 10 ms, 50x500 at most 150 ms, over at least 100 runs per row (the
default: 5 instances x 20 repeats). The planners' kernels are compiled once
per machine and loaded at import (:mod:`creds.kernels`), before any timing.

``tracemalloc`` sees every numpy array the planner allocates from Python
(beliefs, bundles, schedules, problem matrices), not the few path-length
scratch arrays a compiled kernel allocates for itself.

Run::

    .venv/bin/python benchmarks/plan_speed.py                 # creds + baseline
    .venv/bin/python benchmarks/plan_speed.py --methods creds,baseline,greedy \\
        --json benchmarks/results/plan_speed.json

The machine is shared and noisy: the script prints the load average; rerun
and compare medians.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time
import tracemalloc
from typing import Any

import numpy as np

SIZES = ((5, 25), (10, 50), (20, 100), (50, 500))
#: Issue 13's targets (median plan ms), for creds, baseline and greedy alike.
TARGETS_MS = {(5, 25): 1.5, (20, 100): 10.0, (50, 500): 150.0}
TEAM = (26.0, 26.0, 16.0, 16.0, 16.0)


def make_instance(m: int, n: int, seed: int, spread_rate: float | None = None):  # type: ignore[no-untyped-def]
    """The benchmark instance of size ``m x n`` for ``seed``."""
    from instances import generators

    side = 1000.0 * float(np.sqrt(m / 5))
    team = [TEAM[k % 5] for k in range(m)]
    rate = generators.PAPER_SPREAD_RATE if spread_rate is None else spread_rate
    return generators.uniform(m, n, seed, width=side, height=side, speed=team, quench_rate=team,
                              spread_rate=rate, name=f"speed-{m}x{n}-s{seed}")


def measure(method: str, m: int, n: int, instances: int, repeats: int,
            spread_rate: float | None = None) -> dict[str, Any]:
    """Median plan time, peak memory and plan figures for one size and method."""
    from analysis import registry

    fn = registry.get(method)
    times, walls, cpus, peaks, iters, conv, mitig = [], [], [], [], [], [], []
    for seed in range(instances):
        inst = make_instance(m, n, seed, spread_rate)
        inst.fire_fire_distance  # noqa: B018  (instance-level caches, shared by every method)
        inst.deadlines  # noqa: B018
        fn(inst)  # warm-up (imports, caches)
        for _ in range(repeats):
            t, c = time.perf_counter(), time.process_time()
            res = fn(inst)
            walls.append(time.perf_counter() - t)
            cpus.append(time.process_time() - c)
            times.append(res.runtime_s)
        tracemalloc.start()
        fn(inst)
        peaks.append(tracemalloc.get_traced_memory()[1])
        tracemalloc.stop()
        iters.append(res.info.get("iterations", res.info.get("steps")))
        conv.append(res.info.get("converged"))
        mitig.append(res.evaluation.mitigated)
    med = statistics.median(times)
    target = TARGETS_MS.get((m, n))
    return {
        "method": method, "m": m, "n": n, "runs": len(times),
        "median_ms": 1000.0 * med, "min_ms": 1000.0 * min(times), "max_ms": 1000.0 * max(times),
        "cpu_median_ms": 1000.0 * statistics.median(cpus),
        "call_median_ms": 1000.0 * statistics.median(walls),
        "peak_mib": max(peaks) / 2**20,
        "iterations_mean": float(np.mean([i for i in iters if i is not None])) if iters else None,
        "converged": sum(bool(c) for c in conv), "instances": instances,
        "mitigated_mean": float(np.mean(mitig)),
        "target_ms": target, "meets_target": None if target is None else 1000.0 * med <= target,
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--methods", default="creds,baseline")
    ap.add_argument("--sizes", default=",".join(f"{m}x{n}" for m, n in SIZES),
                    help="comma-separated MxN sizes")
    ap.add_argument("--instances", type=int, default=5, help="instances per size")
    ap.add_argument("--repeats", type=int, default=None,
                    help="timed runs per instance (default: 20)")
    ap.add_argument("--spread-rate", type=float, default=None,
                    help="fire spread rate, m/s (default: the paper preset)")
    ap.add_argument("--json", default=None, help="also write the rows to this file")
    args = ap.parse_args(argv)
    sizes = [tuple(int(x) for x in s.split("x")) for s in args.sizes.split(",")]
    load = os.getloadavg() if hasattr(os, "getloadavg") else None
    from instances import generators

    rate = generators.PAPER_SPREAD_RATE if args.spread_rate is None else args.spread_rate
    print(f"machine: {platform.machine()} {platform.processor() or ''} cpus={os.cpu_count()} "
          f"python={platform.python_version()} numpy={np.__version__} load={load} "
          f"spread_rate={rate}")
    rows = []
    head = (f"{'method':<9} {'size':>7} {'runs':>5} {'plan ms':>9} {'min':>8} {'max':>9} "
            f"{'cpu ms':>8} {'call ms':>8} {'peak MiB':>9} {'iters':>6} {'conv':>5} {'mitig':>6}"
            "  target (plan ms median)")
    print(head)
    print("-" * len(head))
    for method in args.methods.split(","):
        for m, n in sizes:
            reps = args.repeats if args.repeats is not None else 20
            r = measure(method, m, n, args.instances, reps, args.spread_rate)
            rows.append(r)
            tgt = "" if r["target_ms"] is None else (
                f"<= {r['target_ms']:g} ms: {'met' if r['meets_target'] else 'NOT met'}")
            it = "-" if r["iterations_mean"] is None else f"{r['iterations_mean']:.1f}"
            print(f"{method:<9} {m:>3}x{n:<3} {r['runs']:>5} {r['median_ms']:>9.2f} "
                  f"{r['min_ms']:>8.2f} {r['max_ms']:>9.2f} {r['cpu_median_ms']:>8.2f} "
                  f"{r['call_median_ms']:>8.2f} {r['peak_mib']:>9.2f} {it:>6} "
                  f"{r['converged']:>2}/{r['instances']:<2} {r['mitigated_mean']:>6.1f}  {tgt}",
                  flush=True)
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump({"machine": {"machine": platform.machine(), "cpus": os.cpu_count(),
                                   "python": platform.python_version(),
                                   "numpy": np.__version__, "load": load},
                       "spread_rate": rate,
                       "rows": rows}, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
