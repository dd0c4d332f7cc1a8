"""The scenario section: the spread rate and fire layout identified on the paper's own FO figures, held out."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd

from analysis.campaign import Task, make_task
from analysis.report import to_markdown
from instances import generators

from ..constants import FIRES, METHODS, MISSION, PAPER_RUNS, STUDY_SETS, TEAMS, published
from ..frames import centre_sets
from ..section import Page, Section, Study
from ..tasks import paper_options

#: The scenario fit: spread rates x fire layouts of the grid, fitted on
#: the FO cells of centre set 0 (``None`` = centres uniform in the area; else (clusters, sigma m)).
SCENARIO_RATES = (0.05, 0.06, 0.07, 0.075, 0.08)
SCENARIO_LAYOUTS: tuple[tuple[int, float] | None, ...] = (None, (3, 100.0), (4, 120.0),
                                                          (5, 150.0), (4, 200.0))
#: Two fitted parameters: the 95 % region is chi2 <= min + this (chi-square, 2 dof).
CHI2_95_2DOF = 5.991


def layout_tag(layout: tuple[int, float] | None) -> str:
    """``uniform`` or ``c4s120`` (4 clusters of sigma 120 m): the scenario groups' layout."""
    return "uniform" if layout is None else f"c{int(layout[0])}s{float(layout[1]):g}"


def scenario_tasks(runs: int, *, methods: Sequence[str] = METHODS) -> list[Task]:
    """FO missions of the scenario fit; group ``scen-r<rate>-<layout>-<team>-<n_fires>``.

    Every (rate, layout) point of :data:`SCENARIO_RATES` x :data:`SCENARIO_LAYOUTS` but the
    paper preset (0.075 m/s, uniform), whose missions are the main study's own (set 0, the
    same instances and seeds), for the paper's two methods, ``runs`` runs per cell.
    """
    tasks = []
    for rate in SCENARIO_RATES:
        for lay in SCENARIO_LAYOUTS:
            if rate == generators.PAPER_SPREAD_RATE and lay is None:
                continue
            kw: dict[str, Any] = {} if lay is None else {"clusters": lay[0], "cluster_std": lay[1]}
            for team in TEAMS:
                for n in FIRES:
                    for k in range(runs):
                        inst = generators.paper(n, team, run=k, set_seed=0, spread_rate=rate, **kw)
                        for m in methods:
                            tasks.append(make_task(
                                inst, m, kind="mission", seed=k,
                                group=f"scen-r{rate:g}-{layout_tag(lay)}-{team}-{n}",
                                observability="full", options=paper_options(inst.n_uavs),
                                mission=MISSION["FO"]))
    return tasks


def cell_figures(success: Sequence[bool], completion_min: Sequence[float],
                 quench_min: Sequence[float]) -> dict[str, Any]:
    """Success %, runs and (mean, sd, n) of completion and quench time (min) of one cell.

    ``completion_min`` and ``quench_min`` are over the successful missions.
    """
    out: dict[str, Any] = {"n": len(success), "k": int(sum(bool(x) for x in success))}
    out["success"] = 100.0 * out["k"] / out["n"] if out["n"] else math.nan
    for name, vals in (("completion", completion_min), ("quench", quench_min)):
        v = np.asarray(vals, dtype=float)
        out[name] = (float(v.mean()) if v.size else math.nan,
                     float(v.std(ddof=1)) if v.size > 1 else math.nan, int(v.size))
    return out


def scenario_zscores(ours: dict[str, Any], paper: dict[str, Any]) -> dict[str, float]:
    """z of each comparable figure of one cell against the paper's (:func:`cell_figures`).

    Success: the difference of two proportions over its pooled standard error
    (our runs and the paper's 100). Completion and quench time, where the
    paper's mean excludes failed missions and we have 3 successes or more:
    the difference of means over ``sqrt(sd_ours^2 / n_ours + sd_paper^2 / 100)``.
    """
    z: dict[str, float] = {}
    p_ours, p_pub = ours["success"] / 100.0, paper["success_rate"] / 100.0
    pool = (ours["k"] + paper["success_rate"]) / (ours["n"] + PAPER_RUNS)
    var = max(pool * (1 - pool), 0.25 / (ours["n"] + PAPER_RUNS))
    z["success"] = (p_ours - p_pub) / math.sqrt(var / ours["n"] + var / PAPER_RUNS)
    for f, pk in (("completion", "completion_time_min"), ("quench", "quench_time_min")):
        pub = paper.get(pk) or {}
        mean, sd, n = ours[f]
        if pub.get("includes_failures") or pub.get("mean") is None or n < 3:
            continue
        se = math.sqrt(sd ** 2 / n + float(pub["std"]) ** 2 / PAPER_RUNS)
        z[f] = (mean - float(pub["mean"])) / se
    return z


def scenario_fit(df: pd.DataFrame, runs: int) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The fit surface (chi2 per grid point, centre set 0) and the held-out check.

    The preset point's rows are the main study's FO missions of set 0 (runs
    ``< runs``); held out: the main study's FO missions of the other centre
    sets at the preset point, per set. Returns ``(surface, held_out)``.
    """
    pub = {(c["team"], c["observability"], int(c["n_fires"]), c["method"]): c
           for c in published()["mission_indices"]}
    d = df[df["kind"] == "mission"]
    groups = d["instance_group"].astype(str)
    set_of = centre_sets(d)

    def chi2(rows: pd.DataFrame, team: str, n: int, m: str) -> tuple[float, int, float]:
        ok = rows["ok"].astype(bool)
        f = cell_figures(ok.tolist(), (rows.loc[ok, "completion_time"].astype(float) / 60).tolist(),
                         (rows.loc[ok, "quench_time"].astype(float) / 60).tolist())
        z = scenario_zscores(f, pub[(team, "FO", n, m)])
        return sum(v * v for v in z.values()), len(z), f["success"] - pub[(team, "FO", n, m)]["success_rate"]

    surface = []
    for rate in SCENARIO_RATES:
        for lay in SCENARIO_LAYOUTS:
            preset = rate == generators.PAPER_SPREAD_RATE and lay is None
            tot, k, sq, cells = 0.0, 0, [], 0
            for team in TEAMS:
                for n in FIRES:
                    for m in METHODS:
                        if preset:
                            sel = ((groups == f"{team}-FO-{n}") & (d["method"] == m)
                                   & (set_of == "0") & (d["seed"].astype(int) < runs))
                        else:
                            sel = ((groups == f"scen-r{rate:g}-{layout_tag(lay)}-{team}-{n}")
                                   & (d["method"] == m))
                        rows = d[sel]
                        if rows.empty:
                            continue
                        c2, kk, diff = chi2(rows, team, n, m)
                        tot, k, cells = tot + c2, k + kk, cells + 1
                        sq.append(diff * diff)
            if cells:
                surface.append({"spread rate (m/s)": f"{rate:g}", "layout": layout_tag(lay),
                                "chi2": tot, "figures": k, "chi2 per figure": tot / max(k, 1),
                                "success RMS (pp)": math.sqrt(float(np.mean(sq)))})
    surf = pd.DataFrame(surface)
    held = []
    for sset in STUDY_SETS[1:]:
        tot, k, sq = 0.0, 0, []
        for team in TEAMS:
            for n in FIRES:
                for m in METHODS:
                    rows = d[(groups == f"{team}-FO-{n}") & (d["method"] == m) & (set_of == str(sset))]
                    if rows.empty:
                        continue
                    c2, kk, diff = chi2(rows, team, n, m)
                    tot, k = tot + c2, k + kk
                    sq.append(diff * diff)
        if k:
            held.append({"centre set": sset, "spread rate (m/s)": f"{generators.PAPER_SPREAD_RATE:g}",
                         "layout": "uniform", "runs per cell": int(len(rows)),
                         "chi2 per figure": tot / k, "success RMS (pp)": math.sqrt(float(np.mean(sq)))})
    return surf, pd.DataFrame(held)


def write(page: Page) -> list[str]:
    """The scenario identified on the paper's FO figures: ``paper_scenario_fit.csv``, held out
    in ``paper_scenario_heldout.csv``."""
    groups = page.df["instance_group"].astype(str)
    scen = page.df[groups.str.startswith("scen-")]
    if scen.empty:
        return []
    runs = int(scen.groupby(["instance_group", "method"]).size().max())
    surf, held = scenario_fit(page.df, runs)
    if surf.empty:
        return []
    page.csv(surf, "paper_scenario_fit.csv")
    best = surf.loc[surf["chi2"].idxmin()]
    region = surf[surf["chi2"] <= float(best["chi2"]) + CHI2_95_2DOF]
    lines = ["## The scenario, identified on the paper's own numbers", "",
             f"The seed gives neither the spread rate nor how its clustered fire centres were "
             f"drawn. Both are fitted on the paper's FO cells (both teams, 15/20/25 fires, CREDS "
             f"and the baseline) of centre set 0, {runs} runs per cell and grid point: `chi2` "
             "sums the squared z of every comparable figure (success; mean completion and quench "
             "time where the paper's mean excludes failed missions), each z combining our "
             "sampling error and the paper's own (its 100 runs: success out of 100, its standard "
             "deviations; `analysis.paper.scenario_zscores`). Layouts: `uniform` (centres "
             "uniform in the area) or `cKsS` (K Gaussian clusters of sigma S m, "
             "`generators.paper(clusters=, cluster_std=)`). The preset point's missions are the "
             "main study's (set 0).", "", to_markdown(surf, 2), "",
             f"* Identified: **{float(best['spread rate (m/s)']):g} m/s, {best['layout']}** "
             f"(chi2 {float(best['chi2']):.1f} over {int(best['figures'])} figures).",
             "* 95 % region (chi2 within 5.99 of the minimum, two fitted parameters; the paper's "
             "sampling error is in every z): "
             + "; ".join(f"{float(r['spread rate (m/s)']):g} m/s {r['layout']}"
                         for _, r in region.iterrows()) + "."]
    if len(held):
        page.csv(held, "paper_scenario_heldout.csv")
        preset = (float(best["spread rate (m/s)"]) == generators.PAPER_SPREAD_RATE
                  and best["layout"] == "uniform")
        lines += [f"* Held out: the preset ({generators.PAPER_SPREAD_RATE:g} m/s, uniform"
                  + ("; the identified point" if preset else
                     "; **not** the identified point, whose held-out check is not run here")
                  + ") on the main study's other centre sets (FO, the same figures; a chi2 per "
                  "figure of about 1 is what sampling error alone gives):", "",
                  to_markdown(held, 2)]
    return lines + [""]


def sizes(study: Study) -> dict[str, int]:
    """Runs per cell and grid point: ``2 runs // 10``; none away from the paper preset's rate."""
    preset = study.spread_rate is None or study.spread_rate == generators.PAPER_SPREAD_RATE
    return {"scenario": max(2 * study.runs // 10, 1) if preset else 0}


def tasks(study: Study) -> list[Task]:
    """The grid's missions (the fit reads the main study's set-0 FO missions for the preset point)."""
    if not study.counts["scenario"]:
        return []
    return scenario_tasks(study.counts["scenario"], methods=[m for m in study.methods if m in METHODS])


SECTION = Section("scenario", write, tasks, sizes)
