"""Wall time of the full ``creds paper`` study, run as the command runs it.

The study's missions are those of :func:`analysis.paper.grid` (the command's
grid: the main tables at ``--runs`` runs per case, FO and PO with the paper's
per-UAV ``D_i``, for the paper's two methods, creds-exchange and the CBBA
peer; PO with range-limited sharing, the DPMC ablations and the robustness
study at ``runs // 2``; the spread-rate sweep on three fire-centre sets at
``3 runs // 10`` per set; the scalability figure at ``--scal-runs``). They
are run by :func:`analysis.campaign.run_campaign` into a fresh results store
with ``--processes`` local workers, exactly as ``creds paper --jobs N`` runs
them (the exact ceiling, ``--exact``, is not part of it). The target is the
whole study at 100 runs per case in at most 5 minutes on a 2-core machine.

Reported: the wall clock, missions per second, and per part of the grid the
missions and their summed runtime (measured inside the workers; the CPU-bound
share of each part), and the load average at the end.

Run::

    .venv/bin/python benchmarks/mission_speed.py              # runs 10 (a tenth)
    .venv/bin/python benchmarks/mission_speed.py --runs 100   # the full study

The machine is shared and noisy: rerun and compare.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import re
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

#: Runs per point of the scalability figure in the recorded study command (docs/paper.md).
SCAL_RUNS = 20


def _part(group: str) -> str:
    for pat, name in ((r"-POR-\d+$", "range-limited PO"), (r"-POG-\d+$", "shared PO"),
                      (r"^abl-", "ablation"),
                      (r"^sweep-", "sweep"), (r"^belief-", "robustness"), (r"^scal-", "scalability"),
                      (r"-PO-\d+$", "main PO (D_i)"), (r"-FO-\d+$", "main FO")):
        if re.search(pat, group):
            return name
    return "other"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=10, help="runs per case (100 = the full study)")
    ap.add_argument("--scal-runs", type=int, default=None,
                    help=f"runs per scalability point [default: {SCAL_RUNS} x runs / 100]")
    ap.add_argument("--processes", type=int, default=2, help="worker processes")
    ap.add_argument("--json", dest="json_out", default=None, help="write the summary here")
    args = ap.parse_args(argv)
    from analysis.campaign import run_campaign
    from analysis.paper import grid
    from analysis.store import ResultsStore

    scal = max(SCAL_RUNS * args.runs // 100, 1) if args.scal_runs is None else args.scal_runs
    tasks, counts = grid(args.runs, scal)
    with tempfile.TemporaryDirectory(prefix="mission_speed_") as tmp:
        db = Path(tmp) / "study.db"
        with ResultsStore(db) as st:
            t0 = time.perf_counter()
            s = run_campaign(tasks, st, jobs=args.processes, progress=False)
            wall = time.perf_counter() - t0
            df = st.dataframe()
    parts: dict[str, list[float]] = defaultdict(list)
    for g, rt in zip(df["instance_group"], df["runtime_s"], strict=True):
        parts[_part(str(g))].append(float(rt or 0.0))
    print(f"machine: {platform.node()} {os.cpu_count()} cores, python {platform.python_version()}; "
          f"{args.processes} processes")
    print(f"grid: {json.dumps(counts, sort_keys=True)}; {len(tasks)} missions, {s.failed} failed")
    print(f"{len(tasks)} missions in {wall:.1f} s: {len(tasks) / wall:.1f} missions/s "
          f"(target at --runs 100: <= 300 s)")
    print(f"{'part':18} {'missions':>8} {'sum runtime s':>14} {'mean ms':>8}")
    for name, rts in sorted(parts.items(), key=lambda kv: -sum(kv[1])):
        print(f"{name:18} {len(rts):8d} {sum(rts):14.1f} {1000 * sum(rts) / len(rts):8.1f}")
    total = sum(sum(v) for v in parts.values())
    print(f"sum of mission runtimes {total:.1f} s (CPU-bound estimate on {args.processes} free "
          f"cores: {total / args.processes:.0f} s)")
    try:
        print(f"load average at the end: {os.getloadavg()[0]:.2f}")
    except OSError:
        pass
    if args.json_out:
        with open(args.json_out, "w", encoding="utf-8") as fh:
            json.dump({"wall_s": wall, "missions": len(tasks), "grid": counts,
                       "processes": args.processes,
                       "parts": {k: {"missions": len(v), "runtime_s": sum(v)} for k, v in parts.items()}},
                      fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
