"""``creds paper``: rerun the seed paper's Monte-Carlo study and set it beside the paper's tables."""

from __future__ import annotations

import os
from pathlib import Path

import click

from instances import generators

from .common import FiniteFloat


@click.command(help="""Rerun the CREDS paper's Monte-Carlo study into --out DIR.

\b
Homogeneous and heterogeneous teams, FO and PO (the paper's per-UAV D_i),
15/20/25 fires, CREDS and the baseline, and beside them creds-exchange and
the CBBA peer (--methods), --runs missions per case (the paper: 100); PO with
range-limited hop-by-hop sharing (--range-runs); the held-out calibration and
the FO spread-rate sweep on independent fire-centre sets (--sweep-runs per
set); paired McNemar / Wilcoxon tests against CREDS; the DPMC ablations
(--ablation-runs); planners believing a wrong spread rate (--belief-runs);
the FO convergence table; the scalability figure (failure % vs fires per
UAV, several quench rates at 20 m/s and speeds at 20 m^2/s, --scal-runs
missions per point).
Writes DIR/paper.md (our tables beside the paper's, with differences),
DIR/paper_*.csv and DIR/paper_*.png. Runs go into --db and are resumed:
rerunning the command only runs what is missing.""")
@click.option("--runs", type=click.IntRange(min=1), default=100, show_default=True,
              help="Monte-Carlo runs per case.")
@click.option("--scal-runs", type=click.IntRange(min=0), default=None,
              help="Runs per point of the scalability figure [default: half of --runs, rounded down]; 0 skips it.")
@click.option("--out", "out", required=True, type=click.Path(file_okay=False), help="Output folder.")
@click.option("--db", default=None, type=click.Path(dir_okay=False),
              help="Results store [default: OUT/paper.db].")
@click.option("--jobs", "-j", type=click.IntRange(min=1), default=None,
              help="Local worker processes [default: number of CPUs].")
@click.option("--scheduler", default=None, metavar="tcp://HOST:PORT",
              help="Run on this Dask distributed scheduler instead of local processes (it must "
                   "answer within 10 s and have a worker within 10 s more).")
@click.option("--spread-rate", type=FiniteFloat(min=0, min_open=True), default=None,
              help=f"Fire spread rate, m/s [default: PAPER_SPREAD_RATE = {generators.PAPER_SPREAD_RATE:g}].")
@click.option("--name", default="paper.md", show_default=True, help="File name of the page.")
@click.option("--notes", default=None, type=click.Path(exists=True, dir_okay=False),
              help="Markdown appended to the page (e.g. the differences explained).")
@click.option("--no-run", is_flag=True, help="Only rewrite the outputs from the stored runs.")
@click.option("--verify", type=click.IntRange(min=0), default=20, show_default=True,
              help="Rerun this many random stored missions and compare (reproducibility).")
@click.option("--progress/--no-progress", default=None, help="Progress bar on stderr.")
@click.option("--exact", "exact", default=None, metavar="METHOD",
              help="Also solve every FO study instance and every instance of the scalability "
                   "figure with this exact method (e.g. routes): the optimal ceiling.")
@click.option("--exact-time-limit", type=FiniteFloat(min=0, min_open=True, max=1e6),
              default=60.0, show_default=True, help="Seconds per exact solve.")
@click.option("--exact-scal-runs", type=click.IntRange(min=0), default=None,
              help="With --exact: solve the first this many runs per point of the scalability "
                   "figure exactly (its optimal ceiling) [default: all --scal-runs]; 0 skips it.")
@click.option("--methods", default="baseline,creds,creds-exchange,cbba", show_default=True,
              help="Planners of the study missions: the paper's two (the reproduction), "
                   "creds-exchange and the CBBA peer beside them (paired against CREDS); any "
                   "registered heuristic.")
@click.option("--range-runs", type=click.IntRange(min=0), default=None,
              help="Runs per case of PO with range-limited sharing "
                   "[default: half of --runs, rounded down, at least 1].")
@click.option("--ablation-runs", type=click.IntRange(min=0), default=None,
              help="Runs per case of the DPMC ablations "
                   "[default: 3/10 of --runs, rounded down, at least 1].")
@click.option("--sweep-runs", type=click.IntRange(min=0), default=None,
              help="Runs per case and fire-centre set of the spread-rate sweep and calibration "
                   "[default: 2/10 of --runs, rounded down, at least 1].")
@click.option("--belief-runs", type=click.IntRange(min=0), default=None,
              help="Runs per point of the wrong-spread-rate study "
                   "[default: 3/10 of --runs, rounded down, at least 1].")
def command(runs: int, scal_runs: int | None, out: str, db: str | None, jobs: int | None,
            scheduler: str | None, spread_rate: float | None, name: str, notes: str | None,
            no_run: bool, verify: int, progress: bool | None, exact: str | None,
            exact_time_limit: float, exact_scal_runs: int | None, methods: str,
            range_runs: int | None, ablation_runs: int | None, sweep_runs: int | None, belief_runs: int | None) -> None:
    from analysis import registry
    from analysis.paper import DEFAULT_METHODS, run_study, write_outputs

    chosen = tuple(dict.fromkeys(m.strip() for m in methods.split(",") if m.strip()))
    bad = [m for m in chosen if m not in registry.names("heuristic")]
    if not chosen or bad:
        raise ValueError(f"--methods: {', '.join(bad) or 'none given'}: not a registered "
                         f"heuristic; choose from {', '.join(registry.names('heuristic'))}")

    scal = runs // 2 if scal_runs is None else scal_runs
    dbp = db or str(Path(out) / "paper.db")
    cmd = f"creds paper --runs {runs} --scal-runs {scal} --out {out}"
    if db:
        cmd += f" --db {db}"
    if scheduler:
        cmd += f" --scheduler {scheduler}"
    elif jobs:
        cmd += f" --jobs {jobs}"
    if spread_rate is not None:
        cmd += f" --spread-rate {spread_rate:g}"
    if notes:
        cmd += f" --notes {notes}"
    if chosen != DEFAULT_METHODS:
        cmd += f" --methods {','.join(chosen)}"
    for flag, val in (("--range-runs", range_runs), ("--ablation-runs", ablation_runs),
                      ("--sweep-runs", sweep_runs), ("--belief-runs", belief_runs)):
        if val is not None:
            cmd += f" {flag} {val}"
    if exact:
        if exact not in registry.names("exact"):
            raise ValueError(f"--exact: {exact!r} is not an exact method; choose one of "
                             f"{', '.join(registry.names('exact'))}")
        cmd += f" --exact {exact} --exact-time-limit {exact_time_limit:g}"
        if exact_scal_runs is not None:
            cmd += f" --exact-scal-runs {exact_scal_runs}"
    info = None
    if scheduler is not None and not no_run:
        from analysis.campaign import check_scheduler

        check_scheduler(scheduler)  # before the folder and the store exist: none left behind
    if not no_run:
        Path(out).mkdir(parents=True, exist_ok=True)
        info = run_study(dbp, runs=runs, scal_runs=scal, jobs=jobs or os.cpu_count() or 1,
                         scheduler=scheduler, progress=progress, spread_rate=spread_rate,
                         exact=exact, exact_time_limit=exact_time_limit,
                         exact_scal_runs=exact_scal_runs, methods=chosen,
                         range_runs=range_runs, ablation_runs=ablation_runs,
                         sweep_runs=sweep_runs, belief_runs=belief_runs)
        click.echo(f"study: {info['run_now']} runs now, {info['already_stored']} already stored, "
                   f"{info['failed']} failed, {info['elapsed_s']:.0f} s", err=True)
    from .common import quiet_progress
    from .report import _spinner

    show = (not quiet_progress()) if progress is None else progress
    with _spinner(f"writing {out}/{name} (verifying {verify} stored missions)", show):
        paths = write_outputs(dbp, out, name=name, command=cmd, run_info=info, notes=notes,
                              verify=verify)
    for p in paths.values():
        click.echo(f"wrote {p}", err=True)
