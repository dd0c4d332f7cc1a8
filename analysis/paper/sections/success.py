"""The success-rate section (paper Table ``tab_SRresults``): the main study's missions and their success table."""

from __future__ import annotations

import numpy as np
import pandas as pd

from analysis.campaign import Task
from analysis.report import to_markdown
from analysis.stats import holm, two_sample_exact, wilson

from ..constants import METHODS, OBS, PAPER_RUNS, STUDY_SETS, published
from ..frames import cell_base, order, split_group
from ..section import Page, Section, Study
from ..tasks import study_tasks


def sizes(study: Study) -> dict[str, int]:
    """Runs per cell of the main study: every method's FO and the paper's two's PO at ``runs``,
    the peers' PO and the range-limited study at half, POG at a quarter, on every centre set."""
    half = max(study.runs // 2, 1)
    return {"main": study.runs, "peers PO": half, "shared PO": max(study.runs // 4, 1),
            "range": half, "centre sets": len(STUDY_SETS)}


def tasks(study: Study) -> list[Task]:
    """The main study's missions: every method on centre set 0, the paper's two on the others."""
    c = study.counts
    out = study_tasks(study.runs, spread_rate=study.spread_rate, methods=study.methods,
                      range_runs=c["range"], peer_runs=c["peers PO"], shared_runs=c["shared PO"])
    main_m = [m for m in study.methods if m in METHODS]
    for s in STUDY_SETS[1:]:
        # the paper's two methods, FO and PO, on every further centre set (same groups: the
        # tables pool the sets and quote their spread)
        out += study_tasks(study.runs, spread_rate=study.spread_rate, set_seed=s, methods=main_m,
                           peer_runs=0)
    return out


def success_table(df: pd.DataFrame) -> pd.DataFrame:
    """Success % per main-study cell beside the paper's: Wilson 95 %, Fisher against its 100 runs, Holm."""
    pidx = {(r["team"], r["observability"], r["n_fires"], r["method"]): r
            for r in published()["mission_indices"]}
    succ = []
    for (team, obs, n, m), g in split_group(df).groupby(["team", "obs", "nf", "method"], sort=True):
        p = pidx.get((team, obs, int(n), m))
        ok = g["ok"]
        sr = 100.0 * float(ok.mean())
        base = cell_base(team, obs, n, m, g)
        lo, hi = wilson(int(ok.sum()), len(g))
        ps = p["success_rate"] if p else np.nan
        # both samples carry sampling error: a two-sided exact test against the paper's 100
        # runs (Fisher), Holm-adjusted over the cells below
        p2 = (two_sample_exact(int(ok.sum()), len(g), int(round(ps)), PAPER_RUNS)
              if p else np.nan)
        succ.append(dict(base, success_ours=sr, ci95_low=lo, ci95_high=hi, success_paper=ps,
                         diff=sr - ps, p_two_sample=p2))
    st = pd.DataFrame(succ)
    if len(st):
        st["p_holm"] = holm(st["p_two_sample"].tolist())
        st["differs_holm_5pct"] = [None if q != q else bool(q < 0.05) for q in st["p_holm"]]
    return order(st)


def fmt_success(t: pd.DataFrame) -> pd.DataFrame:
    """The success table as the page shows it (CI, p-values and Holm's verdict as text)."""
    out = t[["team", "obs", "n_fires", "method", "runs", "sets", "success_ours"]].copy()
    out["sd over sets (pp)"] = [f"{x:.1f}" if x == x else "-" for x in t["set_sd"]]
    out["95% CI (Wilson)"] = [f"{a:.0f}-{b:.0f}" for a, b in zip(t["ci95_low"], t["ci95_high"], strict=True)]
    out["paper"] = t["success_paper"]
    out["diff"] = t["diff"]
    out["p (Fisher, vs paper's 100 runs)"] = [f"{x:.3f}" if x == x else "-" for x in t["p_two_sample"]]
    out["p Holm"] = [f"{x:.3f}" if x == x else "-" for x in t["p_holm"]]
    out["differs (Holm 5%)"] = t["differs_holm_5pct"].map({True: "yes", False: "no"}).fillna("-")
    return out



def write(page: Page) -> list[str]:
    """``paper_success.csv`` (every sharing model) and the FO/PO table beside the paper's."""
    su_all = page.cached("success", success_table)
    page.csv(su_all, "paper_success.csv")
    su_main = su_all[su_all["obs"].isin(list(OBS))] if len(su_all) else su_all
    if not len(su_main):
        return []
    return ["## Success rate (%) — paper Table `tab_SRresults`", "",
            "FO and PO as the paper defines them (PO: each UAV plans only the fires it has "
            "detected itself, `D_i`). Beside the paper's two methods, creds-exchange and the "
            "CBBA peer (no paper value). `p`: two-sided Fisher exact test of our runs "
            "against the paper's 100 runs of the cell (both samples carry sampling error); "
            "`p Holm`: Holm's adjustment over every cell of this table with a paper value; "
            "`differs` says whether the adjusted p is below 0.05.", "",
            to_markdown(fmt_success(su_main), 1), ""]


SECTION = Section("success", write, tasks, sizes)
