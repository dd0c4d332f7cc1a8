"""Shared fixtures: small generated instance sets and the methods available now."""

from __future__ import annotations

from pathlib import Path

import pytest

from analysis import registry
from instances import generators


def heuristics(k: int = 3) -> list[str]:
    """Up to ``k`` fast heuristics that are importable here (edf always is)."""
    return [m for m in ("edf", "creds", "greedy", "baseline") if registry.available(m)][:k]


@pytest.fixture(scope="session")
def set20(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """20 uniform instances, 3 UAVs x 8 fires, in a set folder ``set20``."""
    out = tmp_path_factory.mktemp("sets") / "set20"
    generators.generate_set(out, "uniform", 20, seed=11, n_uavs=3, n_fires=8)
    return out
