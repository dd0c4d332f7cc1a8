"""Reports computed from stored rows only: tables (Markdown + CSV) and plots.

Per instance group and **run setting** (:data:`SETTING_KEYS`: method, method
options, objective, time limit, run kind, observability; never averaged
across settings, a column of the Markdown tables appears when it varies):

* ``runs``, ``errors`` (failed runs, stored with their error), ``statuses``
  (how many runs ended with each status, e.g. ``optimal 16, time_limit 4``)
  and ``optimal_pct`` (the share of runs whose status is ``optimal``: proven
  by the method itself);
* ``success_rate`` (%, every fire mitigated; failed runs count as failures);
* mean and standard deviation of completion time (makespan for a static plan,
  mission completion for a mission), total quench time and FER, **over the
  successful runs** (as in the seed paper, whose failures have no finite
  figures); ``mitigated_pct`` is the mean share of fires mitigated over all runs;
* ``convergence_rate`` (%) and ``mean_iterations`` **over the converged runs**
  (the definition of docs/planner.md; ``mean_iterations_all`` is over every run
  that reports iterations), where the method reports them
  (``info.converged``, ``info.iterations``);
* runtime (median and mean, seconds);
* the optimality gaps (:mod:`analysis.gaps`), one set of columns per kind of
  reference, never averaged across kinds: ``gap_opt_*`` (to a proven
  optimum), ``gap_best_*`` (to a best-known value, a lower estimate) and
  ``gap_bound_*`` (to a proven bound, an upper estimate): runs with that
  reference, mean extra fires missed, mean, median and maximum relative gap
  ``(figure - reference) / reference`` where the counts tie. References come
  from the store and from reference files (:mod:`analysis.reference`; the
  shipped ``best.csv`` files are used automatically).

The ranking views (performance profiles, primal integral, success by instance
axis, paired tests) are computed in :mod:`analysis.ranking`,
:mod:`analysis.primal` and :mod:`analysis.axes` and written by
:mod:`analysis.ranking_report`; this module only calls it.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from instances import objectives

from .gaps import KINDS, finite, with_gaps
from .reference import ReferenceSet, available
from .store import ResultsStore

#: The run setting: runs that differ in any of these are never pooled in a table row, a
#: plot's series or a summary line (the rest of a run's key is the instance and the seed).
SETTING_KEYS = ["method", "options", "objective", "time_limit", "kind", "observability"]

#: Always shown, in this order; the other setting columns only when they vary.
GROUP_KEYS = ["kind", "instance_group", "observability", "method"]

#: The grouping of :func:`summary`: the instance group and the whole run setting.
RUN_KEYS = [*GROUP_KEYS, "options", "objective", "time_limit"]


def options_text(opts: Any) -> str:
    """A method's options as ``key=value`` text, sorted (``""`` for none): one value per setting."""
    if isinstance(opts, str):
        try:
            opts = json.loads(opts)
        except json.JSONDecodeError:
            return opts
    if not opts:
        return ""
    if not isinstance(opts, dict):
        return json.dumps(opts, sort_keys=True)
    return ",".join(f"{k}={json.dumps(v, sort_keys=True, separators=(',', ':'))}"
                    if not isinstance(v, str) else f"{k}={v}" for k, v in sorted(opts.items()))


def _time_limit(p: dict[str, Any]) -> float:
    tl = p.get("time_limit")
    try:
        return math.nan if tl is None else float(tl)
    except (TypeError, ValueError):
        return math.nan


def prepare(df: pd.DataFrame) -> pd.DataFrame:
    """Decode parameters into columns and add ``ratio``.

    ``observability``, ``time_limit`` (seconds, ``nan`` for none), ``options``
    (:func:`options_text`) and ``objective`` (from the parameters where the
    column is empty) come from the run's parameters, so that every part of
    the run setting (:data:`SETTING_KEYS`) is a column.
    """
    out = df.copy()
    params = out["params"].map(lambda s: json.loads(s) if isinstance(s, str) else (s or {}))
    out["observability"] = params.map(lambda p: p.get("observability", "full"))
    out["time_limit"] = params.map(_time_limit).astype(float)
    out["options"] = params.map(lambda p: options_text(p.get("options")))
    obj = params.map(lambda p: p.get("objective"))
    if "objective" in out.columns:
        out["objective"] = out["objective"].where(out["objective"].notna(), obj)
    else:
        out["objective"] = obj
    out["objective"] = out["objective"].fillna(objectives.CANONICAL).astype(str)
    out["ratio"] = out["n_fires"] / out["n_uavs"]
    out["instance_group"] = out["instance_group"].fillna("")
    out["ok"] = out["success"].fillna(False).astype(bool) & (out["status"] != "error")
    return out


def _mean_std(s: pd.Series) -> tuple[float, float]:
    s = s.dropna().astype(float)
    if not len(s):
        return math.nan, math.nan
    return float(s.mean()), float(s.std(ddof=1)) if len(s) > 1 else 0.0


def varying(df: pd.DataFrame, keys: list[str] | None = None) -> list[str]:
    """The setting columns (of ``keys``, default :data:`SETTING_KEYS`) with more than one value in ``df``."""
    keys = SETTING_KEYS if keys is None else keys
    return [k for k in keys if k in df.columns and df[k].nunique(dropna=False) > 1]


def _setting_part(key: str, value: Any) -> str:
    if key == "options":
        return f"options {value}" if value else "default options"
    if key == "time_limit":
        return "no time limit" if value is None or value != value else f"limit {float(value):g} s"
    if key == "objective":
        return f"objective {value}"
    if key == "observability":
        return f"{value} obs."
    return str(value)


def setting_labels(df: pd.DataFrame, keys: list[str] | None = None) -> pd.Series:
    """One label per row naming its run setting: the method and the other settings that vary.

    A setting is named when it varies among the runs of one method (one that
    only varies with the method, like a time limit given to the exact methods
    only, is left out: the method names it).

    E.g. ``creds`` when only the method varies, ``creds, options cost=baseline``
    or ``routes, mission, partial obs.``: rows with the same label have the
    same run setting (:data:`SETTING_KEYS`), so a plot drawn by this label
    never pools settings.
    """
    if df.empty:
        return pd.Series([], index=df.index, dtype=object)
    # a setting fixed by the method (edf without a time limit, routes with one) needs no word
    more = [k for k in varying(df, keys) if k != "method"
            and bool((df.groupby("method")[k].nunique(dropna=False) > 1).any())]

    def label(r: pd.Series) -> str:
        return ", ".join([str(r["method"]), *(_setting_part(k, r[k]) for k in more)])

    return df.apply(label, axis=1).astype(str)


def summary(df: pd.DataFrame) -> pd.DataFrame:
    """One row per instance group and run setting (:data:`RUN_KEYS`); ``df`` from :func:`with_gaps`."""
    recs = []
    df = _with_settings(df)
    for key, g in df.groupby(RUN_KEYS, sort=True, dropna=False):
        good = g[g["ok"]]
        rec: dict[str, Any] = dict(zip(RUN_KEYS, key, strict=True))
        rec["runs"] = len(g)
        rec["errors"] = int((g["status"] == "error").sum())
        rec["success_rate"] = 100.0 * float(g["ok"].mean())
        valid = g[g["status"] != "error"]
        rec["mitigated_pct"] = (100.0 * float((valid["mitigated"] / valid["n_fires"]).mean())
                                if len(valid) else math.nan)
        for col, name in (("completion_time", "completion"), ("quench_time", "quench"),
                          ("fer", "fer")):
            rec[f"{name}_mean"], rec[f"{name}_std"] = _mean_std(good[col])
        conv = g["converged"].dropna().astype(bool)
        rec["convergence_rate"] = 100.0 * float(conv.mean()) if len(conv) else math.nan
        its = g[["iterations", "converged"]].dropna()
        it_conv = its[its["converged"].astype(bool)]["iterations"]
        rec["mean_iterations"] = float(it_conv.mean()) if len(it_conv) else math.nan
        rec["mean_iterations_all"] = float(its["iterations"].mean()) if len(its) else math.nan
        rt = valid["runtime_s"].dropna()
        rec["runtime_median_s"] = float(rt.median()) if len(rt) else math.nan
        rec["runtime_mean_s"] = float(rt.mean()) if len(rt) else math.nan
        st = g["status"].value_counts()
        rec["statuses"] = ", ".join(f"{k} {int(st[k])}" for k in sorted(st.index, key=_status_order))
        rec["optimal_pct"] = 100.0 * float((g["status"] == "optimal").mean())
        rec.update(gap_stats(g))
        recs.append(rec)
    return pd.DataFrame(recs)


def _with_settings(df: pd.DataFrame) -> pd.DataFrame:
    """``df`` with every setting column (older frames without them: the defaults)."""
    missing = [k for k in RUN_KEYS if k not in df.columns]
    if not missing:
        return df
    df = df.copy()
    for k in missing:
        df[k] = {"time_limit": math.nan, "options": "", "objective": objectives.CANONICAL,
                 "observability": "full", "instance_group": ""}.get(k, "")
    return df


def key_columns(summ: pd.DataFrame) -> list[str]:
    """The key columns a table of ``summ`` shows: :data:`GROUP_KEYS`, then the other settings that vary."""
    return GROUP_KEYS + [k for k in RUN_KEYS if k not in GROUP_KEYS and k in summ.columns
                         and summ[k].nunique(dropna=False) > 1]


def _key_frame(rows: pd.DataFrame, cols: list[str]) -> pd.DataFrame:
    t = rows[cols].copy()
    if "options" in t.columns:
        t["options"] = t["options"].map(lambda x: x or "default")
    if "time_limit" in t.columns:
        t["time_limit"] = t["time_limit"].map(lambda x: "none" if x != x else f"{float(x):g}")
        t = t.rename(columns={"time_limit": "time limit (s)"})
    return t


_STATUS_ORDER = ("optimal", "feasible", "time_limit", "infeasible", "error")

#: Words for each kind of reference in tables: label, meaning.
KIND_TEXT = {"opt": ("optimum", "proven optimum"),
             "best": ("best-known", "best-known value (not proven)"),
             "bound": ("bound", "proven bound")}


def _status_order(s: str) -> tuple[int, str]:
    return (_STATUS_ORDER.index(s) if s in _STATUS_ORDER else len(_STATUS_ORDER), str(s))


def gap_stats(g: pd.DataFrame) -> dict[str, Any]:
    """Gap figures of the runs ``g`` (from :func:`analysis.gaps.with_gaps`), one set per kind.

    For each kind ``K`` (``opt``, ``best``, ``bound``): ``gap_K_runs`` (runs
    with that reference), ``gap_K_missed_mean`` (mean extra fires missed),
    ``gap_K_tied`` (runs with the reference's count), ``gap_K_mean_pct``,
    ``gap_K_median_pct``, ``gap_K_max_pct`` (relative gap, %, over the tied
    runs); and ``ref`` (``optimum 16/20, bound 4/20``), ``ref_source``,
    ``at_optimum`` (runs that tie a proven optimum), ``negative_gaps`` (runs
    better than a proven optimum or bound) and ``below_best`` (runs better
    than a best-known value).
    """
    rec: dict[str, Any] = {}
    n = len(g)
    parts, sources = [], set()
    for k, _, _ in KINDS:
        sub = g[g[f"{k}_source"].fillna("") != ""]
        sources |= set(sub[f"{k}_source"])
        if len(sub):
            parts.append(f"{KIND_TEXT[k][0]} {len(sub)}/{n}")
        rel = finite(sub[f"gap_{k}_rel"])
        rec[f"gap_{k}_runs"] = len(sub)
        rec[f"gap_{k}_missed_mean"] = float(sub[f"gap_{k}_missed"].mean()) if len(sub) else math.nan
        rec[f"gap_{k}_tied"] = int((sub[f"gap_{k}_missed"] == 0).sum())
        rec[f"gap_{k}_mean_pct"] = 100.0 * float(rel.mean()) if len(rel) else math.nan
        rec[f"gap_{k}_median_pct"] = 100.0 * float(rel.median()) if len(rel) else math.nan
        rec[f"gap_{k}_max_pct"] = 100.0 * float(rel.max()) if len(rel) else math.nan
    rec["ref"] = ", ".join(parts) or "none"
    rec["ref_source"] = ", ".join(sorted(sources))
    rec["at_optimum"] = int(g["at_optimum"].sum())
    rec["negative_gaps"] = int(g["negative"].sum())
    rec["below_best"] = int(g["below_best"].sum())
    return rec


def _pct(x: float, d: int = 2) -> str:
    return "-" if x != x else f"{x:.{d}f}%"


def optimality_lines(df: pd.DataFrame) -> list[str]:
    """Sentences per method: proofs and time limits of exact methods, heuristics at the optimum.

    Each figure is the one of the gap tables (:func:`gap_stats` over all the
    method's runs): the gap to a proven optimum where there is one, and,
    separately, to the bound and best-known value where there is not.
    """
    lines = []
    solves = df[(df["kind"] == "solve") & (df["status"] != "error")]
    solves = solves.assign(_setting=setting_labels(solves))
    for m, g in solves.groupby("_setting", sort=True):
        gs = gap_stats(g)
        kind = str(g["method_kind"].iloc[0]) if "method_kind" in g.columns else ""
        n = len(g)
        parts = []
        if kind == "exact":
            st = g["status"].value_counts()
            parts.append("status " + ", ".join(f"`{k}` in {int(st[k])}" for k in sorted(st.index, key=_status_order))
                         + f" of {n} runs")
        if gs["gap_opt_runs"]:
            k, no = gs["at_optimum"], gs["gap_opt_runs"]
            miss = int((g["gap_opt_missed"] > 0).sum())
            parts.append(f"at the proven optimum in {k} of {no} runs with one ({100.0 * k / no:.1f}%), "
                         f"extra fires missed in {miss}, mean gap to the optimum "
                         f"{_pct(gs['gap_opt_mean_pct'])} over the {gs['gap_opt_tied']} runs with its count")
        for k, what in (("bound", "the proven bound (an upper estimate)"),
                        ("best", "the best-known value (a lower estimate)")):
            nk = gs[f"gap_{k}_runs"]
            if not nk:
                continue
            miss = int((g[f"gap_{k}_missed"] > 0).sum())
            fewer = int((g[f"gap_{k}_missed"] < 0).sum())
            parts.append(f"against {what}, in {nk} runs without a proven optimum: mean gap "
                         f"{_pct(gs[f'gap_{k}_mean_pct'])} (max {_pct(gs[f'gap_{k}_max_pct'])}) over the "
                         f"{gs[f'gap_{k}_tied']} runs with its count, extra fires missed in {miss}"
                         + (f", more fires mitigated in {fewer}" if fewer else ""))
        if parts:
            lines.append(f"- **{m}** ({kind or 'method'}): " + "; ".join(parts) + ".")
    neg = df[df["negative"]]
    if len(neg):
        lines.append(f"- **WARNING**: {len(neg)} runs beat a proven optimum or bound (negative gap): "
                     + ", ".join(sorted(set(neg["method"] + "@" + neg["instance_name"].astype(str)))[:10]))
    nb = df[df["below_best"]]
    if len(nb):
        lines.append(f"- {len(nb)} runs are better than the best-known value (new best values; "
                     "`creds best` records them): "
                     + ", ".join(sorted(set(nb["method"] + "@" + nb["instance_name"].astype(str)))[:10]))
    return lines


def to_markdown(df: pd.DataFrame, digits: int = 2) -> str:
    """A GitHub Markdown table (no external dependency)."""
    def cell(x: Any) -> str:
        if x is None or (isinstance(x, float) and math.isnan(x)):
            return "-"
        if isinstance(x, (float, np.floating)):
            return f"{x:.{digits}f}"
        return str(x).replace("|", "\\|")

    cols = [str(c) for c in df.columns]
    lines = ["| " + " | ".join(cols) + " |", "|" + "|".join("---" for _ in cols) + "|"]
    for rec in df.itertuples(index=False):
        lines.append("| " + " | ".join(cell(x) for x in rec) + " |")
    return "\n".join(lines)


def pm(mean: float, std: float, digits: int = 2) -> str:
    """``mean ± std`` text, ``-`` when undefined."""
    if mean is None or (isinstance(mean, float) and math.isnan(mean)):
        return "-"
    return f"{mean:.{digits}f} ± {std:.{digits}f}"


def display_table(summ: pd.DataFrame) -> pd.DataFrame:
    """The compact table written to Markdown (mean ± std columns; gaps are in :func:`gap_tables`)."""
    t = _key_frame(summ, key_columns(summ))
    for c in ("runs", "errors", "statuses"):
        t[c] = summ[c]
    t["optimal %"] = summ["optimal_pct"]
    t["success_rate"] = summ["success_rate"]
    t["mitigated_pct"] = summ["mitigated_pct"]
    t["completion (s)"] = [pm(a, b, 1) for a, b in zip(summ["completion_mean"], summ["completion_std"], strict=True)]
    t["quench (s)"] = [pm(a, b, 1) for a, b in zip(summ["quench_mean"], summ["quench_std"], strict=True)]
    t["FER"] = [pm(a, b, 3) for a, b in zip(summ["fer_mean"], summ["fer_std"], strict=True)]
    t["conv %"] = summ["convergence_rate"]
    t["iters (converged)"] = summ["mean_iterations"]
    t["runtime med (s)"] = summ["runtime_median_s"].map(lambda x: f"{x:.3g}" if x == x else "-")
    t["ref"] = summ["ref"]
    return t


#: The gap tables: kind, title, what the gap means.
GAP_TABLES = (
    ("opt", "Gap to proven optima",
     "Against a proven optimum (a run with status `optimal` in the store, or a proven entry of a "
     "reference file): the exact gap."),
    ("best", "Gap to best-known values (not proven)",
     "Instances without a proven optimum, against the best-known value (the best incumbent of a "
     "time-limited exact run, or a reference file's unproven value). The optimum is at most this "
     "value, so the true gap is **at least** this gap (a lower estimate); a negative gap is a new "
     "best value."),
    ("bound", "Gap to proven bounds (upper estimates)",
     "Instances without a proven optimum, against the tightest proven bound (least upper bound "
     "on the fires mitigated; at that count, the greatest lower bound on the area). The optimum "
     "is at least the bound, so the true gap is **at most** this gap (an upper estimate)."),
)


def gap_tables(summ: pd.DataFrame) -> list[tuple[str, str, pd.DataFrame]]:
    """``(title, explanation, table)`` per kind of reference that some run has, kinds never mixed."""
    out = []
    for k, title, note in GAP_TABLES:
        rows = summ[summ[f"gap_{k}_runs"] > 0]
        if rows.empty:
            continue
        t = _key_frame(rows, key_columns(summ))
        t["runs"] = rows["runs"]
        t[f"with {KIND_TEXT[k][0]}"] = rows[f"gap_{k}_runs"]
        if k == "opt":
            t["at optimum"] = rows["at_optimum"]
        t["extra missed (mean)"] = rows[f"gap_{k}_missed_mean"]
        t["same count"] = rows[f"gap_{k}_tied"]
        t["gap mean %"] = rows[f"gap_{k}_mean_pct"]
        t["gap median %"] = rows[f"gap_{k}_median_pct"]
        t["gap max %"] = rows[f"gap_{k}_max_pct"]
        out.append((title, note, t))
    return out


def load(db: str | os.PathLike[str], references: ReferenceSet | None = None) -> pd.DataFrame:
    """Stored rows of ``db`` with decoded parameters and gap columns.

    ``references`` are the reference entries the gaps use besides the
    store's own runs; default: the shipped ones (:func:`analysis.reference.shipped`).
    """
    with ResultsStore(db, readonly=True) as st:
        df = st.dataframe()
    if df.empty:
        raise ValueError(f"{db}: the results store holds no runs")
    return with_gaps(prepare(df), available() if references is None else references)


def write_report(db: str | os.PathLike[str], out_dir: str | os.PathLike[str], *,
                 plots: bool = True, by_size: bool = False, rerun: int = 0,
                 references: ReferenceSet | None = None) -> dict[str, Path]:
    """Write ``report.md``, ``summary.csv``, ``runs.csv``, the plots and the ranking views into ``out_dir``.

    With ``by_size``, each instance group is split by size (``group 3x6``).
    Every stored static plan is re-scored by the evaluator (section
    "Integrity"); ``rerun`` > 0 also reruns that many random stored runs and
    compares them (:mod:`analysis.verify`). ``references``: the reference
    entries of the gaps besides the store (default: the shipped ones). The
    ranking views (performance profiles, primal integral, success by
    instance axis, paired tests) are :func:`analysis.ranking_report.write_ranking`'s;
    without ``plots`` only their CSV files are written.
    """
    from .verify import rerun as _rerun
    from .verify import rescore

    df = load(db, references)
    with ResultsStore(db, readonly=True) as st:
        checks = [("stored static plans re-scored by the evaluator", rescore(st))]
        docs = {str(h): st.instance_doc(str(h)) for h in df["instance_hash"].unique()}
        if rerun > 0:
            checks.append((f"random stored runs rerun (sample of {rerun})", _rerun(st, rerun)))
    if by_size:
        df["instance_group"] = (df["instance_group"] + " " + df["n_uavs"].astype(str) + "x"
                                + df["n_fires"].astype(str)).str.strip()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    summ = summary(df)
    paths = {"summary.csv": out / "summary.csv", "runs.csv": out / "runs.csv",
             "report.md": out / "report.md"}
    summ.to_csv(paths["summary.csv"], index=False)
    # per-run gaps: one column set per kind of reference (the primary ``gap_rel`` mixes kinds)
    drop = ("routes", "info", "bound", "ref_mitigated", "ref_value", "gap_missed", "gap_rel")
    cols = [c for c in df.columns if c not in drop]
    df[cols].to_csv(paths["runs.csv"], index=False)
    figs: dict[str, Path] = {}
    if plots:
        figs = write_plots(df, out)
        paths.update(figs)
    lines = [f"# Campaign report: `{Path(db).name}`", "",
             f"{len(df)} stored runs ({int((df['status'] == 'error').sum())} failed), "
             f"{df['instance_hash'].nunique()} instances, methods: "
             f"{', '.join(sorted(df['method'].unique()))}. Every number below is computed from "
             "the stored rows.", "",
             "Completion time, quench time and FER are mean ± standard deviation over the "
             "successful runs; success rate and mitigated % are over all runs (failed runs count "
             "as unsuccessful). `statuses` counts the runs by their status and `optimal %` is the "
             "share of runs whose status is `optimal` (proven by the method itself). Mean "
             "iterations are over the converged runs.", "",
             "Gaps are on the canonical objective (most fires mitigated, then least destroyed "
             "area): `extra missed` = fires the reference mitigates beyond the run, and, where the "
             "counts are equal, the relative gap (figure - reference) / reference. Three kinds of "
             "reference are kept apart, each in its own table: a proven optimum, a best-known "
             "value (not proven: a lower estimate of the gap) and a proven bound (an upper "
             "estimate). `ref` says which each group has; references come from the stored runs "
             "and from reference files (the shipped `best.csv` of the library sets, by instance "
             f"name and content hash{_ref_files(df)}).", "",
             "## Summary", "", to_markdown(display_table(summ)), ""]
    for title, note, t in gap_tables(summ):
        lines += [f"## {title}", "", note, "", to_markdown(t), ""]
    opt = optimality_lines(df)
    if opt:
        lines += ["## Per method", "", *opt, ""]
    from .ranking_report import write_ranking  # performance profiles, primal integral, axes, tests

    rank_lines, rank_paths = write_ranking(df.assign(setting=setting_labels(df)), out, plots=plots,
                                           docs=docs, table=to_markdown)
    lines += rank_lines
    paths.update(rank_paths)
    lines += ["## Integrity", ""]
    for what, chk in checks:
        lines.append(f"- {chk.line(what)}")
        lines += [f"  - MISMATCH {m}" for m in chk.mismatches[:10]]
    lines.append("")
    errs = df[df["status"] == "error"]
    if len(errs):
        lines += ["## Failed runs", ""]
        for (m, e), g in errs.groupby(["method", "error"], sort=True):
            lines.append(f"- {m}: {len(g)} x `{e}`")
        lines.append("")
    if figs:
        lines += ["## Plots", ""] + [f"![{k}]({p.name})" for k, p in figs.items()] + [""]
    paths["report.md"].write_text("\n".join(lines), encoding="utf-8")
    return paths


def _ref_files(df: pd.DataFrame) -> str:
    srcs = sorted({x.split(" (")[0] for k, _, _ in KINDS for x in df[f"{k}_source"] if x})
    return f"; used here: {', '.join(srcs)}" if srcs else ""


def write_plots(df: pd.DataFrame, out: Path) -> dict[str, Path]:
    """The four standard plots of a campaign, as PNG files in ``out``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .plots.plot_gap import plot_gap
    from .plots.plot_indices_box import plot_indices_box
    from .plots.plot_runtime import plot_runtime
    from .plots.plot_success_ratio import plot_success_ratio

    figs: dict[str, Path] = {}
    # one series per run setting (method and whatever else varies), never pooled: static
    # solves apart from missions, partial observability apart from full
    df = df.assign(setting=setting_labels(df))

    def save(fig: Any, name: str) -> None:
        p = out / name
        fig.savefig(p, dpi=110, bbox_inches="tight")
        plt.close(fig)
        figs[name] = p

    fig, ax = plt.subplots(figsize=(6, 4))
    plot_success_ratio(df, ax=ax, by="setting")
    save(fig, "success_vs_ratio.png")
    fig, axes = plt.subplots(1, 3, figsize=(13, 4))
    for ax, col in zip(axes, ("completion_time", "quench_time", "fer"), strict=True):
        plot_indices_box(df, col, ax=ax, by="setting")
    save(fig, "indices_box.png")
    if (df["ref_kind"] != "none").any():
        fig, ax = plt.subplots(figsize=(7, 4.5))
        plot_gap(df, ax=ax, by="setting")
        save(fig, "gap_distribution.png")
    fig, ax = plt.subplots(figsize=(6, 4))
    plot_runtime(df, ax=ax, by="setting")
    save(fig, "runtime_vs_size.png")
    return figs
