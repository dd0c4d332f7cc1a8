"""Distribution of the relative optimality gap: one box per method and kind of reference."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.patches import Patch

#: Kind of reference -> (legend text, colour). The kinds are never pooled in one box.
KIND_STYLE = {
    "opt": ("to a proven optimum (exact gap)", "C0"),
    "best": ("to a best-known value (lower estimate)", "C2"),
    "bound": ("to a proven bound (upper estimate)", "C3"),
}


def plot_gap(df: pd.DataFrame, ax: Axes | None = None, *, by: str = "method",
             title: str | None = None) -> Axes:
    """Box plot (with points) of the relative gap ``100 (figure - reference) / reference``.

    One box per method **and** kind of reference (proven optimum, best-known
    value, proven bound; coloured, with a legend), so a time-limited exact
    run measured against its bound is drawn as a bound gap, never as a gap
    to an optimum. Only runs whose count equals the reference's have a
    relative gap; the number that miss extra fires is written under each box.
    ``df`` comes from :func:`analysis.gaps.with_gaps`.

    Parameters
    ----------
    df
        Runs with their gaps.
    ax
        Axes to draw on; a new figure's axes if omitted.
    by
        Column whose values get their own boxes (``method``, or the run
        setting of :func:`analysis.report.setting_labels`, so that runs under
        partial observability are never boxed with full-observability runs
        against the same optimum).
    title
        Axes title.

    Returns
    -------
    Axes
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 4.5))
    data, labels, colours, kinds = [], [], [], []
    for m, g in df.groupby(by, sort=True):
        for k, (_, colour) in KIND_STYLE.items():
            sub = g[g[f"{k}_source"].fillna("") != ""]
            if sub.empty:
                continue
            rel = 100.0 * sub[f"gap_{k}_rel"].astype(float).replace([np.inf, -np.inf], np.nan).dropna()
            data.append(rel.to_numpy())
            labels.append(f"{m}\n{k} n={len(sub)}\n+missed: {int((sub[f'gap_{k}_missed'] > 0).sum())}")
            colours.append(colour)
            kinds.append(k)
    if data:
        bp = ax.boxplot([x if len(x) else [np.nan] for x in data], showfliers=False,
                        patch_artist=True)
        for patch, c in zip(bp["boxes"], colours, strict=True):
            patch.set_facecolor(c)
            patch.set_alpha(0.25)
        for pos, (x, c) in enumerate(zip(data, colours, strict=True), start=1):
            jitter = np.random.default_rng(pos).uniform(-0.15, 0.15, size=len(x))
            ax.plot(pos + jitter, x, ".", alpha=0.5, color=c)
        ax.set_xticks(range(1, len(labels) + 1), labels, fontsize=7)
        used = [k for k in KIND_STYLE if k in kinds]
        ax.legend(handles=[Patch(facecolor=KIND_STYLE[k][1], alpha=0.4, label=KIND_STYLE[k][0])
                           for k in used], fontsize=7, loc="best")
    ax.set_ylabel("gap (figure - reference) / reference, %")
    ax.axhline(0.0, color="k", lw=0.8)
    ax.grid(alpha=0.3, axis="y")
    ax.set_title(title or "optimality gap by kind of reference")
    return ax
