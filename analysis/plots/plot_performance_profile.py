"""Performance profile (Dolan and Moré 2002): one step curve per setting, time or value."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.axes import Axes

from .plot_success_ratio import STYLES

#: The profile's x column, x label and default title, per kind.
KINDS = {"time": ("log2_tau", "log2(tau): time / fastest solving time", "time profile"),
         "value": ("gap_pct", "gap g to the best-known value (%)", "value profile")}


def plot_performance_profile(profile: pd.DataFrame, ax: Axes | None = None, *, kind: str = "time",
                             by: str = "method", objective: str | None = None,
                             title: str | None = None) -> Axes:
    """Draw a performance profile: the share of instances against ``log2(tau)`` or the gap.

    Parameters
    ----------
    profile
        :func:`analysis.ranking.time_profile` (``kind="time"``) or
        :func:`analysis.ranking.value_profile` (``kind="value"``).
    ax
        Axes to draw on; a new figure's axes if omitted.
    kind
        ``"time"`` (x: ``log2 tau``) or ``"value"`` (x: the gap in %, on a
        symmetric log scale, linear below 1 %).
    by
        The column naming the settings (one curve each).
    objective
        The objective drawn (default: the first of the profile).
    title
        Axes title.

    Returns
    -------
    Axes
    """
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {sorted(KINDS)}, got {kind!r}")
    x_col, xlabel, default_title = KINDS[kind]
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 4))
    p = profile
    if len(p) and objective is None:
        objective = str(sorted(p["objective"].unique())[0])
    if objective is not None:
        p = p[p["objective"] == objective]
    xs = p[x_col].to_numpy(dtype=float) if len(p) else np.array([0.0])
    right = max(float(np.nanmax(xs)) * 1.05, 1.0)
    for k, (label, g) in enumerate(p.groupby(by, sort=True)):
        g = g.sort_values(x_col)
        x = np.append(g[x_col].to_numpy(dtype=float), right)
        y = np.append(g["share"].to_numpy(dtype=float), float(g["share"].iloc[-1]))
        ax.step(x, y, where="post", ls=STYLES[(k // 10) % len(STYLES)], lw=1.6, alpha=0.9,
                label=str(label))
    if kind == "value":
        ax.set_xscale("symlog", linthresh=1.0)
    ax.set_xlim(0.0, right)
    ax.set_ylim(-0.02, 1.02)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("share of instances")
    ax.grid(alpha=0.3)
    if len(p):
        ax.legend(fontsize=8, loc="lower right")
    n = int(p["instances"].iloc[0]) if len(p) else 0
    ax.set_title(title or f"{default_title} ({n} instances{f', {objective}' if objective else ''})")
    return ax
