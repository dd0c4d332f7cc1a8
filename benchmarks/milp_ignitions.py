"""Time to proof of ``milp`` on instances with late ignitions: the conformance suite's and larger ones.

Instances: the 12 late-ignition instances of ``tests/exact/test_conformance.py``
(``LATE``: 1-3 UAVs, 4-6 fires, half igniting within 40 s; ``area`` on all,
``sum_start`` on every second, as the suite runs them) and ``--extra`` pop-up
instances of 1 UAV and 8 fires with three late ignitions
(``generators.popup(1, 8, seed, popup_fraction=3/8, horizon=40, ...)``, the
suite's settings otherwise). Each run is one ``milp.solve`` without warm start
or start plans (the backend's own search and proof), ``--limit`` seconds.
Prints per instance the status, wall time and load; with ``--out`` writes JSON lines.

Run::

    .venv/bin/python benchmarks/milp_ignitions.py --limit 60 --extra 4
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

from exact import milp
from instances import generators
from tests.exact.test_conformance import LATE


def _extra(k: int) -> list[tuple[str, object, None]]:
    return [(f"popup-1x8-s{s}", generators.popup(1, 8, s, popup_fraction=3 / 8), None)
            for s in range(k)]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--limit", type=float, default=60.0)
    ap.add_argument("--extra", type=int, default=0, help="1x8 pop-up instances added")
    ap.add_argument("--out", type=Path, default=None)
    a = ap.parse_args()
    runs = [(n, i, m, "area") for n, i, m in LATE]
    runs += [(n, i, m, "sum_start") for n, i, m in LATE[::2]]
    runs += [(n, i, m, "area") for n, i, m in _extra(a.extra)]
    rows = []
    for name, inst, mask, objective in runs:
        load = os.getloadavg()[0]
        t = time.perf_counter()
        res = milp.solve(inst, objective=objective, time_limit=a.limit, observed=mask)
        wall = time.perf_counter() - t
        row = {"instance": name, "objective": objective, "status": str(res.status),
               "wall_s": round(wall, 2), "mitigated": res.figures["mitigated"],
               "figure": res.figures[objective], "load": round(load, 2)}
        rows.append(row)
        print(f"{name:22s} {objective:9s} {row['status']:10s} {wall:7.2f} s  load {load:.2f}",
              flush=True)
    walls = sorted(r["wall_s"] for r in rows)
    print(f"max {walls[-1]:.2f} s, median {walls[len(walls) // 2]:.2f} s, "
          f"proven {sum(r['status'] == 'optimal' for r in rows)}/{len(rows)}")
    if a.out is not None:
        with a.out.open("w") as fh:
            for r in rows:
                fh.write(json.dumps(r) + "\n")


if __name__ == "__main__":
    main()
