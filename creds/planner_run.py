"""The one outcome type of every planner: :class:`PlannerRun` (a plan and its statistics)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from instances.plan import Plan


@dataclass(frozen=True)
class PlannerRun:
    """What a planner returns: its ``plan`` and the run's statistics ``info`` (JSON-ready).

    Every planner of :mod:`creds` (CREDS and the baseline, ``creds-exchange``,
    CBBA, the greedy and EDF planners) returns one; the registry turns it into
    an :class:`instances.result.Result`.
    """

    plan: Plan
    info: dict[str, Any] = field(default_factory=dict)
