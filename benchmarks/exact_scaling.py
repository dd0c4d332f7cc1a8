"""Scaling of the exact backends: time to a proven optimum, or the gap at the time limit.

Instances: the paper generator (``instances.generators.paper``: 1 km square,
radii 5-15 m, spread ``PAPER_SPREAD_RATE`` (printed), the heterogeneous 26/26 + 16/16 team cycled to
``m`` UAVs), runs ``0..RUNS-1`` per size. For every backend and size the script
prints the number of proven runs, the median wall time over the runs (the
limit counts for unproven runs), and the median relative gap
``(figure - bound) / bound`` of the canonical objective (count first; a run
whose count is not proven is reported as such). On the largest size it also
compares the best exact incumbent and bound with CREDS (``creds`` from the
registry, falling back to ``edf``).

Run::

    .venv/bin/python benchmarks/exact_scaling.py            # default plan (~15 min)
    .venv/bin/python benchmarks/exact_scaling.py --runs 1 --limit 20 --sizes 2x6 3x10
    .venv/bin/python benchmarks/exact_scaling.py --sizes 5x20 --backends cpsat --runs 10 \
        --teams heterogeneous homogeneous        # 20 instances, as lib:paper's 5x20 members

``--paper-density`` scales the square with the team (the paper's density at
``m`` UAVs: ``--sizes 10x50 --paper-density`` is ``lib:paper-large``'s setting).
``--teams`` runs every size for each team (the paper's two); the load average
(``os.getloadavg``) is printed and recorded before and after every run, since
the machine is shared.

Results are also written as JSON lines to ``benchmarks/results/exact_scaling.jsonl``.
The machine is shared and noisy (2 cores); medians over few runs are indicative.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import time
from pathlib import Path

from analysis import registry
from instances import evaluate, generators, objectives

#: backend -> largest number of fires it is run on by default (beyond, it is hopeless
#: within the limit and would only burn shared CPU)
DEFAULT_MAX_FIRES = {"routes": 25, "cpsat": 25, "milp": 12, "enumerate": 8}
SIZES = ["2x6", "2x7", "2x8", "3x10", "3x12", "4x16", "5x25"]


def _gap(res) -> float:
    """``(figure - bound) / bound`` at the proven count (:func:`instances.objectives.rel_gap`)."""
    if not res.bound["count_proven"]:
        return math.nan
    return objectives.rel_gap(res.figures["area"], res.bound["area"])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--limit", type=float, default=60.0)
    ap.add_argument("--sizes", nargs="*", default=SIZES)
    ap.add_argument("--backends", nargs="*", default=["routes", "cpsat", "milp", "enumerate"])
    ap.add_argument("--teams", nargs="*", default=["heterogeneous"],
                    help="paper teams (heterogeneous, homogeneous); each size is run for each")
    ap.add_argument("--paper-density", action="store_true",
                    help="scale the square with the team (side 1000 sqrt(m/5) m), so that an "
                         "m-UAV instance has the paper's density of UAVs and fires (e.g. 10x50)")
    ap.add_argument("--max-fires", type=int, default=None,
                    help="override the per-backend size cap (DEFAULT_MAX_FIRES)")
    ap.add_argument("--out", default=str(Path(__file__).parent / "results" / "exact_scaling.jsonl"))
    args = ap.parse_args()
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    machine = f"{platform.machine()} {os.cpu_count()} cores, {platform.python_version()}"
    print(f"# exact_scaling: runs={args.runs} limit={args.limit}s teams={','.join(args.teams)} "
          f"spread_rate={generators.PAPER_SPREAD_RATE} machine: {machine}; "
          f"load average at start {os.getloadavg()[0]:.2f}")
    print(f"{'backend':10} {'size':6} {'proven':>7} {'median_s':>9} {'median_gap':>11} {'counts':>10}")
    rows = []
    with open(args.out, "a") as fh:
        for size, team in ((sz, t) for sz in args.sizes for t in args.teams):
            m, n = (int(x) for x in size.split("x"))
            side = 1000.0 * math.sqrt(m / 5.0) if args.paper_density else 1000.0
            insts = [generators.paper(n, team=team, n_uavs=m, run=r, width=side, height=side)
                     for r in range(args.runs)]
            best: dict[int, dict] = {}
            for backend in args.backends:
                if n > (DEFAULT_MAX_FIRES[backend] if args.max_fires is None else args.max_fires):
                    continue
                fn = registry.get(backend)
                times, gaps, proven, counts, valid = [], [], 0, [], 0
                loads = []
                for r, inst in enumerate(insts):
                    load0 = os.getloadavg()[0]
                    t = time.perf_counter()
                    res = fn(inst, time_limit=args.limit)
                    wall = time.perf_counter() - t
                    loads.append(load0)
                    ok = str(res.status) == "optimal"
                    proven += ok
                    times.append(wall)
                    g = _gap(res)
                    gaps.append(g)
                    counts.append(f"{res.figures['mitigated']}/{res.bound['mitigated']}")
                    # the plan re-scored by the evaluator, every fire served at most once
                    served = [k for route in res.plan.routes for k in route]
                    ok_plan = (evaluate(inst, res.plan).figures() == res.figures
                               and len(served) == len(set(served)))
                    valid += ok_plan
                    rec = {"backend": backend, "size": size, "team": team, "run": r,
                           "status": str(res.status), "load_before": load0,
                           "load_after": os.getloadavg()[0],
                           "wall_s": wall, "mitigated": res.figures["mitigated"],
                           "area": res.figures["area"], "bound": res.bound, "gap": g,
                           "limit": args.limit, "machine": machine, "info_mode": res.info.get("mode"),
                           "valid_plan": ok_plan}
                    fh.write(json.dumps(rec, default=float) + "\n")
                    fh.flush()
                    b = best.setdefault(r, {"key": (1, math.inf), "bound": None})
                    key = (-res.figures["mitigated"], res.figures["area"])
                    if key < b["key"]:
                        b["key"] = key
                    if res.bound["count_proven"] and (b["bound"] is None or
                                                      res.bound["area"] > b["bound"][1]):
                        b["bound"] = (res.bound["mitigated"], res.bound["area"])
                finite = [g for g in gaps if math.isfinite(g)]
                mg = statistics.median(finite) if finite else math.nan
                line = (f"{backend:10} {size:6} {proven:>3}/{len(insts):<3} "
                        f"{statistics.median(times):>9.2f} {mg:>11.2e} {','.join(counts):>10}"
                        f"  {team} valid {valid}/{len(insts)} times {','.join(f'{x:.1f}' for x in times)}"
                        f" load {min(loads):.1f}-{max(loads):.1f}")
                print(line, flush=True)
                rows.append(line)
            if size == args.sizes[-1] and m * n >= 100:
                name = "creds" if registry.available("creds") else "edf"
                fn = registry.get(name)
                for r, inst in enumerate(insts):
                    res = fn(inst)
                    b = best.get(r)
                    if b is None or b["bound"] is None:
                        print(f"# {name} run {r}: {res.figures['mitigated']} fires, no proven bound")
                        continue
                    cnt_gap = b["bound"][0] - res.figures["mitigated"]
                    rel = (res.figures["area"] - b["bound"][1]) / b["bound"][1] if cnt_gap == 0 else math.nan
                    print(f"# {name} vs bound, {size} run {r}: {name} {res.figures['mitigated']} fires "
                          f"area {res.figures['area']:.1f}; exact incumbent {-b['key'][0]} fires area "
                          f"{b['key'][1]:.1f}; bound {b['bound'][0]} fires area >= {b['bound'][1]:.1f}; "
                          f"{name} gap to bound: count {cnt_gap}, area {rel:.1%}")


if __name__ == "__main__":
    main()
