"""Paired statistics of the study: two methods on the same missions (exact McNemar, Wilcoxon), Holm-adjusted."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd

from analysis.stats import holm, mcnemar_exact, mcnemar_paired, wilcoxon_paired

from .frames import RANKS, order, sort_rows, split_group


def paired_table(df: pd.DataFrame, first: str, second: str) -> pd.DataFrame:
    """Per (team, obs, fires): success of two methods on the same missions, exact McNemar.

    Missions are paired by instance hash and mission seed; only missions run
    by both methods count. Empty if either method has no study mission.
    """
    d = split_group(df)
    d = d[d["method"].isin((first, second))]
    if d.empty or set(d["method"]) != {first, second}:
        return pd.DataFrame()
    rows = []
    for (team, obs, n), g in d.groupby(["team", "obs", "nf"], sort=True):
        w = (g.assign(ok=g["success"].astype(bool))
             .pivot_table(index=["instance_hash", "seed"], columns="method", values="ok",
                          aggfunc="last").dropna())
        if w.empty or first not in w.columns or second not in w.columns:
            continue
        a, c2 = w[first].astype(bool), w[second].astype(bool)
        test = mcnemar_exact(int((a & ~c2).sum()), int((~a & c2).sum()))
        rows.append({"team": team, "obs": obs, "n_fires": int(n), "pairs": int(len(w)),
                     f"{first} success %": 100.0 * float(a.mean()),
                     f"{second} success %": 100.0 * float(c2.mean()),
                     "b": test.b, "c": test.c, "p (exact McNemar)": test.p_value})
    return order(pd.DataFrame(rows))


def pairs(a: pd.DataFrame, b: pd.DataFrame, cols: Sequence[str]) -> pd.DataFrame:
    """Missions of ``a`` and ``b`` joined on (instance hash, seed): columns ``<col>_a``, ``<col>_b``."""
    keep = ["instance_hash", "seed", *cols]
    return a[keep].merge(b[keep], on=["instance_hash", "seed"], suffixes=("_a", "_b"))


def paired_row(a: pd.DataFrame, b: pd.DataFrame) -> dict[str, Any]:
    """McNemar on success and Wilcoxon on completion time and FER (both successful) of paired missions."""
    w = pairs(a, b, ("ok", "completion_time", "fer"))
    rec: dict[str, Any] = {"pairs": len(w)}
    if w.empty:
        return rec
    sa, sb = w["ok_a"].astype(bool), w["ok_b"].astype(bool)
    t = mcnemar_paired(sa, sb)
    rec.update({"success a %": 100.0 * float(sa.mean()), "success b %": 100.0 * float(sb.mean()),
                "b (a only)": t.b, "c (b only)": t.c, "p McNemar": t.p_value})
    both = w[sa & sb]
    ct = wilcoxon_paired(both["completion_time_a"].astype(float) / 60.0,
                         both["completion_time_b"].astype(float) / 60.0)
    fe = wilcoxon_paired(both["fer_a"].astype(float), both["fer_b"].astype(float))
    rec.update({"both ok": ct.n, "completion a-b median (min)": ct.median_diff,
                "p completion (Wilcoxon)": ct.p_value, "FER a-b median": fe.median_diff,
                "p FER (Wilcoxon)": fe.p_value})
    return rec


def paired_stats(df: pd.DataFrame, ref: str = "creds") -> pd.DataFrame:
    """Every study method against ``ref`` on the same missions, per (obs, team, fires).

    ``a`` = the other method, ``b`` = ``ref``; exact McNemar on success (``b
    (a only)``, ``c (b only)``: discordant pairs) and Wilcoxon signed-rank on
    completion time and FER over the pairs where both succeeded (median of
    the paired difference a - b).
    """
    d = split_group(df)
    rows = []
    for (team, obs, n), g in d.groupby(["team", "obs", "nf"], sort=True):
        r = g[g["method"] == ref]
        if r.empty:
            continue
        for m in sorted(set(g["method"]) - {ref}):
            rows.append({"obs": obs, "team": team, "n_fires": int(n), "a": m, "b": ref,
                         **paired_row(g[g["method"] == m], r)})
    out = pd.DataFrame(rows)
    if out.empty:
        return out
    # Holm's adjustment over the cells of one method and test (the family the page reads)
    for col in ("p McNemar", "p completion (Wilcoxon)", "p FER (Wilcoxon)"):
        if col in out:
            adj = pd.Series(np.nan, index=out.index)
            for _, g in out.groupby("a"):
                adj.loc[g.index] = holm(g[col].astype(float).tolist())
            out[f"{col} Holm"] = adj
    return sort_rows(out, ["obs", "a", "team", "n_fires"], {"obs": RANKS["obs"]})
