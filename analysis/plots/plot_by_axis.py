"""Success rate with Wilson 95 % intervals per value of one instance axis, one series per setting."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.axes import Axes

from .plot_success_ratio import MARKERS

#: Sideways offset between neighbouring settings, as a share of the distance between values.
SPREAD = 0.6


def plot_by_axis(table: pd.DataFrame, axis: str, ax: Axes | None = None, *, by: str = "method",
                 legend: bool = True, title: str | None = None) -> Axes:
    """Draw the success rate per value of ``axis`` with its Wilson interval as error bars.

    Parameters
    ----------
    table
        :func:`analysis.axes.by_axis` (long: ``axis``, ``value``, ``by``,
        ``success_pct``, ``wilson_lo_pct``, ``wilson_hi_pct``); its values
        are drawn in the table's order.
    axis
        The axis drawn (e.g. ``team``, ``fires_per_uav``).
    ax
        Axes to draw on; a new figure's axes if omitted.
    by
        The column naming the settings (one series each, side by side).
    legend
        Draw the legend, to the right of the axes (off for all but one panel
        of a multi-panel figure).
    title
        Axes title.

    Returns
    -------
    Axes
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 4))
    t = table[table["axis"] == axis]
    values = list(dict.fromkeys(t["value"]))
    pos = {v: i for i, v in enumerate(values)}
    groups = list(t.groupby(by, sort=True))
    width = SPREAD / max(len(groups), 1)
    numeric = all(_is_number(v) for v in values)  # joined by lines only when the values are ordered
    for k, (label, g) in enumerate(groups):
        x = np.array([pos[v] for v in g["value"]], dtype=float) + (k - (len(groups) - 1) / 2) * width
        y = g["success_pct"].to_numpy(dtype=float)
        # clipped at 0: an interval's end can sit a rounding error inside 0 % or 100 %
        err = np.clip(np.vstack([y - g["wilson_lo_pct"].to_numpy(dtype=float),
                                 g["wilson_hi_pct"].to_numpy(dtype=float) - y]), 0.0, None)
        ax.errorbar(x, y, yerr=err, marker=MARKERS[k % len(MARKERS)], ls="-" if numeric else "none", lw=1.0, ms=5,
                    capsize=3, alpha=0.9, label=str(label))
    ax.set_xticks(range(len(values)), values)
    ax.set_xlim(-0.5, max(len(values) - 0.5, 0.5))
    ax.set_ylim(-3, 103)
    ax.set_xlabel(axis)
    ax.set_ylabel("success rate (%), Wilson 95 %")
    ax.grid(alpha=0.3, axis="y")
    if groups and legend:
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0))
    ax.set_title(title or f"success by {axis}")
    return ax


def _is_number(v: object) -> bool:
    try:
        float(str(v))
    except ValueError:
        return False
    return True
