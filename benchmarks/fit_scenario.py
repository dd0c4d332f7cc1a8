"""Identify the paper's scenario (spread rate x fire layout) on its own published numbers.

The seed gives neither the fires' spread rate nor how its "spatially
clustered" fire centres were drawn. This script fits both on the paper's FO
cells (5 UAVs, 15/20/25 fires, both teams, CREDS and the baseline): success
rate, mean completion time and mean total quench time (the cells whose means
exclude failed missions), on one fire-centre set, and checks the result on
held-out sets; then it runs the paper's PO cells at the identified scenario on
every set and compares them with the paper by a two-sample exact test.

Fit criterion: ``chi2 = sum z^2`` over the comparable figures, with
``z = (ours - paper) / se`` and ``se`` combining our sampling error and the
paper's own (its success out of 100 runs; its mean's standard deviation over
its 100 runs): ``se^2 = var_ours / n_ours + var_paper / 100``. The 95 %
region is every grid point with ``chi2 <= chi2_min + 5.99`` (two fitted
parameters). Held-out error: the same ``chi2`` per figure (``chi2 / k``) and
the RMS success difference (pp) on each held-out set.

Usage::

    python benchmarks/fit_scenario.py --runs 20 --fit-set 0 --held-out 11 12 13 \\
        --po-runs 25 --jobs 2 --out docs/paper_scenario.md

Writes the page; every figure of docs/paper_scenario.md
comes from here. ``--cache FILE`` keeps every mission's row (JSON lines), so
an interrupted or repeated run reuses what is done.
"""

from __future__ import annotations

import argparse
import collections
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

RATES = (0.05, 0.06, 0.07, 0.075, 0.08)
#: (clusters, cluster_std m); ``None`` = centres uniform in the area (the default)
LAYOUTS: tuple[tuple[int, float] | None, ...] = (None, (3, 100.0), (4, 120.0), (5, 150.0),
                                                 (4, 200.0))
TEAMS = ("homogeneous", "heterogeneous")
METHODS = ("creds", "baseline")
FIRES = (15, 20, 25)
DEFAULT = (0.075, None)


def layout_name(layout: tuple[int, float] | None) -> str:
    return "uniform" if layout is None else f"{layout[0]} clusters, sigma {layout[1]:g} m"


def run_one(task: tuple[float, Any, str, str, int, int, int, str]) -> dict[str, Any]:
    rate, layout, team, method, n, set_seed, k, obs = task
    from analysis import registry
    from analysis.paper import method_options
    from creds import mission
    from creds.mission.loss_anatomy import loss_anatomy
    from instances import generators

    kw: dict[str, Any] = {}
    if layout is not None:
        kw = {"clusters": int(layout[0]), "cluster_std": float(layout[1])}
    inst = generators.paper(n, team, run=k, set_seed=set_seed, spread_rate=rate, **kw)
    out = mission.simulate(inst, registry.get(method), obs, k, sharing="none", record_trace=False,
                           planner_options=method_options(method, inst.n_uavs))
    losses = [] if out.success else [r["reason"] for r in loss_anatomy(out, inst)]
    return {"key": _key(task), "success": bool(out.success),
            "completion": float(out.completion_time) / 60.0 if out.success else None,
            "quench": float(out.quench_time) / 60.0 if out.success else None,
            "fer": float(out.fer) if out.success else None, "losses": losses}


def _key(task: tuple[Any, ...]) -> str:
    rate, layout, team, method, n, set_seed, k, obs = task
    return json.dumps([rate, list(layout) if layout else None, team, method, n, set_seed, k, obs])


def run_all(tasks: list[tuple[Any, ...]], jobs: int, cache: Path | None) -> dict[str, dict[str, Any]]:
    done: dict[str, dict[str, Any]] = {}
    if cache is not None and cache.exists():
        for line in cache.read_text(encoding="utf-8").splitlines():
            if line.strip():
                row = json.loads(line)
                done[row["key"]] = row
    todo = [t for t in tasks if _key(t) not in done]
    if todo:
        fh = open(cache, "a", encoding="utf-8") if cache is not None else None
        try:
            with mp.get_context("spawn").Pool(jobs) as pool:
                for row in pool.imap_unordered(run_one, todo, chunksize=16):
                    done[row["key"]] = row
                    if fh is not None:
                        fh.write(json.dumps(row) + "\n")
        finally:
            if fh is not None:
                fh.close()
    return done


def cell_figures(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """One cell's figures (:func:`analysis.paper.cell_figures`, the study's rule) and FER."""
    from analysis.paper import cell_figures as figures

    ok = [r for r in rows if r["success"]]
    out = figures([r["success"] for r in rows], [r["completion"] for r in ok],
                  [r["quench"] for r in ok])
    v = np.array([r["fer"] for r in ok], dtype=float)
    out["fer"] = (float(v.mean()) if v.size else math.nan,
                  float(v.std(ddof=1)) if v.size > 1 else math.nan, int(v.size))
    return out


def zscores(ours: dict[str, Any], paper: dict[str, Any]) -> dict[str, float]:
    """z of each comparable figure of one cell: :func:`analysis.paper.scenario_zscores`."""
    from analysis.paper import scenario_zscores

    return scenario_zscores(ours, paper)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=20, help="FO runs per cell and set")
    ap.add_argument("--fit-set", type=int, default=0)
    ap.add_argument("--held-out", type=int, nargs="+", default=[11, 12, 13])
    ap.add_argument("--po-runs", type=int, default=25, help="PO runs per cell and set")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--cache", type=Path, default=None)
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "paper_scenario.md")
    a = ap.parse_args(argv)
    from analysis.paper import published
    from analysis.stats import holm, two_sample_exact
    from creds.mission.loss_anatomy import REASONS

    t_start = time.perf_counter()
    pub = {(c["team"], c["observability"], int(c["n_fires"]), c["method"]): c
           for c in published()["mission_indices"]}
    cells = [(t, m, n) for t in TEAMS for m in METHODS for n in FIRES]

    def tasks_for(rate: float, layout: Any, sets: list[int], runs: int, obs: str) -> list[Any]:
        return [(rate, layout, t, m, n, s, k, obs) for (t, m, n) in cells for s in sets
                for k in range(runs)]

    # 1. the fit surface on the fit set (FO)
    fit_tasks = [x for r in RATES for lay in LAYOUTS
                 for x in tasks_for(r, lay, [a.fit_set], a.runs, "full")]
    rows = run_all(fit_tasks, a.jobs, a.cache)

    def chi2(rate: float, layout: Any, sets: list[int], runs: int, obs: str = "full",
             tag: str = "FO") -> tuple[float, int, float, dict[Any, dict[str, Any]]]:
        total, k, sq = 0.0, 0, []
        figs = {}
        for (t, m, n) in cells:
            rs = [rows[_key((rate, layout, t, m, n, s, j, obs))] for s in sets for j in range(runs)]
            f = cell_figures(rs)
            figs[(t, m, n)] = f
            z = zscores(f, pub[(t, tag, n, m)])
            total += sum(v * v for v in z.values())
            k += len(z)
            sq.append((f["success"] - pub[(t, tag, n, m)]["success_rate"]) ** 2)
        return total, k, math.sqrt(float(np.mean(sq))), figs

    surface = []
    for r in RATES:
        for lay in LAYOUTS:
            c2, k, rms, _ = chi2(r, lay, [a.fit_set], a.runs)
            surface.append({"rate": r, "layout": lay, "chi2": c2, "k": k, "rms_pp": rms})
    best = min(surface, key=lambda s: s["chi2"])
    region = [s for s in surface if s["chi2"] <= best["chi2"] + 5.99]
    ident = (best["rate"], best["layout"])

    # 2. held out: the identified scenario and the toolkit's previous default, FO
    points = [ident] + ([DEFAULT] if DEFAULT != ident else [])
    ho_tasks = [x for (r, lay) in points for x in tasks_for(r, lay, a.held_out, a.runs, "full")]
    rows.update(run_all(ho_tasks, a.jobs, a.cache))
    held = []
    for (r, lay) in points:
        for s in a.held_out:
            c2, k, rms, _ = chi2(r, lay, [s], a.runs)
            held.append({"rate": r, "layout": lay, "set": s, "chi2_per_figure": c2 / max(k, 1),
                         "rms_pp": rms})

    # 3. PO at the identified scenario (and the default) on every set
    po_sets = [a.fit_set, *a.held_out]
    po_tasks = [x for (r, lay) in points for x in tasks_for(r, lay, po_sets, a.po_runs, "partial")]
    rows.update(run_all(po_tasks, a.jobs, a.cache))
    po = []
    for (r, lay) in points:
        for (t, m, n) in cells:
            per_set = []
            allr: list[dict[str, Any]] = []
            for s in po_sets:
                rs = [rows[_key((r, lay, t, m, n, s, j, "partial"))] for j in range(a.po_runs)]
                per_set.append(100.0 * sum(x["success"] for x in rs) / len(rs))
                allr += rs
            f = cell_figures(allr)
            paper = pub[(t, "PO", n, m)]
            p = two_sample_exact(f["k"], f["n"], int(round(paper["success_rate"])), 100)
            reasons = collections.Counter(x for rr in allr for x in rr["losses"])
            nl = sum(reasons.values())
            po.append({"rate": r, "layout": lay, "team": t, "method": m, "n_fires": n,
                       "runs": f["n"], "success": f["success"],
                       "set_mean": float(np.mean(per_set)), "set_sd": float(np.std(per_set, ddof=1)),
                       "paper": paper["success_rate"], "p": p,
                       "completion": f["completion"][0], "paper_completion":
                           (paper.get("completion_time_min") or {}).get("mean"),
                       **{x: (100.0 * reasons[x] / nl if nl else 0.0) for x in REASONS}})
    for (r, lay) in points:
        idx = [i for i, row in enumerate(po) if row["rate"] == r and row["layout"] == lay]
        for i, q in zip(idx, holm([po[i]["p"] for i in idx]), strict=True):
            po[i]["p_holm"] = q
    wall = time.perf_counter() - t_start
    write_page(a, surface, best, region, held, po, wall, len(rows))
    return 0


def write_page(a: Any, surface: list[dict[str, Any]], best: dict[str, Any],
               region: list[dict[str, Any]], held: list[dict[str, Any]], po: list[dict[str, Any]],
               wall: float, n_rows: int) -> None:
    from creds.mission.loss_anatomy import REASONS

    L: list[str] = ["# The paper's scenario, identified on its own numbers", ""]
    # the recorded command leaves out --cache (where rows are kept to resume; no effect on them)
    args, skip = [], False
    for x in sys.argv[1:]:
        if skip:
            skip = False
            continue
        if x == "--cache":
            skip = True
            continue
        if not x.startswith("--cache="):
            args.append(x)
    L += ["Generated by `python benchmarks/fit_scenario.py " + " ".join(args) + "` "
          f"({n_rows} missions in the cache, {wall:.0f} s wall this invocation, which reran "
          "none of the missions already in the cache; "
          f"{a.jobs} jobs, {platform.machine()} {mp.cpu_count()} CPUs, "
          f"{time.strftime('%Y-%m-%d %H:%M', time.gmtime())} UTC). Method: the module "
          "docstring of the script; PO = the paper's `D_i` (own detections only).", ""]
    L += [f"## Fit surface (FO, centre set {a.fit_set}, {a.runs} runs per cell)", "",
          "`chi2` over the comparable figures of the 12 FO cells (success, and completion and "
          "quench time where the paper's mean excludes failures), each z combining our "
          "sampling error and the paper's (100 runs); `k` figures; RMS of the success "
          "difference in percentage points.", "",
          "| spread rate (m/s) | layout | chi2 | k | chi2 / k | success RMS (pp) |",
          "|---|---|---|---|---|---|"]
    for s in surface:
        mark = " **(best)**" if s is best else (" (95 % region)" if s in region else "")
        L.append(f"| {s['rate']:g} | {layout_name(s['layout'])}{mark} | {s['chi2']:.1f} | "
                 f"{s['k']} | {s['chi2'] / max(s['k'], 1):.2f} | {s['rms_pp']:.1f} |")
    rates = sorted({s["rate"] for s in region})
    lays = sorted({layout_name(s["layout"]) for s in region})
    L += ["", f"* Identified: **{best['rate']:g} m/s, {layout_name(best['layout'])}** "
          f"(chi2 {best['chi2']:.1f} over {best['k']} figures).",
          f"* 95 % region (chi2 <= min + 5.99, the paper's sampling error included): spread "
          f"rate {', '.join(f'{r:g}' for r in rates)} m/s; layouts: {'; '.join(lays)}.", ""]
    L += ["## Held out (FO)", "", "| spread rate | layout | set | chi2 / figure | success RMS (pp) |",
          "|---|---|---|---|---|"]
    for h in held:
        L.append(f"| {h['rate']:g} | {layout_name(h['layout'])} | {h['set']} | "
                 f"{h['chi2_per_figure']:.2f} | {h['rms_pp']:.1f} |")
    L += ["", "A chi2 per figure near 1 is what sampling error alone gives.", ""]
    L += [f"## PO at the identified scenario, every centre set ({a.po_runs} runs per set)", "",
          "Success pooled over the sets, its mean and standard deviation across sets, the "
          "paper's, the two-sided Fisher exact test against the paper's 100 runs and its Holm "
          "adjustment over the 12 cells of one scenario; losses: share (%) of the failed "
          "missions' lost fires by reason (`creds.mission.loss_anatomy`).", "",
          "| spread | layout | team | method | fires | runs | success % | sets mean (sd) | "
          "paper % | p | p Holm | completion (min) | paper | "
          + " | ".join(REASONS) + " |",
          "|" + "---|" * (13 + len(REASONS))]
    for r in po:
        pc = "-" if r["paper_completion"] is None else f"{r['paper_completion']:.2f}"
        L.append(f"| {r['rate']:g} | {layout_name(r['layout'])} | {r['team']} | {r['method']} | "
                 f"{r['n_fires']} | {r['runs']} | {r['success']:.0f} | {r['set_mean']:.0f} "
                 f"({r['set_sd']:.0f}) | {r['paper']:.0f} | {r['p']:.3f} | {r['p_holm']:.3f} | "
                 f"{r['completion']:.2f} | {pc} | "
                 + " | ".join(f"{r[x]:.0f}" for x in REASONS) + " |")
    a.out.parent.mkdir(parents=True, exist_ok=True)
    a.out.write_text("\n".join(L) + "\n", encoding="utf-8")
    print(f"wrote {a.out}", file=sys.stderr)


if __name__ == "__main__":
    raise SystemExit(main())
