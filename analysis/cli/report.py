"""``creds report``: tables and plots of a results store."""

from __future__ import annotations

import contextlib
import os
import secrets
import shutil
from collections.abc import Iterator
from pathlib import Path

import click

from analysis.reference import available
from analysis.report import write_report
from analysis.store import ResultsStore

from .common import prepare_folder, quiet_progress


@click.command(help="""Write a report of the results store --db into --out DIR.

\b
report.md (Markdown tables), summary.csv (one row per instance group and
run setting: method, options, objective, time limit, kind, observability;
never averaged across settings), runs.csv (one row per stored run, with its
reference and gap) and PNG plots, one series per run setting: success rate
vs fires per UAV, box plots of the mission indices, gap distribution,
runtime vs size. The store is opened read-only and never changed.

\b
Ranking views (a CSV and a PNG each, named in report.md): time and value
performance profiles (Dolan and Moré 2002), the primal integral of exact
runs (Berthold 2013), success with Wilson intervals and gap per instance
axis, and paired tests between methods (exact McNemar, Wilcoxon,
Holm-adjusted). Views that cannot be computed are skipped with a line.

\b
Gaps are (figure - reference) / reference, in separate tables for the three
kinds of reference: proven optima, best-known values (lower estimates) and
proven bounds (upper estimates). References: the stored runs, the shipped
library's best.csv files (by instance name and content hash) and any
--reference FILE.""")
@click.option("--db", required=True, type=click.Path(dir_okay=False), help="Results store file.")
@click.option("--out", "out", required=True, type=click.Path(file_okay=False), help="Output folder.")
@click.option("--no-plots", is_flag=True, help="Tables and CSV files only.")
@click.option("--by-size", is_flag=True, help="Split each instance group by size (UAVs x fires).")
@click.option("--rerun", type=click.IntRange(min=0), default=0, show_default=True,
              help="Also rerun this many random stored runs and compare (reproducibility).")
@click.option("--reference", "reference_files", multiple=True, type=click.Path(dir_okay=False),
              help="Reference file (CSV or JSON, by instance name and content hash; repeatable), "
                   "besides the shipped library's best.csv files.")
def command(db: str, out: str, no_plots: bool, by_size: bool, rerun: int,
            reference_files: tuple[str, ...]) -> None:
    refs = available(reference_files)
    ResultsStore(db, readonly=True).close()  # a missing or foreign --db fails before any folder is made
    target = Path(out)
    prepare_folder(str(target.parent) if str(target.parent) else ".", "--out")
    if target.exists() and not target.is_dir():
        raise click.BadParameter(f"{out}: exists and is not a folder", param_hint="--out")
    with _staging(target) as tmp, _spinner(f"writing report {out}", not quiet_progress()):
        paths = write_report(db, tmp, plots=not no_plots, by_size=by_size, rerun=rerun,
                             references=refs)
    for name, p in paths.items():
        p = target / Path(p).relative_to(tmp) if Path(p).is_relative_to(tmp) else p
        click.echo(f"wrote {p}" if name else str(p), err=True)


@contextlib.contextmanager
def _staging(target: Path) -> Iterator[Path]:
    """Build the report in a temporary folder beside ``target``, then publish it.

    Interrupted or failed, nothing of the new report reaches ``target`` (the
    temporary folder is removed). Done, the files replace their namesakes in
    ``target`` one by one with ``report.md`` last, so a folder holding a
    ``report.md`` always holds the files it names.
    """
    tmp = target.with_name(f".{target.name}.{os.getpid()}.{secrets.token_hex(4)}.tmp")
    tmp.mkdir(parents=True)
    try:
        yield tmp
        if not target.exists():
            os.replace(tmp, target)
            return
        files = sorted((p for p in tmp.rglob("*") if p.is_file()),
                       key=lambda p: (p.name == "report.md", str(p)))
        for f in files:
            dest = target / f.relative_to(tmp)
            dest.parent.mkdir(parents=True, exist_ok=True)
            os.replace(f, dest)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


@contextlib.contextmanager
def _spinner(text: str, enabled: bool) -> Iterator[None]:
    """A rich status spinner on stderr while the report is written (off when not a terminal)."""
    if not enabled:
        yield
        return
    from rich.console import Console

    with Console(stderr=True).status(text):
        yield
