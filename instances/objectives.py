"""Objectives and the ordering of plans.

Every objective is lexicographic: most fires mitigated first, then the least
value of the chosen figure (``area``, the canonical one, ``sum_start`` or
``makespan``). Minimising ``sum_start`` or ``makespan`` alone would be won by
the empty plan, so the count always comes first.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

OBJECTIVES = ("area", "sum_start", "makespan")
CANONICAL = "area"


def check_objective(objective: str) -> str:
    """Return ``objective`` if known, else raise ``ValueError`` naming the choices."""
    if objective not in OBJECTIVES:
        raise ValueError(f"unknown objective {objective!r}; choose one of {', '.join(OBJECTIVES)}")
    return objective


def check_options(options: Mapping[str, Any], valid: Sequence[str]) -> None:
    """Raise ``ValueError`` (one line, naming the valid ones) if ``options`` has an unknown key."""
    unknown = sorted(set(options) - set(valid))
    if unknown:
        raise ValueError(f"unknown option(s) {', '.join(unknown)}; valid: {', '.join(valid)}")


def _fig(x: Any, name: str) -> float:
    if isinstance(x, Mapping):
        return float(x[name])
    return float(getattr(x, name))


def objective_key(figures: Any, objective: str = CANONICAL) -> tuple[int, float]:
    """Sort key, smaller is better: ``(-mitigated, figure)``.

    ``figures`` is an :class:`~instances.evaluate.Evaluation` or a mapping of
    figures (as in a solution's ``objective``).
    """
    check_objective(objective)
    return (-int(_fig(figures, "mitigated")), _fig(figures, objective))


def compare(a: Any, b: Any, objective: str = CANONICAL, rtol: float = 1e-9) -> int:
    """``-1`` if ``a`` is better than ``b``, ``1`` if worse, ``0`` if tied within ``rtol``."""
    ka, kb = objective_key(a, objective), objective_key(b, objective)
    if ka[0] != kb[0]:
        return -1 if ka[0] < kb[0] else 1
    if math.isclose(ka[1], kb[1], rel_tol=rtol, abs_tol=1e-9):
        return 0
    return -1 if ka[1] < kb[1] else 1


def rel_gap(figure: float, reference: float) -> float:
    """The relative gap of a figure to a reference: ``(figure - reference) / |reference|``.

    The one definition of a relative gap in the toolkit (reports, ``creds
    compare``, plots and the exact solvers' ``info["gap_rel"]``): relative to
    the **reference** (a proven optimum, a best-known value or a proven lower
    bound), not to the figure. A zero reference gives ``0`` for a zero figure
    and ``inf`` otherwise. Against a lower bound the result is an upper
    estimate of the gap to the optimum.

    Parameters
    ----------
    figure : float
        The plan's figure (smaller is better).
    reference : float
        The reference value.

    Returns
    -------
    float
    """
    fv, fr = float(figure), float(reference)
    if fr == 0:
        return 0.0 if fv == 0 else math.inf
    return (fv - fr) / abs(fr)


def gap(value: Any, reference: Any, objective: str = CANONICAL) -> dict[str, float]:
    """Lexicographic gap of ``value`` against ``reference`` (optimum, best-known value or bound).

    Returns ``{"missed_extra": reference.mitigated - value.mitigated,
    "rel": rel_gap(figure, reference figure)}`` (see :func:`rel_gap`); the
    relative gap is only meaningful when the counts are equal (``nan``
    otherwise).
    """
    dm = int(_fig(reference, "mitigated")) - int(_fig(value, "mitigated"))
    rel = math.nan if dm != 0 else rel_gap(_fig(value, objective), _fig(reference, objective))
    return {"missed_extra": float(dm), "rel": rel}
