"""The seed paper's Monte-Carlo study, rerun with the toolkit and set beside the published numbers.

Study (the CREDS paper, "Monte-Carlo Analysis"): 5 UAVs in 1 km x 1 km,
300 m sensing, radii U(5, 15) m, 15/20/25 fires at fixed centres per set,
homogeneous (5 x 20 m/s, 20 m^2/s) and heterogeneous (2 x 26/26 + 3 x 16/16)
teams, full (FO) and partial (PO) observability, CREDS and the baseline (and
creds-exchange and CBBA beside them),
``runs`` Monte-Carlo runs per case (the paper: 100). Each run is one closed-loop
mission of :func:`creds.mission.simulate` (search, detect, replan, quench);
run ``k`` uses instance :func:`instances.generators.paper` ``run=k`` and
mission seed ``k``.

Outputs (the grid of every part: :func:`grid`):

* success rates (the paper's Table "Success rate comparison"), FO and PO as
  the paper defines it (per-UAV ``D_i``: own detections only), for the
  paper's two methods, creds-exchange and the CBBA peer (:mod:`creds.cbba`);
* PO under ``D_i`` beside range-limited hop-by-hop sharing (``POR``) and
  complete instant sharing (``POG``) (:func:`po_sharing_table`);
* the held-out calibration of the spread rate (:func:`calibration`) and the
  FO spread-rate sweep with Wilson bands (:func:`sweep_table`, figure);
* paired statistics of every method against CREDS on the same missions:
  exact McNemar on success, Wilcoxon on completion time and FER
  (:func:`paired_stats`);
* the DPMC ablations (:func:`ablation_table`);
* mean ± std of completion time, total quench time (minutes) and FER (the
  supplementary Tables of mean performance indices),
* convergence rate and mean consensus iterations under FO (Table
  "Convergence rate..."), with the definitions of docs/planner.md: the mean
  iterations are over the converged runs (:func:`convergence_figures`),
* the paper's qualitative claims checked on those tables, each with the
  definition it is computed with (column ``how computed``), the FER claim and
  the scalability convergence included,
* the scalability figure: failure % (and CREDS' convergence %) vs
  fires-per-UAV ratio for a homogeneous team, several quench rates at 20 m/s
  and several speeds at 20 m^2/s (FO),
* planners believing a wrong spread rate (:func:`belief_table`, figure),
* messages and bytes per mission of the decentralized planners
  (:func:`messages_table`),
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
from .stats import holm, two_sample_exact
from .store import ResultsStore

#: Runs per cell of the paper's Monte-Carlo study (the two-sample tests' second sample).
PAPER_RUNS = 100

TEAMS = ("homogeneous", "heterogeneous")
#: The paper's two observabilities; PO is the paper's per-UAV ``D_i`` (own detections only).
OBS = {"FO": "full", "PO": "partial"}
#: PO with detections relayed hop by hop over the range-limited graph (and the planners'
#: consensus on that graph): the option beside the paper's definition.
RANGE = "POR"
#: PO with every detection flooded at once to the whole team (the toolkit's earlier default,
#: ``sharing="graph"`` on the complete graph): kept small, to show what D_i changes.
SHARED = "POG"
OBS_ORDER = ("FO", "PO", RANGE, SHARED)
#: Communication range (m) and relay hop time (s) of the range-limited study.
COMM_RANGE = 500.0
HOP_DT = 1.0
#: Mission settings per observability label (:func:`creds.mission.simulate` keywords).
MISSION: dict[str, dict[str, Any]] = {"FO": {"report_messages": True},
                                      "PO": {"sharing": "none", "report_messages": True},
                                      RANGE: {"sharing": "hops", "comm_range": COMM_RANGE,
                                              "hop_dt": HOP_DT, "report_messages": True},
                                      SHARED: {"sharing": "graph", "report_messages": True}}
FIRES = (15, 20, 25)
METHODS = ("baseline", "creds")
#: Fire-centre sets of the main FO/PO cells of the paper's two methods: PO success at 25
#: fires ranges over about 25 points from one set to another (docs/paper_scenario.md), and the
#: paper's own set is unknown, so one set cannot be compared with the paper. Set 0 is the
#: first (the peers and the other parts run on it alone); 1 is the scalability study's and
#: 11-13 the calibration's.
STUDY_SETS = (0, 2, 3, 4)
#: The paper's two (the reproduction) and, beside them, the toolkit's decentralized
#: improvement of CREDS (issue 14; docs/planner.md, "creds-exchange").
EXCHANGE = "creds-exchange"
#: The field's standard decentralized peer (CBBA, time-discounted reward; :mod:`creds.cbba`).
PEER = "cbba"
DEFAULT_METHODS = (*METHODS, EXCHANGE, PEER)
#: Methods of the range-limited study.
RANGE_METHODS = ("baseline", "creds", PEER)
#: DPMC ablations: ``creds`` with one factor of the cost alone ("dpmc" = both = the creds rows).
ABLATION_COSTS = ("slack", "sum_start")
ABLATION_FIRES = (20, 25)
#: The spread-rate sweep (FO) on independent fire-centre sets, and the calibration on it.
SWEEP_RATES = (0.05, 0.06, 0.07, 0.075, 0.08, 0.09)
CAL_SETS = (11, 12, 13)
CAL_FIT_SET = 11
SWEEP_METHODS = ("baseline", "creds", PEER)
#: Believed / true spread rate of the robustness study (FO).
BELIEF_FACTORS = (0.8, 0.9, 1.0, 1.1, 1.2)
BELIEF_FIRES = (20, 25)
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


def method_options(method: str, n_uavs: int, *, comm_range: float | None = None) -> dict[str, Any]:
    """Planner options of a study mission: the paper's cap for the REDS planners, the graph.

    CBBA keeps its own cap (:func:`creds.cbba.plan_cbba`). On the range-limited
    graph the planners get ``comm_range`` and keep their own caps too (news
    needs up to ``d`` rounds to cross a graph of diameter ``d``).
    """
    opts = {} if method == PEER else paper_options(n_uavs)
    if comm_range is not None:
        opts.pop("max_iter", None)
        opts["comm_range"] = float(comm_range)
    return opts


def study_tasks(runs: int, *, spread_rate: float | None = None, set_seed: int = 0,
                methods: Sequence[str] = METHODS, fires: Sequence[int] = FIRES,
                range_runs: int = 0, range_methods: Sequence[str] = RANGE_METHODS,
                peer_runs: int | None = None, shared_runs: int = 0) -> list[Task]:
    """Missions of the main study; group ``<team>-<FO|PO|POR>-<n_fires>``.

    FO and PO (the paper's per-UAV ``D_i``) for every method, ``runs`` runs
    (PO of the methods other than the paper's two: ``peer_runs``, default
    ``runs``); with ``range_runs`` > 0 also POR (range-limited hop-by-hop
    sharing) for the ``range_methods`` (those of ``methods``), ``range_runs``
    runs; with ``shared_runs`` > 0 also POG (every detection flooded at once
    to the whole team) for the paper's two methods.
    """
    peer_runs = runs if peer_runs is None else peer_runs
    sr = generators.PAPER_SPREAD_RATE if spread_rate is None else spread_rate
    tasks = []
    for team in TEAMS:
        for n in fires:
            for k in range(max(runs, range_runs, peer_runs, shared_runs)):
                inst = generators.paper(n, team, run=k, set_seed=set_seed, spread_rate=sr)
                for tag, obs in (*OBS.items(), (RANGE, "partial"), (SHARED, "partial")):
                    if tag == RANGE:
                        if k >= range_runs:
                            continue
                        ms = [m for m in methods if m in range_methods]
                    elif tag == SHARED:
                        if k >= shared_runs:
                            continue
                        ms = [m for m in methods if m in METHODS]
                    else:
                        ms = [m for m in methods
                              if k < (peer_runs if tag == "PO" and m not in METHODS else runs)]
                    cr = COMM_RANGE if tag == RANGE else None
                    for m in ms:
                        tasks.append(make_task(inst, m, kind="mission", seed=k,
                                               group=f"{team}-{tag}-{n}", observability=obs,
                                               options=method_options(m, inst.n_uavs, comm_range=cr),
                                               mission=MISSION[tag]))
    return tasks


def ablation_tasks(runs: int, *, spread_rate: float | None = None, set_seed: int = 0,
                   costs: Sequence[str] = ABLATION_COSTS,
                   fires: Sequence[int] = ABLATION_FIRES) -> list[Task]:
    """CREDS with one DPMC factor alone (FO and PO); group ``abl-<cost>-<team>-<FO|PO>-<n>``."""
    sr = generators.PAPER_SPREAD_RATE if spread_rate is None else spread_rate
    tasks = []
    for team in TEAMS:
        for n in fires:
            for k in range(runs):
                inst = generators.paper(n, team, run=k, set_seed=set_seed, spread_rate=sr)
                for tag, obs in OBS.items():
                    for c in costs:
                        tasks.append(make_task(inst, "creds", kind="mission", seed=k,
                                               group=f"abl-{c}-{team}-{tag}-{n}", observability=obs,
                                               options=dict(paper_options(inst.n_uavs), cost=c),
                                               mission=MISSION[tag]))
    return tasks


#: Variants of the baseline for two of the seed's claims about deadlocks (FO, set 0): no
#: deadlock removal (``w2 = 0``: the assignment held at the cap is kept) and a cap of 9m.
DEADLOCK_VARIANTS: dict[str, dict[str, Any]] = {"noremoval": {"w2": 0}, "cap9m": {"max_iter": 45}}
DEADLOCK_FIRES = (20, 25)


def deadlock_tasks(runs: int, *, spread_rate: float | None = None) -> list[Task]:
    """Baseline FO missions of the deadlock claims; group ``dl-<variant>-<team>-<n_fires>``.

    The same instances and seeds as the main study's set-0 FO runs ``k < runs``, so each
    variant is compared with the paper's settings on the same missions (paired).
    """
    sr = generators.PAPER_SPREAD_RATE if spread_rate is None else spread_rate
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
    from .stats import mcnemar_paired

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


def sweep_tasks(runs: int, *, rates: Sequence[float] = SWEEP_RATES,
                sets: Sequence[int] = CAL_SETS, methods: Sequence[str] = SWEEP_METHODS,
                fires: Sequence[int] = FIRES) -> list[Task]:
    """FO missions per spread rate on independent fire-centre sets; group ``sweep-set<s>-r<rate>-<team>-<n>``."""
    tasks = []
    for s_ in sets:
        for r in rates:
            for team in TEAMS:
                for n in fires:
                    for k in range(runs):
                        inst = generators.paper(n, team, run=k, set_seed=s_, spread_rate=r)
                        for m in methods:
                            tasks.append(make_task(inst, m, kind="mission", seed=k,
                                                   group=f"sweep-set{s_}-r{r:g}-{team}-{n}",
                                                   observability="full",
                                                   options=method_options(m, inst.n_uavs),
                                                   mission=MISSION["FO"]))
    return tasks


def belief_tasks(runs: int, *, spread_rate: float | None = None, set_seed: int = 0,
                 factors: Sequence[float] = BELIEF_FACTORS, methods: Sequence[str] = SWEEP_METHODS,
                 fires: Sequence[int] = BELIEF_FIRES) -> list[Task]:
    """FO missions whose planner believes ``factor x`` the true spread rate; group ``belief-f<f>-<team>-<n>``."""
    sr = generators.PAPER_SPREAD_RATE if spread_rate is None else spread_rate
    tasks = []
    for f in factors:
        for team in TEAMS:
            for n in fires:
                for k in range(runs):
                    inst = generators.paper(n, team, run=k, set_seed=set_seed, spread_rate=sr)
                    for m in methods:
                        tasks.append(make_task(
                            inst, m, kind="mission", seed=k, group=f"belief-f{f:g}-{team}-{n}",
                            observability="full", options=method_options(m, inst.n_uavs),
                            mission=dict(MISSION["FO"], belief_spread_rate=float(f) * sr)))
    return tasks


def scalability_tasks(runs: int, *, spread_rate: float | None = None, set_seed: int = 1,
                      method: str = "creds", ratios: Sequence[int] = SCAL_RATIOS,
                      quench_rates: Sequence[float] = SCAL_QUENCH,
                      speeds: Sequence[float] = SCAL_SPEED) -> list[Task]:
    """FO missions of a homogeneous 5-UAV team; group ``scal-v<speed>-q<quench>``.

    Fire centres come from ``set_seed=1`` (the main study uses set 0), so no
    scalability run coincides with a study run.

    The iteration cap grows with the fires per UAV (:func:`scalability_cap`):
    each consensus iteration adds at most one task per UAV, so the main
    study's fixed ``3 m`` cuts bundles short from about 6 fires per UAV on,
    and "not converged" there measured the cap, not the planner.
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
                                       options={"max_iter": scalability_cap(inst.n_uavs,
                                                                            inst.n_fires)}))
    return tasks


def scalability_cap(n_uavs: int, n_fires: int) -> int:
    """Iteration cap of a scalability mission: ``max(3 m, 3 ceil(n / m))``.

    ``3 m`` (the paper's cap) up to 3 fires per UAV, then three iterations per
    task a UAV's bundle may need to hold (each iteration adds at most one).
    """
    return max(3 * int(n_uavs), 3 * -(-int(n_fires) // int(n_uavs)))


#: The scenario fit (``_scenario_section``): spread rates x fire layouts of the grid, fitted on
#: the FO cells of centre set 0 (``None`` = centres uniform in the area; else (clusters, sigma m)).
SCENARIO_RATES = (0.05, 0.06, 0.07, 0.075, 0.08)
SCENARIO_LAYOUTS: tuple[tuple[int, float] | None, ...] = (None, (3, 100.0), (4, 120.0),
                                                          (5, 150.0), (4, 200.0))
#: Two fitted parameters: the 95 % region is chi2 <= min + this (chi-square, 2 dof).
CHI2_95_2DOF = 5.991


def centre_sets(d: pd.DataFrame) -> pd.Series:
    """The fire-centre set of each stored run, read from its instance name (``-set<k>-``);
    ``"0"`` when the frame has no names (the first set), ``"?"`` for a name without one."""
    if "instance_name" not in d:
        return pd.Series("0", index=d.index)
    return d["instance_name"].astype(str).str.extract(r"-set(\d+)-")[0].fillna("?")


def layout_tag(layout: tuple[int, float] | None) -> str:
    """``uniform`` or ``c4s120`` (4 clusters of sigma 120 m): the scenario groups' layout."""
    return "uniform" if layout is None else f"c{int(layout[0])}s{float(layout[1]):g}"


def scenario_tasks(runs: int, *, methods: Sequence[str] = METHODS) -> list[Task]:
    """FO missions of the scenario fit; group ``scen-r<rate>-<layout>-<team>-<n_fires>``.

    Every (rate, layout) point of :data:`SCENARIO_RATES` x :data:`SCENARIO_LAYOUTS` but the
    paper preset (0.075 m/s, uniform), whose missions are the main study's own (set 0, the
    same instances and seeds), for the paper's two methods, ``runs`` runs per cell.
    """
    tasks = []
    for rate in SCENARIO_RATES:
        for lay in SCENARIO_LAYOUTS:
            if rate == generators.PAPER_SPREAD_RATE and lay is None:
                continue
            kw: dict[str, Any] = {} if lay is None else {"clusters": lay[0], "cluster_std": lay[1]}
            for team in TEAMS:
                for n in FIRES:
                    for k in range(runs):
                        inst = generators.paper(n, team, run=k, set_seed=0, spread_rate=rate, **kw)
                        for m in methods:
                            tasks.append(make_task(
                                inst, m, kind="mission", seed=k,
                                group=f"scen-r{rate:g}-{layout_tag(lay)}-{team}-{n}",
                                observability="full", options=paper_options(inst.n_uavs),
                                mission=MISSION["FO"]))
    return tasks


def grid(runs: int, scal_runs: int, *, range_runs: int | None = None,
         ablation_runs: int | None = None, sweep_runs: int | None = None,
         belief_runs: int | None = None, spread_rate: float | None = None,
         methods: Sequence[str] = DEFAULT_METHODS) -> tuple[list[Task], dict[str, int]]:
    """Every mission of the study, and the runs per cell of each part.

    Defaults from ``runs`` (the main tables' runs per cell, FO of every
    method and PO of the paper's two): PO of creds-exchange and CBBA and the
    range-limited study at ``runs // 2``, the ablations and the robustness
    study at ``3 runs // 10``, PO with complete instant sharing (POG) of the
    paper's two at ``runs // 4``, the spread-rate sweep at ``2 runs // 10`` per
    fire-centre set (so ``3 x`` that per point, pooled over the three sets).
    The sweep and the calibration are at the sweep rates, not at
    ``spread_rate``. (Sized so that the whole grid at ``runs = 100`` takes
    about 5 minutes on 2 cores: ``benchmarks/mission_speed.py``.)
    """
    half = max(runs // 2, 1)
    counts = {"main": runs, "peers PO": half, "shared PO": max(runs // 4, 1),
              "range": half if range_runs is None else range_runs,
              "ablation": max(3 * runs // 10, 1) if ablation_runs is None else ablation_runs,
              "sweep": max(2 * runs // 10, 1) if sweep_runs is None else sweep_runs,
              "belief": max(3 * runs // 10, 1) if belief_runs is None else belief_runs,
              "scalability": scal_runs, "scenario": max(2 * runs // 10, 1),
              "deadlock": max(3 * runs // 10, 1)}
    tasks = study_tasks(runs, spread_rate=spread_rate, methods=methods,
                        range_runs=counts["range"], peer_runs=counts["peers PO"],
                        shared_runs=counts["shared PO"])
    main_m = [m for m in methods if m in METHODS]
    for s in STUDY_SETS[1:]:
        # the paper's two methods, FO and PO, on every further centre set (same groups: the
        # tables pool the sets and quote their spread)
        tasks += study_tasks(runs, spread_rate=spread_rate, set_seed=s, methods=main_m,
                             peer_runs=0)
    counts["centre sets"] = len(STUDY_SETS)
    if "creds" in methods and counts["ablation"] > 0:
        tasks += ablation_tasks(counts["ablation"], spread_rate=spread_rate)
    sweep_m = [m for m in SWEEP_METHODS if m in methods]
    if counts["sweep"] > 0 and sweep_m:
        tasks += sweep_tasks(counts["sweep"], methods=sweep_m)
    if counts["belief"] > 0 and sweep_m:
        tasks += belief_tasks(counts["belief"], spread_rate=spread_rate, methods=sweep_m)
    if scal_runs > 0:
        tasks += scalability_tasks(scal_runs, spread_rate=spread_rate)
    if "baseline" in methods:
        tasks += deadlock_tasks(counts["deadlock"], spread_rate=spread_rate)
    if spread_rate is None or spread_rate == generators.PAPER_SPREAD_RATE:
        # the fit reads the main study's set-0 FO missions for the preset point
        tasks += scenario_tasks(counts["scenario"], methods=[m for m in methods if m in METHODS])
    else:
        counts["scenario"] = 0
    return tasks, counts


def cell_figures(success: Sequence[bool], completion_min: Sequence[float],
                 quench_min: Sequence[float]) -> dict[str, Any]:
    """Success %, runs and (mean, sd, n) of completion and quench time (min) of one cell.

    ``completion_min`` and ``quench_min`` are over the successful missions.
    """
    out: dict[str, Any] = {"n": len(success), "k": int(sum(bool(x) for x in success))}
    out["success"] = 100.0 * out["k"] / out["n"] if out["n"] else math.nan
    for name, vals in (("completion", completion_min), ("quench", quench_min)):
        v = np.asarray(vals, dtype=float)
        out[name] = (float(v.mean()) if v.size else math.nan,
                     float(v.std(ddof=1)) if v.size > 1 else math.nan, int(v.size))
    return out


def scenario_zscores(ours: dict[str, Any], paper: dict[str, Any]) -> dict[str, float]:
    """z of each comparable figure of one cell against the paper's (:func:`cell_figures`).

    Success: the difference of two proportions over its pooled standard error
    (our runs and the paper's 100). Completion and quench time, where the
    paper's mean excludes failed missions and we have 3 successes or more:
    the difference of means over ``sqrt(sd_ours^2 / n_ours + sd_paper^2 / 100)``.
    """
    z: dict[str, float] = {}
    p_ours, p_pub = ours["success"] / 100.0, paper["success_rate"] / 100.0
    pool = (ours["k"] + paper["success_rate"]) / (ours["n"] + PAPER_RUNS)
    var = max(pool * (1 - pool), 0.25 / (ours["n"] + PAPER_RUNS))
    z["success"] = (p_ours - p_pub) / math.sqrt(var / ours["n"] + var / PAPER_RUNS)
    for f, pk in (("completion", "completion_time_min"), ("quench", "quench_time_min")):
        pub = paper.get(pk) or {}
        mean, sd, n = ours[f]
        if pub.get("includes_failures") or pub.get("mean") is None or n < 3:
            continue
        se = math.sqrt(sd ** 2 / n + float(pub["std"]) ** 2 / PAPER_RUNS)
        z[f] = (mean - float(pub["mean"])) / se
    return z


def scenario_fit(df: pd.DataFrame, runs: int) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The fit surface (chi2 per grid point, centre set 0) and the held-out check.

    The preset point's rows are the main study's FO missions of set 0 (runs
    ``< runs``); held out: the main study's FO missions of the other centre
    sets at the preset point, per set. Returns ``(surface, held_out)``.
    """
    pub = {(c["team"], c["observability"], int(c["n_fires"]), c["method"]): c
           for c in published()["mission_indices"]}
    d = df[df["kind"] == "mission"]
    groups = d["instance_group"].astype(str)
    set_of = centre_sets(d)

    def chi2(rows: pd.DataFrame, team: str, n: int, m: str) -> tuple[float, int, float]:
        ok = rows["ok"].astype(bool)
        f = cell_figures(ok.tolist(), (rows.loc[ok, "completion_time"].astype(float) / 60).tolist(),
                         (rows.loc[ok, "quench_time"].astype(float) / 60).tolist())
        z = scenario_zscores(f, pub[(team, "FO", n, m)])
        return sum(v * v for v in z.values()), len(z), f["success"] - pub[(team, "FO", n, m)]["success_rate"]

    surface = []
    for rate in SCENARIO_RATES:
        for lay in SCENARIO_LAYOUTS:
            preset = rate == generators.PAPER_SPREAD_RATE and lay is None
            tot, k, sq, cells = 0.0, 0, [], 0
            for team in TEAMS:
                for n in FIRES:
                    for m in METHODS:
                        if preset:
                            sel = ((groups == f"{team}-FO-{n}") & (d["method"] == m)
                                   & (set_of == "0") & (d["seed"].astype(int) < runs))
                        else:
                            sel = ((groups == f"scen-r{rate:g}-{layout_tag(lay)}-{team}-{n}")
                                   & (d["method"] == m))
                        rows = d[sel]
                        if rows.empty:
                            continue
                        c2, kk, diff = chi2(rows, team, n, m)
                        tot, k, cells = tot + c2, k + kk, cells + 1
                        sq.append(diff * diff)
            if cells:
                surface.append({"spread rate (m/s)": f"{rate:g}", "layout": layout_tag(lay),
                                "chi2": tot, "figures": k, "chi2 per figure": tot / max(k, 1),
                                "success RMS (pp)": math.sqrt(float(np.mean(sq)))})
    surf = pd.DataFrame(surface)
    held = []
    for sset in STUDY_SETS[1:]:
        tot, k, sq = 0.0, 0, []
        for team in TEAMS:
            for n in FIRES:
                for m in METHODS:
                    rows = d[(groups == f"{team}-FO-{n}") & (d["method"] == m) & (set_of == str(sset))]
                    if rows.empty:
                        continue
                    c2, kk, diff = chi2(rows, team, n, m)
                    tot, k = tot + c2, k + kk
                    sq.append(diff * diff)
        if k:
            held.append({"centre set": sset, "spread rate (m/s)": f"{generators.PAPER_SPREAD_RATE:g}",
                         "layout": "uniform", "runs per cell": int(len(rows)),
                         "chi2 per figure": tot / k, "success RMS (pp)": math.sqrt(float(np.mean(sq)))})
    return surf, pd.DataFrame(held)


def run_study(db: str | os.PathLike[str], *, runs: int, scal_runs: int, jobs: int = 1,
              scheduler: Any = None, resume: bool = True, progress: bool | None = None,
              spread_rate: float | None = None, exact: str | None = None,
              exact_time_limit: float = 60.0,
              methods: Sequence[str] = DEFAULT_METHODS, range_runs: int | None = None,
              ablation_runs: int | None = None, sweep_runs: int | None = None,
              belief_runs: int | None = None) -> dict[str, Any]:
    """Run (or resume) every mission of the study into ``db``; returns counts and timing.

    ``methods``: the planners of the study missions (default: the paper's two,
    ``creds-exchange`` and ``cbba``); the parts and their runs: :func:`grid`.
    With ``exact`` (an exact method, e.g. ``routes``), every FO study
    instance is also solved exactly with ``exact_time_limit`` seconds, beside
    the static plans of CREDS, the baseline and the other ``methods``
    (:mod:`analysis.ceiling`): the optimal ceiling.
    """
    tasks, counts = grid(runs, 0, range_runs=range_runs, ablation_runs=ablation_runs,
                         sweep_runs=sweep_runs, belief_runs=belief_runs,
                         spread_rate=spread_rate, methods=methods)
    if exact:
        from .ceiling import STATIC_METHODS, ceiling_tasks

        tasks += ceiling_tasks(runs, exact, exact_time_limit, spread_rate=spread_rate,
                               static_methods=tuple(dict.fromkeys((*STATIC_METHODS, *methods))))
    if scal_runs > 0:
        tasks += scalability_tasks(scal_runs, spread_rate=spread_rate)
    counts["scalability"] = scal_runs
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
        st.set_meta("paper_runs", json.dumps(counts, sort_keys=True))
        if s.done:
            st.set_meta("paper_last_invocation_s", f"{s.elapsed_s:.1f}")
            st.set_meta("paper_last_invocation_runs", f"{s.done} run, {s.skipped} already stored")
    if s.interrupted:
        raise KeyboardInterrupt
    return {"tasks": len(tasks), "run_now": s.done, "already_stored": s.skipped,
            "failed": s.failed, "elapsed_s": time.perf_counter() - t0, "runs": counts}


def _split_group(df: pd.DataFrame) -> pd.DataFrame:
    d = df[df["instance_group"].str.match(r"^(homogeneous|heterogeneous)-(FO|PO|POR|POG)-\d+$")].copy()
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
        by_set = ok.groupby(centre_sets(g)).mean()
        base["sets"] = len(by_set)
        base["set_sd"] = 100.0 * float(by_set.std(ddof=1)) if len(by_set) > 1 else np.nan
        # both samples carry sampling error: a two-sided exact test against the paper's 100
        # runs (Fisher), Holm-adjusted over the cells below
        p2 = (two_sample_exact(int(ok.sum()), len(g), int(round(ps)), PAPER_RUNS)
              if p else np.nan)
        succ.append(dict(base, success_ours=sr, ci95_low=lo, ci95_high=hi, success_paper=ps,
                         diff=sr - ps, p_two_sample=p2))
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
        sc["conv"] = sc["converged"].astype("boolean").astype(float)
        scal = (sc.groupby(["speed", "quench_rate", "ratio"])
                .agg(runs=("ok", "size"), failure_pct=("ok", lambda s: 100.0 * (1 - s.mean())),
                     converged_pct=("conv", lambda s: 100.0 * float(s.mean())))
                .reset_index())
    st = pd.DataFrame(succ)
    if len(st):
        st["p_holm"] = holm(st["p_two_sample"].tolist())
        st["differs_holm_5pct"] = [None if q != q else bool(q < 0.05) for q in st["p_holm"]]
    return {"success": _order(st), "indices": _order(pd.DataFrame(ind)),
            "convergence": _order(pd.DataFrame(conv)), "scalability": scal}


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
    key = {"team": list(TEAMS), "obs": list(OBS_ORDER), "method": list(DEFAULT_METHODS)}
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
    d = d[(d["team"] == team) & d["obs"].isin(list(OBS))].copy()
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


def _grid_figure(tab: pd.DataFrame, path: Path, draw: Any, suptitle: str) -> Path:
    """One panel per (team, fires) cell of ``tab``, drawn by ``draw(sub, ax, title)``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cells = [(t, int(n)) for t in TEAMS for n in sorted(tab["n_fires"].unique())
             if ((tab["team"] == t) & (tab["n_fires"] == n)).any()]
    nf = sorted({n for _, n in cells})
    fig, axes = plt.subplots(2, len(nf), figsize=(4.2 * len(nf), 7.2), squeeze=False)
    for r, team in enumerate(TEAMS):
        for c, n in enumerate(nf):
            ax = axes[r][c]
            sub = tab[(tab["team"] == team) & (tab["n_fires"] == n)]
            if sub.empty:
                ax.set_visible(False)
                continue
            draw(sub, ax, f"{team}, {n} fires")
    fig.suptitle(suptitle, fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=100, bbox_inches="tight")
    plt.close(fig)
    return path


def plot_sweep(tab: pd.DataFrame, path: Path) -> Path:
    """The spread-rate sweep: success vs rate per method, one panel per cell (FO)."""
    from .plots.plot_success_sweep import plot_success_sweep

    return _grid_figure(tab, path, lambda sub, ax, title: plot_success_sweep(sub, ax, title=title),
                        "FO success rate against the spread rate (95% Wilson bands, sets pooled)")


def plot_beliefs(tab: pd.DataFrame, path: Path, spread: str = "?") -> Path:
    """Robustness: success and completion time against the believed / true spread rate (FO)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .plots.plot_belief import plot_belief

    cells = [(t, int(n)) for t in TEAMS for n in sorted(tab["n_fires"].unique())
             if ((tab["team"] == t) & (tab["n_fires"] == n)).any()]
    fig, axes = plt.subplots(2, len(cells), figsize=(4.0 * len(cells), 7.2), squeeze=False)
    for c, (team, n) in enumerate(cells):
        sub = tab[(tab["team"] == team) & (tab["n_fires"] == n)]
        plot_belief(sub, axes[0][c], title=f"{team}, {n} fires")
        plot_belief(sub, axes[1][c], y="completion_min", ylabel="completion time (min, successes)")
    fig.suptitle(f"Planners believing a wrong spread rate (FO; the world's is {spread} m/s)",
                 fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=100, bbox_inches="tight")
    plt.close(fig)
    return path


def plot_calibration_curve(curve: pd.DataFrame, fit_set: int, path: Path) -> Path:
    """The calibration curve of every fire-centre set (:func:`calibration`)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .plots.plot_calibration import plot_calibration

    fig, ax = plt.subplots(figsize=(6.5, 4))
    plot_calibration(curve, ax, fit_set=fit_set)
    fig.savefig(path, dpi=100, bbox_inches="tight")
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
    out = t[["team", "obs", "n_fires", "method", "runs", "sets", "success_ours"]].copy()
    out["sd over sets (pp)"] = [f"{x:.1f}" if x == x else "-" for x in t["set_sd"]]
    out["95% CI (Wilson)"] = [f"{a:.0f}-{b:.0f}" for a, b in zip(t["ci95_low"], t["ci95_high"], strict=True)]
    out["paper"] = t["success_paper"]
    out["diff"] = t["diff"]
    out["p (Fisher, vs paper's 100 runs)"] = [f"{x:.3f}" if x == x else "-" for x in t["p_two_sample"]]
    out["p Holm"] = [f"{x:.3f}" if x == x else "-" for x in t["p_holm"]]
    out["differs (Holm 5%)"] = t["differs_holm_5pct"].map({True: "yes", False: "no"}).fillna("-")
    return out


def loss_table(df: pd.DataFrame) -> pd.DataFrame:
    """Loss anatomy per cell: the share (%) of the failed missions' lost fires by reason.

    Read from each failed mission's stored ``info["losses"]``
    (:func:`creds.loss_anatomy.loss_anatomy`); missions stored before the
    anatomy existed have none and are counted under ``unrecorded``.
    """
    from creds.mission.loss_anatomy import shares

    d = _split_group(df)
    if d.empty:
        return pd.DataFrame()
    d = d[~d["ok"].astype(bool)]
    rows = []
    for (team, obs, n, m), g in d.groupby(["team", "obs", "nf", "method"], sort=True):
        reasons: list[str] = []
        for x in g["info"]:
            info = json.loads(x) if isinstance(x, str) else (x or {})
            losses = info.get("losses")
            reasons += ["unrecorded"] if losses is None else [r["reason"] for r in losses]
        nl = len(reasons)
        rows.append({"team": team, "obs": obs, "n_fires": int(n), "method": m,
                     "failed missions": len(g), "lost fires": nl,
                     **{r: round(v, 1) for r, v in shares(reasons).items()},
                     "unrecorded": round(100.0 * reasons.count("unrecorded") / nl, 1) if nl else 0.0})
    return _order(pd.DataFrame(rows)) if rows else pd.DataFrame()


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
        f"* Runs: {len(study)} study missions, {_span(runs_per_case)} per case and method "
        "(the paper: 100); "
        f"{int(df['instance_group'].str.startswith('scal-').sum())} scalability missions; "
        f"{int((df['status'] == 'error').sum())} failed runs.",
    ]
    if "paper_runs" in meta:
        rc = json.loads(meta["paper_runs"])
        lines.append("* Runs per cell of each part: " + ", ".join(f"{k} {v}" for k, v in rc.items())
                     + f"; {len(df[df['kind'] == 'mission'])} missions in the store in all.")
    if "paper_wall_s" in meta:
        lines.append(f"* Wall clock of all the runs in the store: {float(meta['paper_wall_s']):.0f} s "
                     f"({meta.get('paper_workers', '?')}); sum of per-mission runtimes "
                     f"{df['runtime_s'].sum():.0f} s.")
    if check is not None:
        lines.append(f"* Reproducibility: {check.line(f'{verify} random stored missions rerun')}"
                     + "".join(f"; MISMATCH {m}" for m in check.mismatches[:5]) + ".")
    if "paper_last_invocation_s" in meta:
        lines.append(f"* The last invocation that ran anything took "
                     f"{float(meta['paper_last_invocation_s']):.0f} s wall clock (its runs: "
                     f"{meta.get('paper_last_invocation_runs', '?')}).")
    if run_info:
        lines.append(f"* This invocation: {run_info.get('run_now', 0)} runs now, "
                     f"{run_info.get('already_stored', 0)} already stored, "
                     f"{run_info.get('elapsed_s', 0.0):.0f} s wall clock.")
    lines += ["", "Each run is one closed-loop mission (`creds.mission.simulate`): FO = every UAV "
              "knows every fire from the start; PO = a UAV knows a fire once it has come within "
              "300 m of it, by its own detections only (the paper's `D_i`; `POR`: relayed hop by "
              "hop over a range-limited graph, below), and searches (OMS) when it knows nothing to do. "
              "Success = every fire quenched. Completion time, quench time and FER are mean ± std "
              "over the **successful** missions; the paper's values marked `*` include failed "
              "missions, whose indices the paper sets to 'a very high value', so they cannot be "
              "compared with ours.", ""]
    cl = claims(tabs, paired_stats(df), deadlock_claims(df))
    if len(cl):
        cl.to_csv(outp / "paper_claims.csv", index=False)
        paths["paper_claims.csv"] = outp / "paper_claims.csv"
        lines += ["## The paper's claims, checked on our runs", "",
                  "Each claim is checked per case on the tables below, with the definition in its "
                  "`how computed` column.", "", to_markdown(cl), ""]
    su_all = tabs["success"]
    su_main = su_all[su_all["obs"].isin(list(OBS))] if len(su_all) else su_all
    if len(su_main):
        lines += ["## Success rate (%) — paper Table `tab_SRresults`", "",
                  "FO and PO as the paper defines them (PO: each UAV plans only the fires it has "
                  "detected itself, `D_i`). Beside the paper's two methods, creds-exchange and the "
                  "CBBA peer (no paper value). `p`: two-sided Fisher exact test of our runs "
                  "against the paper's 100 runs of the cell (both samples carry sampling error); "
                  "`p Holm`: Holm's adjustment over every cell of this table with a paper value; "
                  "`differs` says whether the adjusted p is below 0.05.", "",
                  to_markdown(_fmt_succ(su_main), 1), ""]
    lt = loss_table(df)
    if len(lt):
        _csv(lt, outp, paths, "paper_losses.csv")
        lines += ["## Loss anatomy: why the failed missions failed", "",
                  "For every fire a failed mission lost, its reason from the mission's own record "
                  "(`creds.loss_anatomy`; a mission stops at its first loss): `never_detected`, "
                  "`known_too_late` (no UAV that knew it could still start it in time), "
                  "`never_planned` (a knower could have, no replan routed it), `dropped` (routed "
                  "once, left out by a later replan), `skipped` (its UAV reached it too late), "
                  "`queued` (its UAV was still busy before it). Share (%) of the lost fires per "
                  "cell.", "", to_markdown(lt, 1), ""]
    lines += _po_section(df, outp, paths)
    lines += _scenario_section(df, outp, paths)
    lines += _calibration_section(df, outp, paths)
    lines += _sweep_section(df, outp, paths)
    lines += _paired_section(df, outp, paths)
    lines += _ablation_section(df, outp, paths)
    if df["instance_group"].astype(str).str.contains(r"-exact-\d+$").any():
        lines += _ceiling_section(df, outp, paths)
    ind = tabs["indices"]
    if len(ind):
        lines += ["## Mean performance indices — paper Tables `tab_HOMOresults`, `tab_HETEROresults`",
                  "", "PO = the paper's `D_i`; the other sharing models (`POR`, `POG`) are at the end.", "",
                  to_markdown(_fmt_ind(ind[ind["obs"].isin(list(OBS))])), ""]
        por = ind[ind["obs"].isin([RANGE, SHARED])]
        if len(por):
            lines += [f"Range-limited sharing (`POR`, {COMM_RANGE:g} m, hops of {HOP_DT:g} s) and "
                      "complete instant sharing (`POG`):", "", to_markdown(_fmt_ind(por)), ""]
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
        if "converged_pct" in tabs["scalability"]:
            cvs = tabs["scalability"].pivot_table(index=["speed", "quench_rate"], columns="ratio",
                                                  values="converged_pct").reset_index()
            cvs.columns = [str(x) if not isinstance(x, float) else f"ratio {x:g}" for x in cvs.columns]
            lines += ["Convergence (%) of CREDS in the same scalability missions (one planner call "
                      "each; converged within the cap max(3m, 3 ceil(n/m)), which grows with "
                      "the fires per UAV (`scalability_cap`); deadlock removal not counted):", "",
                      to_markdown(cvs, 0), ""]
    lines += _belief_section(df, outp, paths, spread)
    lines += _messages_section(df, outp, paths)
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


def _pairs(a: pd.DataFrame, b: pd.DataFrame, cols: Sequence[str]) -> pd.DataFrame:
    """Missions of ``a`` and ``b`` joined on (instance hash, seed): columns ``<col>_a``, ``<col>_b``."""
    keep = ["instance_hash", "seed", *cols]
    return a[keep].merge(b[keep], on=["instance_hash", "seed"], suffixes=("_a", "_b"))


def _paired_row(a: pd.DataFrame, b: pd.DataFrame) -> dict[str, Any]:
    """McNemar on success and Wilcoxon on completion time and FER (both successful) of paired missions."""
    from .stats import mcnemar_paired, wilcoxon_paired

    w = _pairs(a, b, ("ok", "completion_time", "fer"))
    rec: dict[str, Any] = {"pairs": len(w)}
    if w.empty:
        return rec
    sa, sb = w["ok_a"].astype(bool), w["ok_b"].astype(bool)
    t = mcnemar_paired(sa, sb)
    rec.update({"success a %": 100.0 * float(sa.mean()), "success b %": 100.0 * float(sb.mean()),
                "b (a only)": t.b, "c (b only)": t.c, "p McNemar": t.p_value})
    both = w[sa & sb]
    ct = wilcoxon_paired(both["completion_time_a"].astype(float) / 60.0,
                         both["completion_time_b"].astype(float) / 60.0)
    fe = wilcoxon_paired(both["fer_a"].astype(float), both["fer_b"].astype(float))
    rec.update({"both ok": ct.n, "completion a-b median (min)": ct.median_diff,
                "p completion (Wilcoxon)": ct.p_value, "FER a-b median": fe.median_diff,
                "p FER (Wilcoxon)": fe.p_value})
    return rec


def paired_stats(df: pd.DataFrame, ref: str = "creds") -> pd.DataFrame:
    """Every study method against ``ref`` on the same missions, per (obs, team, fires).

    ``a`` = the other method, ``b`` = ``ref``; exact McNemar on success (``b
    (a only)``, ``c (b only)``: discordant pairs) and Wilcoxon signed-rank on
    completion time and FER over the pairs where both succeeded (median of
    the paired difference a - b).
    """
    d = _split_group(df)
    rows = []
    for (team, obs, n), g in d.groupby(["team", "obs", "nf"], sort=True):
        r = g[g["method"] == ref]
        if r.empty:
            continue
        for m in sorted(set(g["method"]) - {ref}):
            rows.append({"obs": obs, "team": team, "n_fires": int(n), "a": m, "b": ref,
                         **_paired_row(g[g["method"] == m], r)})
    out = pd.DataFrame(rows)
    if out.empty:
        return out
    # Holm's adjustment over the cells of one method and test (the family the page reads)
    for col in ("p McNemar", "p completion (Wilcoxon)", "p FER (Wilcoxon)"):
        if col in out:
            adj = pd.Series(np.nan, index=out.index)
            for _, g in out.groupby("a"):
                adj.loc[g.index] = holm(g[col].astype(float).tolist())
            out[f"{col} Holm"] = adj
    out["_o"] = out["obs"].map({o: i for i, o in enumerate(OBS_ORDER)})
    return out.sort_values(["_o", "a", "team", "n_fires"]).drop(columns="_o").reset_index(drop=True)


def ablation_table(df: pd.DataFrame) -> pd.DataFrame:
    """DPMC's factors alone against both (the ``creds`` rows), on the same missions.

    Per (obs, team, fires) and cost: runs, success % (Wilson 95 %), the
    share of missions whose planner calls all converged within the cap, mean
    completion time and FER of the successful missions, and the paired
    statistics against ``dpmc`` (:func:`_paired_row`, ``a`` = the ablation).
    """
    groups = df["instance_group"].astype(str)
    ab = df[groups.str.match(r"^abl-[a-z_]+-(homogeneous|heterogeneous)-(FO|PO)-\d+$")].copy()
    if ab.empty:
        return pd.DataFrame()
    parts = ab["instance_group"].str.extract(r"^abl-([a-z_]+)-(\w+)-(FO|PO)-(\d+)$")
    ab["cost"], ab["team"], ab["obs"], ab["nf"] = parts[0], parts[1], parts[2], parts[3].astype(int)
    main = _split_group(df)
    main = main[main["method"] == "creds"]
    rows = []
    for (obs, team, n), g in ab.groupby(["obs", "team", "nf"], sort=True):
        ref = main[(main["team"] == team) & (main["obs"] == obs) & (main["nf"] == n)]
        ref = ref[ref["seed"].isin(set(g["seed"]))]
        for cost, sub in [("dpmc", ref), *((c, x) for c, x in g.groupby("cost", sort=True))]:
            good = sub[sub["ok"]]
            lo, hi = wilson(int(sub["ok"].sum()), len(sub))
            rec: dict[str, Any] = {
                "obs": obs, "team": team, "n_fires": int(n), "cost": cost, "runs": len(sub),
                "success %": 100.0 * float(sub["ok"].mean()) if len(sub) else math.nan,
                "95% CI": f"{lo:.0f}-{hi:.0f}",
                "converged %": (100.0 * float(sub["converged"].dropna().astype(bool).mean())
                                if sub["converged"].notna().any() else math.nan),
                "completion (min)": float(good["completion_time"].mean()) / 60.0 if len(good) else math.nan,
                "FER": float(good["fer"].mean()) if len(good) else math.nan}
            if cost != "dpmc":
                pr = _paired_row(sub, ref)
                rec.update({"b (alone only)": pr.get("b (a only)"), "c (dpmc only)": pr.get("c (b only)"),
                            "p McNemar": pr.get("p McNemar"),
                            "p completion (Wilcoxon)": pr.get("p completion (Wilcoxon)")})
            rows.append(rec)
    out = pd.DataFrame(rows)
    out["_o"] = out["obs"].map({o: i for i, o in enumerate(OBS_ORDER)})
    out["_t"] = out["team"].map({t: i for i, t in enumerate(TEAMS)})
    return out.sort_values(["_o", "_t", "n_fires"], kind="stable").drop(columns=["_o", "_t"]) \
        .reset_index(drop=True)


_SWEEP = r"^sweep-set(\d+)-r([\d.]+)-(homogeneous|heterogeneous)-(\d+)$"


def _sweep_rows(df: pd.DataFrame) -> pd.DataFrame:
    groups = df["instance_group"].astype(str)
    sw = df[groups.str.match(_SWEEP)].copy()
    if sw.empty:
        return sw
    parts = sw["instance_group"].str.extract(_SWEEP)
    sw["set"], sw["spread_rate"] = parts[0].astype(int), parts[1].astype(float)
    sw["team"], sw["nf"] = parts[2], parts[3].astype(int)
    return sw


def sweep_table(df: pd.DataFrame) -> pd.DataFrame:
    """FO success rate per (team, fires, method, spread rate), pooled over the fire-centre sets, with Wilson 95 %."""
    sw = _sweep_rows(df)
    if sw.empty:
        return pd.DataFrame()
    rows = []
    for (team, n, m, r), g in sw.groupby(["team", "nf", "method", "spread_rate"], sort=True):
        k = int(g["ok"].sum())
        lo, hi = wilson(k, len(g))
        rows.append({"team": team, "n_fires": int(n), "method": m, "spread_rate": float(r),
                     "sets": int(g["set"].nunique()), "runs": len(g),
                     "success_pct": 100.0 * k / len(g), "ci95_low": lo, "ci95_high": hi})
    out = pd.DataFrame(rows)
    out["_t"] = out["team"].map({t: i for i, t in enumerate(TEAMS)})
    return out.sort_values(["_t", "n_fires", "method", "spread_rate"]).drop(columns="_t") \
        .reset_index(drop=True)


def sweep_convergence(df: pd.DataFrame) -> pd.DataFrame:
    """Convergence % of the FO sweep missions (one planner call each) per method, spread rate and fires.

    Both teams and every fire-centre set pooled; same definition as the
    convergence table (within the cap, deadlock removal not counted).
    """
    sw = _sweep_rows(df)
    if sw.empty:
        return pd.DataFrame()
    sw = sw[sw["converged"].notna()]
    rows = []
    for (m, r, n), g in sw.groupby(["method", "spread_rate", "nf"], sort=True):
        rows.append({"method": m, "spread_rate": float(r), "n_fires": int(n), "runs": len(g),
                     "converged_pct": 100.0 * float(g["converged"].astype(bool).mean())})
    return pd.DataFrame(rows)


def calibration(df: pd.DataFrame, *, fit_set: int = CAL_FIT_SET, boot: int = 1000,
                seed: int = 0) -> dict[str, Any]:
    """The spread rate fitted on one fire-centre set and checked on the others (held out).

    The fit minimises the RMS difference (percentage points) between our FO
    success rates and the paper's over the 12 FO cells of the paper's
    success table (2 teams x 3 fire counts x CREDS and the baseline), at the
    sweep's rates. FO only: the PO cells also depend on the search and
    sharing models, which the paper does not state. Uncertainty: a paired
    bootstrap over the Monte-Carlo runs of the fit set (``boot`` resamples of
    the run indices, the same for every cell and rate) gives the distribution
    of the fitted rate, and the best rates of the held-out sets show how the
    fit moves with the fire centres.

    Returns a dict: ``curve`` (set, spread_rate, rms_pp, cells), ``fit_set``,
    ``fit_rate``, ``held_out`` (set, own best rate, RMS at the fitted rate,
    RMS at its own best), ``boot`` (rate, share of resamples), ``boot_range``
    (5 % and 95 % quantiles), ``runs`` per cell; empty without sweep runs.
    """
    sw = _sweep_rows(df)
    sw = sw[sw["method"].isin(METHODS)] if len(sw) else sw
    if sw.empty:
        return {}
    pub = {(r["team"], r["n_fires"], r["method"]): float(r["success_rate"])
           for r in published()["mission_indices"] if r["observability"] == "FO"}
    cells = sorted(pub)
    rates = sorted(sw["spread_rate"].unique())
    curve = []
    arrays: dict[int, np.ndarray] = {}
    for s_, g in sw.groupby("set", sort=True):
        runs = sorted(g["seed"].unique())
        arr = np.full((len(rates), len(cells), len(runs)), np.nan)
        kpos = {k: i for i, k in enumerate(runs)}
        for (r, team, n, m), x in g.groupby(["spread_rate", "team", "nf", "method"]):
            ci = cells.index((team, int(n), m)) if (team, int(n), m) in pub else -1
            if ci < 0:
                continue
            for k, ok in zip(x["seed"], x["ok"], strict=True):
                arr[rates.index(r), ci, kpos[k]] = float(ok)
        arrays[int(s_)] = arr
        target = np.array([pub[c] for c in cells])
        ours = 100.0 * np.nanmean(arr, axis=2)
        for ri, r in enumerate(rates):
            ok = np.isfinite(ours[ri])
            rms = float(np.sqrt(np.mean((ours[ri][ok] - target[ok]) ** 2))) if ok.any() else np.nan
            curve.append({"set": int(s_), "spread_rate": float(r), "rms_pp": rms,
                          "cells": int(ok.sum())})
    cv = pd.DataFrame(curve)
    if fit_set not in arrays:
        fit_set = min(arrays)
    best = {s_: float(g.loc[g["rms_pp"].idxmin(), "spread_rate"]) for s_, g in cv.groupby("set")}
    fit_rate = best[fit_set]
    held = []
    for s_ in sorted(arrays):
        if s_ == fit_set:
            continue
        g = cv[cv["set"] == s_].set_index("spread_rate")["rms_pp"]
        held.append({"set": s_, "best rate": best[s_], "RMS at fitted rate (pp)": float(g[fit_rate]),
                     "RMS at own best (pp)": float(g[best[s_]])})
    arr = arrays[fit_set]
    target = np.array([pub[c] for c in cells])
    rng = np.random.default_rng(seed)
    K = arr.shape[2]
    idx = rng.integers(0, K, size=(boot, K))
    means = 100.0 * np.nanmean(arr[:, :, idx], axis=3)  # (R, C, B)
    rms_b = np.sqrt(np.nanmean((means - target[None, :, None]) ** 2, axis=1))  # (R, B)
    pick = np.array(rates)[np.argmin(rms_b, axis=0)]
    shares = pd.Series(pick).value_counts(normalize=True).sort_index()
    return {"curve": cv, "fit_set": fit_set, "fit_rate": fit_rate, "held_out": pd.DataFrame(held),
            "boot": pd.DataFrame({"rate": shares.index.astype(float), "share": shares.values}),
            "boot_range": (float(np.quantile(pick, 0.05)), float(np.quantile(pick, 0.95))),
            "runs": K, "best": best, "boot_n": boot}


def belief_table(df: pd.DataFrame) -> pd.DataFrame:
    """FO missions whose planners believe a wrong spread rate: success (Wilson 95 %), completion, FER."""
    pat = r"^belief-f([\d.]+)-(homogeneous|heterogeneous)-(\d+)$"
    groups = df["instance_group"].astype(str)
    b = df[groups.str.match(pat)].copy()
    if b.empty:
        return pd.DataFrame()
    parts = b["instance_group"].str.extract(pat)
    b["factor"], b["team"], b["nf"] = parts[0].astype(float), parts[1], parts[2].astype(int)
    rows = []
    for (team, n, m, f), g in b.groupby(["team", "nf", "method", "factor"], sort=True):
        k = int(g["ok"].sum())
        lo, hi = wilson(k, len(g))
        good = g[g["ok"]]
        rows.append({"team": team, "n_fires": int(n), "method": m, "factor": float(f),
                     "runs": len(g), "success_pct": 100.0 * k / len(g), "ci95_low": lo,
                     "ci95_high": hi,
                     "completion_min": float(good["completion_time"].mean()) / 60.0 if len(good) else np.nan,
                     "fer": float(good["fer"].mean()) if len(good) else np.nan})
    out = pd.DataFrame(rows)
    out["_t"] = out["team"].map({t: i for i, t in enumerate(TEAMS)})
    return out.sort_values(["_t", "n_fires", "method", "factor"]).drop(columns="_t") \
        .reset_index(drop=True)


def messages_table(df: pd.DataFrame) -> pd.DataFrame:
    """Mean messages, kilobytes and planner calls per mission, per (obs, fires, method), both teams pooled."""
    d = _split_group(df)
    if d.empty:
        return pd.DataFrame()
    info = d["info"].map(lambda x: json.loads(x) if isinstance(x, str) else (x or {}))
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
    out["_o"] = out["obs"].map({o: i for i, o in enumerate(OBS_ORDER)})
    return out.sort_values(["_o", "n_fires", "method"]).drop(columns="_o").reset_index(drop=True)


def _csv(t: pd.DataFrame, outp: Path, paths: dict[str, Path], name: str) -> None:
    p = outp / name
    t.to_csv(p, index=False)
    paths[name] = p


def po_sharing_table(df: pd.DataFrame) -> pd.DataFrame:
    """PO success and completion time per sharing model, per (team, fires, method).

    Models: ``PO`` (the paper's ``D_i``), ``POR`` (range-limited hop-by-hop
    relays), ``POG`` (complete instant sharing). Completion time: mean over
    the successful missions (min).
    """
    d = _split_group(df)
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
    return _order(pd.DataFrame(rows))


def _po_section(df: pd.DataFrame, outp: Path, paths: dict[str, Path]) -> list[str]:
    """PO under the paper's ``D_i`` beside range-limited and complete sharing."""
    t = po_sharing_table(df)
    if t.empty:
        return []
    _csv(t, outp, paths, "paper_po_sharing.csv")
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


def _scenario_section(df: pd.DataFrame, outp: Path, paths: dict[str, Path]) -> list[str]:
    """The scenario (spread rate x layout) identified on the paper's FO figures, held out."""
    groups = df["instance_group"].astype(str)
    scen = df[groups.str.startswith("scen-")]
    if scen.empty:
        return []
    runs = int(scen.groupby(["instance_group", "method"]).size().max())
    surf, held = scenario_fit(df, runs)
    if surf.empty:
        return []
    _csv(surf, outp, paths, "paper_scenario_fit.csv")
    best = surf.loc[surf["chi2"].idxmin()]
    region = surf[surf["chi2"] <= float(best["chi2"]) + CHI2_95_2DOF]
    lines = ["## The scenario, identified on the paper's own numbers", "",
             f"The seed gives neither the spread rate nor how its clustered fire centres were "
             f"drawn. Both are fitted on the paper's FO cells (both teams, 15/20/25 fires, CREDS "
             f"and the baseline) of centre set 0, {runs} runs per cell and grid point: `chi2` "
             "sums the squared z of every comparable figure (success; mean completion and quench "
             "time where the paper's mean excludes failed missions), each z combining our "
             "sampling error and the paper's own (its 100 runs: success out of 100, its standard "
             "deviations; `analysis.paper.scenario_zscores`). Layouts: `uniform` (centres "
             "uniform in the area) or `cKsS` (K Gaussian clusters of sigma S m, "
             "`generators.paper(clusters=, cluster_std=)`). The preset point's missions are the "
             "main study's (set 0).", "", to_markdown(surf, 2), "",
             f"* Identified: **{float(best['spread rate (m/s)']):g} m/s, {best['layout']}** "
             f"(chi2 {float(best['chi2']):.1f} over {int(best['figures'])} figures).",
             "* 95 % region (chi2 within 5.99 of the minimum, two fitted parameters; the paper's "
             "sampling error is in every z): "
             + "; ".join(f"{float(r['spread rate (m/s)']):g} m/s {r['layout']}"
                         for _, r in region.iterrows()) + "."]
    if len(held):
        _csv(held, outp, paths, "paper_scenario_heldout.csv")
        preset = (float(best["spread rate (m/s)"]) == generators.PAPER_SPREAD_RATE
                  and best["layout"] == "uniform")
        lines += [f"* Held out: the preset ({generators.PAPER_SPREAD_RATE:g} m/s, uniform"
                  + ("; the identified point" if preset else
                     "; **not** the identified point, whose held-out check is not run here")
                  + ") on the main study's other centre sets (FO, the same figures; a chi2 per "
                  "figure of about 1 is what sampling error alone gives):", "",
                  to_markdown(held, 2)]
    return lines + [""]


def _calibration_section(df: pd.DataFrame, outp: Path, paths: dict[str, Path]) -> list[str]:
    cal = calibration(df)
    if not cal:
        return []
    cv = cal["curve"]
    _csv(cv, outp, paths, "paper_calibration.csv")
    fig = plot_calibration_curve(cv, cal["fit_set"], outp / "paper_calibration.png")
    paths[fig.name] = fig
    pv = cv.pivot_table(index="spread_rate", columns="set", values="rms_pp").reset_index()
    pv.columns = ["spread rate (m/s)" if c == "spread_rate" else f"set {c} RMS (pp)" for c in pv.columns]
    pv["spread rate (m/s)"] = pv["spread rate (m/s)"].map(lambda r: f"{r:g}")
    lo, hi = cal["boot_range"]
    boot = ", ".join(f"{r:g}: {100 * sh:.0f}%" for r, sh in zip(cal["boot"]["rate"], cal["boot"]["share"],
                                                               strict=True))
    held = cal["held_out"]
    return ["## Calibration of the spread rate, held out", "",
            f"The paper does not state the spread rate. It is fitted on fire-centre set "
            f"{cal['fit_set']} and checked on the other sets ({', '.join(str(x) for x in held['set'])}: "
            f"held out), {cal['runs']} runs per cell and set: the RMS difference (percentage points) "
            "between our FO success rates and the paper's over the 12 FO cells of the success table "
            "(2 teams x 15/20/25 fires x CREDS and the baseline), at each rate of the sweep "
            "(`analysis.paper.calibration`). FO only: PO success also depends on the search and "
            "sharing models the paper does not give, so fitting PO cells would fit those too.", "",
            f"* Fitted on set {cal['fit_set']}: **{cal['fit_rate']:g} m/s**. Bootstrap over the "
            f"runs of the fit set ({cal['boot_n']} resamples of the run indices, the same for every "
            f"cell and rate): 5-95% range of the fitted rate {lo:g}-{hi:g} m/s (share of resamples "
            f"per rate: {boot}).",
            "* Held out:", "", to_markdown(held, 3), "",
            f"* Best rate of every set: {', '.join(f'set {k}: {v:g}' for k, v in sorted(cal['best'].items()))} m/s.",
            "", to_markdown(pv, 2), "", "![calibration](paper_calibration.png)", ""]


def _sweep_section(df: pd.DataFrame, outp: Path, paths: dict[str, Path]) -> list[str]:
    sw = sweep_table(df)
    if sw.empty:
        return []
    _csv(sw, outp, paths, "paper_sweep.csv")
    fig = plot_sweep(sw, outp / "paper_sweep.png")
    paths[fig.name] = fig
    pv = sw.assign(cell=sw["success_pct"].map(lambda x: f"{x:.0f}") + " (" +
                   sw["ci95_low"].map(lambda x: f"{x:.0f}") + "-" +
                   sw["ci95_high"].map(lambda x: f"{x:.0f}") + ")")
    pv = pv.pivot_table(index=["team", "n_fires", "method"], columns="spread_rate", values="cell",
                        aggfunc="first").reset_index()
    pv.columns = [f"{c:g} m/s" if isinstance(c, float) else str(c) for c in pv.columns]
    pv = _order(pv.rename(columns={}))
    runs = int(sw["runs"].min())
    return ["## Success rate against the spread rate (the primary comparison)", "",
            f"FO success % (95% Wilson interval) per method and cell at each spread rate, "
            f"{runs} missions per point ({int(sw['sets'].max())} independent fire-centre sets "
            f"({', '.join(str(x) for x in CAL_SETS)}) pooled, the runs of the calibration). Since "
            "the rate is not published and success at 25 fires swings from about 100% to a few "
            "per cent over this range, a method comparison is read along the whole curve, not at "
            "one rate; the single-rate tables above stay as the reproduction.", "",
            "![spread-rate sweep](paper_sweep.png)", "", to_markdown(pv, 0), ""] + _sweep_conv(df, outp, paths)


def _sweep_conv(df: pd.DataFrame, outp: Path, paths: dict[str, Path]) -> list[str]:
    t = sweep_convergence(df)
    if t.empty:
        return []
    _csv(t, outp, paths, "paper_sweep_convergence.csv")
    pv = t.pivot_table(index=["method", "n_fires"], columns="spread_rate",
                       values="converged_pct").reset_index()
    pv.columns = [f"{c:g} m/s" if isinstance(c, float) else str(c) for c in pv.columns]
    return ["Convergence (%) of the same FO sweep missions (one planner call each; within the "
            "cap, deadlock removal not counted), both teams and the three sets pooled, per fire "
            "count: does the baseline's convergence fall with the number of fires at some rate?",
            "", to_markdown(pv, 0), ""]


def _paired_section(df: pd.DataFrame, outp: Path, paths: dict[str, Path]) -> list[str]:
    t = paired_stats(df)
    if t.empty:
        return []
    _csv(t, outp, paths, "paper_paired.csv")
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


def _ablation_section(df: pd.DataFrame, outp: Path, paths: dict[str, Path]) -> list[str]:
    t = ablation_table(df)
    if t.empty:
        return []
    _csv(t, outp, paths, "paper_ablation.csv")
    return ["## Ablation of DPMC", "",
            "CREDS with its path cost's deadline-slack factor alone (`cost=slack`), its start-time "
            "factor alone (`cost=sum_start`) and both (`dpmc`, the CREDS rows of the main study, "
            "restricted to the same runs); FO and PO (D_i). `converged %`: missions whose planner "
            "calls all converged within the 3m cap. Paired against `dpmc` on the same "
            "missions (McNemar on success, Wilcoxon on completion time of the missions both saved).",
            "", to_markdown(t, 3), ""]


def _belief_section(df: pd.DataFrame, outp: Path, paths: dict[str, Path],
                    spread: str = "?") -> list[str]:
    t = belief_table(df)
    if t.empty:
        return []
    _csv(t, outp, paths, "paper_belief.csv")
    fig = plot_beliefs(t, outp / "paper_belief.png", spread)
    paths[fig.name] = fig
    pv = t.assign(cell=t["success_pct"].map(lambda x: f"{x:.0f}")).pivot_table(
        index=["team", "n_fires", "method"], columns="factor", values="cell",
        aggfunc="first").reset_index()
    pv.columns = [f"x{c:g}" if isinstance(c, float) else str(c) for c in pv.columns]
    return ["## Robustness: planners that believe a wrong spread rate", "",
            f"FO missions (set 0, the world's rate {spread} m/s) whose planner is given the instance "
            "with every fire at `factor x` the true rate (`simulate(belief_spread_rate=...)`): it "
            "plans with wrong deadlines and quench times, the world burns at the true rate. "
            f"{int(t['runs'].min())} runs per point; success % per factor:", "",
            to_markdown(pv, 0), "", "![robustness](paper_belief.png)", ""]


def _messages_section(df: pd.DataFrame, outp: Path, paths: dict[str, Path]) -> list[str]:
    t = messages_table(df)
    if t.empty:
        return []
    _csv(t, outp, paths, "paper_messages.csv")
    return ["## Communication of the decentralized planners", "",
            "Per mission, mean over both teams' missions: planner calls, messages (one beliefs row "
            "per directed link and consensus iteration; creds-exchange adds its pair messages), "
            "kilobytes (`creds.comm` sizes: 8-byte header, 8-byte floats, 4-byte indices) and, "
            "under POR, detections relayed by a neighbour.", "", to_markdown(t, 1), ""]


def _ceiling_section(df: pd.DataFrame, outp: Path, paths: dict[str, Path]) -> list[str]:
    """The optimal ceiling table (:mod:`analysis.ceiling`) beside the missions' success."""
    from .ceiling import ceiling_table

    st = _split_group(df).rename(columns={"nf": "n_fires_cell"})
    # the missions on the very instances the exact method solved (the main cells run on
    # several centre sets; the ceiling on the first one only)
    solved = set(df.loc[df["instance_group"].astype(str).str.contains(r"-exact-\d+$"),
                        "instance_hash"])
    st = st[st["instance_hash"].isin(solved)]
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


def _span(desc: pd.Series) -> str:
    """``100`` or ``20-100`` from a ``describe()`` of the runs per case."""
    if not len(desc):
        return "0"
    lo, hi = int(desc.get("min", 0)), int(desc.get("max", 0))
    return f"{lo}" if lo == hi else f"{lo}-{hi}"
