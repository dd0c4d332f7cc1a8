"""Readings of the paper's partial observability, measured on its PO cells over several centre sets.

The seed states what a UAV knows (its own detections, ``D_i``) and when the
team replans (on a new observation), but not what a replan may do to the
fires already planned. This script runs the paper's PO cells (5 UAVs, 15-25
fires, both teams, CREDS and the baseline) under each reading of
:data:`READINGS` on several fire-centre sets, and prints per reading and
cell: the success rate, the two-sided Fisher test against the paper's 100
runs (Holm-adjusted over the cells of the reading) and the loss anatomy
(:mod:`creds.mission.loss_anatomy`) of the failed missions.

Readings
--------
``di``
    The toolkit's default (``creds paper``'s PO): own detections only; on
    every new detection the whole team replans all the fires it knows from
    scratch, and a replan may leave out a fire planned before.
``keep``
    As ``di``, but a replan never loses a fire the current plan would
    mitigate: when the planner's new plan mitigates fewer of the known fires
    than the current plan with the new fires inserted where they fit
    (cheapest feasible insertion, by a UAV that knows them), the latter is
    flown. A commitment rule, not stated by the seed.
``bids``
    Own detections, and every fire some UAV has bid on (``sharing="bids"``):
    the consensus messages carry the winning bids, so a fire on any UAV's
    route is known to the whole team from that replan on.
``graph``
    Every detection reaches the whole team at once (``sharing="graph"``):
    an upper reference for what sharing knowledge could give.

Usage::

    python benchmarks/po_readings.py --runs 40 --sets 0 11 12 13 --jobs 2 [--fires 25]

Prints one table; ``--csv FILE`` also writes it. Every figure in docs/paper.md's
"Partial observability: readings" section comes from this script.
"""

from __future__ import annotations

import argparse
import collections
import csv
import json
import math
import multiprocessing as mp
import platform
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

READINGS = ("di", "keep", "bids", "graph")
METHODS = ("creds", "baseline")
TEAMS = ("homogeneous", "heterogeneous")


class KeepPlanner:
    """A planner wrapper for the ``keep`` reading (see the module docstring)."""

    def __init__(self, fn: Any) -> None:
        self.fn = fn
        self.prev: tuple[tuple[int, ...], ...] | None = None
        self.__name__ = getattr(fn, "__name__", "keep")
        self.kept = 0

    def __call__(self, instance: Any, **kw: Any) -> Any:
        import dataclasses

        from instances import Plan, evaluate

        res = self.fn(instance, **kw)
        state, observed = kw.get("state"), kw.get("observed")
        if self.prev is None or state is None or observed is None:
            self.prev = res.plan.routes
            return res
        done = set(state.done)
        routes = []
        for i, r in enumerate(self.prev):
            r = [j for j in r if j not in done and observed[i, j]]
            lk = state.locked[i]
            if lk is not None:
                r = [lk] + [j for j in r if j != lk]
            elif r and r[0] in done:
                r = r[1:]
            routes.append(r)
        planned = {j for r in routes for j in r}
        new = [j for j in range(instance.n_fires)
               if observed[:, j].any() and j not in planned and j not in done]

        def score(rs: list[list[int]]) -> tuple[int, float]:
            ev = evaluate(instance, Plan(tuple(tuple(r) for r in rs)), state)
            return int(ev.mitigated), -float(ev.area)

        for j in sorted(new, key=lambda j: float(instance.deadlines[:, j].max())):
            best, best_rs = score(routes), None
            for i in range(instance.n_uavs):
                if not observed[i, j]:
                    continue
                lo = 1 if state.locked[i] is not None else 0
                for pos in range(lo, len(routes[i]) + 1):
                    rs = [list(r) for r in routes]
                    rs[i].insert(pos, j)
                    sc = score(rs)
                    if sc > best:
                        best, best_rs = sc, rs
            if best_rs is not None:
                routes = best_rs
        if score(routes)[0] > score([list(r) for r in res.plan.routes])[0]:
            self.kept += 1
            plan = Plan(tuple(tuple(r) for r in routes))
            self.prev = plan.routes
            return dataclasses.replace(res, plan=plan)
        self.prev = res.plan.routes
        return res


def run_one(args: tuple[str, str, str, int, int, int]) -> dict[str, Any]:
    reading, team, method, n_fires, set_seed, k = args
    from analysis import registry
    from analysis.paper import method_options
    from creds import mission
    from creds.mission.loss_anatomy import loss_anatomy
    from instances import generators

    inst = generators.paper(n_fires, team, run=k, set_seed=set_seed,
                            spread_rate=generators.PAPER_SPREAD_RATE)
    fn: Any = registry.get(method)
    if reading == "keep":
        fn = KeepPlanner(fn)
    sharing = reading if reading in ("graph", "bids") else "none"
    out = mission.simulate(inst, fn, "partial", k, sharing=sharing, record_trace=False,
                           planner_options=method_options(method, inst.n_uavs))
    losses = [] if out.success else loss_anatomy(out, inst)
    return {"reading": reading, "team": team, "method": method, "n_fires": n_fires,
            "set": set_seed, "run": k, "success": bool(out.success),
            "reasons": [r["reason"] for r in losses]}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=40)
    ap.add_argument("--sets", type=int, nargs="+", default=[0, 11, 12, 13])
    ap.add_argument("--fires", type=int, nargs="+", default=[25])
    ap.add_argument("--readings", nargs="+", default=list(READINGS), choices=READINGS)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--csv", type=Path, default=None)
    ap.add_argument("--json", type=Path, default=None, help="also write every mission's row")
    a = ap.parse_args(argv)
    from analysis.paper import published
    from analysis.stats import holm, two_sample_exact
    from creds.mission.loss_anatomy import REASONS

    tasks = [(r, t, m, n, s, k) for r in a.readings for t in TEAMS for m in METHODS
             for n in a.fires for s in a.sets for k in range(a.runs)]
    t0 = time.perf_counter()
    with mp.get_context("spawn").Pool(a.jobs) as pool:
        rows = pool.map(run_one, tasks, chunksize=8)
    wall = time.perf_counter() - t0
    pub = published()
    paper_succ = {(c["team"], c["observability"], int(c["n_fires"]), c["method"]):
                  float(c["success_rate"]) for c in pub["mission_indices"]}
    groups: dict[tuple[str, str, str, int], list[dict[str, Any]]] = collections.defaultdict(list)
    for r in rows:
        groups[(r["reading"], r["team"], r["method"], r["n_fires"])].append(r)
    table = []
    for (reading, team, method, n), rs in sorted(groups.items()):
        ok = sum(r["success"] for r in rs)
        per_set = collections.defaultdict(list)
        for r in rs:
            per_set[r["set"]].append(r["success"])
        set_rates = [100.0 * float(np.mean(v)) for _, v in sorted(per_set.items())]
        paper = paper_succ.get((team, "PO", n, method))
        p = (two_sample_exact(ok, len(rs), round(paper), 100) if paper is not None else math.nan)
        reasons = collections.Counter(x for r in rs for x in r["reasons"])
        nl = sum(reasons.values())
        table.append({"reading": reading, "team": team, "method": method, "n_fires": n,
                      "runs": len(rs), "success %": round(100.0 * ok / len(rs), 1),
                      "sets min-max %": f"{min(set_rates):.0f}-{max(set_rates):.0f}",
                      "paper %": paper, "p Fisher": p,
                      **{f"{x} %": round(100.0 * reasons[x] / nl, 0) if nl else 0.0
                         for x in REASONS}})
    for reading in a.readings:
        idx = [i for i, row in enumerate(table) if row["reading"] == reading]
        adj = holm([table[i]["p Fisher"] for i in idx])
        for i, q in zip(idx, adj, strict=True):
            table[i]["p Holm"] = q
    cols = list(table[0])
    print(f"# {len(rows)} missions, sets {a.sets}, {a.runs} runs per set and cell, "
          f"{wall:.0f} s wall on {a.jobs} jobs ({platform.machine()}, "
          f"{mp.cpu_count()} CPUs); losses: % of the failed missions' lost fires")
    print("| " + " | ".join(cols) + " |")
    print("|" + "---|" * len(cols))
    for row in table:
        print("| " + " | ".join(_fmt(row[c]) for c in cols) + " |")
    if a.csv:
        with open(a.csv, "w", newline="", encoding="utf-8") as fh:
            w = csv.DictWriter(fh, fieldnames=cols)
            w.writeheader()
            w.writerows(table)
    if a.json:
        a.json.write_text(json.dumps(rows), encoding="utf-8")
    return 0


def _fmt(x: Any) -> str:
    if isinstance(x, float):
        return "-" if math.isnan(x) else (f"{x:.3f}" if x < 1 else f"{x:.1f}")
    return "-" if x is None else str(x)


if __name__ == "__main__":
    raise SystemExit(main())
