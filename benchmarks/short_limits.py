"""An exact method at short time limits against the heuristics alone, as a user runs them.

Each call is a fresh ``creds solve INSTANCE --method M --time-limit L --json``
process (the limit counts from the command's start, instance loading
included). For the exact methods the runner's start heuristics are listed with
their fires and seconds (``info.runner.start_plans``), so one sees which ran
and how much of the limit each had.

Run::

    .venv/bin/python benchmarks/short_limits.py                      # scale-50x500-s0, 1/2/5 s
    .venv/bin/python benchmarks/short_limits.py --instance lib:scale/scale-10x100-s0 \\
        --limits 1 2 --methods routes cpsat creds-exchange greedy

Results are also written as JSON to ``benchmarks/results/short_limits.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

CREDS = str(Path(sys.executable).with_name("creds"))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--instance", default="lib:scale/scale-50x500-s0")
    ap.add_argument("--limits", nargs="*", type=float, default=[1.0, 2.0, 5.0])
    ap.add_argument("--methods", nargs="*",
                    default=["routes", "creds-exchange", "greedy", "cbba", "baseline"])
    ap.add_argument("--repeats", type=int, default=3, help="runs of every call (in turn)")
    ap.add_argument("--out", default=str(Path(__file__).parent / "results" / "short_limits.json"))
    args = ap.parse_args()
    print(f"# short_limits: {args.instance}; machine: {platform.machine()} {os.cpu_count()} "
          f"cores, {platform.python_version()}; load average at start {os.getloadavg()[0]:.2f}")
    rows = []
    for rep, limit, method in ((r, L, m) for r in range(args.repeats) for L in args.limits
                               for m in args.methods):
        t = time.perf_counter()
        out = subprocess.run([CREDS, "solve", args.instance, "--method", method,
                              "--time-limit", f"{limit:g}", "--json"],
                             capture_output=True, text=True, check=True)
        wall = time.perf_counter() - t
        doc = json.loads(out.stdout)
        starts = (doc.get("info") or {}).get("runner", {}).get("start_plans", {})
        ran = {h: (v.get("mitigated"), round(v.get("runtime_s", 0.0), 2)) if "mitigated" in v
               else "skipped" for h, v in starts.items()}
        rows.append({"repeat": rep, "limit": limit, "method": method, "mitigated": doc["objective"]["mitigated"],
                     "area": doc["objective"]["area"], "status": doc["status"],
                     "wall_s": wall, "start_plans": ran, "load": os.getloadavg()[0]})
        print(f"run {rep + 1}  {limit:>5g} s  {method:15} {doc['objective']['mitigated']:>4} fires  "
              f"wall {wall:5.2f} s  {doc['status']:10} {ran if ran else ''}", flush=True)
    Path(args.out).write_text(json.dumps({"instance": args.instance, "rows": rows}, indent=1) + "\n")


if __name__ == "__main__":
    main()
