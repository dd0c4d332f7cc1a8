"""Objectives as objects, and the ordering of plans.

Every objective is lexicographic: most fires mitigated first, then the least
value of the chosen figure (``area``, the canonical one, ``sum_start`` or
``makespan``). Minimising ``sum_start`` or ``makespan`` alone would be won by
the empty plan, so the count always comes first.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
#: A per-fire term: ``term(start, area_start, completion)``, arrays of the mitigated fires.
Term = Callable[[FloatArray, FloatArray, FloatArray], FloatArray]


@dataclass(frozen=True)
class Objective:
    """One figure a plan can be ranked by, after the count of fires mitigated.

    An objective is what every backend and planner reads instead of
    branching on a name: its per-fire ``term`` and how terms ``combine``
    (``"sum"``: the figure is the sum of the terms of the mitigated fires;
    ``"max"``: their maximum, as for the makespan). Locked fires of a
    mid-mission state give the objective's ``base`` (:meth:`base`); a plan's
    figure is :meth:`total` of the base and its free fires' terms. A
    formulation that cannot model an objective says so by name
    (:func:`unsupported`); ``docs/design.md`` ("Objectives") shows how to add one.

    Attributes
    ----------
    name
        The name users choose (``--objective``) and the figure's key in a
        solution's ``objective`` and in stores.
    unit
        Unit of the figure, for labels.
    description
        One line for ``creds methods`` and the docs.
    term
        Per-fire term from the arrays of start (s), area at start (m^2) and
        completion (s); vectorised.
    combine
        ``"sum"`` or ``"max"``.
    code
        Small integer for compiled kernels (index in :data:`OBJECTIVES`).
    """

    name: str
    unit: str
    description: str
    term: Term
    combine: str = "sum"
    code: int = -1

    def __post_init__(self) -> None:
        if self.combine not in ("sum", "max"):
            raise ValueError(f"objective {self.name!r}: combine must be 'sum' or 'max'")

    @property
    def additive(self) -> bool:
        """True when the figure is a sum of per-fire terms (routes add up)."""
        return self.combine == "sum"

    @property
    def identity(self) -> float:
        """The figure of no fire: ``0`` for a sum, ``-inf`` for a maximum."""
        return 0.0 if self.additive else -math.inf

    def terms(self, start: Any, area_start: Any, completion: Any) -> FloatArray:
        """Per-fire terms of the given fires (arrays of equal shape)."""
        return np.asarray(self.term(np.asarray(start, dtype=float), np.asarray(area_start, dtype=float),
                                    np.asarray(completion, dtype=float)), dtype=float)

    def join(self, a: float, b: float) -> float:
        """Combine two partial figures (two routes, or a base and a route)."""
        return a + b if self.additive else max(a, b)

    def total(self, terms: Any, base: float | None = None) -> float:
        """The figure of ``terms`` on top of ``base`` (default :attr:`identity`)."""
        b = self.identity if base is None else float(base)
        t = np.asarray(terms, dtype=float)
        if not t.size:
            return b
        return b + float(t.sum()) if self.additive else max(b, float(t.max()))

    def base(self, start: Any, area_start: Any, completion: Any, clock: float = 0.0) -> float:
        """The figure of the locked fires (a mid-mission state); a maximum is at least ``clock``."""
        t = self.terms(start, area_start, completion)
        return self.total(t, 0.0 if self.additive else clock)

    def value(self, figures: Any) -> float:
        """This objective's figure of an :class:`~instances.evaluate.Evaluation` or a figures mapping.

        A mapping or an evaluation holding the figure by name gives it; otherwise
        the figure is computed from an evaluation's per-fire arrays.
        """
        if isinstance(figures, Mapping):
            return float(figures[self.name])
        if hasattr(figures, self.name):
            return float(getattr(figures, self.name))
        mit = np.isfinite(figures.fire_start)
        return self.total(self.terms(figures.fire_start[mit], figures.fire_area_start[mit],
                                     figures.fire_completion[mit]))


def _area(start: FloatArray, area: FloatArray, completion: FloatArray) -> FloatArray:
    return area


def _start(start: FloatArray, area: FloatArray, completion: FloatArray) -> FloatArray:
    return start


def _completion(start: FloatArray, area: FloatArray, completion: FloatArray) -> FloatArray:
    return completion


AREA = Objective("area", "m^2", "summed fire area at the start of mitigation (the canonical figure)",
                 _area, "sum", 0)
SUM_START = Objective("sum_start", "s", "summed start times of mitigation", _start, "sum", 1)
MAKESPAN = Objective("makespan", "s", "completion time of the last mitigation", _completion, "max", 2)

_REGISTRY: dict[str, Objective] = {o.name: o for o in (AREA, SUM_START, MAKESPAN)}
#: Names of the built-in objectives, the canonical one first.
OBJECTIVES = tuple(_REGISTRY)
CANONICAL = AREA.name


def register(objective: Objective) -> Objective:
    """Add ``objective`` to the known ones (its ``code`` set to its index); returns it.

    Raises ``ValueError`` if the name is taken. Built-in formulations that do
    not know the new objective refuse it through :func:`unsupported`.
    """
    if objective.name in _REGISTRY:
        raise ValueError(f"objective {objective.name!r} exists")
    obj = replace(objective, code=len(_REGISTRY))
    _REGISTRY[obj.name] = obj
    return obj


def unregister(name: str) -> None:
    """Remove a registered objective (not a built-in one)."""
    if name in OBJECTIVES:
        raise ValueError(f"objective {name!r} is built in")
    _REGISTRY.pop(name, None)


def names() -> tuple[str, ...]:
    """Every known objective's name (the built-in ones first)."""
    return tuple(_REGISTRY)


def get(objective: str | Objective) -> Objective:
    """The :class:`Objective` of a name (or the objective itself); ``ValueError`` naming the choices."""
    if isinstance(objective, Objective):
        return objective
    try:
        return _REGISTRY[objective]
    except KeyError:
        raise ValueError(
            f"unknown objective {objective!r}; choose one of {', '.join(_REGISTRY)}") from None


def check_objective(objective: str | Objective) -> str:
    """Return the name of ``objective`` if known, else raise ``ValueError`` naming the choices."""
    return get(objective).name


def unsupported(who: str, objective: str | Objective) -> ValueError:
    """The error a formulation raises for an objective it cannot model (one line)."""
    return ValueError(f"{who} cannot model the objective {get(objective).name!r}")


def check_options(options: Mapping[str, Any], valid: Sequence[str]) -> None:
    """Raise ``ValueError`` (one line, naming the valid ones) if ``options`` has an unknown key."""
    unknown = sorted(set(options) - set(valid))
    if unknown:
        raise ValueError(f"unknown option(s) {', '.join(unknown)}; valid: {', '.join(valid)}")


def _fig(x: Any, name: str) -> float:
    if isinstance(x, Mapping):
        return float(x[name])
    return float(getattr(x, name))


def objective_key(figures: Any, objective: str | Objective = CANONICAL) -> tuple[int, float]:
    """Sort key, smaller is better: ``(-mitigated, figure)``.

    ``figures`` is an :class:`~instances.evaluate.Evaluation` or a mapping of
    figures (as in a solution's ``objective``).
    """
    obj = get(objective)
    return (-int(_fig(figures, "mitigated")), obj.value(figures))


def compare(a: Any, b: Any, objective: str | Objective = CANONICAL, rtol: float = 1e-9) -> int:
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


def gap(value: Any, reference: Any, objective: str | Objective = CANONICAL) -> dict[str, float]:
    """Lexicographic gap of ``value`` against ``reference`` (optimum, best-known value or bound).

    Returns ``{"missed_extra": reference.mitigated - value.mitigated,
    "rel": rel_gap(figure, reference figure)}`` (see :func:`rel_gap`); the
    relative gap is only meaningful when the counts are equal (``nan``
    otherwise).
    """
    dm = int(_fig(reference, "mitigated")) - int(_fig(value, "mitigated"))
    obj = get(objective)
    rel = math.nan if dm != 0 else rel_gap(obj.value(value), obj.value(reference))
    return {"missed_extra": float(dm), "rel": rel}
