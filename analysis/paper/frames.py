"""Readings of the stored runs shared by the study's sections: centre sets, cells, the paper's row order."""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from .constants import DEFAULT_METHODS, OBS_ORDER, TEAMS

#: Group of a main-study mission: ``<team>-<FO|PO|POR|POG>-<n_fires>``.
MAIN_GROUP = r"^(homogeneous|heterogeneous)-(FO|PO|POR|POG)-\d+$"


def centre_sets(d: pd.DataFrame) -> pd.Series:
    """The fire-centre set of each stored run, read from its instance name (``-set<k>-``);
    ``"0"`` when the frame has no names (the first set), ``"?"`` for a name without one."""
    if "instance_name" not in d:
        return pd.Series("0", index=d.index)
    return d["instance_name"].astype(str).str.extract(r"-set(\d+)-")[0].fillna("?")


def split_group(df: pd.DataFrame) -> pd.DataFrame:
    """The main study's missions, with their cell read from the group: ``team``, ``obs``, ``nf``."""
    d = df[df["instance_group"].astype(str).str.match(MAIN_GROUP)].copy()
    if d.empty:
        return d.assign(team=pd.Series(dtype=str), obs=pd.Series(dtype=str),
                        nf=pd.Series(dtype=int))
    parts = d["instance_group"].str.split("-", expand=True)
    d["team"], d["obs"], d["nf"] = parts[0], parts[1], parts[2].astype(int)
    return d


def cell_base(team: str, obs: str, n: int, m: str, g: pd.DataFrame) -> dict[str, Any]:
    """The leading columns of a main-study cell's row: its key, runs, errors and centre sets.

    ``sets`` is the number of fire-centre sets of the cell and ``set_sd`` the
    standard deviation of the success rate over them (pp).
    """
    base: dict[str, Any] = {"team": team, "obs": obs, "n_fires": int(n), "method": m,
                            "runs": len(g), "errors": int((g["status"] == "error").sum())}
    by_set = g["ok"].groupby(centre_sets(g)).mean()
    base["sets"] = len(by_set)
    base["set_sd"] = 100.0 * float(by_set.std(ddof=1)) if len(by_set) > 1 else np.nan
    return base


#: The paper's order of the values of a column, where it is not the natural one.
RANKS: dict[str, tuple[str, ...]] = {"team": tuple(TEAMS), "obs": tuple(OBS_ORDER)}


def sort_rows(t: pd.DataFrame, cols: Sequence[str],
              ranks: Mapping[str, Sequence[str]] = RANKS) -> pd.DataFrame:
    """``t`` sorted by ``cols``, a column of ``ranks`` in its listed order, the others as they are."""
    def key(s: pd.Series) -> pd.Series:
        if s.name in ranks:
            return s.map({v: i for i, v in enumerate(ranks[str(s.name)])})
        return s

    return t.sort_values(list(cols), key=key).reset_index(drop=True)


def order(t: pd.DataFrame) -> pd.DataFrame:
    """Rows in the paper's order: homogeneous first, FO before PO, fires, baseline before CREDS."""
    if t.empty:
        return t
    cols = [c for c in ("team", "obs", "n_fires", "method") if c in t.columns]
    return sort_rows(t, cols, {**RANKS, "method": tuple(DEFAULT_METHODS)})


def infos(d: pd.DataFrame) -> pd.Series:
    """Each run's ``info`` as a dict (stored as JSON text)."""
    return d["info"].map(lambda x: json.loads(x) if isinstance(x, str) else (x or {}))


def span(desc: pd.Series) -> str:
    """``100`` or ``20-100`` from a ``describe()`` of the runs per case."""
    if not len(desc):
        return "0"
    lo, hi = int(desc.get("min", 0)), int(desc.get("max", 0))
    return f"{lo}" if lo == hi else f"{lo}-{hi}"
