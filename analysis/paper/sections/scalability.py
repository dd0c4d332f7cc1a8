"""The scalability section (paper Figure ``fig_ratio_failure_diff_QRVEL``): CREDS' failure against fires per UAV."""

from __future__ import annotations

from collections.abc import Sequence

import pandas as pd

from analysis.campaign import Task, make_task
from analysis.report import to_markdown
from instances import generators

from ..frames import span
from ..section import Page, Section, Study
from ..tasks import spread_rate_of

SCAL_RATIOS = (1, 2, 3, 4, 5, 6, 7, 8, 9, 10)
SCAL_QUENCH = (15.0, 20.0, 25.0, 30.0)
SCAL_SPEED = (15.0, 20.0, 25.0, 30.0)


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
    sr = spread_rate_of(spread_rate)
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



def scalability_table(df: pd.DataFrame) -> pd.DataFrame:
    """Runs, failure % and convergence % per (speed, quench rate, fires-per-UAV ratio); empty without runs."""
    sc = df[df["instance_group"].str.startswith("scal-")].copy()
    if not len(sc):
        return pd.DataFrame()
    vq = sc["instance_group"].str.extract(r"scal-v([\d.]+)-q([\d.]+)").astype(float)
    sc["speed"], sc["quench_rate"] = vq[0], vq[1]
    sc["ratio"] = sc["n_fires"] / sc["n_uavs"]
    sc["conv"] = sc["converged"].astype("boolean").astype(float)
    return (sc.groupby(["speed", "quench_rate", "ratio"])
            .agg(runs=("ok", "size"), failure_pct=("ok", lambda s: 100.0 * (1 - s.mean())),
                 converged_pct=("conv", lambda s: 100.0 * float(s.mean())))
            .reset_index())


def sizes(study: Study) -> dict[str, int]:
    """Runs per point of the figure: ``--scal-runs``."""
    return {"scalability": study.scal_runs}


def tasks(study: Study) -> list[Task]:
    """The figure's missions (none with ``--scal-runs 0``)."""
    return scalability_tasks(study.scal_runs, spread_rate=study.spread_rate) if study.scal_runs > 0 else []


def _by_ratio(scal: pd.DataFrame, values: str) -> pd.DataFrame:
    """``values`` per (speed, quench rate), one column per ratio."""
    t = scal.pivot_table(index=["speed", "quench_rate"], columns="ratio", values=values).reset_index()
    t.columns = [str(x) if not isinstance(x, float) else f"ratio {x:g}" for x in t.columns]
    return t


def write(page: Page) -> list[str]:
    """``paper_scalability.csv``, the figure and the failure and convergence tables."""
    scal = page.cached("scalability", scalability_table)
    page.csv(scal, "paper_scalability.csv")
    if not len(scal):
        return []

    def draw() -> object:
        from analysis.plots.plot_scalability import plot_scalability

        return plot_scalability(scal)

    page.figure("paper_scalability.png", draw, dpi=110)
    lines = ["## Scalability — paper Figure `fig_ratio_failure_diff_QRVEL`", "",
             "Failure (%) of CREDS, homogeneous 5-UAV team, FO, per fires-per-UAV ratio, "
             f"{span(scal['runs'].describe())} missions per point (fire centres of set 1, so no point repeats a study run). "
             "The paper publishes this only as a figure (no numbers), so no difference is "
             "computed.", "", to_markdown(_by_ratio(scal, "failure_pct"), 0), "",
             "![scalability](paper_scalability.png)", ""]
    if "converged_pct" in scal:
        lines += ["Convergence (%) of CREDS in the same scalability missions (one planner call "
                  "each; converged within the cap max(3m, 3 ceil(n/m)), which grows with "
                  "the fires per UAV (`scalability_cap`); deadlock removal not counted):", "",
                  to_markdown(_by_ratio(scal, "converged_pct"), 0), ""]
    return lines


SECTION = Section("scalability", write, tasks, sizes)
