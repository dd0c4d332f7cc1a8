"""The calibration section: the spread rate fitted on one fire-centre set of the sweep, checked on the others."""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from analysis.report import to_markdown

from ..constants import METHODS, published
from ..section import Page, Section
from .sweep import sweep_rows

#: The fire-centre set the rate is fitted on (the sweep's others are held out).
CAL_FIT_SET = 11


def calibration(df: pd.DataFrame, *, fit_set: int = CAL_FIT_SET, boot: int = 1000,
                seed: int = 0) -> dict[str, Any]:
    """The spread rate fitted on one fire-centre set and checked on the others (held out).

    The fit minimises the RMS difference (percentage points) between our FO
    success rates and the paper's over the 12 FO cells of the paper's
    success table (2 teams x 3 fire counts x CREDS and the baseline), at the
    sweep's rates. FO only: the PO cells also depend on the search and
    sharing models, which the paper does not state. Uncertainty: a paired
    bootstrap over the Monte-Carlo runs of the fit set (``boot`` resamples of
    the run indices, the same for every cell and rate) gives the distribution
    of the fitted rate, and the best rates of the held-out sets show how the
    fit moves with the fire centres.

    Returns a dict: ``curve`` (set, spread_rate, rms_pp, cells), ``fit_set``,
    ``fit_rate``, ``held_out`` (set, own best rate, RMS at the fitted rate,
    RMS at its own best), ``boot`` (rate, share of resamples), ``boot_range``
    (5 % and 95 % quantiles), ``runs`` per cell; empty without sweep runs.
    """
    sw = sweep_rows(df)
    sw = sw[sw["method"].isin(METHODS)] if len(sw) else sw
    if sw.empty:
        return {}
    pub = {(r["team"], r["n_fires"], r["method"]): float(r["success_rate"])
           for r in published()["mission_indices"] if r["observability"] == "FO"}
    cells = sorted(pub)
    rates = sorted(sw["spread_rate"].unique())
    curve = []
    arrays: dict[int, np.ndarray] = {}
    for s_, g in sw.groupby("set", sort=True):
        runs = sorted(g["seed"].unique())
        arr = np.full((len(rates), len(cells), len(runs)), np.nan)
        kpos = {k: i for i, k in enumerate(runs)}
        for (r, team, n, m), x in g.groupby(["spread_rate", "team", "nf", "method"]):
            ci = cells.index((team, int(n), m)) if (team, int(n), m) in pub else -1
            if ci < 0:
                continue
            for k, ok in zip(x["seed"], x["ok"], strict=True):
                arr[rates.index(r), ci, kpos[k]] = float(ok)
        arrays[int(s_)] = arr
        target = np.array([pub[c] for c in cells])
        ours = 100.0 * np.nanmean(arr, axis=2)
        for ri, r in enumerate(rates):
            ok = np.isfinite(ours[ri])
            rms = float(np.sqrt(np.mean((ours[ri][ok] - target[ok]) ** 2))) if ok.any() else np.nan
            curve.append({"set": int(s_), "spread_rate": float(r), "rms_pp": rms,
                          "cells": int(ok.sum())})
    cv = pd.DataFrame(curve)
    if fit_set not in arrays:
        fit_set = min(arrays)
    best = {s_: float(g.loc[g["rms_pp"].idxmin(), "spread_rate"]) for s_, g in cv.groupby("set")}
    fit_rate = best[fit_set]
    held = []
    for s_ in sorted(arrays):
        if s_ == fit_set:
            continue
        g = cv[cv["set"] == s_].set_index("spread_rate")["rms_pp"]
        held.append({"set": s_, "best rate": best[s_], "RMS at fitted rate (pp)": float(g[fit_rate]),
                     "RMS at own best (pp)": float(g[best[s_]])})
    arr = arrays[fit_set]
    target = np.array([pub[c] for c in cells])
    rng = np.random.default_rng(seed)
    K = arr.shape[2]
    idx = rng.integers(0, K, size=(boot, K))
    means = 100.0 * np.nanmean(arr[:, :, idx], axis=3)  # (R, C, B)
    rms_b = np.sqrt(np.nanmean((means - target[None, :, None]) ** 2, axis=1))  # (R, B)
    pick = np.array(rates)[np.argmin(rms_b, axis=0)]
    shares = pd.Series(pick).value_counts(normalize=True).sort_index()
    return {"curve": cv, "fit_set": fit_set, "fit_rate": fit_rate, "held_out": pd.DataFrame(held),
            "boot": pd.DataFrame({"rate": shares.index.astype(float), "share": shares.values}),
            "boot_range": (float(np.quantile(pick, 0.05)), float(np.quantile(pick, 0.95))),
            "runs": K, "best": best, "boot_n": boot}


def write(page: Page) -> list[str]:
    """``paper_calibration.csv``, the curve's figure and the fit, held out."""
    cal = calibration(page.df)
    if not cal:
        return []
    cv = cal["curve"]
    page.csv(cv, "paper_calibration.csv")

    def draw() -> object:
        import matplotlib.pyplot as plt

        from analysis.plots.plot_calibration import plot_calibration

        fig, ax = plt.subplots(figsize=(6.5, 4))
        plot_calibration(cv, ax, fit_set=cal["fit_set"])
        return fig

    page.figure("paper_calibration.png", draw, dpi=100)
    pv = cv.pivot_table(index="spread_rate", columns="set", values="rms_pp").reset_index()
    pv.columns = ["spread rate (m/s)" if c == "spread_rate" else f"set {c} RMS (pp)" for c in pv.columns]
    pv["spread rate (m/s)"] = pv["spread rate (m/s)"].map(lambda r: f"{r:g}")
    lo, hi = cal["boot_range"]
    boot = ", ".join(f"{r:g}: {100 * sh:.0f}%" for r, sh in zip(cal["boot"]["rate"], cal["boot"]["share"],
                                                               strict=True))
    held = cal["held_out"]
    return ["## Calibration of the spread rate, held out", "",
            f"The paper does not state the spread rate. It is fitted on fire-centre set "
            f"{cal['fit_set']} and checked on the other sets ({', '.join(str(x) for x in held['set'])}: "
            f"held out), {cal['runs']} runs per cell and set: the RMS difference (percentage points) "
            "between our FO success rates and the paper's over the 12 FO cells of the success table "
            "(2 teams x 15/20/25 fires x CREDS and the baseline), at each rate of the sweep "
            "(`analysis.paper.calibration`). FO only: PO success also depends on the search and "
            "sharing models the paper does not give, so fitting PO cells would fit those too.", "",
            f"* Fitted on set {cal['fit_set']}: **{cal['fit_rate']:g} m/s**. Bootstrap over the "
            f"runs of the fit set ({cal['boot_n']} resamples of the run indices, the same for every "
            f"cell and rate): 5-95% range of the fitted rate {lo:g}-{hi:g} m/s (share of resamples "
            f"per rate: {boot}).",
            "* Held out:", "", to_markdown(held, 3), "",
            f"* Best rate of every set: {', '.join(f'set {k}: {v:g}' for k, v in sorted(cal['best'].items()))} m/s.",
            "", to_markdown(pv, 2), "", "![calibration](paper_calibration.png)", ""]


SECTION = Section("calibration", write)
