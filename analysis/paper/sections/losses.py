"""The loss-anatomy section: why the failed missions failed, per cell."""

from __future__ import annotations

import pandas as pd

from analysis.report import to_markdown

from ..frames import infos, order, split_group
from ..section import Page, Section


def loss_table(df: pd.DataFrame) -> pd.DataFrame:
    """Loss anatomy per cell: the share (%) of the failed missions' lost fires by reason.

    Read from each failed mission's stored ``info["losses"]``
    (:func:`creds.mission.loss_anatomy.loss_anatomy`); missions stored before the
    anatomy existed have none and are counted under ``unrecorded``.
    """
    from creds.mission.loss_anatomy import shares

    d = split_group(df)
    if d.empty:
        return pd.DataFrame()
    d = d[~d["ok"].astype(bool)]
    rows = []
    for (team, obs, n, m), g in d.groupby(["team", "obs", "nf", "method"], sort=True):
        reasons: list[str] = []
        for info in infos(g):
            losses = info.get("losses")
            reasons += ["unrecorded"] if losses is None else [r["reason"] for r in losses]
        nl = len(reasons)
        rows.append({"team": team, "obs": obs, "n_fires": int(n), "method": m,
                     "failed missions": len(g), "lost fires": nl,
                     **{r: round(v, 1) for r, v in shares(reasons).items()},
                     "unrecorded": round(100.0 * reasons.count("unrecorded") / nl, 1) if nl else 0.0})
    return order(pd.DataFrame(rows)) if rows else pd.DataFrame()


def write(page: Page) -> list[str]:
    """``paper_losses.csv`` and its table."""
    lt = loss_table(page.df)
    if not len(lt):
        return []
    page.csv(lt, "paper_losses.csv")
    return ["## Loss anatomy: why the failed missions failed", "",
            "For every fire a failed mission lost, its reason from the mission's own record "
            "(`creds.mission.loss_anatomy`; a mission stops at its first loss): `never_detected`, "
            "`known_too_late` (no UAV that knew it could still start it in time), "
            "`never_planned` (a knower could have, no replan routed it), `dropped` (routed "
            "once, left out by a later replan), `skipped` (its UAV reached it too late), "
            "`queued` (its UAV was still busy before it). Share (%) of the lost fires per "
            "cell.", "", to_markdown(lt, 1), ""]


SECTION = Section("losses", write)
