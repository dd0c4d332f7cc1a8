"""Map of a simulated mission: trajectories by mode, detections, fires at a chosen time."""

from __future__ import annotations

import math

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.lines import Line2D
from matplotlib.patches import Circle

from analysis.plots._frame import draw_area_frame
from creds.mission import SEARCH, TRAVEL, MissionResult
from instances import Instance, physics


def plot_mission(instance: Instance, result: MissionResult, ax: Axes | None = None, *,
                 time: float | None = None, title: str | None = None, labels: bool = True) -> Axes:
    """Draw the mission up to ``time`` (default: its end).

    UAV paths come from the exact segment history: travel legs solid, OMS
    search dotted, in each UAV's colour; triangles mark the starts, circles
    the positions at ``time`` with the sensing disc. Fires are drawn at their
    radius at ``time`` (red while burning, faint ring of the initial size
    once out); a star marks where each fire was detected, a cross a lost fire.

    Parameters
    ----------
    instance
        The simulated instance.
    result
        :func:`creds.mission.simulate`'s result (its trace gives the radii).
    ax
        Axes to draw on; a new figure's axes if omitted.
    time
        Clock of the snapshot (s); the mission's end if omitted.
    title
        Axes title; a summary of the outcome if omitted.
    labels
        Write fire and UAV ids.

    Returns
    -------
    Axes
        The axes drawn on.
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 7))
    t = result.end_time if time is None else float(time)
    colors = plt.get_cmap("tab10")
    draw_area_frame(ax, instance)
    radii = _radii_at(result, instance, t)
    for j, fid in enumerate(instance.fire_ids):
        x, y = instance.fire_xy[j]
        r = radii[j]
        if math.isnan(r):  # not ignited yet
            ax.plot([x], [y], marker=".", color="0.6", ms=4)
        elif r > 0:
            ax.add_patch(Circle((x, y), r, color="tab:red", alpha=0.65, lw=0))
        else:
            ax.add_patch(Circle((x, y), instance.radius[j], fill=False, color="tab:green", lw=1.0))
        if result.fire_lost[j]:
            ax.plot([x], [y], marker="x", color="k", ms=10, mew=2)
        if labels:
            ax.annotate(fid, (x, y), xytext=(4, 4), textcoords="offset points", fontsize=8)
    for tt, kind, i, _j in result.events:
        if kind == "detect" and tt <= t:
            p = _position(result.segments[i], tt)
            ax.plot([p[0]], [p[1]], marker="*", color=colors(i % 10), ms=9, mec="k", mew=0.4)
    for i, uid in enumerate(instance.uav_ids):
        c = colors(i % 10)
        seg = result.segments[i]
        for row in seg:
            t0, t1, x0, y0, x1, y1, mode = row[:7]
            if t0 > t or not t1 > t0:
                continue
            if math.isfinite(t1) and t1 > t:
                f = (t - t0) / (t1 - t0)
                x1, y1 = x0 + f * (x1 - x0), y0 + f * (y1 - y0)
            if mode == TRAVEL:
                ax.plot([x0, x1], [y0, y1], color=c, lw=1.6)
            elif mode == SEARCH:
                ax.plot([x0, x1], [y0, y1], color=c, lw=0.8, ls=":")
        sx, sy = instance.uav_xy[i]
        ax.plot([sx], [sy], marker="^", color=c, ms=9, ls="none")
        p = _position(seg, t)
        ax.plot([p[0]], [p[1]], marker="o", color=c, ms=7, mec="k", mew=0.6)
        ax.add_patch(Circle((p[0], p[1]), instance.sensing_radius[i], fill=False, ls=":", lw=0.9,
                            color=c))
        if labels:
            ax.annotate(f"{uid} v={instance.speed[i]:g} q={instance.quench_rate[i]:g}", (sx, sy),
                        xytext=(4, -10), textcoords="offset points", fontsize=8, color=c)
    handles = [Line2D([], [], color="k", lw=1.6, label="travel"),
               Line2D([], [], color="k", lw=0.8, ls=":", label="OMS search"),
               Line2D([], [], color="w", marker="*", mfc="0.5", mec="k", ms=9, label="detection"),
               Line2D([], [], color="w", marker="^", mfc="0.5", ms=9, label="start")]
    ax.legend(handles=handles, loc="upper right", fontsize=7, framealpha=0.8)
    if title is None:
        outcome = "success" if result.success else f"failure ({result.reason}"
        if result.failed_fire:
            outcome += f": {result.failed_fire} at {result.failed_time:.0f} s"
        outcome += "" if result.success else ")"
        title = (f"{instance.name}: {result.planner}, {result.observability} observability, "
                 f"t = {t:.0f} s\n{outcome}, {result.n_replans} replans")
    ax.set_title(title, fontsize=9)
    return ax


def _position(seg: np.ndarray, t: float) -> np.ndarray:
    k = int(np.clip(np.searchsorted(seg[:, 0], t, side="right") - 1, 0, len(seg) - 1))
    t0, t1, x0, y0, x1, y1 = seg[k, :6]
    if not math.isfinite(t1) or t1 <= t0:
        return np.array([x0, y0])
    f = min(max((t - t0) / (t1 - t0), 0.0), 1.0)
    return np.array([x0 + f * (x1 - x0), y0 + f * (y1 - y0)])


def _radii_at(result: MissionResult, instance: Instance, t: float) -> np.ndarray:
    tr = result.trace
    if tr is None:  # no trace: growth only, 0 once quenched
        r = physics.radius_at(instance.radius, instance.spread_rate, instance.ignition_time, t)
        r = np.where(t < instance.ignition_time, np.nan, r)  # not the timing rule: no fire before ignition
        return np.where(result.fire_completion <= t, 0.0, r)
    k = int(np.clip(np.searchsorted(tr.times, t, side="right") - 1, 0, len(tr.times) - 1))
    return tr.radii[k]
