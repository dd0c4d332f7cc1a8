"""The seed paper's Monte-Carlo study, rerun with the toolkit and set beside the published numbers.

Study (the CREDS paper, "Monte-Carlo Analysis"): 5 UAVs in 1 km x 1 km,
300 m sensing, radii U(5, 15) m, 15/20/25 fires at fixed centres per set,
homogeneous (5 x 20 m/s, 20 m^2/s) and heterogeneous (2 x 26/26 + 3 x 16/16)
teams, full (FO) and partial (PO) observability, CREDS and the baseline,
``runs`` Monte-Carlo runs per case (the paper: 100). Each run is one closed-loop
mission of :func:`creds.mission.simulate` (search, detect, replan, quench);
run ``k`` uses instance :func:`instances.generators.paper` ``run=k`` and
mission seed ``k``.

Outputs:

* success rates (the paper's Table "Success rate comparison"),
* mean ± std of completion time, total quench time (minutes) and FER (the
  supplementary Tables of mean performance indices),
* convergence rate and mean consensus iterations under FO (Table
  "Convergence rate..."), with the definitions of docs/planner.md: the mean
  iterations are over the converged runs (:func:`convergence_figures`),
* the paper's qualitative claims checked on those tables, each with the
  definition it is computed with (column ``how computed``),
* the scalability figure: failure % vs fires-per-UAV ratio for a homogeneous
  team, several quench rates at 20 m/s and several speeds at 20 m^2/s (FO),
* box plots of the mission indices per team.

Each table has our value, the paper's (``analysis/data/paper_published.json``,
transcribed from the seed's LaTeX) and the difference.
"""

from __future__ import annotations

import json
import math
import os
import platform
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from instances import generators

from .campaign import Task, make_task, run_campaign
from .report import load, pm, to_markdown
from .store import ResultsStore

TEAMS = ("homogeneous", "heterogeneous")
OBS = {"FO": "full", "PO": "partial"}
FIRES = (15, 20, 25)
METHODS = ("baseline", "creds")
#: The paper's two (the reproduction) and, beside them, the toolkit's decentralized
#: improvement of CREDS (issue 14; docs/planner.md, "creds-exchange").
EXCHANGE = "creds-exchange"
DEFAULT_METHODS = (*METHODS, EXCHANGE)
SCAL_RATIOS = (1, 2, 3, 4, 5, 6, 7, 8, 9, 10)
SCAL_QUENCH = (15.0, 20.0, 25.0, 30.0)
SCAL_SPEED = (15.0, 20.0, 25.0, 30.0)
PUBLISHED = Path(__file__).resolve().parent / "data" / "paper_published.json"


def published() -> dict[str, Any]:
    """The paper's numbers, with their source (``analysis/data/paper_published.json``)."""
    return dict(json.loads(PUBLISHED.read_text(encoding="utf-8")))


def paper_options(n_uavs: int) -> dict[str, Any]:
    """Planner options of the paper's simulations: the iteration cap fixed at ``3 m``.

    ("The maximum limit of iterations is fixed at 3m for the simulation
    studies.") Pinned so that the study does not follow later changes of the
    planner's default cap.
    """
    return {"max_iter": 3 * int(n_uavs)}


def study_tasks(runs: int, *, spread_rate: float | None = None, set_seed: int = 0,
                methods: Sequence[str] = METHODS, fires: Sequence[int] = FIRES) -> list[Task]:
    """Missions of the main study; group ``<team>-<FO|PO>-<n_fires>``."""
    sr = generators.PAPER_SPREAD_RATE if spread_rate is None else spread_rate
    tasks = []
    for team in TEAMS:
        for n in fires:
            for k in range(runs):
                inst = generators.paper(n, team, run=k, set_seed=set_seed, spread_rate=sr)
                for tag, obs in OBS.items():
                    for m in methods:
                        tasks.append(make_task(inst, m, kind="mission", seed=k,
                                               group=f"{team}-{tag}-{n}", observability=obs,
                                               options=paper_options(inst.n_uavs)))
    return tasks


def scalability_tasks(runs: int, *, spread_rate: float | None = None, set_seed: int = 1,
                      method: str = "creds", ratios: Sequence[int] = SCAL_RATIOS,
                      quench_rates: Sequence[float] = SCAL_QUENCH,
                      speeds: Sequence[float] = SCAL_SPEED) -> list[Task]:
    """FO missions of a homogeneous 5-UAV team; group ``scal-v<speed>-q<quench>``.

    Fire centres come from ``set_seed=1`` (the main study uses set 0), so no
    scalability run coincides with a study run.
    """
    sr = generators.PAPER_SPREAD_RATE if spread_rate is None else spread_rate
    configs = sorted({(20.0, q) for q in quench_rates} | {(v, 20.0) for v in speeds})
    tasks = []
    for v, q in configs:
        for ratio in ratios:
            for k in range(runs):
                inst = generators.paper(5 * ratio, "homogeneous", run=k, set_seed=set_seed,
                                        spread_rate=sr, speed=v, quench_rate=q)
                tasks.append(make_task(inst, method, kind="mission", seed=k,
                                       group=f"scal-v{v:g}-q{q:g}", observability="full",
                                       options=paper_options(inst.n_uavs)))
    return tasks


def run_study(db: str | os.PathLike[str], *, runs: int, scal_runs: int, jobs: int = 1,
              scheduler: Any = None, resume: bool = True, progress: bool | None = None,
              spread_rate: float | None = None, exact: str | None = None,
              exact_time_limit: float = 60.0,
              methods: Sequence[str] = DEFAULT_METHODS) -> dict[str, Any]:
    """Run (or resume) every mission of the study into ``db``; returns counts and timing.

    ``methods``: the planners of the study missions (default: the paper's two
    and ``creds-exchange``). With ``exact`` (an exact method, e.g. ``routes``),
    every FO study instance is also solved exactly with ``exact_time_limit``
    seconds, beside the static plans of CREDS, the baseline and the other
    ``methods`` (:mod:`analysis.ceiling`): the optimal ceiling.
    """
    tasks = study_tasks(runs, spread_rate=spread_rate, methods=methods)
    if exact:
        from .ceiling import STATIC_METHODS, ceiling_tasks

        tasks += ceiling_tasks(runs, exact, exact_time_limit, spread_rate=spread_rate,
                               static_methods=tuple(dict.fromkeys((*STATIC_METHODS, *methods))))
    if scal_runs > 0:
        tasks += scalability_tasks(scal_runs, spread_rate=spread_rate)
    t0 = time.perf_counter()
    sr = generators.PAPER_SPREAD_RATE if spread_rate is None else spread_rate
    with ResultsStore(db) as st:
        old = st.meta().get("paper_spread_rate")
        if old is not None and float(old) != sr:
            raise ValueError(f"{db}: holds a study at spread rate {old} m/s, not {sr:g}; "
                             "use another --db")
        st.set_meta("paper_spread_rate", f"{sr:g}")
        s = run_campaign(tasks, st, jobs=jobs, scheduler=scheduler, resume=resume,
                         progress=progress)
        meta = st.meta()
        st.set_meta("paper_wall_s", f"{float(meta.get('paper_wall_s', 0)) + s.elapsed_s:.1f}")
        where = f"Dask scheduler {scheduler}" if scheduler else f"{jobs} local worker processes"
        if s.done:
            st.set_meta("paper_workers", where)
    if s.interrupted:
        raise KeyboardInterrupt
    return {"tasks": len(tasks), "run_now": s.done, "already_stored": s.skipped,
            "failed": s.failed, "elapsed_s": time.perf_counter() - t0}


def _split_group(df: pd.DataFrame) -> pd.DataFrame:
    d = df[df["instance_group"].str.match(r"^(homogeneous|heterogeneous)-(FO|PO)-\d+$")].copy()
    parts = d["instance_group"].str.split("-", expand=True)
    d["team"], d["obs"], d["nf"] = parts[0], parts[1], parts[2].astype(int)
    return d


def convergence_figures(g: pd.DataFrame) -> tuple[float, float, float, int]:
    """Convergence rate (%), mean iterations over the converged runs, over all runs, converged runs.

    The definitions of docs/planner.md: CR = share of the runs that report
    convergence and converged within the cap (``converged`` true; deadlock
    removal does not count); I_avg = mean consensus iterations **of the
    converged runs** (a run stopped at the cap is not averaged in; the mean
    over every run is returned as well, as ``creds convergence`` prints
    ``I_all``).
    """
    c = g[["converged", "iterations"]].copy()
    flags = c["converged"].dropna().astype(bool)
    cr = 100.0 * float(flags.mean()) if len(flags) else np.nan
    conv = c[c["converged"].notna() & c["converged"].astype(bool)]["iterations"].dropna()
    every = c["iterations"].dropna()
    return (cr, float(conv.mean()) if len(conv) else np.nan,
            float(every.mean()) if len(every) else np.nan, int(flags.sum()))


def tables(df: pd.DataFrame) -> dict[str, pd.DataFrame]:
    """Our tables beside the paper's: ``success``, ``indices``, ``convergence``, ``scalability``."""
    pub = published()
    pidx = {(r["team"], r["observability"], r["n_fires"], r["method"]): r
            for r in pub["mission_indices"]}
    pconv = {(r["team"], r["n_fires"], r["method"]): r for r in pub["convergence"]}
    d = _split_group(df)
    succ, ind, conv = [], [], []
    for (team, obs, n, m), g in d.groupby(["team", "obs", "nf", "method"], sort=True):
        p = pidx.get((team, obs, int(n), m))
        ok = g["ok"]
        sr = 100.0 * float(ok.mean())
        base = {"team": team, "obs": obs, "n_fires": int(n), "method": m, "runs": len(g),
                "errors": int((g["status"] == "error").sum())}
        lo, hi = wilson(int(ok.sum()), len(g))
        ps = p["success_rate"] if p else np.nan
        succ.append(dict(base, success_ours=sr, ci95_low=lo, ci95_high=hi, success_paper=ps,
                         diff=sr - ps, paper_in_ci=bool(lo <= ps <= hi) if p else False))
        good = g[ok]
        rec = dict(base, successes=len(good))
        for col, key, scale in (("completion_time", "completion_time_min", 60.0),
                                ("quench_time", "quench_time_min", 60.0), ("fer", "fer", 1.0)):
            vals = good[col].dropna().astype(float) / scale
            mean = float(vals.mean()) if len(vals) else np.nan
            std = float(vals.std(ddof=1)) if len(vals) > 1 else (0.0 if len(vals) else np.nan)
            pv = p[key] if p else None
            name = key.replace("_min", "")
            rec[f"{name}_ours"] = mean
            rec[f"{name}_ours_std"] = std
            rec[f"{name}_paper"] = pv["mean"] if pv else np.nan
            rec[f"{name}_paper_std"] = pv["std"] if pv and pv["std"] is not None else np.nan
            rec[f"{name}_paper_with_failures"] = bool(pv["includes_failures"]) if pv else False
            rec[f"{name}_diff"] = mean - pv["mean"] if pv else np.nan
        ind.append(rec)
        if obs == "FO":
            pc = pconv.get((team, int(n), m))
            cr, ia, ia_all, n_conv = convergence_figures(g)
            conv.append(dict(base, convergence_ours=cr,
                             convergence_paper=pc["convergence_rate"] if pc else np.nan,
                             convergence_diff=cr - pc["convergence_rate"] if pc else np.nan,
                             converged_runs=n_conv, iterations_ours=ia,
                             iterations_paper=pc["mean_iterations"] if pc else np.nan,
                             iterations_diff=ia - pc["mean_iterations"] if pc else np.nan,
                             iterations_ours_all=ia_all))
    sc = df[df["instance_group"].str.startswith("scal-")].copy()
    scal = pd.DataFrame()
    if len(sc):
        vq = sc["instance_group"].str.extract(r"scal-v([\d.]+)-q([\d.]+)").astype(float)
        sc["speed"], sc["quench_rate"] = vq[0], vq[1]
        sc["ratio"] = sc["n_fires"] / sc["n_uavs"]
        scal = (sc.groupby(["speed", "quench_rate", "ratio"])
                .agg(runs=("ok", "size"), failure_pct=("ok", lambda s: 100.0 * (1 - s.mean())))
                .reset_index())
    return {"success": _order(pd.DataFrame(succ)), "indices": _order(pd.DataFrame(ind)),
            "convergence": _order(pd.DataFrame(conv)), "scalability": scal}


def claims(tabs: dict[str, pd.DataFrame]) -> pd.DataFrame:
    """The paper's qualitative claims, checked on our tables (claim, holds, detail)."""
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
        add("CREDS >= baseline success at 25 fires",
            [(f"{t}-{o}-25: {rate(t, o, 25, 'creds'):.0f}% vs {rate(t, o, 25, 'baseline'):.0f}%",
              rate(t, o, 25, "creds") >= rate(t, o, 25, "baseline"))
             for t in TEAMS for o in OBS if rate(t, o, 25, "creds") == rate(t, o, 25, "creds")],
            succ_how + "; CREDS's against the baseline's in the same case")
        add("heterogeneous >= homogeneous team for CREDS at 25 fires",
            [(f"{o}-25: {rate('heterogeneous', o, 25, 'creds'):.0f}% vs {rate('homogeneous', o, 25, 'creds'):.0f}%",
              rate("heterogeneous", o, 25, "creds") >= rate("homogeneous", o, 25, "creds"))
             for o in OBS if rate("homogeneous", o, 25, "creds") == rate("homogeneous", o, 25, "creds")],
            succ_how + "; the heterogeneous team's against the homogeneous team's")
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
            "not count), per team and fire count")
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
        add("the baseline needs at least 20% more iterations than CREDS", pairs,
            "mean consensus iterations over the converged FO runs of each method (I_avg of "
            "docs/planner.md; runs stopped at the cap are left out), baseline / CREDS - 1, per "
            "team and fire count")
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


def wilson(k: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """95% Wilson score interval (in %) of a success rate ``k / n``."""
    if n == 0:
        return math.nan, math.nan
    p = k / n
    den = 1 + z * z / n
    mid = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return 100.0 * max(0.0, mid - half), 100.0 * min(1.0, mid + half)


def _order(t: pd.DataFrame) -> pd.DataFrame:
    """Rows in the paper's order: homogeneous first, FO before PO, fires, baseline before CREDS."""
    if t.empty:
        return t
    key = {"team": list(TEAMS), "obs": list(OBS), "method": list(DEFAULT_METHODS)}
    cols = [c for c in ("team", "obs", "n_fires", "method") if c in t.columns]
    return t.sort_values(cols, key=lambda s: s.map(
        {v: i for i, v in enumerate(key[s.name])}) if s.name in key else s).reset_index(drop=True)


def plot_scalability(scal: pd.DataFrame, path: Path) -> Path:
    """The scalability figure: (a) quench rates at 20 m/s, (b) speeds at 20 m^2/s."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    for ax, fixed, vary, unit, title in (
            (axes[0], "speed", "quench_rate", "m²/s", "(a) quench rate varied, speed 20 m/s"),
            (axes[1], "quench_rate", "speed", "m/s", "(b) speed varied, quench rate 20 m²/s")):
        sub = scal[scal[fixed] == 20.0]
        for val, g in sub.groupby(vary):
            ax.plot(g["ratio"], g["failure_pct"], marker="o", label=f"{val:g} {unit}")
        ax.set_xlabel("fires per UAV")
        ax.set_title(title, fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    axes[0].set_ylabel("failure (%)")
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path


def plot_boxes(df: pd.DataFrame, team: str, path: Path) -> Path:
    """Box plots of completion time, quench time (min) and FER for one team, FO and PO."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .plots.plot_indices_box import plot_indices_box

    d = _split_group(df)
    d = d[d["team"] == team].copy()
    d["completion_time"] = d["completion_time"] / 60.0
    d["quench_time"] = d["quench_time"] / 60.0
    d["case"] = d["obs"] + " " + d["method"].map({"creds": "CREDS", "baseline": "base"}).fillna(d["method"])
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
    for ax, col, lab in zip(axes, ("completion_time", "quench_time", "fer"),
                            ("completion time (min)", "total quench time (min)", "FER"), strict=True):
        plot_indices_box(d, col, ax=ax, by="case", title=lab)
        ax.set_ylabel(lab)
    fig.suptitle(f"{team} team: mission indices of the successful runs", fontsize=11)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path


def machine() -> str:
    """One line describing the machine."""
    cpu = platform.processor() or ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return (f"{platform.system()} {platform.machine()}, {cpu or 'unknown CPU'}, "
            f"{os.cpu_count()} logical CPUs, Python {sys.version.split()[0]}")


def _fmt_succ(t: pd.DataFrame) -> pd.DataFrame:
    out = t[["team", "obs", "n_fires", "method", "runs", "success_ours"]].copy()
    out["95% CI (Wilson)"] = [f"{a:.0f}-{b:.0f}" for a, b in zip(t["ci95_low"], t["ci95_high"], strict=True)]
    out["paper"] = t["success_paper"]
    out["diff"] = t["diff"]
    out["paper in CI"] = t["paper_in_ci"].map({True: "yes", False: "no"})
    return out


def _fmt_ind(t: pd.DataFrame) -> pd.DataFrame:
    out = t[["team", "obs", "n_fires", "method", "runs", "successes"]].copy()
    for name, lab, dg in (("completion_time", "completion (min)", 2), ("quench_time", "quench (min)", 2),
                          ("fer", "FER", 2)):
        out[f"{lab} ours"] = [pm(a, b, dg) for a, b in zip(t[f"{name}_ours"], t[f"{name}_ours_std"], strict=True)]
        out[f"{lab} paper"] = [
            (f"{a:.{dg}f}*" if star else pm(a, b, dg))
            for a, b, star in zip(t[f"{name}_paper"], t[f"{name}_paper_std"],
                                  t[f"{name}_paper_with_failures"], strict=True)]
        out[f"{lab} diff"] = [
            "n/c" if star else (f"{d:+.{dg}f}" if d == d else "-")
            for d, star in zip(t[f"{name}_diff"], t[f"{name}_paper_with_failures"], strict=True)]
    return out


def write_outputs(db: str | os.PathLike[str], out: str | os.PathLike[str], *,
                  name: str = "paper.md", command: str = "", run_info: dict[str, Any] | None = None,
                  notes: str | os.PathLike[str] | None = None, verify: int = 20) -> dict[str, Path]:
    """Tables (CSV + Markdown), figures and the Markdown page of the study in ``out``.

    ``verify`` random stored missions are rerun from the store and compared
    (a reproducibility check quoted on the page).
    """
    df = load(db)
    outp = Path(out)
    outp.mkdir(parents=True, exist_ok=True)
    tabs = tables(df)
    paths: dict[str, Path] = {}
    for key, t in tabs.items():
        p = outp / f"paper_{key}.csv"
        t.to_csv(p, index=False)
        paths[p.name] = p
    figs: list[Path] = []
    if len(tabs["scalability"]):
        figs.append(plot_scalability(tabs["scalability"], outp / "paper_scalability.png"))
    for team in TEAMS:
        if (_split_group(df)["team"] == team).any():
            figs.append(plot_boxes(df, team, outp / f"paper_box_{team}.png"))
    for f in figs:
        paths[f.name] = f
    study = _split_group(df)
    runs_per_case = (study.groupby(["instance_group", "method"]).size().describe()
                     if len(study) else pd.Series(dtype=float))
    pub = published()
    with ResultsStore(db, create=False) as st:
        meta = st.meta()
        check = None
        if verify > 0:
            from .verify import rerun

            check = rerun(st, verify)
    spread = meta.get("paper_spread_rate", "unrecorded")
    lines = [
        "# The seed paper's Monte-Carlo study, rerun", "",
        "Generated by `creds paper` (`analysis/paper.py`) from the results store; every number of "
        "ours below is computed from stored runs. The paper's numbers are transcribed in "
        "`analysis/data/paper_published.json` (" + pub["source"].split(":")[0] + ").", "",
        "## How this was produced", "",
        f"* Command: `{command or 'creds paper'}`",
        f"* Machine: {machine()} (shared with other jobs, so runtimes are noisy).",
        f"* Date (UTC): {time.strftime('%Y-%m-%d %H:%M', time.gmtime())}; toolkit "
        f"{df['toolkit_version'].dropna().iloc[0] if df['toolkit_version'].notna().any() else '?'}.",
        f"* Spread rate of every fire: {spread} m/s "
        "(`instances.generators.PAPER_SPREAD_RATE`; the paper does not state it).",
        f"* Runs: {len(study)} study missions, {_span(runs_per_case)} per case "
        "(the paper: 100); "
        f"{int(df['instance_group'].str.startswith('scal-').sum())} scalability missions; "
        f"{int((df['status'] == 'error').sum())} failed runs.",
    ]
    if "paper_wall_s" in meta:
        lines.append(f"* Wall clock of all the runs in the store: {float(meta['paper_wall_s']):.0f} s "
                     f"({meta.get('paper_workers', '?')}); sum of per-mission runtimes "
                     f"{df['runtime_s'].sum():.0f} s.")
    if check is not None:
        lines.append(f"* Reproducibility: {check.line(f'{verify} random stored missions rerun')}"
                     + "".join(f"; MISMATCH {m}" for m in check.mismatches[:5]) + ".")
    if run_info:
        lines.append(f"* This invocation: {run_info.get('run_now', 0)} runs now, "
                     f"{run_info.get('already_stored', 0)} already stored, "
                     f"{run_info.get('elapsed_s', 0.0):.0f} s wall clock.")
    lines += ["", "Each run is one closed-loop mission (`creds.mission.simulate`): FO = every UAV "
              "knows every fire from the start; PO = a UAV knows a fire once it has come within "
              "300 m of it (detections shared), and searches (OMS) when it knows nothing to do. "
              "Success = every fire quenched. Completion time, quench time and FER are mean ± std "
              "over the **successful** missions; the paper's values marked `*` include failed "
              "missions, whose indices the paper sets to 'a very high value', so they cannot be "
              "compared with ours.", ""]
    cl = claims(tabs)
    if len(cl):
        cl.to_csv(outp / "paper_claims.csv", index=False)
        paths["paper_claims.csv"] = outp / "paper_claims.csv"
        lines += ["## The paper's claims, checked on our runs", "",
                  "Each claim is checked per case on the tables below, with the definition in its "
                  "`how computed` column.", "", to_markdown(cl), ""]
    if len(tabs["success"]):
        lines += ["## Success rate (%) — paper Table `tab_SRresults`", "",
                  to_markdown(_fmt_succ(tabs["success"]), 1), ""]
    if df["instance_group"].astype(str).str.contains(r"-exact-\d+$").any():
        lines += _ceiling_section(df, outp, paths)
    pair = paired_table(df, EXCHANGE, "creds")
    if len(pair):
        pair.to_csv(outp / "paper_paired.csv", index=False)
        paths["paper_paired.csv"] = outp / "paper_paired.csv"
        lines += [f"## {EXCHANGE} against CREDS on the same missions (paired)", "",
                  f"Both planners on the same instances and mission seeds (FO and PO). `b` = "
                  f"missions {EXCHANGE} succeeds and CREDS fails, `c` = the reverse; `p` is the "
                  "two-sided exact McNemar p-value (`analysis.stats.mcnemar_exact`: an exact "
                  "binomial test of b among b + c at 1/2).", "", to_markdown(pair, 3), ""]
    if len(tabs["indices"]):
        lines += ["## Mean performance indices — paper Tables `tab_HOMOresults`, `tab_HETEROresults`",
                  "", to_markdown(_fmt_ind(tabs["indices"])), ""]
    if len(tabs["convergence"]):
        c = tabs["convergence"][["team", "n_fires", "method", "runs", "convergence_ours",
                                 "convergence_paper", "convergence_diff", "converged_runs",
                                 "iterations_ours", "iterations_paper", "iterations_diff",
                                 "iterations_ours_all"]]
        lines += ["## Convergence under FO — paper Table `tab_convergence`", "",
                  "Convergence rate (%) and mean consensus iterations of the initial plan "
                  "(FO: one planner call per mission). As in docs/planner.md, "
                  "`convergence_ours` is the share of runs converged within the cap (deadlock "
                  "removal does not count) and `iterations_ours` the mean over the "
                  "`converged_runs` only; `iterations_ours_all` is the mean over every run, "
                  "including runs stopped at the cap.", "", to_markdown(c, 2), ""]
    if len(tabs["scalability"]):
        s = tabs["scalability"].pivot_table(index=["speed", "quench_rate"], columns="ratio",
                                            values="failure_pct").reset_index()
        s.columns = [str(x) if not isinstance(x, float) else f"ratio {x:g}" for x in s.columns]
        lines += ["## Scalability — paper Figure `fig_ratio_failure_diff_QRVEL`", "",
                  "Failure (%) of CREDS, homogeneous 5-UAV team, FO, per fires-per-UAV ratio, "
                  f"{_span(tabs['scalability']['runs'].describe())} missions per point (fire centres of set 1, so no point repeats a study run). "
                  "The paper publishes this only as a figure (no numbers), so no difference is "
                  "computed.", "", to_markdown(s, 0), "", "![scalability](paper_scalability.png)", ""]
    for team in TEAMS:
        if (outp / f"paper_box_{team}.png").exists():
            lines += [f"![{team} box plots](paper_box_{team}.png)", ""]
    if notes:
        lines += [Path(notes).read_text(encoding="utf-8").rstrip(), ""]
    page = outp / name
    page.write_text("\n".join(lines), encoding="utf-8")
    paths[name] = page
    return paths


def paired_table(df: pd.DataFrame, first: str, second: str) -> pd.DataFrame:
    """Per (team, obs, fires): success of two methods on the same missions, exact McNemar.

    Missions are paired by instance hash and mission seed; only missions run
    by both methods count. Empty if either method has no study mission.
    """
    from .stats import mcnemar_exact

    d = _split_group(df)
    d = d[d["method"].isin((first, second))]
    if d.empty or set(d["method"]) != {first, second}:
        return pd.DataFrame()
    rows = []
    for (team, obs, n), g in d.groupby(["team", "obs", "nf"], sort=True):
        w = (g.assign(ok=g["success"].astype(bool))
             .pivot_table(index=["instance_hash", "seed"], columns="method", values="ok",
                          aggfunc="last").dropna())
        if w.empty or first not in w.columns or second not in w.columns:
            continue
        a, c2 = w[first].astype(bool), w[second].astype(bool)
        test = mcnemar_exact(int((a & ~c2).sum()), int((~a & c2).sum()))
        rows.append({"team": team, "obs": obs, "n_fires": int(n), "pairs": int(len(w)),
                     f"{first} success %": 100.0 * float(a.mean()),
                     f"{second} success %": 100.0 * float(c2.mean()),
                     "b": test.b, "c": test.c, "p (exact McNemar)": test.p_value})
    return _order(pd.DataFrame(rows))


def _ceiling_section(df: pd.DataFrame, outp: Path, paths: dict[str, Path]) -> list[str]:
    """The optimal ceiling table (:mod:`analysis.ceiling`) beside the missions' success."""
    from .ceiling import ceiling_table

    st = _split_group(df).rename(columns={"nf": "n_fires_cell"})
    missions = pd.DataFrame({"team": st["team"], "obs": st["obs"], "n_fires": st["n_fires_cell"],
                             "method": st["method"], "success": st["success"].astype(float)})
    tab = ceiling_table(df, missions)
    p = outp / "paper_ceiling.csv"
    tab.to_csv(p, index=False)
    paths[p.name] = p
    ex = df[df["instance_group"].astype(str).str.contains(r"-exact-\d+$")]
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
            f"Every FO study instance solved exactly by `{methods}` "
            f"(time limit {', '.join(f'{t:g}' for t in limits)} s per instance; `analysis/ceiling.py`). "
            "Under FO a mission is one plan made at t = 0, so the static optimum is the best any "
            "planner can do: `optimal success %` counts instances where a plan saving every fire "
            "exists (found), `proven` those whose exact run ended `optimal`, `unknown` those "
            "where no saving plan was found but the count bound still allows one. PO columns are "
            "set against the same FO optimum (a clairvoyant ceiling). The gap is "
            "(area - optimum) / optimum of the static plan (t = 0), over the `gap n` instances "
            "with a proven optimum where the heuristic saves as many fires; `worse count` "
            "counts instances where it saves fewer.", "", to_markdown(tab[cols], 2), ""]


def _span(desc: pd.Series) -> str:
    """``100`` or ``20-100`` from a ``describe()`` of the runs per case."""
    if not len(desc):
        return "0"
    lo, hi = int(desc.get("min", 0)), int(desc.get("max", 0))
    return f"{lo}" if lo == hi else f"{lo}-{hi}"
