"""``creds compare``: solve instances with several methods and print one table with gaps."""

from __future__ import annotations

import json
import math
import sys
from typing import Any

import click
import pandas as pd

from analysis.campaign import build_tasks, expand_instances, run_task
from analysis.gaps import with_gaps
from analysis.reference import ReferenceSet, available, contradictions
from analysis.report import prepare
from analysis.store import rows_frame
from instances import objectives
from instances.evaluate import FIGURES

from .benchmark import parse_methods, parse_options
from .common import (
    SECONDS,
    SEED,
    add_log_handler,
    check_method_options,
    objective_option,
    print_json,
)

#: The columns of ``--csv`` and ``--json``, in order (the evaluator's figures among them).
COLUMNS = ["instance", "method", "kind", "status", "mitigated", "n_fires", "success", "area",
           "sum_start", "makespan", "quench_time", "fer", "runtime_s", "ref", "ref_value",
           "ref_source", "gap_missed", "gap_rel", "optimal",
           "gap_opt_missed", "gap_opt_rel", "opt_source",
           "gap_best_missed", "gap_best_rel", "best_source",
           "gap_bound_missed", "gap_bound_rel", "bound_source", "negative", "error"]

#: Gap columns of the printed table: kind, header.
GAP_COLUMNS = (("opt", "gap to optimum"), ("best", "to best-known (>=)"), ("bound", "to bound (<=)"))


def compare_rows(specs: list[str], methods: list[str], *, objective: str = objectives.CANONICAL,
                 time_limit: float | None = None, seed: int = 0,
                 observability: str = "full", references: ReferenceSet | None = None,
                 options: dict[str, dict[str, Any]] | None = None) -> pd.DataFrame:
    """One row per (instance, method): figures, status, runtime and gaps (:mod:`analysis.gaps`).

    The references are the certified or best-known values of ``references``
    (default: the shipped library's, matched by instance name and content
    hash) and the exact methods of this call; a proven optimum is used when
    there is one (``ref`` = ``optimum``), else the bound and the best-known
    value, each in its own columns (``gap_bound_*`` is an upper estimate,
    ``gap_best_*`` a lower estimate of the gap to the optimum). ``ref``,
    ``ref_value``, ``gap_missed`` and ``gap_rel`` repeat the primary
    reference (optimum, else bound, else best-known), whose kind is ``ref``;
    ``optimal`` says whether the plan ties a proven optimum, ``negative``
    whether it beats a proven optimum or bound (beyond the tolerance
    :data:`analysis.gaps.OPT_RTOL`: the reference is wrong). ``options`` maps
    a method name to its options. The frame's ``attrs["contradictions"]``
    lists the reference entries that an ``optimal`` run of this call
    contradicts (:func:`analysis.reference.contradictions`).
    """
    tasks = build_tasks(expand_instances(specs, group="compare"), methods, [seed],
                        observability=[observability], objective=objective, time_limit=time_limit,
                        options=options)
    refs = available() if references is None else references
    df = with_gaps(prepare(rows_frame(run_task(t) for t in tasks)), refs)
    out = pd.DataFrame({
        "instance": df["instance_name"], "method": df["method"], "kind": df["method_kind"],
        "status": df["status"], "n_fires": df["n_fires"], **{f: df[f] for f in FIGURES},
        "runtime_s": df["runtime_s"], "ref": df["ref_kind"], "ref_value": df["ref_value"],
        "ref_source": df["ref_source"], "gap_missed": df["gap_missed"],
        "gap_rel": df["gap_rel"], "optimal": df["at_optimum"], "negative": df["negative"],
        "error": df["error"]})
    for k, _ in GAP_COLUMNS:
        for c in (f"gap_{k}_missed", f"gap_{k}_rel", f"{k}_source"):
            out[c] = df[c]
    out = out[COLUMNS]
    out.attrs["contradictions"] = contradictions(refs, df)
    return out


def warnings_of(df: pd.DataFrame) -> list[str]:
    """Lines for stderr: reference entries contradicted by a proof of this call, runs below a proof."""
    lines = [f"creds: warning: {c}" for c in df.attrs.get("contradictions", [])]
    for r in df[df["negative"].fillna(False).astype(bool)].itertuples():
        k = "opt" if r.opt_source else "bound"
        what = "proven optimum" if k == "opt" else "proven bound"
        missed, rel = getattr(r, f"gap_{k}_missed"), getattr(r, f"gap_{k}_rel")
        by = (f"{-int(missed)} more fires" if missed and missed < 0
              else f"a gap of {100.0 * rel:+.2f}%")
        lines.append(f"creds: warning: {r.method} on {r.instance} beats the {what} of "
                     f"{getattr(r, f'{k}_source')} ({by}): that reference is wrong")
    return lines


def _gap_text(r: Any, k: str) -> str:
    src = getattr(r, f"{k}_source")
    if not src or r.status == "error":
        return "-"
    missed, rel = getattr(r, f"gap_{k}_missed"), getattr(r, f"gap_{k}_rel")
    if missed and missed > 0:
        return f"+{int(missed)} missed"
    if missed and missed < 0:
        return f"{int(missed)} missed" + (" (!)" if k in ("opt", "bound") else "")
    if k == "opt" and r.optimal:
        return "0 (optimal)"
    flag = " (!)" if r.negative and missed == 0 and k in ("opt", "bound") and rel < 0 else ""
    return f"{100.0 * rel:+.2f}%{flag}" if math.isfinite(rel) else "-"


def _num(x: Any, d: int = 1) -> str:
    return "-" if x is None or (isinstance(x, float) and not math.isfinite(x)) else f"{x:.{d}f}"


@click.command(help="""Solve each INSTANCE with each method and print one comparison table.

\b
Columns: figures of each plan (scored by the shared evaluator), status,
runtime and each method's gap, (figure - reference) / reference where the
fires mitigated tie, else the extra fires missed. Three kinds of reference,
in separate columns: a proven optimum (from a shipped instance's best.csv,
a --reference file, or an exact method of this call that proved it); where
there is none, a best-known value (a lower estimate of the gap) and a
proven bound (an upper estimate). Column `ref` names the references used.
A plan better than a proven optimum or bound is marked (!) and warned about
on stderr, as is a reference entry that an optimal run of this call
contradicts. The exit status is 1 when a method failed (after the table).
Example: creds compare lib:tiny/tiny-2x4-u0.json --methods creds,baseline""")
@click.argument("instances", nargs=-1, required=True, metavar="INSTANCE...")
@click.option("--methods", "-m", default="creds,creds-exchange,baseline,routes", show_default=True,
              help="Comma-separated method names.")
@objective_option()
@click.option("--time-limit", type=SECONDS, default=None,
              help="Time limit per solve (exact methods), seconds.")
@click.option("--seed", type=SEED, default=0, show_default=True,
              help="Random seed (0 to 2^31 - 1).")
@click.option("--observability", type=click.Choice(["full", "partial"]), default="full",
              show_default=True)
@click.option("--reference", "reference_files", multiple=True, type=click.Path(dir_okay=False),
              help="Reference file (CSV or JSON, by instance name and content hash; repeatable), "
                   "besides the shipped library's best.csv files.")
@click.option("--option", "option", multiple=True, metavar="METHOD.KEY=VALUE",
              help="A method option (repeatable), e.g. enumerate.max_fires=10.")
@click.option("--log", "--verbose", "log", is_flag=True,
              help="Log progress on stderr; sets CREDS_SOLVER_LOG=1, the switch for the "
                   "backends' own solver logs (HiGHS, CP-SAT).")
@click.option("--json", "as_json", is_flag=True, help="Print a JSON list of rows.")
@click.option("--csv", "as_csv", is_flag=True, help="Print CSV.")
def command(instances: tuple[str, ...], methods: str, objective: str, time_limit: float | None,
            seed: int, observability: str, reference_files: tuple[str, ...],
            option: tuple[str, ...], log: bool, as_json: bool, as_csv: bool) -> None:
    if as_json and as_csv:
        raise click.BadParameter("choose one of --json and --csv")
    names = parse_methods(methods)
    opts = parse_options(option)
    stray = sorted(set(opts) - set(names))
    if stray:
        raise click.BadParameter(f"options for methods not in --methods: {', '.join(stray)}",
                                 param_hint="--option")
    refs = available(reference_files)  # bad files fail before any solve
    for m, o in opts.items():
        check_method_options(m, o)
    add_log_handler(log)
    df = compare_rows(list(instances), names, objective=objective,
                      time_limit=time_limit, seed=seed, observability=observability,
                      references=refs, options=opts)
    if as_csv:
        df.to_csv(sys.stdout, index=False)
    elif as_json:
        print_json(json.loads(df.to_json(orient="records", double_precision=15)))
    else:
        _print_table(df, objective)
    sys.stdout.flush()
    for line in warnings_of(df):
        click.echo(line, err=True)
    failed = int((df["status"] == "error").sum())
    if failed:  # after the table: the other methods' figures are still shown
        click.echo(f"creds: {failed} of {len(df)} runs failed", err=True)
        raise SystemExit(1)


def _print_table(df: pd.DataFrame, objective: str) -> None:
    """The human table on stdout (rich), with a note on the gaps and the failed runs' errors."""
    from rich.console import Console
    from rich.table import Table

    gaps = [(k, h) for k, h in GAP_COLUMNS if (df[f"{k}_source"].fillna("") != "").any()]
    table = Table(show_edge=False)
    # one figure column per built-in objective (each a row column)
    for c in ("instance", "method", "status", "mitigated", *objectives.OBJECTIVES,
              "runtime (s)", *(h for _, h in gaps), "ref"):
        table.add_column(c, justify="left" if c in ("instance", "method", "status", "ref") else "right")
    for r in df.itertuples():
        srcs = sorted({getattr(r, f"{k}_source") for k, _ in gaps if getattr(r, f"{k}_source")})
        table.add_row(r.instance, r.method, r.status if r.status != "error" else "[red]error",
                      "-" if r.status == "error" else f"{int(r.mitigated)}/{r.n_fires}",
                      *(_num(getattr(r, o)) for o in objectives.OBJECTIVES), _num(r.runtime_s, 3),
                      *(_gap_text(r, k) for k, _ in gaps), "; ".join(srcs) or "none")
    console = Console(width=None if sys.stdout.isatty() else 200)
    console.print(table)
    if gaps:
        notes = {"best": "'to best-known' is a lower estimate", "bound": "'to bound' an upper estimate"}
        extra = [notes[k] for k, _ in gaps if k in notes]
        console.print(f"gap = ({objective} - reference) / reference where the fires mitigated tie"
                      + (f"; {' and '.join(extra)} of the gap to the optimum" if extra else "") + ".",
                      highlight=False)
    if df["negative"].fillna(False).astype(bool).any():
        console.print("(!) better than a proven optimum or bound: that reference is wrong "
                      "(warnings on stderr).", highlight=False)
    for r in df[df["status"] == "error"].itertuples():
        console.print(f"[red]{r.method} on {r.instance}: {r.error}")
