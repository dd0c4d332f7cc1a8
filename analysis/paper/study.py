"""The study's runs: the grid of every section's missions (:func:`grid`) and running it into a store (:func:`run_study`)."""

from __future__ import annotations

import json
import os
import time
from collections.abc import Sequence
from typing import Any

from analysis.campaign import Task, run_campaign
from analysis.store import ResultsStore

from .constants import DEFAULT_METHODS
from .section import Study
from .sections import SECTIONS
from .sections.scalability import EXACT_PART
from .tasks import spread_rate_of


def grid(runs: int, scal_runs: int, *, range_runs: int | None = None,
         ablation_runs: int | None = None, sweep_runs: int | None = None,
         belief_runs: int | None = None, spread_rate: float | None = None,
         methods: Sequence[str] = DEFAULT_METHODS, exact: str | None = None,
         exact_time_limit: float = 60.0,
         exact_scal_runs: int | None = None) -> tuple[list[Task], dict[str, int]]:
    """Every mission of the study, and the runs per cell of each part.

    Defaults from ``runs`` (the main tables' runs per cell, FO of every
    method and PO of the paper's two): PO of creds-exchange and CBBA and the
    range-limited study at ``runs // 2``, the ablations and the robustness
    study at ``3 runs // 10``, PO with complete instant sharing (POG) of the
    paper's two at ``runs // 4``, the spread-rate sweep at ``2 runs // 10`` per
    fire-centre set (so ``3 x`` that per point, pooled over the three sets).
    The sweep and the calibration are at the sweep rates, not at
    ``spread_rate``. (Sized so that the whole grid at ``runs = 100`` takes
    about 5 minutes on 2 cores: ``benchmarks/mission_speed.py``.) Each
    section of :data:`~analysis.paper.sections.SECTIONS` gives its parts'
    sizes and its tasks; with ``exact`` (an exact method, e.g. ``routes``),
    every FO study instance is also solved exactly with ``exact_time_limit``
    seconds (:mod:`analysis.ceiling`), and so is every instance of the
    scalability figure, or its first ``exact_scal_runs`` runs per point
    (:func:`~analysis.paper.scalability_exact_tasks`).
    """
    study = Study(runs, scal_runs, spread_rate=spread_rate, methods=tuple(methods), exact=exact,
                  exact_time_limit=exact_time_limit)
    for section in SECTIONS:
        study.counts.update(section.sizes(study))
    given = {"range": range_runs, "ablation": ablation_runs, "sweep": sweep_runs,
             "belief": belief_runs,
             EXACT_PART: min(exact_scal_runs, scal_runs) if exact and exact_scal_runs is not None
             else None}
    study.counts.update({k: v for k, v in given.items() if v is not None})
    tasks = [t for section in SECTIONS for t in section.tasks(study)]
    return tasks, study.counts


def run_study(db: str | os.PathLike[str], *, runs: int, scal_runs: int, jobs: int = 1,
              scheduler: Any = None, resume: bool = True, progress: bool | None = None,
              spread_rate: float | None = None, exact: str | None = None,
              exact_time_limit: float = 60.0, exact_scal_runs: int | None = None,
              methods: Sequence[str] = DEFAULT_METHODS, range_runs: int | None = None,
              ablation_runs: int | None = None, sweep_runs: int | None = None,
              belief_runs: int | None = None) -> dict[str, Any]:
    """Run (or resume) every mission of the study into ``db``; returns counts and timing.

    ``methods``: the planners of the study missions (default: the paper's two,
    ``creds-exchange`` and ``cbba``); the parts and their runs: :func:`grid`.
    With ``exact`` (an exact method, e.g. ``routes``), every FO study
    instance is also solved exactly with ``exact_time_limit`` seconds, beside
    the static plans of CREDS, the baseline and the other ``methods``
    (:mod:`analysis.ceiling`): the optimal ceiling; so is every instance of
    the scalability figure, or its first ``exact_scal_runs`` runs per point.
    """
    tasks, counts = grid(runs, scal_runs, range_runs=range_runs, ablation_runs=ablation_runs,
                         sweep_runs=sweep_runs, belief_runs=belief_runs, spread_rate=spread_rate,
                         methods=methods, exact=exact, exact_time_limit=exact_time_limit,
                         exact_scal_runs=exact_scal_runs)
    t0 = time.perf_counter()
    sr = spread_rate_of(spread_rate)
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
