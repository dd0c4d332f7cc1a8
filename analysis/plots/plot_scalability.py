"""The scalability figure: failure % against fires per UAV, (a) quench rates varied, (b) speeds varied."""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib.pyplot as plt
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.figure import Figure


def plot_scalability(scal: pd.DataFrame, axes: Sequence[Axes] | None = None) -> Figure:
    """Plot ``failure_pct`` against ``ratio``: quench rates at 20 m/s, then speeds at 20 m^2/s.

    Parameters
    ----------
    scal
        Rows ``speed``, ``quench_rate``, ``ratio``, ``failure_pct``
        (:func:`analysis.paper.scalability_table`).
    axes
        Two axes to draw on (sharing y); a new figure's if omitted.

    Returns
    -------
    Figure
    """
    if axes is None:
        _, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    for ax, fixed, vary, unit, title in (
            (axes[0], "speed", "quench_rate", "m²/s", "(a) quench rate varied, speed 20 m/s"),
            (axes[1], "quench_rate", "speed", "m/s", "(b) speed varied, quench rate 20 m²/s")):
        sub = scal[scal[fixed] == 20.0]
        for val, g in sub.groupby(vary):
            ax.plot(g["ratio"], g["failure_pct"], marker="o", label=f"{val:g} {unit}")
        ax.set_xlabel("fires per UAV")
        ax.set_title(title, fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    axes[0].set_ylabel("failure (%)")
    fig = axes[0].figure
    assert isinstance(fig, Figure)
    return fig
