"""One panel per (team, fires) cell of a study table, each drawn by a given panel plot."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import matplotlib.pyplot as plt
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.figure import Figure

TEAMS = ("homogeneous", "heterogeneous")


def plot_cell_grid(tab: pd.DataFrame, draw: Callable[[pd.DataFrame, Axes, str], Any],
                   axes: Sequence[Sequence[Axes]] | None = None, *, suptitle: str = "",
                   teams: Sequence[str] = TEAMS) -> Figure:
    """A row per team and a column per fire count, each panel ``draw(sub, ax, title)``.

    Parameters
    ----------
    tab
        Rows with ``team`` and ``n_fires``.
    draw
        Draws one cell's rows ``sub`` on ``ax`` with the title ``"<team>, <n> fires"``.
    axes
        A grid of ``len(teams)`` x fire counts axes; a new figure's if omitted.
        Panels of cells without rows are hidden.
    suptitle
        Title of the figure.
    teams
        The rows' teams, in order.

    Returns
    -------
    Figure
    """
    nf = sorted({int(n) for t in teams for n in sorted(tab["n_fires"].unique())
                 if ((tab["team"] == t) & (tab["n_fires"] == n)).any()})
    grid: Any = axes
    if grid is None:
        _, grid = plt.subplots(len(teams), len(nf), figsize=(4.2 * len(nf), 7.2), squeeze=False)
    for r, team in enumerate(teams):
        for c, n in enumerate(nf):
            ax = grid[r][c]
            sub = tab[(tab["team"] == team) & (tab["n_fires"] == n)]
            if sub.empty:
                ax.set_visible(False)
                continue
            draw(sub, ax, f"{team}, {n} fires")
    fig = grid[0][0].figure
    assert isinstance(fig, Figure)
    fig.suptitle(suptitle, fontsize=11)
    fig.tight_layout()
    return fig
