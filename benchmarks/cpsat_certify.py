"""``cpsat`` in cutoff mode certifying ``lib:paper``'s shipped optima: proven, or the bound it reached.

For each named member of ``lib:paper`` the shipped best plan (``best.csv``,
``best_routes``) is handed to ``cpsat`` through the registry as its only start
plan (as ``creds solve`` runs it: under the watchdog) with ``cutoff=True``:
``cpsat`` then tries to prove that no plan saves more fires, nor the same
fires with less area beyond its tolerance. The script prints, per instance,
the status, the time, the certified gap (shipped area - proven bound) /
shipped area and the load average before and after, and a count of the
certified optima.

Run::

    .venv/bin/python benchmarks/cpsat_certify.py --fires 25 --runs 3 --limit 120
    .venv/bin/python benchmarks/cpsat_certify.py --names paper-hetero-5x25-set0-run0

Results are also written as JSON lines (``--out``).
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import platform
import time
from pathlib import Path

from analysis import registry
from instances import Plan, library


def _best() -> dict[str, dict[str, str]]:
    with open(library.ROOT / "paper" / "best.csv", newline="") as f:
        return {row["name"]: row for row in csv.DictReader(f)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--names", nargs="*", default=None, help="lib:paper members (default: --fires/--runs)")
    ap.add_argument("--fires", type=int, default=25)
    ap.add_argument("--runs", type=int, default=3, help="runs 0..RUNS-1 of each team")
    ap.add_argument("--teams", nargs="*", default=["hetero", "homo"])
    ap.add_argument("--limit", type=float, default=120.0)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default=str(Path(__file__).parent / "results" / "cpsat_certify.jsonl"))
    args = ap.parse_args()
    best = _best()
    names = args.names or [f"paper-{t}-5x{args.fires}-set0-run{r}"
                           for t in args.teams for r in range(args.runs)]
    method = registry.get("cpsat")
    print(f"# cpsat cutoff=True, limit {args.limit} s, workers {args.workers}, "
          f"{platform.machine()} {os.cpu_count()} cores")
    certified = 0
    with open(args.out, "a") as out:
        for name in names:
            row = best[name]
            inst = library.load(f"paper/{name}")
            plan = Plan.from_ids(inst, json.loads(row["best_routes"]))
            load0 = os.getloadavg()[0]
            t = time.perf_counter()
            res = method(inst, time_limit=args.limit, start_plans=[plan], cutoff=True,
                         workers=args.workers)
            wall = time.perf_counter() - t
            load1 = os.getloadavg()[0]
            shipped = float(row["best_area"])
            bound = res.bound or {}
            gap = (shipped - float(bound.get("area", float("nan")))) / shipped
            ok = str(res.status) == "optimal"
            certified += ok
            print(f"{name}: {res.status} in {wall:.1f} s, mitigated {res.figures['mitigated']}"
                  f" (bound {bound.get('mitigated')}), area {res.figures['area']:.1f}"
                  f" (shipped {shipped:.1f}), certified gap {gap:.2e}, load {load0:.2f}-{load1:.2f}",
                  flush=True)
            out.write(json.dumps({"name": name, "status": str(res.status), "wall_s": wall,
                                  "limit_s": args.limit, "workers": args.workers,
                                  "area": res.figures["area"], "shipped_area": shipped,
                                  "bound": bound, "gap": gap, "load": [load0, load1]}) + "\n")
    print(f"# certified {certified} of {len(names)}")


if __name__ == "__main__":
    main()
