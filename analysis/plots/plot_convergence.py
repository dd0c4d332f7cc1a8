"""Per-iteration statistics of one CREDS / baseline run (conflicts, assigned tasks)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.ticker import MaxNLocator


def plot_convergence(info: Mapping[str, Any], ax: Axes | None = None, *,
                     label: str | None = None, title: str | None = None) -> Axes:
    """Draw the assigned tasks and the conflicts of each iteration of a planner run.

    Parameters
    ----------
    info
        ``Result.info`` (or ``PlannerRun.info``) of ``creds`` / ``baseline``: its
        ``stats`` lists ``assigned`` and ``conflicts`` are drawn against the
        iteration number, the cap (``max_iter``) as a dotted line, and the
        iteration that decided the plan is marked (a star if the run
        converged, a cross if deadlock removal decided).
    ax
        Axes to draw on; a new figure's axes if omitted.
    label
        Prefix of the legend entries (e.g. the cost's name).
    title
        Axes title.

    Returns
    -------
    Axes
        The axes drawn on.
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 3.5))
    stats = info["stats"]
    it = np.arange(1, len(stats["assigned"]) + 1)
    pre = f"{label}: " if label else ""
    (line,) = ax.plot(it, stats["assigned"], marker="o", ms=3, label=f"{pre}assigned tasks")
    ax.plot(it, stats["conflicts"], ls="--", color=line.get_color(), marker=".",
            label=f"{pre}conflicts before consensus")
    sel = int(info.get("selected_iteration", it[-1] if len(it) else 0))
    if 1 <= sel <= len(it):
        ax.plot([sel], [stats["assigned"][sel - 1]], marker="*" if info.get("converged") else "X",
                ms=12, color=line.get_color(), ls="none")
    cap = info.get("max_iter")
    if cap is not None:
        ax.axvline(cap, color="0.5", ls=":", lw=1)
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel("iteration")
    ax.set_ylabel("tasks")
    ax.set_xlim(0.5, max(len(it), cap or 0) + 0.5)
    ax.legend(fontsize=8)
    if title:
        ax.set_title(title)
    return ax
