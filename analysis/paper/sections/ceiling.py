"""The optimal-ceiling section: every FO study instance solved exactly, beside the missions' success."""

from __future__ import annotations

import json

import pandas as pd

from analysis.campaign import Task
from analysis.report import to_markdown

from ..constants import EXCHANGE
from ..frames import split_group
from ..section import Page, Section, Study

#: The groups of the exact runs (:mod:`analysis.ceiling`).
EXACT_GROUP = r"-exact-\d+$"


def write(page: Page) -> list[str]:
    """``paper_ceiling.csv`` and the ceiling table (:mod:`analysis.ceiling`) beside the missions' success."""
    df = page.df
    exact = df["instance_group"].astype(str).str.contains(EXACT_GROUP)
    if not exact.any():
        return []
    from analysis.ceiling import ceiling_table

    st = split_group(df).rename(columns={"nf": "n_fires_cell"})
    # the missions on the very instances the exact method solved (the main cells run on
    # several centre sets; the ceiling on the first one only)
    st = st[st["instance_hash"].isin(set(df.loc[exact, "instance_hash"]))]
    missions = pd.DataFrame({"team": st["team"], "obs": st["obs"], "n_fires": st["n_fires_cell"],
                             "method": st["method"], "success": st["success"].astype(float)})
    tab = ceiling_table(df, missions)
    page.csv(tab, "paper_ceiling.csv")
    ex = df[exact]
    methods = ", ".join(sorted(ex["method"].unique()))
    limits = sorted({json.loads(x).get("time_limit") if isinstance(x, str) else x.get("time_limit")
                     for x in ex["params"]} - {None})
    cols = ["team", "fires", "instances", "optimal success %", "proven", "unknown",
            "creds FO mission success %", "baseline FO mission success %",
            f"{EXCHANGE} FO mission success %", f"{EXCHANGE} FO below ceiling (pp)",
            "creds PO mission success %", "baseline PO mission success %",
            f"{EXCHANGE} PO mission success %",
            "creds gap to optimum % (mean)", "creds gap n", "creds worse count",
            "baseline gap to optimum % (mean)", "baseline gap n",
            f"{EXCHANGE} gap to optimum % (mean)", f"{EXCHANGE} gap n", f"{EXCHANGE} worse count",
            "exact median s"]
    cols = [c for c in cols if c in tab.columns]
    return ["## The optimal ceiling (FO static optimum)", "",
            f"Every FO study instance of centre set 0 solved exactly by `{methods}` "
            f"(time limit {', '.join(f'{t:g}' for t in limits)} s per instance; `analysis/ceiling.py`). "
            "Under FO a mission is one plan made at t = 0, so the static optimum is the best any "
            "planner can do: `optimal success %` counts instances where a plan saving every fire "
            "exists (found), `proven` those whose exact run ended `optimal`, `unknown` those "
            "where no saving plan was found but the count bound still allows one. PO columns are "
            "set against the same FO optimum (a clairvoyant ceiling). The gap is "
            "(area - optimum) / optimum of the static plan (t = 0), over the `gap n` instances "
            "with a proven optimum where the heuristic saves as many fires; `worse count` "
            "counts instances where it saves fewer.", "", to_markdown(tab[cols], 2), ""]


def tasks(study: Study) -> list[Task]:
    """With ``study.exact``: the exact runs and the static plans of every FO study instance."""
    if not study.exact:
        return []
    from analysis.ceiling import STATIC_METHODS, ceiling_tasks

    return ceiling_tasks(study.runs, study.exact, study.exact_time_limit,
                         spread_rate=study.spread_rate,
                         static_methods=tuple(dict.fromkeys((*STATIC_METHODS, *study.methods))))


SECTION = Section("ceiling", write, tasks)
