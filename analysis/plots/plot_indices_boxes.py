"""A team's mission indices side by side: completion time, total quench time (min) and FER, boxed per case."""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib.pyplot as plt
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from .plot_indices_box import plot_indices_box

#: The three panels: column and label.
PANELS = (("completion_time", "completion time (min)"), ("quench_time", "total quench time (min)"),
          ("fer", "FER"))


def plot_indices_boxes(d: pd.DataFrame, axes: Sequence[Axes] | None = None, *, by: str = "case",
                       title: str = "") -> Figure:
    """Three box plots of :data:`PANELS` (:func:`plot_indices_box`), one box per ``by`` and size.

    Parameters
    ----------
    d
        Stored runs of one team, times already in minutes, with the column ``by``.
    axes
        Three axes to draw on; a new figure's if omitted.
    by
        Column whose values are boxed side by side.
    title
        Title of the figure.

    Returns
    -------
    Figure
    """
    if axes is None:
        _, axes = plt.subplots(1, 3, figsize=(15, 4.5))
    for ax, (col, lab) in zip(axes, PANELS, strict=True):
        plot_indices_box(d, col, ax=ax, by=by, title=lab)
        ax.set_ylabel(lab)
    fig = axes[0].figure
    assert isinstance(fig, Figure)
    fig.suptitle(title, fontsize=11)
    return fig
