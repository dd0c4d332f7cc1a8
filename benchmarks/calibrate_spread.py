"""Calibrate the default spread rate of the paper preset from Monte-Carlo missions.

The CREDS paper does not state the fire spread rate of its Monte-Carlo study.
For each candidate spread rate this script runs the paper's grid (2 teams x
2 observabilities x 15/20/25 fires x 2 planners, ``--runs`` runs per cell,
instances from :func:`instances.generators.paper` with that spread rate, the
same runs for both planners) as closed-loop missions and compares the success
rates with the paper's Table (success rate comparison of CREDS with the
baseline). The score of a rate is the root-mean-square difference over the
24 cells (in percentage points); the script also reports, per rate, the
paper's qualitative claims at 25 fires:

* CREDS success >= baseline success (each team, each observability);
* heterogeneous >= homogeneous for CREDS (each observability).

Run::

    .venv/bin/python benchmarks/calibrate_spread.py                 # 7 rates x 480 missions
    .venv/bin/python benchmarks/calibrate_spread.py --rates 0.07 --runs 100

``--anatomy 0.075 --runs 100`` tabulates which fires the PO 25-fire
failures lose, and whether they had been detected.

``--held-out DB`` is the sound calibration of ``creds paper``
(:func:`analysis.paper.calibration`): FO missions of the sweep
(:func:`analysis.paper.sweep_tasks`, ``--runs`` per cell and fire-centre set,
sets :data:`analysis.paper.CAL_SETS`) into the results store ``DB``
(resumed), the rate fitted on one set and reported on the others (held out),
with a bootstrap over the runs::

    .venv/bin/python benchmarks/calibrate_spread.py --held-out /tmp/cal.db --runs 20

Results go to ``benchmarks/results/calibrate_spread.json`` (per-mission rows
and the summary); ``docs/calibration.md`` quotes them.
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import multiprocessing as mp
import os
import platform
import sys
import time
from pathlib import Path
from typing import Any

TEAMS = ("homogeneous", "heterogeneous")
OBS = ("full", "partial")
FIRES = (15, 20, 25)
PLANNERS = ("creds", "baseline")

#: The paper's success rates (%), Table "Success rate comparison of CREDS with baseline":
#: PAPER[obs][team][planner] = (15 fires, 20 fires, 25 fires).
PAPER: dict[str, dict[str, dict[str, tuple[int, int, int]]]] = {
    "full": {"homogeneous": {"baseline": (100, 93, 78), "creds": (100, 100, 91)},
             "heterogeneous": {"baseline": (96, 89, 75), "creds": (100, 100, 96)}},
    "partial": {"homogeneous": {"baseline": (100, 100, 66), "creds": (100, 100, 71)},
                "heterogeneous": {"baseline": (100, 100, 67), "creds": (100, 100, 84)}},
}


def _one(job: tuple[float, str, str, int, int, str]) -> dict[str, Any]:
    from creds.mission import simulate
    from instances import generators

    rate, team, obs, n_fires, run, planner = job
    inst = generators.paper(n_fires, team, run, spread_rate=rate)
    res = simulate(inst, planner, obs, seed=run, record_trace=False)
    return {"rate": rate, "team": team, "obs": obs, "n_fires": n_fires, "run": run,
            "planner": planner, "success": bool(res.success),
            "completion_time": None if math.isnan(res.completion_time) else round(res.completion_time, 2),
            "quench_time": round(res.quench_time, 2), "fer": round(res.fer, 4),
            "n_replans": res.n_replans}


def _anatomy_one(job: tuple[float, str, int, str]) -> tuple[str, str, str | None, bool]:
    import numpy as np

    from creds.mission import simulate
    from instances import generators

    rate, team, run, planner = job
    inst = generators.paper(25, team, run, spread_rate=rate)
    res = simulate(inst, planner, "partial", seed=run, record_trace=False)
    if res.success or res.failed_fire is None:
        return team, planner, None, False
    j = inst.fire_index(res.failed_fire)
    return team, planner, res.failed_fire, bool(not np.isfinite(res.fire_detect[j]))


def failure_anatomy(rate: float, runs: int, processes: int) -> None:
    """Print, per team and planner, the PO 25-fire failures: count, most lost fires, undetected."""
    from collections import Counter

    jobs = list(itertools.product([rate], TEAMS, range(runs), PLANNERS))
    ctx = mp.get_context("fork" if sys.platform != "win32" else "spawn")
    with ctx.Pool(processes, initializer=_warm) as pool:
        out = pool.map(_anatomy_one, jobs, chunksize=4)
    print(f"partial observability, 25 fires, spread {rate:g} m/s, {runs} runs per case")
    print("| PO, 25 fires | failures | most lost fires | lost fire never detected |")
    print("|---|---|---|---|")
    for team, planner in itertools.product(TEAMS, PLANNERS):
        lost = [(f, u) for t, p, f, u in out if (t, p) == (team, planner) and f is not None]
        top = ", ".join(f"{f} x{k}" for f, k in Counter(f for f, _ in lost).most_common(3))
        print(f"| {team}, {planner} | {len(lost)} | {top} | {sum(u for _, u in lost)} |")


def _warm(_: int = 0) -> None:
    import creds.mission  # noqa: F401
    import creds.planner  # noqa: F401


def noise_floor(runs: int) -> float:
    """RMS distance (pp) expected from sampling alone if the true rates were the paper's.

    ``sqrt(mean over cells of p (1 - p) / runs)`` with ``p`` the paper's rate: a
    measured RMS near this value matches the paper within Monte-Carlo noise.
    """
    var = [p / 100 * (1 - p / 100) / runs for obs in PAPER.values() for team in obs.values()
           for rates in team.values() for p in rates]
    return 100.0 * math.sqrt(sum(var) / len(var))


def summarise(rows: list[dict[str, Any]], rate: float) -> dict[str, Any]:
    """Success rates per cell, the RMS distance to the paper and the qualitative checks."""
    from analysis.stats import wilson

    cells: dict[str, Any] = {}
    sq = []
    for obs, team, planner in itertools.product(OBS, TEAMS, PLANNERS):
        for k, nf in enumerate(FIRES):
            cell = [r for r in rows if (r["rate"], r["obs"], r["team"], r["planner"], r["n_fires"])
                    == (rate, obs, team, planner, nf)]
            ok = sum(r["success"] for r in cell)
            rate_pct = 100.0 * ok / len(cell)
            paper = PAPER[obs][team][planner][k]
            sq.append((rate_pct - paper) ** 2)
            lo, hi = wilson(ok, len(cell), z=1.96)  # in %, the z of the recorded results
            cells[f"{obs}/{team}/{planner}/{nf}"] = {"success": rate_pct, "paper": paper, "n": len(cell),
                                                    "ci95": [lo, hi]}
    rms = math.sqrt(sum(sq) / len(sq))

    def sr(obs: str, team: str, planner: str, nf: int = 25) -> float:
        return float(cells[f"{obs}/{team}/{planner}/{nf}"]["success"])

    checks = {}
    for obs in OBS:
        for team in TEAMS:
            checks[f"creds>=baseline {obs}/{team}"] = sr(obs, team, "creds") >= sr(obs, team, "baseline")
        checks[f"hetero>=homo creds {obs}"] = sr(obs, "heterogeneous", "creds") >= sr(obs, "homogeneous", "creds")
    return {"rate": rate, "rms_pp": rms, "cells": cells, "checks": checks}


def held_out(db: str, runs: int, processes: int) -> int:
    """Run the sweep into ``db`` and print the held-out calibration."""
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from analysis.campaign import run_campaign
    from analysis.paper import METHODS, calibration, sweep_tasks
    from analysis.report import load, to_markdown
    from analysis.store import ResultsStore

    with ResultsStore(db) as st:
        s = run_campaign(sweep_tasks(runs, methods=METHODS), st, jobs=processes, resume=True,
                         progress=False)
    print(f"{s.done} missions run, {s.skipped} already stored, {s.elapsed_s:.0f} s")
    cal = calibration(load(db))
    lo, hi = cal["boot_range"]
    print(f"fitted on set {cal['fit_set']}: {cal['fit_rate']:g} m/s (bootstrap 5-95%: {lo:g}-{hi:g}); "
          f"best per set: {cal['best']}")
    print(to_markdown(cal["held_out"], 3))
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rates", default="0.04,0.05,0.06,0.07,0.08,0.09,0.10",
                    help="comma-separated candidate spread rates (m/s)")
    ap.add_argument("--runs", type=int, default=20, help="runs per cell")
    ap.add_argument("--processes", type=int, default=2)
    ap.add_argument("--out", default=str(Path(__file__).parent / "results" / "calibrate_spread.json"))
    ap.add_argument("--summarise", metavar="JSON", default=None,
                    help="only re-summarise the rows of an earlier run (its --out file)")
    ap.add_argument("--anatomy", metavar="RATE", type=float, default=None,
                    help="only tabulate which fires are lost under PO with 25 fires at RATE")
    ap.add_argument("--held-out", metavar="DB", default=None,
                    help="fit on one fire-centre set, report on the others (analysis.paper.calibration)")
    args = ap.parse_args(argv)
    if args.held_out:
        return held_out(args.held_out, args.runs, args.processes)
    if args.anatomy is not None:
        failure_anatomy(args.anatomy, args.runs, args.processes)
        return 0
    if args.summarise:
        with open(args.summarise, encoding="utf-8") as fh:
            old = json.load(fh)
        rows, meta = old["rows"], old["meta"]
        rates = sorted({r["rate"] for r in rows})
        wall = meta["wall_s"]
        args.out = args.summarise
    else:
        rates = [float(x) for x in args.rates.split(",") if x]
        jobs = list(itertools.product(rates, TEAMS, OBS, FIRES, range(args.runs), PLANNERS))
        ctx = mp.get_context("fork" if sys.platform != "win32" else "spawn")
        t0 = time.perf_counter()
        with ctx.Pool(args.processes, initializer=_warm) as pool:
            rows = pool.map(_one, jobs, chunksize=4)
        wall = time.perf_counter() - t0
        meta = {"machine": platform.node(), "cores": os.cpu_count(), "processes": args.processes,
                "runs_per_cell": args.runs, "wall_s": wall, "python": platform.python_version()}
    summaries = [summarise(rows, r) for r in rates]
    print(f"machine: {meta['machine']}, {meta['cores']} cores, {meta['processes']} processes; "
          f"{len(rows)} missions in {wall:.0f} s ({meta['runs_per_cell']} runs per cell)")
    head = "| cell (obs / team / planner / fires) | paper | " + " | ".join(f"{r:g}" for r in rates) + " |"
    print(head)
    print("|" + "---|" * (2 + len(rates)))
    for key in summaries[0]["cells"]:
        vals = " | ".join(f"{s['cells'][key]['success']:.0f}" for s in summaries)
        print(f"| {key} | {summaries[0]['cells'][key]['paper']} | {vals} |")
    print("| **RMS distance to the paper (pp)** | | "
          + " | ".join(f"**{s['rms_pp']:.1f}**" for s in summaries) + " |")
    print(f"(sampling-noise floor of the RMS at {meta['runs_per_cell']} runs per cell: "
          f"{noise_floor(int(meta['runs_per_cell'])):.1f} pp)")
    for name in summaries[0]["checks"]:
        print(f"| {name} (25 fires) | yes | "
              + " | ".join("yes" if s["checks"][name] else "NO" for s in summaries) + " |")
    best = min(summaries, key=lambda s: s["rms_pp"])
    print(f"closest to the paper: spread rate {best['rate']:g} m/s (RMS {best['rms_pp']:.1f} pp)")
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with open(out, "w", encoding="utf-8") as fh:
        json.dump({"meta": meta, "summaries": summaries, "rows": rows}, fh, separators=(",", ":"))
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
