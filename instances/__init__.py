"""The problem: data model, fire physics, plan evaluation, generators and file formats.

This package knows nothing of any solver. Every plan from every method is
scored by :func:`evaluate`, so comparisons never depend on a solver grading
itself.
"""

from typing import TYPE_CHECKING, Any

from . import physics
from .errors import InputError, InstanceError, SolutionError
from .evaluate import FIGURES, Evaluation, evaluate
from .instance import INSTANCE_FORMAT, Instance
from .io import (
    atomic_path,
    atomic_write_text,
    binding_note,
    check_claims,
    read_instance,
    read_instance_stream,
    read_solution,
    solution_from_dict,
    write_instance,
    write_solution,
)
from .objectives import (
    CANONICAL,
    OBJECTIVES,
    check_objective,
    check_options,
    compare,
    gap,
    objective_key,
)
from .plan import Plan
from .result import SOLUTION_FORMAT, Result, Status, json_safe, make_result, toolkit_version
from .state import MissionState

if TYPE_CHECKING:
    from . import generators

__all__ = [
    "CANONICAL",
    "FIGURES",
    "INSTANCE_FORMAT",
    "OBJECTIVES",
    "SOLUTION_FORMAT",
    "Evaluation",
    "InputError",
    "Instance",
    "InstanceError",
    "MissionState",
    "Plan",
    "Result",
    "SolutionError",
    "Status",
    "atomic_path",
    "atomic_write_text",
    "binding_note",
    "check_claims",
    "check_objective",
    "check_options",
    "compare",
    "evaluate",
    "gap",
    "generators",
    "json_safe",
    "make_result",
    "objective_key",
    "physics",
    "read_instance",
    "read_instance_stream",
    "read_solution",
    "solution_from_dict",
    "toolkit_version",
    "write_instance",
    "write_solution",
]


def __getattr__(name: str) -> Any:
    # ``instances.generators`` is imported when first used (solving a file or a library
    # instance does not need it: some 15 ms of every command)
    if name == "generators":
        import importlib

        return importlib.import_module(f"{__name__}.generators")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
