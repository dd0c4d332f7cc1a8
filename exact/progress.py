"""Where a backend reports its progress: each better incumbent and each new bound, to callbacks.

The caller of an exact backend (``analysis.runner``'s watchdog, a notebook)
passes ``on_incumbent`` and ``on_bound`` to its ``solve``; the backend hands
them to its :class:`~exact.problem.Prepared` problem, and every plan it scores
(:func:`exact.incumbent.plan_key`) that beats the best reported so far, and
every bound it proves on the way, reaches them. A callback that raises is
ignored: reporting never breaks a solve.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, TypeVar

if TYPE_CHECKING:
    from instances import Plan

F = TypeVar("F", bound=Callable[..., Any])

#: ``on_incumbent(plan)``: a better plan than every one reported before.
OnIncumbent = Callable[["Plan"], None]
#: ``on_bound(bound)``: the bound the backend has proven so far (a result's ``bound`` mapping).
OnBound = Callable[[dict[str, Any]], None]


@dataclass
class Progress:
    """The callbacks of one solve, and the best incumbent key reported to them."""

    on_incumbent: OnIncumbent | None = None
    on_bound: OnBound | None = None
    best: tuple[int, float] | None = field(default=None)

    def incumbent(self, key: tuple[int, float], plan: Callable[[], Plan]) -> None:
        """Report ``plan()`` if its key beats every one reported before (``plan`` is built lazily)."""
        if self.on_incumbent is None or (self.best is not None and not key < self.best):
            return
        self.best = key
        with contextlib.suppress(Exception):
            self.on_incumbent(plan())

    def bound(self, bound: dict[str, Any]) -> None:
        """Report a bound (the mapping of :meth:`exact.bounds.Bound.as_dict`)."""
        if self.on_bound is not None:
            with contextlib.suppress(Exception):
                self.on_bound(dict(bound))


def reports_progress(solve: F) -> F:
    """Declare that ``solve`` takes ``start_plans``, ``on_incumbent`` and ``on_bound`` (returns it).

    Every built-in exact backend's ``solve`` does; the registry's runner
    (``analysis.runner``) passes them to a solve that says so and calls any
    other exact method without them.
    """
    solve.reports_progress = True  # type: ignore[attr-defined]
    return solve
