"""The optimal ceiling of the paper's study: every FO instance solved exactly.

Under full observability a mission of the study is one plan made at ``t = 0``
with every fire known and the UAVs at their starts, so the best outcome any
planner can reach is the optimum of the static instance. For every study
instance (team, number of fires, run ``k``: :func:`instances.generators.paper`)
this module stores one exact run (``kind="solve"``, group
``<team>-exact-<n>``) and the static plans of CREDS and the baseline (group
``<team>-static-<n>``), and tabulates per cell:

* **optimal success %**: instances on which a plan saving every fire was found
  (a found plan is proof that success is possible); with ``proven`` the number
  of instances whose exact run ended ``optimal`` (count and area certified);
  ``unknown`` counts instances where no plan saves every fire but the count
  bound still allows it (a time-out), so the true ceiling lies between the
  optimal success % and that plus ``unknown``;
* the FO missions' success % of CREDS and the baseline beside it (and of any
  other heuristic stored beside them, e.g. ``creds-exchange``), with how many
  percentage points each is below the ceiling;
* **CREDS' certified area gap**: ``(area - optimum) / optimum`` of the static
  CREDS plan, over the instances whose optimum is proven and which CREDS
  solves with the optimum's count (the one gap definition of
  :mod:`analysis.gaps`: relative to the reference, here a proven optimum);
  ``creds worse count`` counts instances where CREDS saves fewer fires than
  the optimum.

PO cells are shown against the same FO optimum: the clairvoyant ceiling of a
planner that would know every fire from the start.
"""

from __future__ import annotations

from collections.abc import Sequence

import pandas as pd

from analysis.campaign import Task, make_task
from analysis.paper.constants import FIRES, TEAMS
from instances import generators, objectives

#: The heuristics whose static plans are set against the optimum: the paper's two, CREDS first.
STATIC_METHODS = ("creds", "baseline")


def ceiling_tasks(runs: int, method: str, time_limit: float, *, spread_rate: float | None = None,
                  set_seed: int = 0, fires: Sequence[int] = FIRES,
                  teams: Sequence[str] = TEAMS,
                  static_methods: Sequence[str] = STATIC_METHODS) -> list[Task]:
    """Exact runs and static heuristic plans (``static_methods``) of every FO study instance."""
    sr = generators.PAPER_SPREAD_RATE if spread_rate is None else spread_rate
    tasks = []
    for team in teams:
        for n in fires:
            for k in range(runs):
                inst = generators.paper(n, team, run=k, set_seed=set_seed, spread_rate=sr)
                tasks.append(make_task(inst, method, kind="solve", seed=0,
                                       group=f"{team}-exact-{n}", time_limit=time_limit))
                for m in static_methods:
                    tasks.append(make_task(inst, m, kind="solve", seed=k,
                                           group=f"{team}-static-{n}"))
    return tasks


def ceiling_table(df: pd.DataFrame, missions: pd.DataFrame | None = None) -> pd.DataFrame:
    """Per (team, fires): optimal success %, proven, unknown, and the heuristics beside it.

    ``df`` holds the stored rows (:func:`analysis.report.load` or the store's
    dataframe); ``missions`` optionally the FO/PO mission rows with columns
    ``team``, ``obs``, ``n_fires``, ``method``, ``success``.
    """
    rows = []
    fig = objectives.CANONICAL  # the exact runs' and the static plans' objective
    groups = df["instance_group"].astype(str)
    ex = df[groups.str.match(r"^(homogeneous|heterogeneous)-exact-\d+$")]
    st = df[groups.str.match(r"^(homogeneous|heterogeneous)-static-\d+$")]
    # the paper's two first, then any other heuristic stored beside them (creds-exchange)
    methods = [*STATIC_METHODS, *sorted(set(st["method"]) - set(STATIC_METHODS))]
    for (grp), g in ex.groupby("instance_group", sort=False):
        team, _, n = str(grp).split("-")
        n_fires = int(n)
        g = g.drop_duplicates("instance_hash", keep="last")
        ok = g["status"] != "error"
        saved_all = (g["mitigated"] == g["n_fires"]) & ok
        proven = (g["status"] == "optimal") & ok
        count_open = ok & ~saved_all & (g["bound_mitigated"].fillna(g["n_fires"]) >= g["n_fires"])
        ceiling = 100.0 * float(saved_all.sum()) / max(1, len(g))
        row = {"team": team, "fires": n_fires, "instances": int(len(g)),
               "optimal success %": ceiling,
               "proven": int(proven.sum()), "unknown": int(count_open.sum()),
               "errors": int((~ok).sum()),
               "exact median s": float(g.loc[ok, "runtime_s"].median()) if ok.any() else float("nan")}
        opt = g[proven].set_index("instance_hash")
        s = st[st["instance_group"] == f"{team}-static-{n}"]
        for m in methods:
            sm = s[s["method"] == m].drop_duplicates("instance_hash", keep="last")
            sm = sm.set_index("instance_hash")
            both = sm.index.intersection(opt.index)
            same = [h for h in both if sm.at[h, "mitigated"] == opt.at[h, "mitigated"]]
            gaps = [objectives.rel_gap(float(sm.at[h, fig]), float(opt.at[h, fig]))
                    for h in same if float(opt.at[h, fig]) > 0]
            row[f"{m} static success %"] = (100.0 * float((sm["mitigated"] == sm["n_fires"]).sum())
                                            / max(1, len(sm)))
            row[f"{m} gap to optimum % (mean)"] = (100.0 * sum(gaps) / len(gaps)) if gaps else float("nan")
            row[f"{m} gap n"] = len(gaps)
            row[f"{m} worse count"] = int(sum(1 for h in both
                                              if sm.at[h, "mitigated"] < opt.at[h, "mitigated"]))
        if missions is not None and len(missions):
            for obs in ("FO", "PO"):
                for m in [*methods, *sorted(set(missions["method"]) - set(methods))]:
                    mm = missions[(missions["team"] == team) & (missions["obs"] == obs)
                                  & (missions["n_fires"] == n_fires) & (missions["method"] == m)]
                    rate = 100.0 * float(mm["success"].mean()) if len(mm) else float("nan")
                    row[f"{m} {obs} mission success %"] = rate
                    if obs == "FO":  # percentage points below the optimal ceiling
                        row[f"{m} FO below ceiling (pp)"] = ceiling - rate
        rows.append(row)
    out = pd.DataFrame(rows)
    if len(out):
        out = out.sort_values(["team", "fires"], ascending=[False, True]).reset_index(drop=True)
    return out
