"""Compilation of the exchange's numba kernels on first use (none at import).

A kernel is a plain Python function of one of the exchange's modules,
registered with :func:`kernel`. It calls the physics of
:mod:`instances.physics` by name (``start_time``, ``in_time``,
``radius_scalar``, ``quench_time_coef``: the timing rule and the radius and
quench rules themselves) and the other kernels of its module. :func:`_compile_all`
imports numba, compiles those very physics functions and every kernel
(``njit(cache=True)``: the machine code is written next to the source, or to
``NUMBA_CACHE_DIR``, the first time on a machine, and loaded from there
afterwards) and binds each kernel's name in its module to the compiled one;
a kernel's callees resolve to the compiled functions. Python code calls a
kernel through its module (``kernels.path_figure``), so that it reaches the
compiled function once bound. :func:`load` also runs each module's warm-up
(registered with :func:`warm_up`: its kernels once on a tiny problem, with
the argument types a plan uses), so that no plan pays for loading them.
Importing :mod:`creds.exchange` compiles and plans nothing: the planner
calls :func:`load` before the first plan's clock starts, and
:class:`creds.exchange.scoring.Scorer` on first use.

The compiled kernels do only IEEE arithmetic in a fixed order, comparisons
and the C library's ``log1p``, without fast-math, so they give the bits of
the plain functions (as :mod:`creds.kernels` does).
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import Any, TypeVar

import numpy as np

from instances import physics

_F = TypeVar("_F", bound=Callable[..., Any])
#: The physics the kernels call, by the name they call it: compiled from these functions.
PHYSICS: dict[str, Callable[..., Any]] = {
    "start_time": physics.start_time,
    "in_time": physics.in_time,
    "radius_scalar": physics.radius_scalar,
    "quench_time_coef": physics.quench_time_coef,
}
#: Every kernel's plain function, by module and name (definition order).
_PY: dict[str, dict[str, Callable[..., Any]]] = {}
#: Every module's warm-up (:func:`warm_up`).
_WARM: list[Callable[[], None]] = []
_loaded = False


def kernel(fn: _F) -> _F:
    """Register ``fn`` as a kernel of its module (compiled by :func:`_compile_all`)."""
    _PY.setdefault(fn.__module__, {})[fn.__name__] = fn
    return fn


def registered() -> dict[str, Callable[..., Any]]:
    """Every registered kernel as its module's name is bound now (plain or compiled), keyed
    ``module.name``; a compiled one lists its loaded argument types in ``signatures``."""
    return {f"{module}.{name}": vars(sys.modules[module])[name]
            for module, fns in _PY.items() for name in fns}


def warm_up(fn: Callable[[], None]) -> Callable[[], None]:
    """Register ``fn`` as its module's warm-up: it calls the module's kernels once on a tiny
    problem, with the argument types of a plan (run by :func:`load`)."""
    _WARM.append(fn)
    return fn


def load() -> None:
    """Compile (or load from numba's cache) every kernel and run the warm-ups; once per process."""
    global _loaded
    if _loaded:
        return
    _compile_all()
    _loaded = True
    for fn in _WARM:
        fn()


def _compile_all() -> None:
    """Import numba, wrap the physics and every registered kernel, bind their names.

    Each module's physics names and kernel names are rebound to the compiled
    functions before any is compiled, so a kernel's callees are the compiled
    ones; nothing is compiled until a kernel is first called (numba compiles,
    or loads from its cache, per argument types).
    """
    from numba import njit

    phys = {name: njit(cache=True)(fn) for name, fn in PHYSICS.items()}
    for module, fns in _PY.items():
        names = vars(sys.modules[module])
        names.update({name: f for name, f in phys.items() if name in names})
        names.update({name: njit(cache=True)(fn) for name, fn in fns.items()})


def tiny_problem() -> tuple[tuple[Any, ...], Any]:
    """The kernel arrays ``K`` and candidate mask of a tiny problem (2 UAVs, 3 fires), with the
    array types of :class:`creds.exchange.scoring.Scorer`'s, for the warm-ups."""
    f = np.ones((2, 3))
    K = (np.ones((3, 3)), f * 10.0, f * 1e4, f * 50.0, f * 1000.0, f * 20.0, np.zeros(3),
         np.ones(3), np.full(3, 0.05), np.full(2, 10.0))
    return K, np.ones((2, 3), dtype=bool)
