"""The seed paper's Monte-Carlo study, rerun with the toolkit and set beside the published numbers.

Study (the CREDS paper, "Monte-Carlo Analysis"): 5 UAVs in 1 km x 1 km,
300 m sensing, radii U(5, 15) m, 15/20/25 fires at fixed centres per set,
homogeneous (5 x 20 m/s, 20 m^2/s) and heterogeneous (2 x 26/26 + 3 x 16/16)
teams, full (FO) and partial (PO) observability, CREDS and the baseline (and
creds-exchange and CBBA beside them),
``runs`` Monte-Carlo runs per case (the paper: 100). Each run is one closed-loop
mission of :func:`creds.mission.simulate` (search, detect, replan, quench);
run ``k`` uses instance :func:`instances.generators.paper` ``run=k`` and
mission seed ``k``.

The page is a list of sections (:data:`analysis.paper.sections.SECTIONS`, in
page order), one module each under ``analysis/paper/sections/`` holding its
missions (``tasks``, sized by ``sizes``), its table, its figure (drawn by a
function of :mod:`analysis.plots`) and its Markdown (``write``):

* ``header``: how the page was produced (command, machine, runs, reproducibility);
* ``claims``: the paper's qualitative claims checked on the tables, each with
  the definition it is computed with (column ``how computed``), and the
  baseline variants of the deadlock claims;
* ``success``: the main study's missions and the success rates (the paper's
  Table "Success rate comparison"), FO and PO as the paper defines it
  (per-UAV ``D_i``: own detections only), for the paper's two methods,
  creds-exchange and the CBBA peer (:mod:`creds.cbba`);
* ``losses``: why the failed missions failed;
* ``po_sharing``: PO under ``D_i`` beside range-limited hop-by-hop sharing
  (``POR``) and complete instant sharing (``POG``);
* ``scenario``: the spread rate and fire layout identified on the paper's FO figures;
* ``calibration`` and ``sweep``: the held-out calibration of the spread rate
  and the FO spread-rate sweep with Wilson bands (figures);
* ``paired``: every method against CREDS on the same missions: exact McNemar
  on success, Wilcoxon on completion time and FER (:mod:`analysis.paper.paired`);
* ``ablation``: the DPMC ablations;
* ``ceiling``: the optimal ceiling (:mod:`analysis.ceiling`);
* ``indices``: mean ± std of completion time, total quench time (minutes) and
  FER (the supplementary Tables of mean performance indices);
* ``convergence``: convergence rate and mean consensus iterations under FO
  (Table "Convergence rate..."), with the definitions of docs/planner.md;
* ``scalability``: failure % (and CREDS' convergence %) vs fires-per-UAV ratio
  for a homogeneous team, several quench rates at 20 m/s and several speeds
  at 20 m^2/s (FO, figure);
* ``belief``: planners believing a wrong spread rate (figure);
* ``messages``: messages and bytes per mission of the decentralized planners;
* ``boxes``: box plots of the mission indices per team.

Each table has our value, the paper's (``analysis/data/paper_published.json``,
transcribed from the seed's LaTeX) and the difference. :func:`grid` gathers
every section's missions, :func:`run_study` runs them into a store and
:func:`write_outputs` writes the page. A new section is one module with a
``SECTION`` and one entry in :data:`~analysis.paper.sections.SECTIONS`.
"""

from __future__ import annotations

from analysis.stats import wilson

from .constants import (
    COMM_RANGE,
    DEFAULT_METHODS,
    EXCHANGE,
    FIRES,
    HOP_DT,
    METHODS,
    MISSION,
    OBS,
    OBS_ORDER,
    PAPER_RUNS,
    PEER,
    PUBLISHED,
    RANGE,
    RANGE_METHODS,
    SHARED,
    STUDY_SETS,
    SWEEP_METHODS,
    TEAMS,
    published,
)
from .frames import centre_sets
from .page import write_outputs
from .paired import paired_stats, paired_table
from .section import Page, Section, Study
from .sections import SECTIONS
from .sections.ablation import ABLATION_COSTS, ABLATION_FIRES, ablation_table, ablation_tasks
from .sections.belief import BELIEF_FACTORS, BELIEF_FIRES, belief_table, belief_tasks
from .sections.calibration import CAL_FIT_SET, calibration
from .sections.claims import (
    DEADLOCK_FIRES,
    DEADLOCK_VARIANTS,
    claims,
    deadlock_claims,
    deadlock_tasks,
)
from .sections.convergence import convergence_figures, convergence_table
from .sections.header import machine
from .sections.indices import indices_table
from .sections.losses import loss_table
from .sections.messages import messages_table
from .sections.po_sharing import po_sharing_table
from .sections.scalability import (
    SCAL_METHODS,
    SCAL_QUENCH,
    SCAL_RATIOS,
    SCAL_SPEED,
    scalability_cap,
    scalability_exact_tasks,
    scalability_instances,
    scalability_table,
    scalability_tasks,
)
from .sections.scenario import (
    CHI2_95_2DOF,
    SCENARIO_LAYOUTS,
    SCENARIO_RATES,
    cell_figures,
    layout_tag,
    scenario_fit,
    scenario_tasks,
    scenario_zscores,
)
from .sections.success import success_table
from .sections.sweep import CAL_SETS, SWEEP_RATES, sweep_convergence, sweep_table, sweep_tasks
from .study import grid, run_study
from .tables import TABLES, tables
from .tasks import method_options, paper_options, study_tasks

__all__ = [
    "ABLATION_COSTS", "ABLATION_FIRES", "BELIEF_FACTORS", "BELIEF_FIRES", "CAL_FIT_SET", "CAL_SETS",
    "CHI2_95_2DOF", "COMM_RANGE", "DEADLOCK_FIRES", "DEADLOCK_VARIANTS", "DEFAULT_METHODS",
    "EXCHANGE", "FIRES", "HOP_DT", "METHODS", "MISSION", "OBS", "OBS_ORDER", "PAPER_RUNS", "PEER",
    "PUBLISHED", "RANGE", "RANGE_METHODS", "SCAL_QUENCH", "SCAL_METHODS", "SCAL_RATIOS", "SCAL_SPEED",
    "SCENARIO_LAYOUTS", "SCENARIO_RATES", "SECTIONS", "SHARED", "STUDY_SETS", "SWEEP_METHODS",
    "SWEEP_RATES", "TABLES", "TEAMS", "Page", "Section", "Study", "ablation_table",
    "ablation_tasks", "belief_table", "belief_tasks", "calibration", "cell_figures",
    "centre_sets", "claims", "convergence_figures", "convergence_table", "deadlock_claims",
    "deadlock_tasks", "grid", "indices_table", "layout_tag", "loss_table", "machine",
    "messages_table", "method_options", "paired_stats", "paired_table", "paper_options",
    "po_sharing_table", "published", "run_study", "scalability_cap", "scalability_exact_tasks",
    "scalability_instances", "scalability_table", "scalability_tasks", "scenario_fit",
    "scenario_tasks", "scenario_zscores", "study_tasks",
    "success_table", "sweep_convergence", "sweep_table", "sweep_tasks", "tables", "wilson",
    "write_outputs"]
