"""Campaigns: methods x instances x seeds, static solves and/or missions.

A campaign is a list of :class:`Task` (one per run, :mod:`analysis.campaign.tasks`).
:func:`run_campaign` (:mod:`analysis.campaign.execution`) executes the tasks
that are not yet in the :class:`~analysis.store.ResultsStore` and commits each
row as soon as its run ends:

* locally on a process pool (``jobs`` worker processes; ``jobs=1`` runs in
  this process), with a rich progress bar (done, failed, rate, ETA);
* or on an existing Dask distributed cluster (``scheduler="tcp://HOST:PORT"``,
  or a :class:`distributed.Client`; :mod:`analysis.campaign.scheduler`).

Workers never touch the store: they return rows (:func:`run_task`,
:mod:`analysis.campaign.rows`), the parent writes them (one writer).
Interrupting the parent (Ctrl-C, or killing it) loses only the runs that were
in flight; ``resume=True`` skips every stored key.

A worker run never raises: a method that fails gives a row with
``status="error"`` and the error message, stored like any other. Instances
named on the command line are read by :func:`expand_instances`
(:mod:`analysis.campaign.inputs`).
"""

from __future__ import annotations

from .execution import CampaignSummary, check_version, failure_groups, pending, run_campaign
from .inputs import expand_instances
from .rows import mission_figures, mission_row, observed_mask, run_task
from .scheduler import SCHEDULER_TIMEOUT_S, SCHEDULER_WORKERS_WAIT_S, check_scheduler
from .tasks import KINDS, OBSERVABILITY, Task, build_tasks, make_task

__all__ = ["KINDS", "OBSERVABILITY", "SCHEDULER_TIMEOUT_S", "SCHEDULER_WORKERS_WAIT_S",
           "CampaignSummary", "Task", "build_tasks", "check_scheduler", "check_version",
           "expand_instances", "failure_groups", "make_task", "mission_figures", "mission_row",
           "observed_mask", "pending", "run_campaign", "run_task"]
