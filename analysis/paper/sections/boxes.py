"""The box-plot section: each team's mission indices of the successful FO and PO missions."""

from __future__ import annotations

import pandas as pd

from ..constants import OBS, TEAMS
from ..frames import split_group
from ..section import Page, Section


def team_cases(df: pd.DataFrame, team: str) -> pd.DataFrame:
    """A team's FO and PO study missions, times in minutes, ``case`` = ``<obs> <method>``."""
    d = split_group(df)
    d = d[(d["team"] == team) & d["obs"].isin(list(OBS))].copy()
    d["completion_time"] = d["completion_time"] / 60.0
    d["quench_time"] = d["quench_time"] / 60.0
    d["case"] = d["obs"] + " " + d["method"].map({"creds": "CREDS", "baseline": "base"}).fillna(d["method"])
    return d


def write(page: Page) -> list[str]:
    """``paper_box_<team>.png`` of every team with study missions, and the images."""
    lines: list[str] = []
    for team in TEAMS:
        if (split_group(page.df)["team"] == team).any():
            def draw(team: str = team) -> object:
                from analysis.plots.plot_indices_boxes import plot_indices_boxes

                return plot_indices_boxes(team_cases(page.df, team),
                                          title=f"{team} team: mission indices of the successful runs")

            page.figure(f"paper_box_{team}.png", draw, dpi=110)
        if (page.out / f"paper_box_{team}.png").exists():
            lines += [f"![{team} box plots](paper_box_{team}.png)", ""]
    return lines


SECTION = Section("boxes", write)
