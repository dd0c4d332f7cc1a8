"""Success rate against the fires' spread rate, one line per method with its 95% Wilson band."""

from __future__ import annotations

import matplotlib.pyplot as plt
import pandas as pd
from matplotlib.axes import Axes


def plot_success_sweep(tab: pd.DataFrame, ax: Axes | None = None, *, x: str = "spread_rate",
                       by: str = "method", title: str | None = None,
                       xlabel: str = "spread rate (m/s)") -> Axes:
    """Plot ``success_pct`` against ``x`` with the band ``ci95_low``..``ci95_high``.

    Parameters
    ----------
    tab
        One row per (``by``, ``x``) point with columns ``success_pct``,
        ``ci95_low``, ``ci95_high`` (as :func:`analysis.paper.sweep_table`
        gives for one cell).
    ax
        Axes to draw on; a new figure's axes if omitted.
    x, by
        The x column and the column whose values get one line each.
    title, xlabel
        Axes title and x label.

    Returns
    -------
    Axes
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 4))
    for label, g in tab.groupby(by, sort=False):
        g = g.sort_values(x)
        line = ax.plot(g[x], g["success_pct"], marker="o", ms=3, label=str(label))[0]
        ax.fill_between(g[x], g["ci95_low"], g["ci95_high"], color=line.get_color(), alpha=0.15,
                        lw=0)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("success rate (%)")
    ax.set_ylim(-3, 103)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    if title:
        ax.set_title(title, fontsize=9)
    return ax
