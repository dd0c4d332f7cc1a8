"""``creds report``: tables and plots of a results store."""

from __future__ import annotations

import click

from analysis.reference import available
from analysis.report import write_report


@click.command(help="""Write a report of the results store --db into --out DIR.

\b
report.md (Markdown tables), summary.csv (one row per kind, group,
observability and method), runs.csv (one row per stored run, with its
reference and gap) and PNG plots: success rate vs fires per UAV, box plots
of the mission indices, gap distribution, runtime vs size.

\b
Gaps are (figure - reference) / reference, in separate tables for the three
kinds of reference: proven optima, best-known values (lower estimates) and
proven bounds (upper estimates). References: the stored runs, the shipped
library's best.csv files (by instance name and content hash) and any
--reference FILE.""")
@click.option("--db", required=True, type=click.Path(dir_okay=False), help="Results store file.")
@click.option("--out", "out", required=True, type=click.Path(file_okay=False), help="Output folder.")
@click.option("--no-plots", is_flag=True, help="Tables only.")
@click.option("--by-size", is_flag=True, help="Split each instance group by size (UAVs x fires).")
@click.option("--rerun", type=click.IntRange(min=0), default=0, show_default=True,
              help="Also rerun this many random stored runs and compare (reproducibility).")
@click.option("--reference", "reference_files", multiple=True, type=click.Path(dir_okay=False),
              help="Reference file (CSV or JSON, by instance name and content hash; repeatable), "
                   "besides the shipped library's best.csv files.")
def command(db: str, out: str, no_plots: bool, by_size: bool, rerun: int,
            reference_files: tuple[str, ...]) -> None:
    refs = available(reference_files)
    paths = write_report(db, out, plots=not no_plots, by_size=by_size, rerun=rerun,
                         references=refs)
    for name, p in paths.items():
        click.echo(f"wrote {p}" if name else str(p))
