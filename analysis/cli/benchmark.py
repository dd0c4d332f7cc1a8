"""``creds benchmark``: run a campaign (methods x instances x seeds) into a results store."""

from __future__ import annotations

import importlib.util
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import click

from analysis.campaign import (
    KINDS,
    OBSERVABILITY,
    build_tasks,
    check_scheduler,
    expand_instances,
    failure_groups,
    run_campaign,
)
from analysis.store import ResultsStore

from .common import SECONDS, check_method_options, objective_option, parse_value, prepare_output

#: Formats of --export.
EXPORT_SUFFIXES = (".parquet", ".csv")


def parse_methods(text: str) -> list[str]:
    """``"creds,baseline"`` -> ``["creds", "baseline"]`` (order kept, duplicates dropped)."""
    out: list[str] = []
    for m in (x.strip() for x in text.split(",")):
        if m and m not in out:
            out.append(m)
    if not out:
        raise click.BadParameter("name at least one method", param_hint="--methods")
    return out


def parse_seeds(text: str) -> list[int]:
    """``"0,3,5"``, ``"0-9"`` or a mix -> sorted unique non-negative seeds."""
    seeds: set[int] = set()
    try:
        for part in (p.strip() for p in text.split(",")):
            if not part:
                continue
            a, _, b = part.partition("-")
            lo, hi = int(a), int(b or a)
            if lo < 0 or hi < lo:
                raise ValueError
            seeds.update(range(lo, hi + 1))
    except ValueError:
        raise click.BadParameter(f"expected seeds like 0,1,2 or 0-9, got {text!r}",
                                 param_hint="--seeds") from None
    if not seeds:
        raise click.BadParameter("name at least one seed", param_hint="--seeds")
    return sorted(seeds)


def parse_options(items: tuple[str, ...]) -> dict[str, dict[str, object]]:
    """``("creds.w1=3", "creds.cost=\"baseline\"")`` -> ``{"creds": {"w1": 3, "cost": "baseline"}}``.

    Values are JSON when they parse as JSON, else strings.
    """
    out: dict[str, dict[str, object]] = {}
    for item in items:
        left, eq, value = item.partition("=")
        method, dot, key = left.partition(".")
        if not (eq and dot and method and key):
            raise click.BadParameter(f"expected METHOD.KEY=VALUE, got {item!r}", param_hint="--option")
        out.setdefault(method, {})[key] = parse_value(value)
    return out


def _both(value: str, choices: tuple[str, ...]) -> list[str]:
    return list(choices) if value == "both" else [value]


@click.command(help="""Run METHODS on every INSTANCE (files, set folders, lib:NAME) into a results store.

\b
Each run (instance x method x kind x observability x seed) is one row of --db,
committed when the run ends. Interrupt at any time (Ctrl-C or kill) and rerun
with --resume: stored runs are skipped, none is duplicated. Failed runs are
stored with their error (--retry-failed reruns them). Every option is checked
before the first run (method options, --export, --scheduler, the --db folder).
The campaign ends with a table on stdout, one row per run setting (method,
and options, objective, time limit, kind, observability where they vary):
runs, failed, optimal, gap to a proven optimum (any proof in the store
counts); the failure messages go to stderr, grouped. The exit status is 1
when any run of the campaign failed, 130 when interrupted.

\b
Example:
  creds benchmark instances/library/tiny --methods edf,creds,greedy,routes \\
      --time-limit 10 --jobs 2 --db results.db
""")
@click.argument("instances", nargs=-1, required=True, metavar="INSTANCES...")
@click.option("--methods", "-m", default="creds,baseline", show_default=True,
              help="Comma-separated method names (see `creds methods`).")
@click.option("--db", default="results.db", show_default=True, type=click.Path(dir_okay=False),
              help="Results store file (created if missing).")
@click.option("--time-limit", type=SECONDS, default=None,
              help="Time limit per run in seconds (exact solvers).")
@click.option("--jobs", "-j", type=click.IntRange(min=1), default=None,
              help="Local worker processes [default: number of CPUs]; 1 runs in this process.")
@click.option("--scheduler", default=None, metavar="tcp://HOST:PORT",
              help="Run on this Dask distributed scheduler instead of local processes "
                   "(it must answer as a Dask scheduler within 10 s and have a worker "
                   "within 10 s more).")
@click.option("--seeds", default="0", show_default=True, help="Seeds: 0,1,2 or 0-9.")
@click.option("--kind", type=click.Choice([*KINDS, "both"]), default="solve", show_default=True,
              help="Static solves, simulated missions (creds.mission), or both.")
@click.option("--observability", type=click.Choice([*OBSERVABILITY, "both"]), default="full",
              show_default=True, help="Full: every UAV knows every fire; partial: sensing radius.")
@objective_option()
@click.option("--option", "option", multiple=True, metavar="METHOD.KEY=VALUE",
              help="A method option (repeatable), e.g. creds.w1=3; part of the run key.")
@click.option("--group", default=None, help="Instance group label [default: the set folder's name].")
@click.option("--resume", is_flag=True, help="Skip runs already in --db.")
@click.option("--retry-failed", is_flag=True, help="With --resume, delete and rerun failed runs.")
@click.option("--export", "export", default=None, type=click.Path(dir_okay=False),
              help="Afterwards, export the whole store to this .parquet or .csv file.")
@click.option("--force", is_flag=True, help="Let --export replace an existing file.")
@click.option("--reference", "ref_file", default=None, type=click.Path(dir_okay=False),
              help="Afterwards, fold the store's runs into this reference file (CSV or .json, "
                   "e.g. a set's best.csv), as `creds best` does: better plans, new proofs "
                   "and tighter bounds replace its entries.")
@click.option("--progress/--no-progress", default=None,
              help="Progress bar on stderr [default: when stderr is a terminal].")
def command(instances: tuple[str, ...], methods: str, db: str, time_limit: float | None,
            jobs: int | None, scheduler: str | None, seeds: str, kind: str, observability: str,
            objective: str, option: tuple[str, ...], group: str | None, resume: bool, retry_failed: bool,
            export: str | None, force: bool, ref_file: str | None, progress: bool | None) -> None:
    names = parse_methods(methods)
    seed_list = parse_seeds(seeds)
    opts = parse_options(option)
    stray = sorted(set(opts) - set(names))
    if stray:
        raise click.BadParameter(f"options for methods not in --methods: {', '.join(stray)}",
                                 param_hint="--option")
    if retry_failed and not resume:
        raise click.BadParameter("--retry-failed needs --resume", param_hint="--retry-failed")
    check_export(export, force=force)
    if ref_file is not None:
        check_reference(ref_file)
    insts = expand_instances(instances, group)
    tasks = build_tasks(insts, names, seed_list, kinds=_both(kind, KINDS),
                        observability=_both(observability, OBSERVABILITY),
                        objective=objective, time_limit=time_limit,
                        options=opts)
    for m, o in opts.items():
        check_method_options(m, o, option="--option")
    if scheduler is not None:
        check_scheduler(scheduler)
    prepare_output(db, "--db")
    fresh = not Path(db).exists()
    store = ResultsStore(db)
    try:
        if retry_failed:
            n = store.delete_failed()
            click.echo(f"deleted {n} failed runs to rerun them", err=True)
        summary = run_campaign(tasks, store, jobs=jobs or os.cpu_count() or 1,
                               scheduler=scheduler, resume=resume, progress=progress)
        keys = [t.key for t in tasks]
        failures = store.errors(keys)
        click.echo(f"{summary.line()}; store {db} holds {len(store)} runs", err=True)
        if not summary.interrupted:
            print_summary(store, keys)
            print_failures(failures)
        if export and not summary.interrupted:
            store.export(export)
            click.echo(f"exported to {export}", err=True)
        if ref_file is not None and not summary.interrupted:
            from analysis.cli.best import update_reference

            update_reference(store.dataframe(), ref_file, Path(ref_file))
    except BaseException:
        _drop_if_empty(store, db, fresh)
        raise
    _drop_if_empty(store, db, fresh)
    if summary.interrupted:
        click.echo("interrupted: finished runs are stored; rerun with --resume", err=True)
        raise SystemExit(130)
    if failures:
        raise SystemExit(1)


def check_reference(path: str) -> None:
    """Refuse a --reference file that is not .csv or .json, or does not parse, up front."""
    if Path(path).suffix.lower() not in (".csv", ".json"):
        raise click.BadParameter(f"{path}: a reference file ends in .csv or .json",
                                 param_hint="--reference")
    if Path(path).exists():
        from analysis import reference

        reference.read(path)  # a file that does not parse: one line, status 2, before any run
    else:
        prepare_output(path, "--reference", force=True)
    folder = Path(path).resolve().parent
    if not os.access(folder, os.W_OK):  # written atomically: a temporary file beside it
        raise click.BadParameter(f"{path}: cannot write in its folder {folder.name!r}",
                                 param_hint="--reference")


def check_export(path: str | None, *, force: bool = False) -> None:
    """Refuse an --export file of an unknown format (or parquet without pyarrow), or an
    existing file without ``--force``, up front."""
    if path is None:
        return
    p = prepare_output(path, "--export", force=force, suffixes=EXPORT_SUFFIXES)
    if p is not None and p.suffix.lower() == ".parquet" and importlib.util.find_spec("pyarrow") is None:
        raise click.BadParameter(f"{path}: writing parquet needs pyarrow; export to .csv",
                                 param_hint="--export")


def _drop_if_empty(store: ResultsStore, db: str, fresh: bool) -> None:
    """Close ``store``; remove its file if this call created it and no run was stored."""
    try:
        empty = len(store) == 0
    except Exception:  # noqa: BLE001 - closed or broken: keep the file
        empty = False
    store.close()
    if fresh and empty:
        for suffix in ("", "-wal", "-shm", "-journal"):
            Path(db + suffix).unlink(missing_ok=True)


def summary_rows(store: ResultsStore, keys: Sequence[str]) -> list[dict[str, Any]]:
    """Per run setting of the campaign: runs, failed, optimal and the gap to a proven optimum.

    One row per run setting (:data:`analysis.report.SETTING_KEYS`: method,
    options, objective, time limit, run kind, observability), never pooled;
    ``setting`` names the parts that vary among the campaign's runs.
    ``gap`` is the mean relative gap (``(figure - optimum) / optimum``) over
    the runs that have a proven optimum as reference (:mod:`analysis.gaps`:
    any run of the **whole store** that proved it, as ``creds report`` uses,
    and the shipped best.csv files) and mitigate as many fires; ``gap_n`` is
    the number of such runs, ``missed`` the runs that mitigate fewer fires.
    ``gap_best``/``gap_best_n``/``missed_best`` and ``gap_bound``/... are the
    same against a best-known value (a lower estimate of the gap) and a
    proven bound (an upper estimate), for the runs without a proven optimum.
    """
    from analysis.report import SETTING_KEYS, prepare, varying

    df = prepare(store.dataframe())
    gap = _gaps(df)
    wanted = df["run_key"].isin(set(keys))
    df = df[wanted]
    if gap is not None:
        gap = gap[wanted]
    more = varying(df, [k for k in SETTING_KEYS if k != "method"])
    out = []
    for setting, g in df.groupby(["method", *more], sort=False, dropna=False):
        vals = setting if isinstance(setting, tuple) else (setting,)
        row: dict[str, Any] = {"method": vals[0], "setting": dict(zip(more, vals[1:], strict=True)),
                               "runs": len(g), "failed": int((g["status"] == "error").sum()),
                               "optimal": int((g["status"] == "optimal").sum()),
                               "gap": None, "gap_n": 0, "missed": 0}
        for k, suffix in (("opt", ""), ("best", "_best"), ("bound", "_bound")):
            row[f"gap{suffix}"], row[f"gap{suffix}_n"], row[f"missed{suffix}"] = None, 0, 0
            if gap is None or f"gap_{k}_rel" not in gap.columns:
                continue
            gg = gap.loc[g.index]
            rel = gg[f"gap_{k}_rel"].astype(float)
            ok = rel[(gg[f"gap_{k}_missed"] == 0) & rel.notna()]
            row[f"gap{suffix}"] = float(ok.mean()) if len(ok) else None
            row[f"gap{suffix}_n"] = len(ok)
            row[f"missed{suffix}"] = int((gg[f"gap_{k}_missed"] > 0).sum())
        out.append(row)
    return out


def _gaps(df: Any) -> Any:
    """``df`` (prepared) with the gap columns of :func:`analysis.gaps.with_gaps`, or ``None``."""
    try:
        from analysis.gaps import with_gaps
        from analysis.reference import available

        out = with_gaps(df, available())
        return out if {"gap_opt_rel", "gap_opt_missed"} <= set(out.columns) else None
    except Exception:  # noqa: BLE001 - the table still gives runs, failed and optimal
        return None


def _setting_cell(key: str, value: Any) -> str:
    if key == "options":
        return str(value) or "default"
    if key == "time_limit":
        return "none" if value is None or value != value else f"{float(value):g}"
    return str(value)


def _gap_cell(r: dict[str, Any], suffix: str) -> str:
    """``12.34% (5 runs), 2 runs miss fires`` for one kind of reference, ``-`` without one."""
    mean, n, missed = r[f"gap{suffix}"], r[f"gap{suffix}_n"], r[f"missed{suffix}"]
    text = "-" if mean is None else f"{100.0 * mean:.2f}% ({n} runs)"
    if missed:
        text += f", {missed} runs miss fires"
    return text


def print_summary(store: ResultsStore, keys: Sequence[str]) -> None:
    """Print the per-setting table of the campaign on stdout (it is the command's output)."""
    from rich.console import Console
    from rich.table import Table

    rows = summary_rows(store, keys)
    more = list(rows[0]["setting"]) if rows else []
    heads = {"options": "options", "objective": "objective", "time_limit": "time limit (s)",
             "kind": "kind", "observability": "observability"}
    # the estimates where there is no optimum, as in `creds report` (each kind in its column)
    extra = [(sfx, head) for sfx, head in (("_best", "to best-known (>=)"), ("_bound", "to bound (<=)"))
             if any(r[f"gap{sfx}_n"] or r[f"missed{sfx}"] for r in rows)]
    gap_heads = ["gap to optimum", *(h for _, h in extra)]
    table = Table(show_edge=False, title="campaign summary")
    for c in ("method", *(heads[k] for k in more), "runs", "failed", "optimal", *gap_heads):
        table.add_column(c, justify="right" if c in ("runs", "failed", "optimal", *gap_heads)
                         else "left")
    for r in rows:
        table.add_row(str(r["method"]), *(_setting_cell(k, r["setting"][k]) for k in more),
                      str(r["runs"]), f"[red]{r['failed']}[/red]" if r["failed"] else "0",
                      str(r["optimal"]), *(_gap_cell(r, sfx) for sfx in ("", *(s for s, _ in extra))))
    Console(width=None if os.isatty(1) else 120).print(table)


def print_failures(failures: list[tuple[str, str, str]], limit: int = 3) -> None:
    """Print the failed runs on stderr, grouped by method and message."""
    if not failures:
        return
    click.echo(f"{len(failures)} runs failed:", err=True)
    for method, message, names in failure_groups(failures):
        shown = ", ".join(names[:limit]) + (f" and {len(names) - limit} more" if len(names) > limit else "")
        click.echo(f"  {method}: {len(names)} runs ({shown}): {message}", err=True)
