"""Success rate against the fires-per-UAV ratio, one line per method (or other label)."""

from __future__ import annotations

from typing import Any

import matplotlib.pyplot as plt
import pandas as pd
from matplotlib.axes import Axes

#: Markers and line styles of the series, in order.
MARKERS = ("o", "s", "^", "D", "v", "P", "X", "*")
STYLES = ("-", "--", ":", "-.")
#: Sideways display offset between neighbouring series (points).
OFFSET_PT = 4.0


def plot_success_ratio(df: pd.DataFrame, ax: Axes | None = None, *, by: str = "method",
                       failure: bool = False, title: str | None = None) -> Axes:
    """Plot the success rate (or failure rate) per fires-per-UAV ratio.

    Parameters
    ----------
    df
        Stored runs with ``n_fires``, ``n_uavs``, ``success`` and ``status``
        (as from :func:`analysis.report.load`).
    ax
        Axes to draw on; a new figure's axes if omitted.
    by
        Column whose values get one line each. Each line has its own marker
        and is drawn :data:`OFFSET_PT` points beside the previous one, so that
        lines with equal rates stay visible (the data are not moved).
    failure
        Plot ``100 - success rate`` (the seed's scalability figure).
    title
        Axes title.

    Returns
    -------
    Axes
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 4))
    d = df.assign(ratio=df["n_fires"] / df["n_uavs"],
                  ok=df["success"].fillna(False).astype(bool) & (df["status"] != "error"))
    groups = list(d.groupby(by, sort=True))
    # series that agree would hide each other (creds behind routes): each gets its own
    # marker and line style, the first drawn on top, and is drawn a few points sideways
    # (a display offset: the data, and the axis, stay exact)
    from matplotlib.transforms import ScaledTranslation

    fig: Any = ax.figure
    for k, (label, g) in enumerate(groups):
        rate = 100.0 * g.groupby("ratio")["ok"].mean()
        y = 100.0 - rate if failure else rate
        dx = (k - (len(groups) - 1) / 2.0) * OFFSET_PT / 72.0
        (line,) = ax.plot(rate.index, y.values, marker=MARKERS[k % len(MARKERS)],
                          ls=STYLES[(k // len(MARKERS)) % len(STYLES)],
                          ms=max(8.0 - 0.8 * k, 4.0), mfc="none" if k % 2 else None, mew=1.4,
                          lw=1.4, alpha=0.9, zorder=3 + len(groups) - k, label=str(label))
        # set after plotting: the axes' limits come from the data, as for any line
        line.set_transform(ax.transData + ScaledTranslation(dx, 0.0, fig.dpi_scale_trans))
    ax.set_xlabel("fires per UAV")
    ax.set_ylabel("failure (%)" if failure else "success rate (%)")
    ax.set_ylim(-3, 103)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title or ("failure vs fires per UAV" if failure else "success rate vs fires per UAV"))
    return ax
