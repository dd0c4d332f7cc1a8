"""The claims section: the paper's qualitative claims checked on the tables, and the deadlock variants they need."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import pandas as pd

from analysis.campaign import Task, make_task
from analysis.report import to_markdown
from analysis.stats import mcnemar_paired
from instances import generators

from ..constants import FIRES, MISSION, OBS, TEAMS
from ..frames import centre_sets
from ..paired import paired_stats
from ..section import Page, Section, Study
from ..tables import TABLES
from ..tasks import paper_options, spread_rate_of

#: Variants of the baseline for two of the seed's claims about deadlocks (FO, set 0): no
#: deadlock removal (``w2 = 0``: the assignment held at the cap is kept) and a cap of 9m.
DEADLOCK_VARIANTS: dict[str, dict[str, Any]] = {"noremoval": {"w2": 0}, "cap9m": {"max_iter": 45}}
DEADLOCK_FIRES = (20, 25)


def deadlock_tasks(runs: int, *, spread_rate: float | None = None) -> list[Task]:
    """Baseline FO missions of the deadlock claims; group ``dl-<variant>-<team>-<n_fires>``.

    The same instances and seeds as the main study's set-0 FO runs ``k < runs``, so each
    variant is compared with the paper's settings on the same missions (paired).
    """
    sr = spread_rate_of(spread_rate)
    tasks = []
    for team in TEAMS:
        for n in DEADLOCK_FIRES:
            for k in range(runs):
                inst = generators.paper(n, team, run=k, set_seed=0, spread_rate=sr)
                for name, extra in DEADLOCK_VARIANTS.items():
                    opts = dict(paper_options(inst.n_uavs), **extra)
                    tasks.append(make_task(inst, "baseline", kind="mission", seed=k,
                                           group=f"dl-{name}-{team}-{n}", observability="full",
                                           options=opts, mission=MISSION["FO"]))
    return tasks


def deadlock_claims(df: pd.DataFrame) -> list[dict[str, Any]]:
    """Per (variant, team, fires): the baseline's success and convergence with the variant
    against the paper's settings on the same missions (exact McNemar on success)."""
    d = df[df["kind"] == "mission"]
    groups = d["instance_group"].astype(str)
    set0 = centre_sets(d) == "0"
    out = []
    for name in DEADLOCK_VARIANTS:
        for team in TEAMS:
            for n in DEADLOCK_FIRES:
                var = d[groups == f"dl-{name}-{team}-{n}"]
                ref = d[(groups == f"{team}-FO-{n}") & (d["method"] == "baseline") & set0]
                w = var.merge(ref, on=["instance_hash", "seed"], suffixes=("_v", "_p"))
                if w.empty:
                    continue
                t = mcnemar_paired(w["ok_p"].astype(bool), w["ok_v"].astype(bool))
                out.append({"variant": name, "team": team, "n_fires": n, "pairs": len(w),
                            "success paper settings %": 100.0 * float(w["ok_p"].astype(bool).mean()),
                            "success variant %": 100.0 * float(w["ok_v"].astype(bool).mean()),
                            "converged paper settings %": 100.0 * float(
                                w["converged_p"].astype("boolean").astype(float).mean()),
                            "converged variant %": 100.0 * float(
                                w["converged_v"].astype("boolean").astype(float).mean()),
                            "paper only": t.b, "variant only": t.c, "p McNemar": t.p_value})
    return out



def claims(tabs: dict[str, pd.DataFrame], paired: pd.DataFrame | None = None,
           deadlock: Sequence[dict[str, Any]] = ()) -> pd.DataFrame:
    """The paper's qualitative claims, checked on our tables (claim, holds, detail).

    ``paired`` (:func:`paired_stats`) makes the FER claim a paired test on the
    same missions (baseline against CREDS, Wilcoxon signed-rank over the
    missions both saved) instead of a comparison of unpaired means.
    """
    out: list[dict[str, Any]] = []
    su, cv, sc = tabs["success"], tabs["convergence"], tabs["scalability"]

    def add(claim: str, cells: list[tuple[str, bool]], how: str) -> None:
        if cells:
            bad = [c for c, ok in cells if not ok]
            out.append({"claim (paper)": claim, "holds here": f"{len(cells) - len(bad)}/{len(cells)}",
                        "exceptions": "; ".join(bad) or "none", "how computed": how})

    succ_how = "success rate = % of missions with every fire quenched, per case (column success_ours)"

    if len(su):
        def rate(team: str, obs: str, n: int, m: str) -> float:
            r = su[(su.team == team) & (su.obs == obs) & (su.n_fires == n) & (su.method == m)]
            return float(r["success_ours"].iloc[0]) if len(r) else math.nan

        add("CREDS succeeds in 100% of missions up to 4 fires per UAV (15, 20 fires)",
            [(f"{t}-{o}-{n}: {rate(t, o, n, 'creds'):.0f}%", rate(t, o, n, "creds") == 100.0)
             for t in TEAMS for o in OBS for n in (15, 20) if rate(t, o, n, "creds") == rate(t, o, n, "creds")],
            succ_how + "; holds in a case when it is 100%")
        def baseline_vs_creds(t: str, o: str, n: int) -> pd.Series | None:
            """The paired table's row of the baseline against CREDS in one cell, if any."""
            if paired is None or not len(paired) or "p McNemar" not in paired:
                return None
            r = paired[(paired["a"] == "baseline") & (paired["b"] == "creds")
                       & (paired["team"] == t) & (paired["obs"] == o) & (paired["n_fires"] == n)]
            return r.iloc[0] if len(r) else None

        def mcnemar(t: str, o: str, n: int) -> str:
            r0 = baseline_vs_creds(t, o, n)
            if r0 is None:
                return ""
            return (f" (paired: {int(r0['c (b only)'])} missions CREDS only, "
                    f"{int(r0['b (a only)'])} baseline only, McNemar p {float(r0['p McNemar']):.3f})")

        add("CREDS >= baseline success at 25 fires",
            [(f"{t}-{o}-25: {rate(t, o, 25, 'creds'):.0f}% vs {rate(t, o, 25, 'baseline'):.0f}%"
              + mcnemar(t, o, 25),
              rate(t, o, 25, "creds") >= rate(t, o, 25, "baseline"))
             for t in TEAMS for o in OBS if rate(t, o, 25, "creds") == rate(t, o, 25, "creds")],
            succ_how + "; CREDS's against the baseline's in the same case, with the paired "
            "exact McNemar test on the same missions")
        if paired is not None and len(paired) and "p McNemar Holm" in paired:
            sig = []
            for t in TEAMS:
                for o in OBS:
                    r0 = baseline_vs_creds(t, o, 25)
                    if r0 is not None:
                        q, bo, co = (float(r0["p McNemar Holm"]), int(r0["b (a only)"]),
                                     int(r0["c (b only)"]))
                        sig.append((f"{t}-{o}-25: {co} CREDS only vs {bo} baseline only, "
                                    f"McNemar p {float(r0['p McNemar']):.3f}, Holm {q:.3f}",
                                    co > bo and q < 0.05))
            add("CREDS saves more missions than the baseline at 25 fires (paired, significant)",
                sig, "the same missions (instance and seed) flown by both: discordant pairs and "
                "the exact McNemar test, Holm-adjusted over the cells of the paired table; holds "
                "when CREDS has more missions of its own and the adjusted p is below 0.05")
        add("heterogeneous >= homogeneous team for CREDS at 25 fires",
            [(f"{o}-25: {rate('heterogeneous', o, 25, 'creds'):.0f}% vs {rate('homogeneous', o, 25, 'creds'):.0f}%",
              rate("heterogeneous", o, 25, "creds") >= rate("homogeneous", o, 25, "creds"))
             for o in OBS if rate("homogeneous", o, 25, "creds") == rate("homogeneous", o, 25, "creds")],
            succ_how + "; the heterogeneous team's against the homogeneous team's")
        def runs(team: str, obs: str, n: int, m: str) -> int:
            r = su[(su.team == team) & (su.obs == obs) & (su.n_fires == n) & (su.method == m)]
            return int(r["runs"].iloc[0]) if len(r) and "runs" in r else 0

        def diff_ci(a: tuple[str, str, int, str], b: tuple[str, str, int, str]) -> tuple[float, float, float]:
            # difference of two success rates (pp) and its 95 % Wald interval
            pa, pb = rate(*a) / 100.0, rate(*b) / 100.0
            na, nb = runs(*a), runs(*b)
            if not (na and nb):
                return math.nan, math.nan, math.nan
            se = math.sqrt(pa * (1 - pa) / na + pb * (1 - pb) / nb)
            d = 100.0 * (pa - pb)
            return d, d - 196.0 * se, d + 196.0 * se

        mags = []
        for label, a, b, paper_pp in (
                ("CREDS - baseline, heterogeneous FO 25", ("heterogeneous", "FO", 25, "creds"),
                 ("heterogeneous", "FO", 25, "baseline"), 21.0),
                ("CREDS - baseline, heterogeneous PO 25", ("heterogeneous", "PO", 25, "creds"),
                 ("heterogeneous", "PO", 25, "baseline"), 17.0),
                ("heterogeneous - homogeneous CREDS, PO 25", ("heterogeneous", "PO", 25, "creds"),
                 ("homogeneous", "PO", 25, "creds"), 13.0)):
            d, lo, hi = diff_ci(a, b)
            if d == d:
                mags.append((f"{label}: {d:+.0f} pp (95% {lo:+.0f} to {hi:+.0f}) vs paper "
                             f"+{paper_pp:.0f}", lo <= paper_pp <= hi))
        add("the success gains of +21 (FO) and +17 (PO) points over the baseline and +13 of "
            "the heterogeneous team (25 fires)", mags,
            succ_how + "; difference of two rates with its 95% Wald interval (the runs of each "
            "cell); holds when the paper's figure lies inside the interval")
        if rate("homogeneous", "FO", 20, "baseline") == rate("homogeneous", "FO", 20, "baseline"):
            fo, po = rate("homogeneous", "FO", 20, "baseline"), rate("homogeneous", "PO", 20,
                                                                     "baseline")
            add("the homogeneous baseline does better under PO than under FO at 20 fires",
                [(f"homogeneous-20 baseline: PO {po:.0f}% vs FO {fo:.0f}%", po > fo)],
                succ_how + "; PO against FO of the baseline, homogeneous team, 20 fires")
        add("partial observability lowers CREDS success at 25 fires",
            [(f"{t}-25: PO {rate(t, 'PO', 25, 'creds'):.0f}% vs FO {rate(t, 'FO', 25, 'creds'):.0f}%",
              rate(t, "PO", 25, "creds") <= rate(t, "FO", 25, "creds"))
             for t in TEAMS if rate(t, "FO", 25, "creds") == rate(t, "FO", 25, "creds")],
            succ_how + "; PO against FO, same team")
    if len(cv):
        add("CREDS converges in 100% of FO runs",
            [(f"{r.team}-{r.n_fires}: {r.convergence_ours:.0f}%", r.convergence_ours == 100.0)
             for r in cv[cv.method == "creds"].itertuples()],
            "convergence rate = % of FO runs converged within the 3m cap (deadlock removal does "
            "not count), per team and fire count (all four centre sets)")
        pairs = []
        for (t, n), g in cv.groupby(["team", "n_fires"], sort=False):
            b = g[g.method == "baseline"]["iterations_ours"]
            c = g[g.method == "creds"]["iterations_ours"]
            if len(b) and len(c):
                bi, ci = float(b.iloc[0]), float(c.iloc[0])
                if not (math.isfinite(bi) and math.isfinite(ci) and ci > 0):
                    pairs.append((f"{t}-{n}: no converged runs of one method", False))
                    continue
                more = 100.0 * (bi / ci - 1.0)
                pairs.append((f"{t}-{n}: {more:+.0f}%", more >= 20.0))
        dl = []
        for n, g in cv[cv.method == "baseline"].groupby("n_fires", sort=True):
            ho = g[g.team == "homogeneous"]["convergence_ours"]
            he = g[g.team == "heterogeneous"]["convergence_ours"]
            if len(ho) and len(he):
                dl.append((f"FO-{n}: heterogeneous {float(he.iloc[0]):.0f}% vs homogeneous "
                           f"{float(ho.iloc[0]):.0f}% converged",
                           float(he.iloc[0]) <= float(ho.iloc[0])))
        add("the heterogeneous baseline deadlocks (fails to converge) more than the homogeneous "
            "one", dl, "convergence rate of the baseline's FO runs within the 3m cap, "
            "heterogeneous against homogeneous team, per fire count")
        add("the baseline needs at least 20% more iterations than CREDS", pairs,
            "mean consensus iterations over the converged FO runs of each method (I_avg of "
            "docs/planner.md; runs stopped at the cap are left out), baseline / CREDS - 1, per "
            "team and fire count")
    dl_how = ("the baseline's FO missions of centre set 0 flown with the paper's settings (cap "
              "3m, deadlock removal with w2 = m) and with the variant, on the same instances and "
              "seeds: success and the exact McNemar test on the discordant missions")
    rem = [r for r in deadlock if r["variant"] == "noremoval"]
    if rem:
        add("deadlock removal raises the baseline's success", [
            (f"{r['team']}-FO-{r['n_fires']}: {r['success paper settings %']:.0f}% with, "
             f"{r['success variant %']:.0f}% without ({r['paper only']} / {r['variant only']} "
             f"missions saved only with / without, p {r['p McNemar']:.3f})",
             r["success paper settings %"] >= r["success variant %"]) for r in rem],
            dl_how + "; without removal (w2 = 0) the assignment held at the cap is flown; "
            "holds when success with removal is at least that without")
    cap = [r for r in deadlock if r["variant"] == "cap9m"]
    if cap:
        add("a cap above 3m has a negligible effect on the baseline", [
            (f"{r['team']}-FO-{r['n_fires']}: success {r['success paper settings %']:.0f}% at 3m, "
             f"{r['success variant %']:.0f}% at 9m (p {r['p McNemar']:.3f}); converged "
             f"{r['converged paper settings %']:.0f}% vs {r['converged variant %']:.0f}%",
             r["p McNemar"] >= 0.05) for r in cap],
            dl_how + "; cap 9m = 45; holds when the success difference is not significant "
            "(McNemar p >= 0.05)")
    ind = tabs.get("indices", pd.DataFrame())
    if paired is not None and len(paired) and "FER a-b median" in paired:
        pf = paired[(paired["a"] == "baseline") & (paired["b"] == "creds")
                    & (paired["team"] == "heterogeneous") & paired["obs"].isin(list(OBS))]
        pcells: list[tuple[str, bool]] = []
        for _, r in pf.iterrows():
            med, pv = float(r["FER a-b median"]), float(r["p FER (Wilcoxon)"])
            if med == med:
                # holds unless CREDS's FER is significantly higher (baseline - CREDS < 0, p < 0.05)
                pcells.append((f"heterogeneous-{r['obs']}-{r['n_fires']}: baseline - CREDS median "
                              f"{med:+.3f}, p {pv:.3f}", not (med < 0 and pv < 0.05)))
        if pcells:
            add("CREDS has lower or equal FER than the baseline in all heterogeneous cases "
                "(paired)", pcells,
                "FER of the same missions (both saved), baseline minus CREDS: median of the "
                "paired difference and the two-sided Wilcoxon signed-rank p; fails where CREDS's "
                "FER is significantly higher (p < 0.05, not adjusted)")
    if len(ind):
        def fer(obs: str, n: int, m: str) -> float:
            r = ind[(ind.team == "heterogeneous") & (ind.obs == obs) & (ind.n_fires == n)
                    & (ind.method == m)]
            return float(r["fer_ours"].iloc[0]) if len(r) else math.nan

        cells = [(o, n) for o in OBS for n in FIRES
                 if math.isfinite(fer(o, n, "creds")) and math.isfinite(fer(o, n, "baseline"))]
        add("CREDS has lower or equal FER than the baseline in all heterogeneous cases",
            [(f"heterogeneous-{o}-{n}: {fer(o, n, 'creds'):.2f} vs {fer(o, n, 'baseline'):.2f}",
              fer(o, n, "creds") <= fer(o, n, "baseline")) for o, n in cells],
            "FER = (area at the starts - initial area) / initial area, over the fires started "
            "(docs/design.md); mean over the successful missions of each method (column FER ours "
            "of the indices table), CREDS against the baseline, per heterogeneous case")
    if len(sc) and "converged_pct" in sc:
        cfg = []
        for (v, q), g in sc.dropna(subset=["converged_pct"]).groupby(["speed", "quench_rate"]):
            worst = g.loc[g["converged_pct"].idxmin()]
            bad = g[g["converged_pct"] < 100.0]
            cfg.append((f"v{v:g}-q{q:g}: {len(bad)} of {len(g)} ratios below 100%, lowest "
                        f"{worst['converged_pct']:.0f}% at ratio {worst['ratio']:g}", bad.empty))
        add("docs/planner.md: DPMC (CREDS) converges in every scalability run", cfg,
            "convergence rate = % of the FO scalability missions of CREDS (one planner call each) "
            "converged within the cap max(3m, 3 ceil(n/m)) (deadlock removal does not count), "
            "per fires-per-UAV "
            "ratio; holds for a speed/quench-rate configuration when it is 100% at every ratio")
    if len(sc):
        mean_fail = sc.groupby(["speed", "quench_rate"])["failure_pct"].mean()
        hi_q = mean_fail.get((20.0, float(sc["quench_rate"].max())), math.nan)
        hi_v = mean_fail.get((float(sc["speed"].max()), 20.0), math.nan)
        if hi_q == hi_q and hi_v == hi_v:
            add("raising the quench rate lowers failures more than raising the speed",
                [(f"mean failure over ratios: quench {sc['quench_rate'].max():g} -> {hi_q:.0f}%, "
                  f"speed {sc['speed'].max():g} -> {hi_v:.0f}%", hi_q < hi_v)],
                "failure % (missions not quenching every fire) averaged over the fires-per-UAV "
                "ratios: highest quench rate at 20 m/s against highest speed at 20 m^2/s")
    return pd.DataFrame(out)



def sizes(study: Study) -> dict[str, int]:
    """Runs per cell of the deadlock variants: ``3 runs // 10``."""
    return {"deadlock": max(3 * study.runs // 10, 1)}


def tasks(study: Study) -> list[Task]:
    """The deadlock variants' missions (the baseline's: none without it)."""
    if "baseline" not in study.methods:
        return []
    return deadlock_tasks(study.counts["deadlock"], spread_rate=study.spread_rate)


def write(page: Page) -> list[str]:
    """``paper_claims.csv`` and the claims table."""
    tabs = {name: page.cached(name, table) for name, table in TABLES.items()}
    cl = claims(tabs, page.cached("paired", paired_stats), deadlock_claims(page.df))
    if not len(cl):
        return []
    page.csv(cl, "paper_claims.csv")
    return ["## The paper's claims, checked on our runs", "",
            "Each claim is checked per case on the tables below, with the definition in its "
            "`how computed` column.", "", to_markdown(cl), ""]


SECTION = Section("claims", write, tasks, sizes)
