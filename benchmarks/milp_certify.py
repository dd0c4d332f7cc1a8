"""``milp``'s cutoff certificate of the shipped ``lib:paper`` optima: each best plan of ``best.csv`` as the start.

For every chosen member of ``instances/library/paper`` the plan of its
``best_routes`` column (the optimum ``routes`` proved) is the only start plan
of one ``milp.solve(..., cutoff=True)`` call: no heuristics, no warm start, so
the proof is ``milp``'s own (its model, its network, HiGHS). A member is
*certified* when the status is ``optimal`` and the figures equal the shipped
ones (count equal, area within 1e-6 relative); a ``milp`` plan better than the
shipped one would be printed as ``BETTER`` (it would refute the shipped
optimum). Prints per member the status, wall time, bound and load; with
``--out`` writes JSON lines.

Run::

    .venv/bin/python benchmarks/milp_certify.py --sizes 5x15 5x20 --runs 0 1 2 --limit 600
    .venv/bin/python benchmarks/milp_certify.py --sizes 5x25 --teams hetero --runs 0 --flow-arcs 60000
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import time
from pathlib import Path

from exact import milp
from instances import Plan, read_instance

PAPER = Path(__file__).resolve().parents[1] / "instances" / "library" / "paper"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sizes", nargs="*", default=["5x15", "5x20"])
    ap.add_argument("--teams", nargs="*", default=["hetero", "homo"])
    ap.add_argument("--runs", nargs="*", type=int, default=list(range(10)))
    ap.add_argument("--limit", type=float, default=600.0)
    ap.add_argument("--flow-arcs", type=int, default=None,
                    help="milp's option network_flow_arcs (default: its own)")
    ap.add_argument("--out", type=Path, default=None)
    a = ap.parse_args()
    best = {r["name"]: r for r in csv.DictReader((PAPER / "best.csv").open())}
    rows = []
    for size in a.sizes:
        for team in a.teams:
            for run in a.runs:
                name = f"paper-{team}-{size}-set0-run{run}"
                ref = best[name]
                inst = read_instance(PAPER / f"{name}.json")
                ids = json.loads(ref["best_routes"])
                plan = Plan.from_ids(inst, ids)
                load = os.getloadavg()[0]
                t = time.perf_counter()
                opts = {} if a.flow_arcs is None else {"network_flow_arcs": a.flow_arcs}
                res = milp.solve(inst, start_plans=[plan], cutoff=True, time_limit=a.limit, **opts)
                wall = time.perf_counter() - t
                area, mit = float(ref["best_area"]), int(ref["best_mitigated"])
                same = (res.figures["mitigated"] == mit
                        and math.isclose(res.figures["area"], area, rel_tol=1e-6))
                better = (-res.figures["mitigated"], res.figures["area"]) < (-mit, area * (1 - 1e-6))
                verdict = ("BETTER" if better else "certified" if same and str(res.status) == "optimal"
                           else "not certified")
                row = {"instance": name, "status": str(res.status), "verdict": verdict,
                       "wall_s": round(wall, 2), "area": res.figures["area"], "shipped": area,
                       "bound": res.bound["area"] if res.bound else None, "load": round(load, 2)}
                rows.append(row)
                print(f"{name:30s} {verdict:13s} {row['status']:10s} {wall:7.1f} s  "
                      f"bound {row['bound']}  load {load:.2f}", flush=True)
    n = sum(r["verdict"] == "certified" for r in rows)
    print(f"certified {n}/{len(rows)}; limit {a.limit:g} s; "
          f"max {max(r['wall_s'] for r in rows):.1f} s")
    if a.out is not None:
        with a.out.open("w") as fh:
            for r in rows:
                fh.write(json.dumps(r) + "\n")


if __name__ == "__main__":
    main()
