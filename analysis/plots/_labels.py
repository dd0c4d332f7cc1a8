"""Labels on the map plots: bounded length, no overlap, kept inside the figure."""

from __future__ import annotations

from collections.abc import Sequence

from matplotlib.axes import Axes

#: Longest id or name drawn on a map (longer ones end in an ellipsis): the saved figure grows
#: to hold every text, so an unbounded id would make an unbounded PNG.
MAX_LABEL = 24
#: Longest title drawn above a map.
MAX_TITLE = 60

#: Offsets (points) tried in turn for a label beside its anchor: above right, below right,
#: above left, below left, further above and below.
OFFSETS: tuple[tuple[float, float], ...] = ((4, 4), (4, -11), (-4, 4), (-4, -11),
                                            (4, 13), (4, -20), (-4, 13), (-4, -20))


def short(text: str, limit: int = MAX_LABEL) -> str:
    """``text`` cut to ``limit`` characters, the last one an ellipsis when cut."""
    return text if len(text) <= limit else text[:max(limit - 1, 1)] + "\u2026"


class LabelPlacer:
    """Greedy placement of text labels beside anchors, without overlapping each other.

    Each label is tried at the :data:`OFFSETS` around its anchor; the first
    position whose box neither overlaps a placed label nor leaves the axes is
    kept. A label with no free position is left out and counted in
    :attr:`hidden`. Boxes are estimated from the font size (no renderer).

    Parameters
    ----------
    ax
        The axes, with its final limits (and aspect) set.
    fontsize
        Font size of the labels (points).
    """

    def __init__(self, ax: Axes, fontsize: float) -> None:
        ax.apply_aspect()
        self.ax = ax
        self.fontsize = fontsize
        fig = ax.figure
        self.px = fig.dpi / 72.0  # pixels per point
        self.bounds = ax.get_window_extent()
        self.boxes: list[tuple[float, float, float, float]] = []
        self.hidden = 0

    def block(self, x: float, y: float, radius_pt: float = 4.0) -> None:
        """Keep labels off a marker at data point ``(x, y)``."""
        cx, cy = self.ax.transData.transform((x, y))
        r = radius_pt * self.px
        self.boxes.append((cx - r, cy - r, cx + r, cy + r))

    def _box(self, x: float, y: float, text: str, dx: float,
             dy: float) -> tuple[float, float, float, float]:
        cx, cy = self.ax.transData.transform((x, y))
        w = 0.6 * self.fontsize * len(text) * self.px
        h = 1.15 * self.fontsize * self.px
        x0 = cx + dx * self.px if dx >= 0 else cx + dx * self.px - w
        y0 = cy + dy * self.px
        return (x0, y0, x0 + w, y0 + h)

    def place(self, x: float, y: float, text: str,
              offsets: Sequence[tuple[float, float]] = OFFSETS) -> tuple[float, float] | None:
        """A free offset (points) for ``text`` at data point ``(x, y)``, or ``None`` (hidden)."""
        b = self.bounds
        for dx, dy in offsets:
            box = self._box(x, y, text, dx, dy)
            inside = (box[0] >= b.x0 and box[2] <= b.x1 and box[1] >= b.y0 and box[3] <= b.y1)
            if inside and not any(_overlap(box, o) for o in self.boxes):
                self.boxes.append(box)
                return (dx, dy)
        self.hidden += 1
        return None


def _overlap(a: tuple[float, float, float, float], b: tuple[float, float, float, float]) -> bool:
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]
