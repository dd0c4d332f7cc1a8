"""The paired section: every method against CREDS on the same missions."""

from __future__ import annotations

from analysis.report import to_markdown

from ..paired import paired_stats
from ..section import Page, Section


def write(page: Page) -> list[str]:
    """``paper_paired.csv`` and the paired table (the method in ``a``, CREDS in ``b``)."""
    t = page.cached("paired", paired_stats)
    if t.empty:
        return []
    page.csv(t, "paper_paired.csv")
    show = t.drop(columns=["b"]).rename(columns={
        "a": "method", "success a %": "method success %", "success b %": "CREDS success %",
        "b (a only)": "b (method only)", "c (b only)": "c (CREDS only)",
        "completion a-b median (min)": "completion method-CREDS median (min)",
        "FER a-b median": "FER method-CREDS median"})
    return ["## Every method against CREDS on the same missions (paired)", "",
            "Same instances and mission seeds. Success: `b (method only)` = missions the method "
            "saves and CREDS does not, `c (CREDS only)` the reverse; `p McNemar` the two-sided exact McNemar "
            "p-value (`analysis.stats.mcnemar_exact`: exact binomial test of b among b + c at 1/2). "
            "Indices over the `both ok` missions (both succeeded): median of the paired difference "
            "method - CREDS and the two-sided Wilcoxon signed-rank p-value "
            "(`analysis.stats.wilcoxon_paired`). Up to 18 cells (obs x team x fires) and 3 tests "
            "per method: each `... Holm` column is the p-value adjusted by Holm's step-down over "
            "the cells of that method and test (`analysis.stats.holm`); a difference is called "
            "significant on this page only when its Holm-adjusted p is below 0.05.", "",
            to_markdown(show, 3), ""]


SECTION = Section("paired", write)
