"""``creds convergence``: the paper's convergence study (Table ``tab_convergence``).

For each number of fires and team, ``N`` Monte-Carlo runs of the paper's
set-up (:func:`instances.generators.paper`: 5 UAVs, 1 km square, fixed fire
centres per set, random radii and UAV starts per run) are planned under full
observability with CREDS (DPMC) and with the baseline cost; the table gives
the convergence rate (converged within the ``3m`` cap without deadlock
removal) and the mean number of iterations of the converged runs, beside the
paper's published values.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from importlib import resources
from typing import Any

import click
import numpy as np

from creds.planner import plan_creds
from instances import evaluate, generators

from .common import SEED, FiniteFloat


def _paper_table() -> dict[tuple[str, str, int], tuple[float, float]]:
    """The paper's Table tab_convergence, read from the one transcription of its numbers."""
    doc = json.loads(resources.files("analysis").joinpath("data/paper_published.json").read_text())
    cost = {"creds": "dpmc", "baseline": "baseline"}
    return {(r["team"], cost[r["method"]], int(r["n_fires"])):
            (float(r["convergence_rate"]), float(r["mean_iterations"]))
            for r in doc["convergence"]}


#: The paper's Table tab_convergence: (team, cost, n_fires) -> (CR %, I_avg).
PAPER_TABLE: dict[tuple[str, str, int], tuple[float, float]] = _paper_table()

COST_LABEL = {"baseline": "Baseline", "dpmc": "CREDS"}


def study(
    fires: list[int],
    teams: list[str],
    costs: list[str],
    runs: int,
    *,
    set_seed: int = 0,
    spread_rate: float = generators.PAPER_SPREAD_RATE,
    on_plan: Callable[[], None] | None = None,
    **planner_options: Any,
) -> list[dict[str, Any]]:
    """Run the convergence study; one row per (n_fires, team, cost).

    ``on_plan`` is called after each planner run (a progress bar), of which
    there are ``len(fires) * len(teams) * len(costs) * runs``.

    Row keys: ``n_fires, team, cost, runs, converged_pct, iter_mean_converged,
    iter_mean_all, deadlock_pct, success_pct, mitigated_mean, plan_ms_median``
    and the paper's ``paper_cr``, ``paper_iter`` where published.
    """
    rows = []
    for n in fires:
        for team in teams:
            insts = [generators.paper(n, team, run=r, set_seed=set_seed, spread_rate=spread_rate)
                     for r in range(runs)]
            for cost in costs:
                conv, iters, dead, succ, mit, ms = [], [], [], [], [], []
                for inst in insts:
                    t0 = time.perf_counter()
                    out = plan_creds(inst, cost=cost, **planner_options)
                    ms.append(1000.0 * (time.perf_counter() - t0))
                    ev = evaluate(inst, out.plan)
                    conv.append(bool(out.info["converged"]))
                    iters.append(int(out.info["iterations"]))
                    dead.append(bool(out.info["deadlock_removal"]))
                    succ.append(bool(ev.success))
                    mit.append(int(ev.mitigated))
                    if on_plan is not None:
                        on_plan()
                conv_a, it_a = np.array(conv), np.array(iters, dtype=float)
                paper = PAPER_TABLE.get((team, cost, n))
                rows.append({
                    "n_fires": n, "team": team, "cost": cost, "runs": runs,
                    "converged_pct": 100.0 * conv_a.mean(),
                    "iter_mean_converged": float(it_a[conv_a].mean()) if conv_a.any() else None,
                    "iter_mean_all": float(it_a.mean()),
                    "deadlock_pct": 100.0 * float(np.mean(dead)),
                    "success_pct": 100.0 * float(np.mean(succ)),
                    "mitigated_mean": float(np.mean(mit)),
                    "plan_ms_median": float(np.median(ms)),
                    "paper_cr": None if paper is None else paper[0],
                    "paper_iter": None if paper is None else paper[1],
                })
    return rows


def _f(x: float | None, d: int = 2) -> str:
    return "-" if x is None else f"{x:.{d}f}"


def format_table(rows: list[dict[str, Any]], *, paper: bool = True) -> str:
    """A plain-text table: one line per (n_fires, team, cost), ours beside the paper's."""
    head = (f"{'n_t':>4} {'team':<13} {'cost':<9} {'runs':>4} {'CR%':>6} {'I_avg':>6} "
            f"{'I_all':>6} {'dead%':>6} {'succ%':>6} {'ms':>6}")
    if paper:
        head += f" | {'paper CR%':>9} {'paper I_avg':>11}"
    lines = [head, "-" * len(head)]
    for r in rows:
        line = (f"{r['n_fires']:>4} {r['team']:<13} {COST_LABEL.get(r['cost'], r['cost']):<9} "
                f"{r['runs']:>4} {r['converged_pct']:>6.1f} {_f(r['iter_mean_converged']):>6} "
                f"{r['iter_mean_all']:>6.2f} {r['deadlock_pct']:>6.1f} {r['success_pct']:>6.1f} "
                f"{r['plan_ms_median']:>6.1f}")
        if paper:
            line += f" | {_f(r['paper_cr'], 0):>9} {_f(r['paper_iter']):>11}"
        lines.append(line)
    return "\n".join(lines)


def _int_list(value: str, name: str) -> list[int]:
    try:
        out = [int(x) for x in value.split(",") if x.strip()]
    except ValueError:
        raise click.BadParameter(f"expected comma-separated integers, got {value!r}",
                                 param_hint=name) from None
    if not out or any(x < 1 for x in out):
        raise click.BadParameter("expected positive integers", param_hint=name)
    return out


#: Bytes per fire pair of one CREDS plan (its n x n tables: measured ~48 n^2 bytes at 1,500
#: fires) and of one instance of the study (its cached n x n distances, 8 n^2, kept per run).
PLAN_BYTES_PER_PAIR, RUN_BYTES_PER_PAIR = 48, 8
#: The study's memory budget: beyond it, it is refused up front.
MEMORY_LIMIT = 4 * 2**30


def study_bytes(n_fires: int, runs: int) -> int:
    """An estimate of the peak memory of the study at ``n_fires`` fires and ``runs`` runs."""
    return (PLAN_BYTES_PER_PAIR + RUN_BYTES_PER_PAIR * runs) * n_fires * n_fires


def _check_memory(n_fires: int, runs: int) -> None:
    need = study_bytes(n_fires, runs)
    if need > MEMORY_LIMIT:
        raise click.UsageError(
            f"--fires {n_fires} with --runs {runs} would need about {need / 2**30:,.1f} GiB "
            f"(~{PLAN_BYTES_PER_PAIR} + {RUN_BYTES_PER_PAIR} x runs bytes per pair of fires); "
            f"the limit is {MEMORY_LIMIT / 2**30:g} GiB: lower --fires or --runs")


def _choice_list(value: str, allowed: tuple[str, ...], name: str) -> list[str]:
    out = [x.strip() for x in value.split(",") if x.strip()]
    bad = [x for x in out if x not in allowed]
    if not out or bad:
        raise click.BadParameter(f"choose from {', '.join(allowed)}; got {value!r}", param_hint=name)
    return out


@click.command(help="Convergence study of CREDS (DPMC) vs the baseline, like the paper's table "
                    "(full observability, paper Monte-Carlo set-up).")
@click.option("--runs", "-n", type=click.IntRange(min=1), default=100, show_default=True,
              help="Monte-Carlo runs per (fires, team).")
@click.option("--fires", default="15,20,25", show_default=True, help="Numbers of fires.")
@click.option("--teams", default="homogeneous,heterogeneous", show_default=True,
              help="Teams (homogeneous, heterogeneous).")
@click.option("--costs", default="baseline,dpmc", show_default=True,
              help="Path costs (baseline, dpmc, area, sum_start).")
@click.option("--set-seed", type=SEED, default=0, show_default=True,
              help="Fire-centre set seed, 0 to 2^31 - 1.")
@click.option("--spread-rate", type=FiniteFloat(min=0, min_open=True),
              default=generators.PAPER_SPREAD_RATE, show_default=True, help="Fire spread rate (m/s).")
@click.option("--w1", type=click.IntRange(min=1), default=2, show_default=True,
              help="Iterations with unchanged winners to declare convergence.")
@click.option("--w2", type=click.IntRange(min=0), default=None,
              help="Deadlock-removal iterations (default m).")
@click.option("--max-iter", type=click.IntRange(min=1), default=None,
              help="Iteration cap (default 3m).")
@click.option("--bundle", type=click.Choice(["single", "full"]), default="single",
              show_default=True, help="One task per UAV per iteration (paper) or full bundles.")
@click.option("--no-paper", is_flag=True, help="Do not print the paper's values.")
@click.option("--json", "as_json", is_flag=True, help="Print the rows as JSON.")
def command(runs: int, fires: str, teams: str, costs: str, set_seed: int, spread_rate: float,
            w1: int, w2: int | None, max_iter: int | None, bundle: str, no_paper: bool,
            as_json: bool) -> None:
    fl = _int_list(fires, "--fires")
    tl = _choice_list(teams, tuple(generators.PAPER_TEAMS), "--teams")
    cl = _choice_list(costs, ("baseline", "dpmc", "area", "sum_start"), "--costs")
    _check_memory(max(fl), runs)
    from .common import print_json, quiet_progress

    with _Progress(len(fl) * len(tl) * len(cl) * runs, not quiet_progress(as_json)) as bar:
        rows = study(fl, tl, cl, runs, set_seed=set_seed, spread_rate=spread_rate, w1=w1, w2=w2,
                     max_iter=max_iter, bundle=bundle, on_plan=bar.advance)
    if as_json:
        print_json(rows)
        return
    click.echo(f"convergence study: {runs} runs per row, set seed {set_seed}, spread rate "
               f"{spread_rate} m/s, full observability, w1={w1}, w2={'m' if w2 is None else w2}, "
               f"cap={'3m' if max_iter is None else max_iter}, bundle={bundle}")
    click.echo("CR% = converged within the cap without deadlock removal; I_avg = mean iterations "
               "of converged runs; I_all = all runs; dead% = deadlock removal decided; succ% = "
               "every fire mitigated (evaluator); ms = median plan time")
    click.echo(format_table(rows, paper=not no_paper))


class _Progress:
    """A rich bar over the planner runs on stderr (a no-op when ``enabled`` is false)."""

    def __init__(self, total: int, enabled: bool) -> None:
        self.total, self.enabled = total, enabled
        self._bar: Any = None
        self._task: Any = None

    def __enter__(self) -> _Progress:
        if self.enabled:
            from rich.console import Console
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                Progress,
                TextColumn,
                TimeRemainingColumn,
            )

            self._bar = Progress(TextColumn("planner runs"), BarColumn(), MofNCompleteColumn(),
                                 TimeRemainingColumn(), console=Console(stderr=True), transient=True)
            self._bar.__enter__()
            self._task = self._bar.add_task("runs", total=self.total)
        return self

    def advance(self) -> None:
        if self._bar is not None:
            self._bar.update(self._task, advance=1)

    def __exit__(self, *exc: object) -> None:
        if self._bar is not None:
            self._bar.__exit__(None, None, None)
