"""What a section of the paper page is: its runs (:class:`Study`), its outputs (:class:`Page`), :class:`Section`."""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from analysis.campaign import Task


@dataclass
class Study:
    """The parameters of a study's grid, handed to every section's ``sizes`` and ``tasks``.

    Attributes
    ----------
    runs
        Runs per cell of the main tables (``--runs``).
    scal_runs
        Runs per point of the scalability figure (``--scal-runs``).
    spread_rate
        The fires' spread rate (``None``: the paper preset's).
    methods
        The planners of the study missions.
    exact, exact_time_limit
        The exact method of the optimal ceiling (``None``: none) and its seconds.
    counts
        Runs per cell of each part, filled from the sections' ``sizes`` and
        the given overrides before any ``tasks`` is called.
    """

    runs: int
    scal_runs: int
    spread_rate: float | None = None
    methods: Sequence[str] = ()
    exact: str | None = None
    exact_time_limit: float = 60.0
    counts: dict[str, int] = field(default_factory=dict)


class Page:
    """The outputs of one rendering: the stored runs, the output folder and the files written.

    Sections read the runs (``df``, ``meta``), write their tables and figures
    through :meth:`csv` and :meth:`figure` (each recorded in ``paths``) and
    share computed tables through :meth:`cached`.

    Parameters
    ----------
    df
        The stored runs (:func:`analysis.report.load`).
    out
        The output folder.
    db
        The results store (for the sections that reread it).
    meta
        The store's ``meta`` table.
    command, run_info, verify
        The command quoted on the page, what this invocation ran and how many
        stored missions to rerun (the header's lines).
    """

    def __init__(self, df: pd.DataFrame, out: Path, *, db: str | os.PathLike[str],
                 meta: Mapping[str, str],
                 command: str = "", run_info: Mapping[str, Any] | None = None,
                 verify: int = 0) -> None:
        self.df = df
        self.out = out
        self.db = db
        self.meta = dict(meta)
        self.command = command
        self.run_info = run_info
        self.verify = verify
        self.paths: dict[str, Path] = {}
        self._cache: dict[str, Any] = {}

    @property
    def spread(self) -> str:
        """The study's spread rate as stored (``unrecorded`` if the store does not say)."""
        return self.meta.get("paper_spread_rate", "unrecorded")

    def cached(self, name: str, compute: Callable[[pd.DataFrame], Any]) -> Any:
        """``compute(df)``, computed once per page under ``name``."""
        if name not in self._cache:
            self._cache[name] = compute(self.df)
        return self._cache[name]

    def csv(self, t: pd.DataFrame, name: str) -> Path:
        """Write ``t`` to ``out/name`` (no index)."""
        p = self.out / name
        t.to_csv(p, index=False)
        self.paths[name] = p
        return p

    def figure(self, name: str, draw: Callable[[], Any], dpi: int) -> Path:
        """Save the figure ``draw()`` returns to ``out/name`` (Agg backend, tight box) and close it."""
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig = draw()
        p = self.out / name
        fig.savefig(p, dpi=dpi, bbox_inches="tight")
        plt.close(fig)
        self.paths[name] = p
        return p


def no_tasks(study: Study) -> list[Task]:
    """The tasks of a section that only reads runs of the others."""
    return []


def no_sizes(study: Study) -> dict[str, int]:
    """The run counts of a section that has no runs of its own."""
    return {}


@dataclass(frozen=True)
class Section:
    """One section of the paper page: its missions, its run counts and its Markdown.

    Attributes
    ----------
    name
        A short name (for messages and the list of sections).
    write
        ``write(page) -> lines``: the section's Markdown lines (``[]`` when its
        runs are not in the store), its tables and figures written through the page.
    tasks
        ``tasks(study) -> [Task]``: the runs the section needs (``study.counts`` filled).
    sizes
        ``sizes(study) -> {part: runs}``: the runs per cell of its parts, as
        the page's "Runs per cell of each part" line lists them.
    """

    name: str
    write: Callable[[Page], list[str]]
    tasks: Callable[[Study], list[Task]] = no_tasks
    sizes: Callable[[Study], dict[str, int]] = no_sizes
