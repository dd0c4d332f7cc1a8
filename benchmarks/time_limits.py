"""Whole-call overrun of the exact methods past their time limit.

Every registered exact method must return within ``limit + max(1 s, 5 %)`` of
its time limit, for the whole call: the heuristic start plans, model building,
solver set-up and the solve (``analysis.runner``). This script calls each
method through the registry, exactly as ``creds solve`` does, on paper-preset
instances (``instances.generators.paper(n, n_uavs=m, run=r)``, spread
``PAPER_SPREAD_RATE``) and measures the wall time of the call.

With ``--cli`` each call is instead a whole ``creds solve FILE --method M
--time-limit L --json`` process (start-up, reading the instance and printing
included), timed from outside.

For each method, size and limit it prints the runs, the largest overrun
``wall - limit`` and the allowance, how many runs were within it, and the
statuses; every run goes to the JSON file with the machine, the load average
before and after it, and how the watchdog ended it (``info["runner"]``).

Run::

    .venv/bin/python benchmarks/time_limits.py                 # 3 methods x 3 sizes x 3 limits x 3 runs
    .venv/bin/python benchmarks/time_limits.py --limits 2 --sizes 2x8 --runs 1
    .venv/bin/python benchmarks/time_limits.py --cli --runs 1 --limits 2 5 \
        --out benchmarks/results/time_limits_cli.json
    .venv/bin/python benchmarks/time_limits.py --table benchmarks/results/time_limits.json

The default plan takes about ``3 * 3 * 3 * (2 + 5 + 20)`` s, 12 minutes.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from analysis import registry
from analysis.paper import machine
from analysis.runner import overrun_allowance
from instances import generators, write_instance

METHODS = ["routes", "cpsat", "milp"]
SIZES = ["2x8", "4x16", "5x25"]
LIMITS = [2.0, 5.0, 20.0]


def _load() -> list[float]:
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except OSError:  # pragma: no cover - not on this platform
        return []


def markdown(doc: dict[str, Any]) -> str:
    """Per size and limit (rows) and method (columns): the largest overrun and the outcomes."""
    cells = {(c["method"], c["size"], c["limit"]): c for c in doc["summary"]}
    methods = list(dict.fromkeys(c["method"] for c in doc["summary"]))
    keys = list(dict.fromkeys((c["size"], c["limit"]) for c in doc["summary"]))
    lines = ["| size | limit | allowance | " + " | ".join(methods) + " |",
             "|---|---|---|" + "---|" * len(methods)]
    for size, lim in keys:
        row = []
        for m in methods:
            c = cells.get((m, size, lim))
            runs = [r for r in doc["rows"] if (r["method"], r["size"], r["limit"]) == (m, size, lim)]
            killed = sum(str(r.get("watchdog", "")).startswith("killed") for r in runs)
            proven = sum(r["status"] == "optimal" for r in runs)
            row.append("" if c is None else
                       f"{c['max_overrun_s']:+.2f} ({c['within']}/{c['runs']}; "
                       f"{proven} opt, {killed} killed)")
        allow = max(1.0, 0.05 * lim)
        lines.append(f"| {size} | {lim:g} s | {allow:g} s | " + " | ".join(row) + " |")
    loads = [r["load_before"][0] for r in doc["rows"] if r.get("load_before")]
    lines.append("")
    lines.append(f"Largest overrun `wall - limit` in s (calls within `limit + max(1 s, 5 %)` / runs; "
                 "runs proven optimal, runs killed by the watchdog); "
                 f"{doc['within']}/{doc['calls']} calls within; mode {doc.get('mode', 'registry')}; "
                 f"{doc['machine']}; {doc['runs']} runs per cell; 1-min load average "
                 f"{min(loads):.2f}-{max(loads):.2f} over the runs; finished {doc['finished_at']}.")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--methods", nargs="*", default=METHODS)
    ap.add_argument("--sizes", nargs="*", default=SIZES, help="UAVs x fires, e.g. 4x16")
    ap.add_argument("--limits", nargs="*", type=float, default=LIMITS)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--cli", action="store_true",
                    help="time whole `creds solve` processes instead of registry calls")
    ap.add_argument("--out", default=str(Path(__file__).parent / "results" / "time_limits.json"))
    ap.add_argument("--table", metavar="JSON", default=None,
                    help="print the Markdown table of a results file (docs/exact.md) and exit")
    args = ap.parse_args()
    if args.table:
        print(markdown(json.loads(Path(args.table).read_text())))
        return
    tmpdir = Path(tempfile.mkdtemp(prefix="time_limits_"))
    creds_cmd = [sys.executable, "-c", "from analysis.cli import run; run()"]
    started = time.time()
    load0 = _load()
    what = "whole `creds solve` processes" if args.cli else "registry calls (in process)"
    print(f"# time_limits: {what}; machine {machine()}; runs {args.runs} per cell; "
          f"load average at start {load0}", flush=True)
    print(f"{'method':8} {'size':5} {'limit':>6} {'runs':>4} {'max over':>9} {'allow':>6} "
          f"{'within':>6}  statuses / watchdog", flush=True)
    rows: list[dict[str, Any]] = []
    summary: list[dict[str, Any]] = []
    for size in args.sizes:
        m, n = (int(x) for x in size.split("x"))
        insts = [generators.paper(n, n_uavs=m, run=r) for r in range(args.runs)]
        for method in args.methods:
            fn = registry.get(method)
            for limit in args.limits:
                allow = overrun_allowance(limit)
                cell = []
                for r, inst in enumerate(insts):
                    la = _load()
                    if args.cli:
                        path = tmpdir / f"{size}-{r}.json"
                        if not path.exists():
                            write_instance(inst, path)
                        t = time.perf_counter()
                        proc = subprocess.run(creds_cmd + ["solve", str(path), "--method", method,
                                                           "--time-limit", str(limit), "--json"],
                                              capture_output=True, text=True, check=True)
                        wall = time.perf_counter() - t
                        doc = json.loads(proc.stdout)
                        status, fig, info = doc["status"], doc["objective"], doc.get("info") or {}
                    else:
                        t = time.perf_counter()
                        res = fn(inst, time_limit=limit)
                        wall = time.perf_counter() - t
                        status, fig, info = str(res.status), res.figures, res.info
                    run = dict(info.get("runner") or {})
                    row = {"method": method, "size": size, "run": r, "limit": limit,
                           "wall_s": wall, "overrun_s": wall - limit, "allowance_s": allow,
                           "within": wall <= limit + allow, "status": status,
                           "mitigated": int(fig["mitigated"]),
                           "area": fig["area"],
                           "watchdog": run.get("watchdog"),
                           "heuristics_s": run.get("heuristics_s"),
                           "load_before": la, "load_after": _load()}
                    rows.append(row)
                    cell.append(row)
                worst = max(c["overrun_s"] for c in cell)
                ok = sum(c["within"] for c in cell)
                sts = ",".join(sorted({c["status"] for c in cell}))
                wd = ",".join(sorted({str(c["watchdog"]) for c in cell}))
                summary.append({"method": method, "size": size, "limit": limit, "runs": len(cell),
                                "max_overrun_s": worst, "allowance_s": allow, "within": ok})
                print(f"{method:8} {size:5} {limit:>6.0f} {len(cell):>4} {worst:>+9.2f} "
                      f"{allow:>6.2f} {ok:>3}/{len(cell):<2}  {sts} / {wd}", flush=True)
    load1 = _load()
    total = sum(r["within"] for r in rows)
    print(f"# {total}/{len(rows)} calls within limit + max(1 s, 5 %); load average at end {load1}; "
          f"{time.time() - started:.0f} s in all", flush=True)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    doc = {"script": "benchmarks/time_limits.py", "mode": "cli" if args.cli else "registry",
           "machine": machine(), "runs": args.runs,
           "load_start": load0, "load_end": load1,
           "finished_at": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
           "within": total, "calls": len(rows), "summary": summary, "rows": rows}
    tmp = out.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(doc, indent=1) + "\n")
    tmp.replace(out)
    try:  # no machine paths in the output that goes into the repository
        shown = out.resolve().relative_to(Path(__file__).resolve().parents[1])
    except ValueError:
        shown = Path(out.name)
    print(f"# wrote {shown}")


if __name__ == "__main__":
    main()
