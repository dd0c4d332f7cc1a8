"""What the mission tests read off a simulated mission: a UAV's position on its exact segments."""

from __future__ import annotations

import math

import numpy as np


def pos_at(seg: np.ndarray, t: float) -> np.ndarray:
    """Position on a UAV's exact segment history (rows ``t0 t1 x0 y0 x1 y1 ...``) at time ``t``."""
    k = max(int(np.searchsorted(seg[:, 0], t, side="right") - 1), 0)
    t0, t1, x0, y0, x1, y1 = seg[k, :6]
    if not math.isfinite(t1) or t1 <= t0:
        return np.array([x0, y0])
    f = min(max((t - t0) / (t1 - t0), 0.0), 1.0)
    return np.array([x0 + f * (x1 - x0), y0 + f * (y1 - y0)])
