"""The primal gap function p(t) of exact runs (Berthold 2013), averaged per setting."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.axes import Axes

from .plot_success_ratio import STYLES


def plot_primal_integral(curve: pd.DataFrame, ax: Axes | None = None, *, by: str = "method",
                         summary: pd.DataFrame | None = None, objective: str | None = None,
                         title: str | None = None) -> Axes:
    """Draw the mean primal gap ``p(t)`` of each setting against time; its area is the integral.

    Parameters
    ----------
    curve
        :func:`analysis.primal.mean_curve` (``t``, ``p_mean`` per setting).
    ax
        Axes to draw on; a new figure's axes if omitted.
    by
        The column naming the settings (one step curve each).
    summary
        :func:`analysis.primal.primal_summary`: when given, each legend entry
        carries the setting's mean primal integral.
    objective
        The objective drawn (default: the first of ``curve``).
    title
        Axes title.

    Returns
    -------
    Axes
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 4))
    c = curve
    if len(c) and objective is None:
        objective = str(sorted(c["objective"].unique())[0])
    if objective is not None:
        c = c[c["objective"] == objective]
    means = {}
    if summary is not None and len(summary):
        s = summary[summary["objective"] == objective] if objective is not None else summary
        means = dict(zip(s[by], s["primal_integral_mean"], strict=True))
    for k, (label, g) in enumerate(c.groupby(by, sort=True)):
        g = g.sort_values("t")
        text = str(label) + (f" (mean P = {means[label]:.3g} s)" if label in means else "")
        ax.step(g["t"].to_numpy(dtype=float), g["p_mean"].to_numpy(dtype=float), where="post",
                ls=STYLES[(k // 10) % len(STYLES)], lw=1.6, alpha=0.9, label=text)
    right = float(np.nanmax(c["t"])) if len(c) else 1.0
    ax.set_xlim(0.0, right if right > 0 else 1.0)
    ax.set_ylim(-0.02, 1.02)
    ax.set_xlabel("time since the call started (s)")
    ax.set_ylabel("mean primal gap p(t)")
    ax.grid(alpha=0.3)
    if len(c):
        ax.legend(fontsize=8, loc="upper right")
    ax.set_title(title or "primal gap over time (area under it: the primal integral)")
    return ax
