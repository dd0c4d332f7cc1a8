"""A mission index against the spread rate the planners believe (as a multiple of the true rate)."""

from __future__ import annotations

import matplotlib.pyplot as plt
import pandas as pd
from matplotlib.axes import Axes


def plot_belief(tab: pd.DataFrame, ax: Axes | None = None, *, y: str = "success_pct",
                ylabel: str = "success rate (%)", by: str = "method",
                title: str | None = None) -> Axes:
    """Plot column ``y`` against ``factor`` (believed / true spread rate), one line per ``by``.

    Parameters
    ----------
    tab
        Rows with ``factor``, ``by`` and ``y`` (:func:`analysis.paper.belief_table`,
        one cell); ``ci95_low`` / ``ci95_high`` give a band when ``y`` is
        ``success_pct``.
    ax
        Axes to draw on; a new figure's axes if omitted.
    y, ylabel
        The plotted column and its label.
    by
        Column whose values get one line each.
    title
        Axes title.

    Returns
    -------
    Axes
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 4))
    for label, g in tab.groupby(by, sort=False):
        g = g.sort_values("factor")
        line = ax.plot(g["factor"], g[y], marker="o", ms=3, label=str(label))[0]
        if y == "success_pct" and "ci95_low" in g:
            ax.fill_between(g["factor"], g["ci95_low"], g["ci95_high"], color=line.get_color(),
                            alpha=0.15, lw=0)
    ax.axvline(1.0, color="0.5", lw=0.8)
    ax.set_xlabel("believed / true spread rate")
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    if title:
        ax.set_title(title, fontsize=9)
    return ax
