"""The physics the kernels compile: the very functions of :mod:`instances.physics`.

The timing rule (:func:`instances.physics.start_time`,
:func:`instances.physics.in_time`), the radius rule
(:func:`instances.physics.radius_scalar`) and the quench time
(:func:`instances.physics.quench_time_coef`) are registered as kernels under
the names the other kernels call them by, so the planners' schedules follow
the evaluator's rules bit for bit: numba compiles these functions themselves,
from their own module, and the plain Python path calls them.
"""

from __future__ import annotations

from instances import physics as _rules

from .registry import kernel

_quench = kernel(_rules.quench_time_coef, "_quench")
_radius = kernel(_rules.radius_scalar, "_radius")
_start = kernel(_rules.start_time, "_start")
_in_time = kernel(_rules.in_time, "_in_time")
