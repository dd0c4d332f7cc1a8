"""Box plots of a mission index (completion time, quench time, FER) per method and size."""

from __future__ import annotations

from typing import Any

import matplotlib.pyplot as plt
import pandas as pd
from matplotlib.axes import Axes

#: Axis labels of the mission indices; an objective's figure is labelled by :func:`index_label`.
LABELS = {"completion_time": "completion time (s)", "quench_time": "total quench time (s)",
          "fer": "fire expansion ratio"}


def index_label(index: str) -> str:
    """The label of a column: a mission index's, an objective's figure with its unit, else the name."""
    from instances import objectives

    if index in LABELS:
        return LABELS[index]
    if index in objectives.names():
        obj = objectives.get(index)
        return f"{obj.name.replace('_', ' ')} ({obj.unit})"
    return index


def plot_indices_box(df: pd.DataFrame, index: str = "fer", ax: Axes | None = None, *,
                     by: str = "method", successful_only: bool = True,
                     title: str | None = None) -> Axes:
    """Box plot of ``index`` for each ``(n_fires, by)`` pair.

    Parameters
    ----------
    df
        Stored runs.
    index
        Column to plot (``completion_time``, ``quench_time``, ``fer``, or an
        objective's figure such as ``area``).
    ax
        Axes to draw on; a new figure's axes if omitted.
    by
        Column whose values are boxed side by side within each fire count.
    successful_only
        Keep only successful runs (failures have no finite indices).
    title
        Axes title.

    Returns
    -------
    Axes
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 4))
    fig: Any = ax.figure
    if fig.get_layout_engine() is None:
        # panels side by side (the report's three): room for each panel's y label beside its
        # tick labels, none drawn over the neighbour's
        fig.set_layout_engine("constrained")
    d = df[df["status"] != "error"]
    if successful_only:
        d = d[d["success"].fillna(False).astype(bool)]
    d = d[d[index].notna()]
    data, labels = [], []
    for (n, label), g in d.groupby(["n_fires", by], sort=True):
        data.append(g[index].astype(float).values)
        labels.append(f"{label} | {n}")
    if data:
        ax.boxplot(data, showfliers=True)
        ax.set_xticks(range(1, len(labels) + 1), labels, fontsize=7, rotation=60, ha="right")
        ax.set_xlabel(f"{by} | fires", fontsize=8)
    ax.set_ylabel(index_label(index))
    ax.grid(alpha=0.3, axis="y")
    ax.set_title(title or index_label(index))
    return ax
