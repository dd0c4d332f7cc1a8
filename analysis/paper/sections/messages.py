"""The communication section: messages, kilobytes and planner calls per mission of the decentralized planners."""

from __future__ import annotations

import pandas as pd

from analysis.report import to_markdown

from ..frames import infos, sort_rows, split_group
from ..section import Page, Section


def messages_table(df: pd.DataFrame) -> pd.DataFrame:
    """Mean messages, kilobytes and planner calls per mission, per (obs, fires, method), both teams pooled."""
    d = split_group(df)
    if d.empty:
        return pd.DataFrame()
    info = infos(d)
    d = d.assign(messages=info.map(lambda i: i.get("messages")),
                 kbytes=info.map(lambda i: (i.get("bytes") / 1000.0) if i.get("bytes") is not None else None),
                 calls=info.map(lambda i: (i.get("n_replans") or 0) + 1),
                 relays=info.map(lambda i: i.get("relays")))
    rows = []
    for (obs, n, m), g in d.groupby(["obs", "nf", "method"], sort=True):
        msg = pd.to_numeric(g["messages"], errors="coerce").dropna()
        if msg.empty:
            continue
        rows.append({"obs": obs, "n_fires": int(n), "method": m, "missions": len(g),
                     "planner calls": float(g["calls"].mean()),
                     "messages": float(msg.mean()),
                     "kB": float(pd.to_numeric(g["kbytes"], errors="coerce").mean()),
                     "relayed detections": float(pd.to_numeric(g["relays"], errors="coerce").mean())})
    out = pd.DataFrame(rows)
    if out.empty:
        return out
    return sort_rows(out, ["obs", "n_fires", "method"])


def write(page: Page) -> list[str]:
    """``paper_messages.csv`` and its table."""
    t = messages_table(page.df)
    if t.empty:
        return []
    page.csv(t, "paper_messages.csv")
    return ["## Communication of the decentralized planners", "",
            "Per mission, mean over both teams' missions: planner calls, messages (one beliefs row "
            "per directed link and consensus iteration; creds-exchange adds its pair messages), "
            "kilobytes (`creds.comm` sizes: 8-byte header, 8-byte floats, 4-byte indices) and, "
            "under POR, detections relayed by a neighbour.", "", to_markdown(t, 1), ""]


SECTION = Section("messages", write)
