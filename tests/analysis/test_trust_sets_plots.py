"""Plots whose series, labels and legends can all be seen."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

from analysis.cli import main  # noqa: E402
from instances import Instance, library  # noqa: E402


def _extents(fig, texts):  # type: ignore[no-untyped-def]
    r = fig.canvas.get_renderer()
    return [t.get_window_extent(r) for t in texts if t.get_visible() and t.get_text()]


def _overlaps(a, b) -> bool:  # type: ignore[no-untyped-def]
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


def _crowded() -> Instance:
    """30 fires in a 1 km area, 20 of them within a few metres (ids that would overlap)."""
    from instances import generators

    doc = generators.uniform(3, 30, 4).to_dict()
    for k, f in enumerate(doc["fires"][:20]):
        f["x"], f["y"] = 500.0 + 3.0 * (k % 5), 500.0 + 2.0 * (k // 5)
    return Instance.from_dict(doc)


def test_show_has_a_legend_for_its_circles_and_no_overlapping_ids() -> None:
    from analysis.plots.plot_instance import plot_instance

    inst = _crowded()
    ax = plot_instance(inst)
    fig = ax.figure
    fig.canvas.draw()
    legend = ax.get_legend()
    assert legend is not None
    names = [t.get_text() for t in legend.get_texts()]
    assert any("critical radius" in n and "dashed" in n for n in names)
    assert any("sensing radius" in n and "dotted" in n for n in names)
    assert any("not written" in n for n in names)  # crowded ids left out are counted
    boxes = _extents(fig, [t for t in ax.texts])
    assert boxes
    for i, a in enumerate(boxes):
        for b in boxes[i + 1:]:
            assert not _overlaps(a, b), "two ids drawn over each other"
    plt.close(fig)


def test_show_of_a_huge_id_is_a_small_picture(tmp_path: Path, capsys) -> None:
    from PIL import Image

    doc = library.load("paper-example").to_dict()
    doc["name"] = "N" * 100_000
    doc["fires"][0]["id"] = "F" * 100_000
    doc["uavs"][0]["id"] = "U" * 100_000
    src = tmp_path / "long.json"
    src.write_text(json.dumps(doc))
    png = tmp_path / "long.png"
    assert main(["show", str(src), "-o", str(png)]) == 0
    capsys.readouterr()
    with Image.open(png) as im:
        w, h = im.size
    assert w * h < 4_000_000, (w, h)


def test_success_vs_ratio_keeps_equal_series_visible() -> None:
    from analysis.plots.plot_success_ratio import plot_success_ratio

    rows = []
    for method in ("creds", "routes"):
        for n in (10, 15, 20):
            for s in range(4):
                rows.append({"method": method, "n_fires": n, "n_uavs": 5, "status": "feasible",
                             "success": s < (25 - n) // 5})
    ax = plot_success_ratio(pd.DataFrame(rows))
    a, b = ax.get_lines()[:2]
    assert np.array_equal(a.get_ydata(), b.get_ydata())  # equal rates...
    assert a.get_marker() != b.get_marker()  # ...told apart by their markers
    assert np.array_equal(a.get_xdata(), b.get_xdata())  # the data stay exact...
    xy = np.column_stack([a.get_xdata(), a.get_ydata()]).astype(float)
    pa, pb = a.get_transform().transform(xy), b.get_transform().transform(xy)
    assert np.all(np.abs(pa[:, 0] - pb[:, 0]) >= 3)  # ...drawn side by side (pixels)
    assert a.get_zorder() > b.get_zorder()  # the first (creds) on top
    lo, hi = ax.get_xlim()
    assert lo < 2.0 and hi > 4.0  # the axes hold the data (ratios 2, 3, 4)
    ylo, yhi = ax.get_ylim()
    assert ylo <= 0 and yhi >= 75
    plt.close(ax.figure)


def test_indices_box_labels_clear_of_the_ticks() -> None:
    from analysis.plots.plot_indices_box import plot_indices_box

    rng = np.random.default_rng(0)
    rows = [{"method": m, "n_fires": n, "status": "feasible", "success": True,
             "completion_time": float(rng.uniform(100, 1500)),
             "quench_time": float(rng.uniform(100, 1700)), "fer": float(rng.uniform(0.4, 2.9))}
            for m in ("creds", "edf", "routes") for n in (4, 5, 6) for _ in range(6)]
    df = pd.DataFrame(rows)
    fig, axes = plt.subplots(1, 3, figsize=(13, 4))
    for ax, col in zip(axes, ("completion_time", "quench_time", "fer"), strict=True):
        plot_indices_box(df, col, ax=ax)
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    for k, ax in enumerate(axes):
        label = ax.yaxis.label.get_window_extent(r)
        ticks = _extents(fig, ax.get_yticklabels())
        assert not any(_overlaps(label, t) for t in ticks), f"panel {k}: y label over its ticks"
        if k:
            left = axes[k - 1].get_tightbbox(r)
            assert label.x0 >= left.x1 - 1, f"panel {k}: y label over the panel on its left"
    plt.close(fig)


@pytest.mark.parametrize("corner", ["right", "bottom-right"])
def test_animation_labels_stay_inside_the_frame(corner: str) -> None:
    from analysis import registry
    from analysis.plots.animate_mission import animate_mission
    from creds import mission

    doc = library.load("paper-example").to_dict()
    doc["name"] = "a-rather-long-instance-name-" * 8
    # UAVs at the edge of the area, fires at the right edge: their labels used to run off
    for u in doc["uavs"]:
        u["x"], u["y"] = 1000.0, (0.0 if corner == "bottom-right" else 500.0)
    for k, f in enumerate(doc["fires"]):
        f["x"] = 995.0 - 40.0 * (k % 2)
    doc.pop("meta", None)
    inst = Instance.from_dict(doc)
    res = mission.simulate(inst, registry.get("edf"), "full", 0, record_trace=True)
    anim = animate_mission(inst, res, None, frames=4)
    fig = anim._fig  # type: ignore[attr-defined]
    anim._func(0)  # type: ignore[attr-defined]  # the first frame: UAVs at their start
    fig.canvas.draw()
    page = fig.bbox
    ax = fig.axes[0]
    for box in _extents(fig, [*ax.texts, ax.title]):
        assert box.x0 >= page.x0 - 1 and box.x1 <= page.x1 + 1, "a label runs off the picture"
        assert box.y0 >= page.y0 - 1 and box.y1 <= page.y1 + 1, "a label runs off the picture"
    plt.close(fig)
