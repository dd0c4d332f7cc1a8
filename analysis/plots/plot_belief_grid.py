"""Planners believing a wrong spread rate: success and completion time against the factor, one column per cell."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import matplotlib.pyplot as plt
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from .plot_belief import plot_belief

TEAMS = ("homogeneous", "heterogeneous")


def plot_belief_grid(tab: pd.DataFrame, axes: Sequence[Sequence[Axes]] | None = None, *,
                     spread: str = "?", teams: Sequence[str] = TEAMS) -> Figure:
    """Success (top row) and completion time (bottom row) against the believed / true rate.

    Parameters
    ----------
    tab
        Rows of :func:`analysis.paper.belief_table` (``team``, ``n_fires``, ``factor``...).
    axes
        Two rows of one axes per (team, fires) cell; a new figure's if omitted.
    spread
        The world's spread rate (m/s), for the title.
    teams
        The cells' teams, in order.

    Returns
    -------
    Figure
    """
    cells = [(t, int(n)) for t in teams for n in sorted(tab["n_fires"].unique())
             if ((tab["team"] == t) & (tab["n_fires"] == n)).any()]
    grid: Any = axes
    if grid is None:
        _, grid = plt.subplots(2, len(cells), figsize=(4.0 * len(cells), 7.2), squeeze=False)
    for c, (team, n) in enumerate(cells):
        sub = tab[(tab["team"] == team) & (tab["n_fires"] == n)]
        plot_belief(sub, grid[0][c], title=f"{team}, {n} fires")
        plot_belief(sub, grid[1][c], y="completion_min", ylabel="completion time (min, successes)")
    fig = grid[0][0].figure
    assert isinstance(fig, Figure)
    fig.suptitle(f"Planners believing a wrong spread rate (FO; the world's is {spread} m/s)",
                 fontsize=11)
    fig.tight_layout()
    return fig
