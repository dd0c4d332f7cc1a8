"""The FO convergence section (paper Table ``tab_convergence``): convergence rate and mean iterations."""

from __future__ import annotations

import numpy as np
import pandas as pd

from analysis.report import to_markdown

from ..constants import published
from ..frames import cell_base, order, split_group
from ..section import Page, Section


def convergence_figures(g: pd.DataFrame) -> tuple[float, float, float, int]:
    """Convergence rate (%), mean iterations over the converged runs, over all runs, converged runs.

    The definitions of docs/planner.md: CR = share of the runs that report
    convergence and converged within the cap (``converged`` true; deadlock
    removal does not count); I_avg = mean consensus iterations **of the
    converged runs** (a run stopped at the cap is not averaged in; the mean
    over every run is returned as well, as ``creds convergence`` prints
    ``I_all``).
    """
    c = g[["converged", "iterations"]].copy()
    flags = c["converged"].dropna().astype(bool)
    cr = 100.0 * float(flags.mean()) if len(flags) else np.nan
    conv = c[c["converged"].notna() & c["converged"].astype(bool)]["iterations"].dropna()
    every = c["iterations"].dropna()
    return (cr, float(conv.mean()) if len(conv) else np.nan,
            float(every.mean()) if len(every) else np.nan, int(flags.sum()))


def convergence_table(df: pd.DataFrame) -> pd.DataFrame:
    """Per FO cell: convergence rate and mean iterations (:func:`convergence_figures`) beside the paper's."""
    pconv = {(r["team"], r["n_fires"], r["method"]): r for r in published()["convergence"]}
    conv = []
    for (team, obs, n, m), g in split_group(df).groupby(["team", "obs", "nf", "method"], sort=True):
        if obs != "FO":
            continue
        pc = pconv.get((team, int(n), m))
        cr, ia, ia_all, n_conv = convergence_figures(g)
        conv.append(dict(cell_base(team, obs, n, m, g), convergence_ours=cr,
                         convergence_paper=pc["convergence_rate"] if pc else np.nan,
                         convergence_diff=cr - pc["convergence_rate"] if pc else np.nan,
                         converged_runs=n_conv, iterations_ours=ia,
                         iterations_paper=pc["mean_iterations"] if pc else np.nan,
                         iterations_diff=ia - pc["mean_iterations"] if pc else np.nan,
                         iterations_ours_all=ia_all))
    return order(pd.DataFrame(conv))


def write(page: Page) -> list[str]:
    """``paper_convergence.csv`` and its table."""
    cv = page.cached("convergence", convergence_table)
    page.csv(cv, "paper_convergence.csv")
    if not len(cv):
        return []
    c = cv[["team", "n_fires", "method", "runs", "convergence_ours", "convergence_paper",
            "convergence_diff", "converged_runs", "iterations_ours", "iterations_paper",
            "iterations_diff", "iterations_ours_all"]]
    return ["## Convergence under FO — paper Table `tab_convergence`", "",
            "Convergence rate (%) and mean consensus iterations of the initial plan "
            "(FO: one planner call per mission). As in docs/planner.md, "
            "`convergence_ours` is the share of runs converged within the cap (deadlock "
            "removal does not count) and `iterations_ours` the mean over the "
            "`converged_runs` only; `iterations_ours_all` is the mean over every run, "
            "including runs stopped at the cap.", "", to_markdown(c, 2), ""]


SECTION = Section("convergence", write)
