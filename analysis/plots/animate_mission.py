"""Animation of a simulated mission (matplotlib; GIF through Pillow, no ffmpeg needed)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.animation import FuncAnimation, PillowWriter
from matplotlib.axes import Axes
from matplotlib.patches import Circle
from matplotlib.transforms import offset_copy

from analysis.plots._frame import draw_area_frame
from analysis.plots._labels import LabelPlacer, short
from creds.mission import MODE_NAMES, SEARCH, MissionResult
from creds.mission.oms import LEVEL_NAMES
from instances import Instance

#: Most frames an animation may have (``--frames``): 1,000 s of GIF at 10 fps; beyond, the
#: frame index alone would take gigabytes (``--frames 100000000``) and the trace, one
#: instant per search step, rarely has that many instants anyway.
MAX_FRAMES = 10_000


def animate_mission(instance: Instance, result: MissionResult, path: str | Path | None = None, *,
                    ax: Axes | None = None, frames: int = 120, fps: int = 10, dpi: int = 80,
                    tail: float = 120.0) -> FuncAnimation:
    """Animate the mission: fires growing and shrinking, UAVs with sensing circles, routes, clock.

    Each frame shows the fires at their radius (dark red while unknown to the
    team, red once known, green ring once out), every UAV with its sensing
    disc, its recent track (``tail`` seconds), its mode (and OMS level while
    searching), dashed lines along its planned route (the latest plan, fires
    not yet started), and the clock.

    Parameters
    ----------
    instance
        The simulated instance.
    result
        :func:`creds.mission.simulate`'s result, with a trace.
    path
        Write a GIF here (``PillowWriter``) if given.
    ax
        Axes to draw on; a new figure's axes if omitted.
    frames
        Number of frames, spread evenly over the trace (at most :data:`MAX_FRAMES`;
        a trace with fewer instants gives one frame per instant).
    fps
        Frames per second of the GIF.
    dpi
        Resolution of the GIF.
    tail
        Length of the track drawn behind each UAV (s).

    Returns
    -------
    FuncAnimation
        The animation (already saved if ``path`` was given).
    """
    if not 2 <= int(frames) <= MAX_FRAMES:
        raise ValueError(f"--frames: {frames} frames is outside 2..{MAX_FRAMES:,} (an animation "
                         f"of the mission's trace has at most {MAX_FRAMES:,} frames)")
    tr = result.trace
    if tr is None:
        raise ValueError("the mission has no trace: simulate with record_trace=True")
    if ax is None:
        fig0, ax = plt.subplots(figsize=(6, 6))
        fig0.subplots_adjust(left=0.11, right=0.97, bottom=0.08, top=0.94)
    fig = ax.figure
    colors = plt.get_cmap("tab10")
    m, n = instance.n_uavs, instance.n_fires
    idx = np.unique(np.linspace(0, len(tr.times) - 1, max(2, frames)).round().astype(int))
    draw_area_frame(ax, instance)
    ax.set_title(f"{short(instance.name, 36)}: {short(result.planner, 16)}, "
                 f"{result.observability} observability", fontsize=9)
    placer = LabelPlacer(ax, 7)
    for x, y in instance.fire_xy.tolist():
        placer.block(x, y, 3.0)
    fire_patches = []
    for j in range(n):
        x, y = instance.fire_xy[j]
        c = Circle((x, y), instance.radius[j], color="tab:red", alpha=0.7, lw=0)
        ax.add_patch(c)
        fire_patches.append(c)
        text = short(instance.fire_ids[j])
        off = placer.place(x, y, text)  # inside the axes, overlapping no other id
        if off is not None:
            ax.annotate(text, (x, y), xytext=off, textcoords="offset points", fontsize=7,
                        ha="left" if off[0] >= 0 else "right")
    # UAV tags move with the UAV: beside it in points (not metres, whatever the area's size),
    # on its left in the right part of the area and above it near the bottom, so that they
    # stay inside the frame
    page: Any = fig
    tag_at = {(sx, sy): offset_copy(ax.transData, fig=page, x=6 * sx, y=(8 if sy > 0 else -14),
                                    units="points") for sx in (1, -1) for sy in (1, -1)}
    sense, dots, tracks, routes, tags = [], [], [], [], []
    for i in range(m):
        col = colors(i % 10)
        s = Circle(tuple(tr.positions[0, i]), instance.sensing_radius[i], fill=False, ls=":", lw=0.9,
                   color=col)
        ax.add_patch(s)
        sense.append(s)
        (d,) = ax.plot([], [], marker="o", color=col, ms=7, mec="k", mew=0.6, ls="none")
        (tk,) = ax.plot([], [], color=col, lw=1.0)
        (rt,) = ax.plot([], [], color=col, lw=0.8, ls="--", alpha=0.8)
        tg = ax.text(0, 0, "", fontsize=7, color=col, clip_on=True)
        dots.append(d)
        tracks.append(tk)
        routes.append(rt)
        tags.append(tg)
    clock = ax.text(0.02, 0.97, "", transform=ax.transAxes, fontsize=10, va="top",
                    bbox={"facecolor": "w", "alpha": 0.8, "lw": 0})
    replan_times = np.array([r.time for r in result.replans]) if result.replans else np.zeros(0)

    def draw(k: int) -> list:
        t = float(tr.times[k])
        for j, c in enumerate(fire_patches):
            r = tr.radii[k, j]
            if math.isnan(r):
                c.set_visible(False)
                continue
            c.set_visible(True)
            if r > 0:
                c.set_radius(r)
                c.set_fill(True)
                c.set_linewidth(0)
                c.set_color("tab:red" if tr.known[k, j] else "darkred")
                c.set_alpha(0.75 if tr.known[k, j] else 0.45)
            else:
                c.set_radius(instance.radius[j])
                c.set_fill(False)
                c.set_linewidth(1.2)
                c.set_color("tab:green")
                c.set_alpha(0.9)
        plan = None
        if replan_times.size and t >= replan_times[0]:
            plan = result.replans[int(np.searchsorted(replan_times, t, side="right") - 1)].routes
        lo = int(np.searchsorted(tr.times, t - tail))
        for i in range(m):
            p = tr.positions[k, i]
            sense[i].center = (p[0], p[1])
            dots[i].set_data([p[0]], [p[1]])
            tracks[i].set_data(tr.positions[lo:k + 1, i, 0], tr.positions[lo:k + 1, i, 1])
            mode = int(tr.modes[k, i])
            label = MODE_NAMES[mode]
            if mode == SEARCH and tr.levels[k, i] >= 0:
                label += f" ({LEVEL_NAMES[tr.levels[k, i]]})"
            sx = -1 if p[0] > 0.6 * instance.width else 1
            sy = 1 if p[1] < 0.1 * instance.height else -1
            tags[i].set_transform(tag_at[(sx, sy)])
            tags[i].set_horizontalalignment("left" if sx > 0 else "right")
            tags[i].set_position((p[0], p[1]))
            tags[i].set_text(f"{short(instance.uav_ids[i])} {label}")
            xs, ys = [p[0]], [p[1]]
            if plan is not None:
                for j in plan[i]:
                    if not (np.isfinite(result.fire_start[j]) and result.fire_start[j] <= t):
                        xs.append(instance.fire_xy[j, 0])
                        ys.append(instance.fire_xy[j, 1])
            routes[i].set_data(xs if len(xs) > 1 else [], ys if len(ys) > 1 else [])
        out = int(np.sum(tr.radii[k] == 0))
        clock.set_text(f"t = {t:6.0f} s   quenched {out}/{n}")
        return [*fire_patches, *sense, *dots, *tracks, *routes, *tags, clock]

    anim = FuncAnimation(fig, draw, frames=idx.tolist(), blit=False,  # type: ignore[arg-type]
                         interval=1000 / fps)
    if path is not None:
        anim.save(str(path), writer=PillowWriter(fps=fps), dpi=dpi)
        plt.close(fig)  # type: ignore[arg-type]
    return anim
