"""The calibration curve: RMS difference to the paper's success table against the spread rate, per fire-centre set."""

from __future__ import annotations

import matplotlib.pyplot as plt
import pandas as pd
from matplotlib.axes import Axes


def plot_calibration(tab: pd.DataFrame, ax: Axes | None = None, *, fit_set: int | None = None,
                     title: str | None = None) -> Axes:
    """Plot ``rms_pp`` against ``spread_rate``, one line per ``set``.

    Parameters
    ----------
    tab
        Rows ``set``, ``spread_rate``, ``rms_pp`` (:func:`analysis.paper.calibration`).
    ax
        Axes to draw on; a new figure's axes if omitted.
    fit_set
        The set the rate is fitted on (drawn solid; held-out sets dashed).
    title
        Axes title.

    Returns
    -------
    Axes
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 4))
    for s, g in tab.groupby("set", sort=True):
        g = g.sort_values("spread_rate")
        fit = fit_set is not None and int(s) == int(fit_set)
        ax.plot(g["spread_rate"], g["rms_pp"], marker="o", ms=3, ls="-" if fit else "--",
                label=f"set {s}" + (" (fit)" if fit else " (held out)"))
    ax.set_xlabel("spread rate (m/s)")
    ax.set_ylabel("RMS difference to the paper (pp)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title or "success table: RMS difference to the paper", fontsize=9)
    return ax
