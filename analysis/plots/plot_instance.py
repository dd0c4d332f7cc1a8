"""Map of an instance (and optionally a plan), drawn to scale."""

from __future__ import annotations

from typing import Any

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.lines import Line2D
from matplotlib.patches import Circle

from analysis.plots._frame import draw_area_frame
from analysis.plots._labels import MAX_TITLE, LabelPlacer, short
from instances import Instance, Plan, evaluate

#: Largest saved map, as a multiple of the figure's size in each direction.
MAX_FIGURE_SCALE = 2.0


def plot_instance(instance: Instance, plan: Plan | None = None, ax: Axes | None = None,
                  *, title: str | None = None, labels: bool = True) -> Axes:
    """Draw fires, critical radii, UAVs with sensing circles and routes.

    Fires are filled circles of their initial radius, to scale; the dashed
    circle around each is its critical radius for the UAV serving it (the
    largest over UAVs when it is unrouted). UAVs are triangles with dotted
    sensing circles. Routes are arrows in the UAV's colour; missed fires of a
    plan are marked with a cross. A legend beside the map names these marks.
    Ids are cut to :data:`~analysis.plots._labels.MAX_LABEL` characters and
    written where they overlap no other id or marker; the legend counts those
    left out.

    Parameters
    ----------
    instance
        The instance.
    plan
        Optional plan whose routes are drawn.
    ax
        Axes to draw on; a new figure's axes if omitted.
    title
        Axes title; the instance name if omitted.
    labels
        Write fire and UAV ids.

    Returns
    -------
    Axes
        The axes drawn on.
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 7))
    colors = plt.get_cmap("tab10")
    draw_area_frame(ax, instance)
    owner = plan.owner(instance.n_fires) if plan is not None else [-1] * instance.n_fires
    missed = evaluate(instance, plan).fire_missed if plan is not None else np.zeros(instance.n_fires, bool)
    rc = instance.critical_radius
    for j in range(instance.n_fires):
        x, y = instance.fire_xy[j]
        r = instance.radius[j]
        ax.add_patch(Circle((x, y), r, color="tab:red", alpha=0.6, lw=0))
        rcj = rc[owner[j], j] if owner[j] >= 0 else float(np.max(rc[:, j]))
        if np.isfinite(rcj):
            ax.add_patch(Circle((x, y), rcj, fill=False, ls="--", lw=0.7, color="tab:red", alpha=0.7))
        if plan is not None and missed[j]:
            ax.plot([x], [y], marker="x", color="k", ms=9, mew=2)
    for i in range(instance.n_uavs):
        x, y = instance.uav_xy[i]
        c = colors(i % 10)
        ax.plot([x], [y], marker="^", color=c, ms=9, ls="none")
        ax.add_patch(Circle((x, y), instance.sensing_radius[i], fill=False, ls=":", lw=0.9, color=c))
        if plan is not None:
            px, py = x, y
            for j in plan.routes[i]:
                fx, fy = instance.fire_xy[j]
                ax.annotate("", xy=(fx, fy), xytext=(px, py),
                            arrowprops={"arrowstyle": "->", "color": c, "lw": 1.4})
                px, py = fx, fy
    hidden = _draw_labels(ax, instance, colors) if labels else 0
    _legend(ax, plan is not None and bool(np.any(missed)), hidden)
    ax.set_title(short(title if title is not None else instance.name, MAX_TITLE))
    return ax


def _draw_labels(ax: Axes, instance: Instance, colors: Any) -> int:
    """Write the UAV and fire ids where they overlap nothing; return how many were left out."""
    placer = LabelPlacer(ax, 8)
    for x, y in (*instance.fire_xy.tolist(), *instance.uav_xy.tolist()):
        placer.block(x, y)
    for i, uid in enumerate(instance.uav_ids):
        x, y = instance.uav_xy[i]
        text = f"{short(uid)} v={instance.speed[i]:g} q={instance.quench_rate[i]:g}"
        off = placer.place(x, y, text, offsets=((4, -12), (4, 5), (-4, -12), (-4, 5)))
        if off is not None:
            ax.annotate(text, (x, y), xytext=off, textcoords="offset points", fontsize=8,
                        color=colors(i % 10), ha="left" if off[0] >= 0 else "right")
    for j, fid in enumerate(instance.fire_ids):
        x, y = instance.fire_xy[j]
        extra = f" (t0={instance.ignition_time[j]:g})" if instance.ignition_time[j] > 0 else ""
        text = short(fid) + extra
        off = placer.place(x, y, text)
        if off is not None:
            ax.annotate(text, (x, y), xytext=off, textcoords="offset points", fontsize=8,
                        ha="left" if off[0] >= 0 else "right")
    return placer.hidden


def _legend(ax: Axes, missed: bool, hidden: int) -> None:
    """The key to the map's marks, beside the area (and how many ids overlapped and were left out)."""
    handles: list[Any] = [
        Line2D([], [], marker="o", ls="none", color="tab:red", alpha=0.6, ms=8,
               label="fire (initial radius)"),
        Line2D([], [], ls="--", lw=0.9, color="tab:red", label="critical radius (dashed)"),
        Line2D([], [], marker="^", ls="none", color="0.3", ms=8, label="UAV"),
        Line2D([], [], ls=":", lw=1.2, color="0.3", label="sensing radius (dotted)"),
        Line2D([], [], ls="-", lw=1.4, color="0.3", marker=">", ms=5, label="route"),
    ]
    if missed:
        handles.append(Line2D([], [], marker="x", ls="none", color="k", ms=8, mew=2,
                              label="missed fire"))
    if hidden:
        handles.append(Line2D([], [], ls="none", label=f"{hidden} id{'s' if hidden != 1 else ''} "
                                                      "not written (overlapping)"))
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8,
              frameon=False, borderaxespad=0.0)


def save_figure(ax: Axes, path: str, **kwargs: Any) -> None:
    """Save the figure of ``ax`` to ``path`` and close it."""
    fig: Any = ax.figure
    dpi = kwargs.pop("dpi", 120)
    # the tight box holds every text drawn; should one still be huge, keep the figure's own
    # size rather than write a picture of hundreds of megapixels
    w, h = fig.get_size_inches()
    box = fig.get_tightbbox(fig.canvas.get_renderer())
    tight = box.width <= MAX_FIGURE_SCALE * w and box.height <= MAX_FIGURE_SCALE * h
    fig.savefig(path, bbox_inches="tight" if tight else None, dpi=dpi, **kwargs)
    plt.close(fig)
