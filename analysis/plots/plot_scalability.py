"""The scalability figure: failure % against fires per UAV, (a) quench rates varied, (b) speeds varied, with the optimum."""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib.pyplot as plt
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.typing import LineStyleType

#: Per planner: the table's column of each row of panels (mission failure, fires not saved),
#: its line style and marker.
SERIES: tuple[tuple[str, tuple[str, str], LineStyleType, str], ...] = (
    ("CREDS", ("failure_pct", "creds_lost_pct"), "-", "o"),
    ("baseline", ("baseline_failure_pct", "baseline_lost_pct"), "--", "s"),
    ("optimum", ("optimal_failure_pct", "optimal_lost_pct"), ":", "^"))
#: The panels' fixed parameter, the varied one, its unit and the title.
PANELS = (("speed", "quench_rate", "m²/s", "(a) quench rate varied, speed 20 m/s"),
          ("quench_rate", "speed", "m/s", "(b) speed varied, quench rate 20 m²/s"))


def plot_scalability(scal: pd.DataFrame, axes: Sequence[Axes] | None = None) -> Figure:
    """Plot failure against ``ratio``: quench rates at 20 m/s, then speeds at 20 m^2/s.

    One colour per configuration; CREDS solid (circles), the baseline dashed
    (squares) and the optimum dotted (triangles) where the table has their
    columns. The optimum's line is its proven bound; where not every
    instance of a point is proven, a band reaches up to the best plans found
    (``..._found_pct``) and the marker is hollow. With the fires-not-saved
    columns (``creds_lost_pct``, ...) a second row of panels shows them.

    Parameters
    ----------
    scal
        Rows ``speed``, ``quench_rate``, ``ratio``, ``failure_pct`` and
        optionally ``baseline_failure_pct``, ``optimal_failure_pct``,
        ``optimal_failure_found_pct``, ``proven``, ``exact_instances`` and the
        ``..._lost_pct`` columns (:func:`analysis.paper.scalability_table`).
    axes
        Two axes per row to draw on (sharing y per row); a new figure's if omitted.

    Returns
    -------
    Figure
    """
    n_rows = 2 if "optimal_lost_pct" in scal else 1
    if axes is None:
        _, grid = plt.subplots(n_rows, 2, figsize=(11, 4 * n_rows), sharey="row", squeeze=False,
                               layout="constrained" if n_rows > 1 else None)
        axes = list(grid.ravel())
    ylabels = ("failure (%: missions not quenching every fire)", "fires not saved (%)")
    for row in range(n_rows):
        for col, (fixed, vary, unit, title) in enumerate(PANELS):
            ax = axes[2 * row + col]
            sub = scal[scal[fixed] == 20.0]
            for i, (val, g) in enumerate(sub.groupby(vary)):
                colour = f"C{i}"
                for name, cols, style, marker in SERIES:
                    if cols[row] in g:
                        _series(ax, g, cols[row], colour, style, marker,
                                label=f"{val:g} {unit}" if name == "CREDS" else None)
            ax.set_xlabel("fires per UAV")
            if row == 0:
                ax.set_title(title, fontsize=10)
            ax.grid(alpha=0.3)
            handles = ax.get_legend_handles_labels()[0]
            styles = [Line2D([], [], color="0.3", linestyle=style, marker=marker, label=name)
                      for name, cols, style, marker in SERIES if cols[row] in sub]
            handles += styles if len(styles) > 1 else []
            ax.legend(handles=handles, fontsize=8)
        axes[2 * row].set_ylabel(ylabels[row])
    fig = axes[0].figure
    assert isinstance(fig, Figure)
    return fig


def _series(ax: Axes, g: pd.DataFrame, col: str, colour: str, style: LineStyleType, marker: str,
            label: str | None) -> None:
    """One planner's line; for the optimum its band and hollow markers where not all are proven."""
    g = g.sort_values("ratio")
    found = col.replace("_pct", "_found_pct")
    if found not in g:
        ax.plot(g["ratio"], g[col], color=colour, linestyle=style, marker=marker, label=label)
        return
    ax.plot(g["ratio"], g[col], color=colour, linestyle=style, label=label)
    ax.fill_between(g["ratio"], g[col], g[found], color=colour, alpha=0.15, linewidth=0)
    open_ = (g["proven"] < g["exact_instances"]).to_numpy()
    for hollow in (False, True):
        pts = g[open_ == hollow]
        ax.plot(pts["ratio"], pts[col], color=colour, linestyle="none", marker=marker,
                markerfacecolor="white" if hollow else colour)
