"""The partial-observability section: the paper's ``D_i`` beside range-limited and complete sharing."""

from __future__ import annotations

import math
from typing import Any

import pandas as pd

from analysis.report import to_markdown
from analysis.stats import wilson

from ..constants import COMM_RANGE, HOP_DT, RANGE, SHARED
from ..frames import order, split_group
from ..section import Page, Section


def po_sharing_table(df: pd.DataFrame) -> pd.DataFrame:
    """PO success and completion time per sharing model, per (team, fires, method).

    Models: ``PO`` (the paper's ``D_i``), ``POR`` (range-limited hop-by-hop
    relays), ``POG`` (complete instant sharing). Completion time: mean over
    the successful missions (min).
    """
    d = split_group(df)
    d = d[d["obs"].isin(["PO", RANGE, SHARED])]
    if d.empty or d["obs"].nunique() < 2:
        return pd.DataFrame()
    rows = []
    for (team, n, m), g in d.groupby(["team", "nf", "method"], sort=True):
        rec: dict[str, Any] = {"team": team, "n_fires": int(n), "method": m}
        for tag in ("PO", RANGE, SHARED):
            x = g[g["obs"] == tag]
            if x.empty:
                continue
            k = int(x["ok"].sum())
            lo, hi = wilson(k, len(x))
            good = x[x["ok"]]
            label = "D_i" if tag == "PO" else tag
            rec[f"{label} runs"] = len(x)
            rec[f"{label} success %"] = 100.0 * k / len(x)
            rec[f"{label} 95% CI"] = f"{lo:.0f}-{hi:.0f}"
            rec[f"{label} completion (min)"] = (float(good["completion_time"].mean()) / 60.0
                                                if len(good) else math.nan)
        rows.append(rec)
    return order(pd.DataFrame(rows))



def write(page: Page) -> list[str]:
    """``paper_po_sharing.csv`` and its table."""
    """PO under the paper's ``D_i`` beside range-limited and complete sharing."""
    t = po_sharing_table(page.df)
    if t.empty:
        return []
    page.csv(t, "paper_po_sharing.csv")
    return ["## Partial observability: the paper's D_i beside range-limited sharing", "",
            f"`D_i` (the success table's PO): a UAV knows only the fires it has detected itself "
            f"(the seed's `D_i`, `x_ij = 0` for `j` not in `D_i`; "
            f"`creds.mission.simulate(sharing=\"none\")`); the planners' consensus runs over the "
            f"complete graph, as in the paper. `POR`: detections are relayed hop by hop over the "
            f"range-limited graph (UAVs closer than {COMM_RANGE:g} m; one hop per {HOP_DT:g} s tick, "
            f"`sharing=\"hops\"`, `docs/mission.md`), and the planners' consensus runs over the "
            f"same range-limited graph at each planning instant (`comm_range={COMM_RANGE:g}`). "
            "`POG`: every detection reaches the whole team at once (complete graph, "
            "`sharing=\"graph\"`, the toolkit's earlier study setting). The runs of each model are "
            "the first runs of the same cases (same instances and mission seeds). Completion: "
            "mean over the successful missions.", "",
            to_markdown(t, 1), ""]


SECTION = Section("po_sharing", write)
