"""Compiled kernels of the planners' and the missions' hot loops (numba, cached on disk).

What is compiled, by module, and where its rules are documented:

* :mod:`~creds.kernels.physics`: the timing rule, the radius rule and the
  quench time of :mod:`instances.physics` themselves (``njit`` of the very
  functions), so the planners' schedules are the evaluator's bit for bit;
* :mod:`~creds.kernels.costs`: path schedules and marginal insertion costs
  (:mod:`creds.costs`, ``docs/planner.md``, "Costs") of the built-in costs
  (:data:`KINDS`), on the arrays of a :class:`KProblem`
  (:mod:`~creds.kernels.problem`, with the team's :class:`KState`);
* :mod:`~creds.kernels.reds`: REDS' bundle step and release (Algorithm 1)
  and the centralized greedy insertion (:mod:`creds.greedy`);
* :mod:`~creds.kernels.consensus`: the consensus rounds
  (:mod:`creds.consensus`): the paper's rules (Algorithm 2) and CBBA's rule
  table with timestamps;
* :mod:`~creds.kernels.planner`: one CREDS iteration, and the iterations up
  to a cap (:func:`creds.planner.plan_creds`);
* :mod:`~creds.kernels.cbba`: CBBA's path times and marginal gains
  (:mod:`creds.cbba`);
* :mod:`~creds.kernels.motion` and :mod:`~creds.kernels.oms`: the mission's
  motion, sensing and search steps (:mod:`creds.mission`).

Two paths, the same bits (:mod:`~creds.kernels.lazy`): every kernel is a
plain Python function first, bound to its name until the process's planning
calls reach :data:`PYTHON_WORK` UAV-fire pairs, then compiled (:class:`mode`
and ``CREDS_KERNELS`` choose explicitly); :func:`warm_up` loads the groups a
module calls (:mod:`~creds.kernels.warm`). ``tests/creds/test_python_path.py``
runs the small golden cases through both paths.

The Python modules keep the interfaces (:func:`creds.costs.schedule`,
:func:`creds.costs.insertion_costs`, :func:`creds.consensus.consensus_round`,
:func:`creds.planner.plan_creds`); ``tests/creds/test_kernels.py`` compares
the kernels with the reference formulas and with brute force, and
``tests/test_golden.py`` holds plans, iterations and figures to those
recorded before the kernels existed. ``jit_<name>`` (``jit_quench``,
``jit_radius``, ``jit_start``, ``jit_in_time``, ...) is the compiled form of a
kernel, for modules that compile kernels of their own calling it.
"""

from __future__ import annotations

from typing import Any

from .cbba import cbba_gains, cbba_times
from .consensus import cbba_round, paper_round
from .costs import (
    BASELINE,
    COMPILED_OBJECTIVES,
    DPMC,
    KINDS,
    OBJECTIVE,
    PRUNE_WORK,
    SLACK,
    SQRT_PI,
    insertion,
    objective_kind,
    path_schedule,
)
from .lazy import (
    GROUPS,
    MODE_ENV,
    MODES,
    PYTHON_WORK,
    active,
    compiled,
    current_mode,
    mode,
    plain,
    prepare,
    start,
    warm_up,
)
from .motion import (
    detection_times,
    ended,
    next_times,
    open_unknown,
    segment_positions,
    set_segments,
    stepping,
)
from .oms import (
    boundary_room,
    field_gradient,
    flights_finish,
    levy_chain,
    oms_finish,
    oms_levels,
    search_heat,
)
from .physics import _in_time as _in_time
from .physics import _quench as _quench
from .physics import _radius as _radius
from .physics import _start as _start
from .planner import iteration, rounds, team_stats
from .problem import KProblem, KState, as_kproblem, new_state
from .reds import (
    add_one,
    bundle_phase,
    conflicts,
    greedy,
    refresh,
    release,
    release_all,
    reset_schedules,
)
from .registry import NONE, BoolArray, FloatArray, IntArray

__all__ = [
    "BASELINE", "COMPILED_OBJECTIVES", "DPMC", "GROUPS", "KINDS", "MODES", "MODE_ENV", "NONE",
    "OBJECTIVE", "PRUNE_WORK", "PYTHON_WORK", "SLACK", "SQRT_PI", "BoolArray", "FloatArray", "IntArray",
    "KProblem", "KState", "active", "add_one", "as_kproblem", "boundary_room", "bundle_phase",
    "cbba_gains", "cbba_round", "cbba_times", "compiled", "conflicts", "current_mode", "detection_times", "ended",
    "field_gradient", "flights_finish", "greedy", "insertion", "iteration", "levy_chain", "mode",
    "new_state", "next_times", "objective_kind", "oms_finish", "oms_levels", "open_unknown",
    "paper_round", "path_schedule", "plain", "prepare", "refresh", "release", "release_all",
    "reset_schedules", "rounds", "search_heat", "segment_positions", "set_segments", "stepping",
    "team_stats", "warm_up",
]


def __getattr__(attr: str) -> Any:
    # ``jit_<name>``: the compiled kernel ``_<name>`` or ``<name>`` (imports numba, binds nothing)
    if attr.startswith("jit_"):
        from .registry import PLAIN

        name = attr[4:]
        for key in ("_" + name, name):
            if key in PLAIN:
                return compiled(key)
    raise AttributeError(f"module {__name__!r} has no attribute {attr!r}")


start()
