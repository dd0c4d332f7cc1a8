"""The result every method returns, and its status vocabulary."""

from __future__ import annotations

import enum
import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from .evaluate import Evaluation, evaluate
from .instance import Instance
from .plan import Plan
from .state import MissionState

SOLUTION_FORMAT = "creds-solution/1"


def json_safe(obj: Any) -> Any:
    """``obj`` made strict-JSON-ready: non-finite floats become ``None``.

    Mappings become dicts with string keys, tuples and arrays lists, numpy
    scalars Python numbers; anything else that JSON cannot hold becomes its
    string. Every ``creds-solution/1`` document (and every ``--json`` output of
    the command line) goes through this, so none ever holds ``NaN`` or
    ``Infinity`` (which strict JSON parsers reject): a figure that is not finite,
    such as an unbounded column-generation bound, is written as ``null``.
    """
    if isinstance(obj, bool) or obj is None or isinstance(obj, (str, int)):
        return obj
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, Mapping):
        return {str(k): json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple, set, frozenset)):
        return [json_safe(v) for v in obj]
    if isinstance(obj, enum.Enum):
        return json_safe(obj.value)
    if hasattr(obj, "tolist"):  # numpy scalars and arrays
        return json_safe(obj.tolist())
    return str(obj)


_VERSION: str | None = None


def toolkit_version() -> str:
    """The installed creds-toolkit version (``"unknown"`` when not installed)."""
    global _VERSION
    if _VERSION is None:
        try:
            from importlib.metadata import version

            _VERSION = version("creds-toolkit")
        except Exception:  # noqa: BLE001 - not installed (running from a source tree)
            _VERSION = "unknown"
    return _VERSION


class Status(str, enum.Enum):
    """What a method can say about its plan.

    ``optimal`` only when proven; ``feasible`` for a heuristic's plan or an
    unproven incumbent; ``time_limit`` when a solver stopped at its limit
    (its incumbent and bound are reported); ``infeasible`` never for a valid
    instance (the empty plan is always feasible); ``error`` when it failed.
    """

    OPTIMAL = "optimal"
    FEASIBLE = "feasible"
    INFEASIBLE = "infeasible"
    TIME_LIMIT = "time_limit"
    ERROR = "error"

    def __str__(self) -> str:
        return self.value


@dataclass(frozen=True, eq=False)
class Result:
    """A method's plan, re-scored by :func:`~instances.evaluate.evaluate`.

    Parameters
    ----------
    method
        Registry name of the method.
    status
        See :class:`Status`.
    plan
        The plan.
    evaluation
        The evaluator's score of ``plan`` (never the method's own bookkeeping).
    objective
        The objective the method optimised (``area``, ``sum_start``, ``makespan``).
    bound
        Proven bound ``{"mitigated": upper bound on the count, <objective>:
        lower bound on the figure at that count}``; ``None`` for heuristics.
    runtime_s
        Wall-clock time of the solve.
    info
        Method-specific statistics (iterations, convergence, per-iteration
        stats, solver logs), JSON-ready.
    """

    method: str
    status: Status
    plan: Plan
    evaluation: Evaluation
    objective: str = "area"
    bound: dict[str, float] | None = None
    runtime_s: float = 0.0
    info: dict[str, Any] = field(default_factory=dict)

    @property
    def figures(self) -> dict[str, Any]:
        """The evaluator's figures of the plan."""
        return self.evaluation.figures()

    def to_solution(self, instance: Instance, *, schedule: bool = False) -> dict[str, Any]:
        """The ``creds-solution/1`` document; with ``schedule``, per-fire rows under ``fires``.

        The document names the instance and carries its content hash
        (``instance_hash``), so a reader can refuse it on another instance, and
        the ``toolkit_version`` that wrote it. It is strict JSON: a non-finite
        figure (in ``objective``, ``bound`` or ``info``) is ``null``
        (:func:`json_safe`).
        """
        doc: dict[str, Any] = {
            "format": SOLUTION_FORMAT,
            "instance": instance.name,
            "method": self.method,
            "status": str(self.status),
            "routes": self.plan.to_ids(instance),
            "objective": self.figures,
            "bound": None if self.bound is None else dict(self.bound),
            "runtime_s": float(self.runtime_s),
            "objective_name": self.objective,
            "instance_hash": instance.content_hash,
            "toolkit_version": toolkit_version(),
        }
        if self.info:
            doc["info"] = self.info
        if schedule:
            doc["fires"] = self.evaluation.schedule(instance)
        return dict(json_safe(doc))


def make_result(
    instance: Instance,
    plan: Plan,
    method: str,
    status: Status | str,
    *,
    started: float | None = None,
    runtime_s: float | None = None,
    objective: str = "area",
    bound: dict[str, float] | None = None,
    info: dict[str, Any] | None = None,
    state: MissionState | None = None,
) -> Result:
    """Build a :class:`Result`, scoring ``plan`` with the shared evaluator.

    Pass ``started`` (a :func:`time.perf_counter` reading) or ``runtime_s``.
    """
    if runtime_s is None:
        runtime_s = time.perf_counter() - started if started is not None else 0.0
    return Result(
        method=method,
        status=Status(status),
        plan=plan,
        evaluation=evaluate(instance, plan, state),
        objective=objective,
        bound=bound,
        runtime_s=float(runtime_s),
        info=dict(info or {}),
    )
