"""``creds best``: update a reference file (best-known values, proven optima) from a results store."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click

from analysis import reference
from analysis.store import ResultsStore


@click.command(help="""Update the reference file --reference from the runs of the results store --db.

\b
For each stored static solve (instance name and content hash, objective) the
file keeps the best plan known (its figures, routes, the method, when it was
found and the toolkit version) and the tightest proven bound. An entry is
replaced only by a strictly better plan, or by an equal one proven optimal;
a bound only by a tighter one. A stored plan better than an entry's proven
optimum is a conflict: the entry is kept, the conflict printed and the exit
status is 1. An entry better than a stored proof (a run with status optimal)
is contradicted: it is kept and a warning printed on stderr. The file (CSV or .json) is created if missing.
Example: creds best --db results.db --reference best.csv""")
@click.option("--db", required=True, type=click.Path(dir_okay=False), help="Results store file.")
@click.option("--reference", "ref_file", required=True, type=click.Path(dir_okay=False),
              help="Reference file to update (CSV or .json); created if missing.")
@click.option("--out", "out", default=None, type=click.Path(dir_okay=False),
              help="Write the updated file here instead of over --reference.")
@click.option("--dry-run", is_flag=True, help="Print what would change; write nothing.")
def command(db: str, ref_file: str, out: str | None, dry_run: bool) -> None:
    target = Path(out or ref_file)
    if target.suffix.lower() not in (".csv", ".json"):
        raise click.BadParameter(f"{target.name}: a reference file ends in .csv or .json",
                                 param_hint="--out" if out else "--reference")
    with ResultsStore(db, readonly=True) as st:
        df = st.dataframe()
    if df.empty:
        raise ValueError(f"{db}: the results store holds no runs")
    update_reference(df, ref_file, target, dry_run=dry_run)


def update_reference(df: Any, ref_file: str, target: Path, *, dry_run: bool = False) -> None:
    """Fold the stored rows ``df`` into the reference file ``ref_file``, written to ``target``.

    Prints each change on stdout and a summary line on stderr (what ``creds best`` and
    ``creds benchmark --reference`` show); a stored plan beating a proven optimum of the
    file is a conflict: the entry is kept and the exit status is 1.
    """
    refs = reference.read(ref_file) if Path(ref_file).exists() else reference.ReferenceSet()
    summary = reference.update_from_store(refs, df)
    for c in summary.conflicts:
        click.echo(f"creds: conflict: {c}", err=True)
    for c in summary.contradicted:  # the entry is kept; the user must decide which is wrong
        click.echo(f"creds: warning: {c}", err=True)
    for what, names in (("new", summary.added), ("improved", summary.improved),
                        ("newly proven", summary.proven), ("tighter bound", summary.bound_tightened)):
        for n in names:
            click.echo(f"{what}: {n}")
    if not dry_run:
        reference.write(refs, target)
    click.echo(f"{'would update' if dry_run else 'wrote'} {target}: {summary.line()}", err=True)
    if summary.conflicts:  # status 1: the store contradicts a proof (the entries were kept)
        raise click.ClickException(f"{len(summary.conflicts)} stored plans beat a proven optimum "
                                   "of the reference file; those entries were kept")
