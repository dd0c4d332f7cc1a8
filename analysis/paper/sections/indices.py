"""The mean-performance-indices section (paper Tables ``tab_HOMOresults``, ``tab_HETEROresults``)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from analysis.report import pm, to_markdown

from ..constants import COMM_RANGE, HOP_DT, OBS, RANGE, SHARED, published
from ..frames import cell_base, order, split_group
from ..section import Page, Section

#: The indices of a successful mission: column, the paper's key, the divisor to its unit.
INDICES = (("completion_time", "completion_time_min", 60.0),
           ("quench_time", "quench_time_min", 60.0), ("fer", "fer", 1.0))


def indices_table(df: pd.DataFrame) -> pd.DataFrame:
    """Mean ± std of completion time, quench time (min) and FER of the successful missions per cell, beside the paper's."""
    pidx = {(r["team"], r["observability"], r["n_fires"], r["method"]): r
            for r in published()["mission_indices"]}
    ind = []
    for (team, obs, n, m), g in split_group(df).groupby(["team", "obs", "nf", "method"], sort=True):
        p = pidx.get((team, obs, int(n), m))
        good = g[g["ok"]]
        rec = dict(cell_base(team, obs, n, m, g), successes=len(good))
        for col, key, scale in INDICES:
            vals = good[col].dropna().astype(float) / scale
            mean = float(vals.mean()) if len(vals) else np.nan
            std = float(vals.std(ddof=1)) if len(vals) > 1 else (0.0 if len(vals) else np.nan)
            pv = p[key] if p else None
            name = key.replace("_min", "")
            rec[f"{name}_ours"] = mean
            rec[f"{name}_ours_std"] = std
            rec[f"{name}_paper"] = pv["mean"] if pv else np.nan
            rec[f"{name}_paper_std"] = pv["std"] if pv and pv["std"] is not None else np.nan
            rec[f"{name}_paper_with_failures"] = bool(pv["includes_failures"]) if pv else False
            rec[f"{name}_diff"] = mean - pv["mean"] if pv else np.nan
        ind.append(rec)
    return order(pd.DataFrame(ind))


def fmt_indices(t: pd.DataFrame) -> pd.DataFrame:
    """The indices table as the page shows it (``mean ± std``; ``*``: the paper's mean includes failures)."""
    out = t[["team", "obs", "n_fires", "method", "runs", "successes"]].copy()
    for name, lab, dg in (("completion_time", "completion (min)", 2), ("quench_time", "quench (min)", 2),
                          ("fer", "FER", 2)):
        out[f"{lab} ours"] = [pm(a, b, dg) for a, b in zip(t[f"{name}_ours"], t[f"{name}_ours_std"], strict=True)]
        out[f"{lab} paper"] = [
            (f"{a:.{dg}f}*" if star else pm(a, b, dg))
            for a, b, star in zip(t[f"{name}_paper"], t[f"{name}_paper_std"],
                                  t[f"{name}_paper_with_failures"], strict=True)]
        out[f"{lab} diff"] = [
            "n/c" if star else (f"{d:+.{dg}f}" if d == d else "-")
            for d, star in zip(t[f"{name}_diff"], t[f"{name}_paper_with_failures"], strict=True)]
    return out



def write(page: Page) -> list[str]:
    """``paper_indices.csv`` and the FO/PO table, then the other sharing models'."""
    ind = page.cached("indices", indices_table)
    page.csv(ind, "paper_indices.csv")
    if not len(ind):
        return []
    lines = ["## Mean performance indices — paper Tables `tab_HOMOresults`, `tab_HETEROresults`",
             "", "PO = the paper's `D_i`; the other sharing models (`POR`, `POG`) are at the end.", "",
             to_markdown(fmt_indices(ind[ind["obs"].isin(list(OBS))])), ""]
    por = ind[ind["obs"].isin([RANGE, SHARED])]
    if len(por):
        lines += [f"Range-limited sharing (`POR`, {COMM_RANGE:g} m, hops of {HOP_DT:g} s) and "
                  "complete instant sharing (`POG`):", "", to_markdown(fmt_indices(por)), ""]
    return lines


SECTION = Section("indices", write)
