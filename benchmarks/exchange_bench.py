"""creds-exchange against the proven optima of ``lib:bench``: fires at the optimum's count, area gap.

For every instance of ``lib:bench`` (the JSON files listed in ``index.csv`` of
``--dir``) whose optimum is proven in the results store ``--db`` (a run of
``routes`` with status ``optimal``, matched by the instance's content hash;
the store is opened read-only), the method (default ``creds-exchange``, with
its default options or ``--option KEY=VALUE``) is run once through the
registry (full observability, complete graph, ``objective="area"``) and its
plan re-scored by the evaluator (:func:`instances.evaluate`). Printed, per
size, per axis of ``index.csv`` (team, layout, ignition, spread) and overall:

* ``at opt``: instances where the plan mitigates as many fires as the
  optimum (share of all proven instances);
* ``gap %``: mean of ``(area - optimum) / optimum``
  (:func:`instances.objectives.rel_gap`) over the instances whose optimum
  mitigates every fire, computed over the runs that also mitigate every fire
  (``n``); ``miss``: those of them where the plan misses a fire;
* runtime: median and max of the method's ``runtime_s`` (one run per instance,
  after one warm-up run on the first instance).

Run::

    .venv/bin/python benchmarks/exchange_bench.py --db bench.db
    .venv/bin/python benchmarks/exchange_bench.py --db bench.db --every 4 --option pair_exact=12
    .venv/bin/python benchmarks/exchange_bench.py --db bench.db --out benchmarks/results/exchange_bench.txt

The figures but the times are deterministic; the machine, its load average
and the run count are printed with them.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import sqlite3
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

#: The axes of ``index.csv`` the figures are broken down by.
AXES = ("team", "layout", "ignition", "spread")


def _value(text: str) -> Any:
    for conv in (int, float):
        try:
            return conv(text)
        except ValueError:
            pass
    return text


def optima(db: str) -> dict[str, tuple[int, float]]:
    """The proven optimum (mitigated, area) per instance hash of the store ``db`` (read-only)."""
    con = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    try:
        rows = con.execute("SELECT instance_hash, mitigated, area FROM runs "
                           "WHERE method = 'routes' AND status = 'optimal' "
                           "AND mitigated IS NOT NULL AND area IS NOT NULL").fetchall()
    finally:
        con.close()
    best: dict[str, tuple[int, float]] = {}
    for h, mit, area in rows:
        cur = best.get(h)
        if cur is None or (-int(mit), float(area)) < (-cur[0], cur[1]):
            best[h] = (int(mit), float(area))
    return best


def summarise(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Counts, share at the optimum's count, the gap over the all-mitigated optima, runtimes."""
    n = len(rows)
    at = sum(1 for r in rows if r["mitigated"] >= r["opt_mitigated"])
    full = [r for r in rows if r["opt_mitigated"] == r["n_fires"]]
    gaps = [r["gap"] for r in full if r["mitigated"] == r["n_fires"]]
    times = [r["runtime_s"] for r in rows]
    return {"n": n, "at_opt": at, "share": 100.0 * at / n if n else 0.0,
            "full": len(full), "miss": len(full) - len(gaps),
            "gap_mean": statistics.mean(gaps) if gaps else float("nan"),
            "gap_max": max(gaps) if gaps else float("nan"), "gap_n": len(gaps),
            "t_median": statistics.median(times) if times else float("nan"),
            "t_max": max(times) if times else float("nan")}


def table(title: str, groups: dict[str, list[dict[str, Any]]], emit: Callable[[str], None]) -> None:
    """One markdown table of :func:`summarise` per group."""
    emit(f"\n| {title} | proven | at opt | share % | all-fire optima | miss | gap % mean "
         "| gap % max | median s | max s |")
    emit("|---|---|---|---|---|---|---|---|---|---|")
    for key, rs in groups.items():
        s = summarise(rs)
        emit(f"| {key} | {s['n']} | {s['at_opt']} | {s['share']:.1f} | {s['full']} | {s['miss']} "
             f"| {s['gap_mean']:.3f} | {s['gap_max']:.2f} | {s['t_median']:.3f} "
             f"| {s['t_max']:.3f} |")


def main(argv: list[str] | None = None) -> int:
    """Run the method on the proven instances and print the tables."""
    from analysis import registry
    from analysis.paper import machine
    from instances import evaluate, objectives, read_instance

    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("--db", required=True, help="results store holding the proven optima")
    ap.add_argument("--dir", default=str(ROOT / "instances" / "library" / "bench"),
                    help="folder of the lib:bench instances and their index.csv")
    ap.add_argument("--method", default="creds-exchange")
    ap.add_argument("--option", action="append", default=[], metavar="KEY=VALUE",
                    help="option for the method (repeatable), e.g. pair_exact=12")
    ap.add_argument("--sizes", default=None, help="only these sizes, e.g. 5x30,10x50")
    ap.add_argument("--every", type=int, default=1,
                    help="every N-th proven instance in index order (a fixed subset)")
    ap.add_argument("--out", default=None, help="also write the output to this file")
    ap.add_argument("--json", default=None, help="write the per-instance rows here")
    args = ap.parse_args(argv)
    opts: dict[str, Any] = {}
    for kv in args.option:
        if "=" not in kv:
            raise SystemExit(f"--option needs KEY=VALUE, got {kv!r}")
        k, v = kv.split("=", 1)
        opts[k] = _value(v)
    if args.every < 1:
        raise SystemExit("--every must be at least 1")
    folder = Path(args.dir)
    index = folder / "index.csv"
    if not index.is_file():
        raise SystemExit(f"no index.csv in {folder}")
    if not Path(args.db).is_file():
        raise SystemExit(f"no results store {args.db}")
    sizes = {s.strip() for s in args.sizes.split(",")} if args.sizes else None
    best = optima(args.db)
    with index.open(newline="") as fh:
        entries = [e for e in csv.DictReader(fh) if e["hash"] in best
                   and (sizes is None or f"{e['n_uavs']}x{e['n_fires']}" in sizes)]
    entries = entries[::args.every]
    if not entries:
        raise SystemExit("no proven instance matches")
    lines: list[str] = []

    def emit(text: str = "") -> None:
        print(text, flush=True)
        lines.append(text)

    solve = registry.get(args.method)
    load = os.getloadavg()
    emit(f"machine: {machine()}, cpu count {os.cpu_count()}")
    emit(f"load average at start: {load[0]:.2f} / {load[1]:.2f} / {load[2]:.2f}")
    emit(f"method {args.method}, options {opts or 'default'}; proven instances {len(entries)} "
         f"(every {args.every}), one run each")
    started = time.perf_counter()
    rows: list[dict[str, Any]] = []
    for e in entries:
        inst = read_instance(folder / e["file"])
        if inst.content_hash != e["hash"]:
            raise SystemExit(f"{e['name']}: content hash differs from index.csv")
        if not rows:
            solve(inst, **opts)  # warm-up: kernels compiled and loaded
        res = solve(inst, **opts)
        ev = evaluate(inst, res.plan)  # re-scored: the planner's own figures are not used
        om, oa = best[e["hash"]]
        rows.append({"name": e["name"], "size": f"{e['n_uavs']}x{e['n_fires']}",
                     **{a: e[a] for a in AXES}, "n_fires": inst.n_fires,
                     "mitigated": int(ev.mitigated), "area": float(ev.area),
                     "opt_mitigated": om, "opt_area": oa,
                     "gap": 100.0 * objectives.rel_gap(float(ev.area), oa),
                     "runtime_s": float(res.runtime_s)})
    wall = time.perf_counter() - started
    by_size: dict[str, list[dict[str, Any]]] = {}
    for r in sorted(rows, key=lambda r: tuple(map(int, r["size"].split("x")))):
        by_size.setdefault(r["size"], []).append(r)
    table("size", by_size, emit)
    for a in AXES:
        groups: dict[str, list[dict[str, Any]]] = {}
        for r in rows:
            groups.setdefault(r[a], []).append(r)
        table(a, dict(sorted(groups.items())), emit)
    table("overall", {"all": rows}, emit)
    s = summarise(rows)
    emit(f"\noverall: {s['at_opt']} / {s['n']} at the optimum's count ({s['share']:.1f} %); "
         f"gap {s['gap_mean']:.3f} % mean over {s['gap_n']} of {s['full']} all-fire optima "
         f"({s['miss']} miss fires); runtime median {s['t_median']:.3f} s, "
         f"max {s['t_max']:.3f} s; {len(rows)} runs, {wall:.0f} s wall")
    below = [r["name"] for r in rows if r["mitigated"] < r["opt_mitigated"]]
    emit(f"below the optimum's count: {', '.join(below) or 'none'}")
    end = os.getloadavg()
    emit(f"load average at end: {end[0]:.2f} / {end[1]:.2f} / {end[2]:.2f}")
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text("\n".join(lines) + "\n")
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps({"rows": rows, "options": opts,
                                               "load_start": load, "load_end": end}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
