"""Runtime against instance size (UAVs x fires), one series per method, log scale."""

from __future__ import annotations

import matplotlib.pyplot as plt
import pandas as pd
from matplotlib.axes import Axes


def plot_runtime(df: pd.DataFrame, ax: Axes | None = None, *, by: str = "method",
                 title: str | None = None) -> Axes:
    """Scatter of run times with the median per size, against ``n_uavs * n_fires``.

    Parameters
    ----------
    df
        Stored runs.
    ax
        Axes to draw on; a new figure's axes if omitted.
    by
        Column whose values get one series each (``method``, or a run setting label).
    title
        Axes title.

    Returns
    -------
    Axes
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 4))
    d = df[(df["status"] != "error") & df["runtime_s"].notna()]
    d = d.assign(size=d["n_uavs"] * d["n_fires"], rt=d["runtime_s"].clip(lower=1e-5))
    for k, (m, g) in enumerate(d.groupby(by, sort=True)):
        ax.plot(g["size"], g["rt"], ".", alpha=0.25, color=f"C{k}")
        med = g.groupby("size")["rt"].median()
        ax.plot(med.index, med.values, "-o", color=f"C{k}", label=str(m), ms=4)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("size (UAVs x fires)")
    ax.set_ylabel("runtime (s)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    ax.set_title(title or "runtime vs size")
    return ax
