"""The lazy path: plain Python kernels until the work pays for numba, then the compiled ones.

Every kernel is a plain Python function first (:mod:`creds.kernels.registry`).
A process starts with those bound to the kernels' names and numba not
imported; :func:`prepare` (called by :func:`creds.costs.build_problem` and,
before its clock starts, by :func:`creds.planner.plan_creds`) loads numba once
the process's planning calls reach :data:`PYTHON_WORK` UAV-fire pairs, and
binds the compiled kernels from then on (:class:`mode` and :data:`MODE_ENV`
choose a path explicitly; missions, :mod:`creds.greedy` and :mod:`creds.cbba`
always load numba: :data:`COMPILED_GROUPS`). So a small plan (``creds solve
lib:paper-example``) never imports numba, and the first command on a machine
compiles nothing. The results are identical: the kernels do only IEEE
arithmetic in a fixed order, comparisons, and the C library's
``log1p``/``sqrt``/``exp``, which CPython's :mod:`math` calls too (never
numpy's SIMD functions, whose last bit differs); numba compiles without
fast-math.

Binding a path sets the kernels' names in every module of
:mod:`creds.kernels` (the package's namespace included), so
``kernels.path_schedule(...)`` calls the bound form. Compiled kernels use
``cache=True``: the first use on a machine compiles them (15-35 s for the
planner's) and writes the machine code next to their source files (or to
``NUMBA_CACHE_DIR``); every later process loads it from there (some 0.5 s
with numba's import). :func:`warm_up` names the kernels a module calls; they
are loaded with numba, so a planning call never pays for it.
"""

from __future__ import annotations

import os
import sys
from typing import Any

from . import warm
from .registry import PLAIN

#: Kernel groups of :func:`warm_up` (each but ``costs`` asked for by the module that calls them).
GROUPS = ("planner", "greedy", "costs", "consensus", "cbba", "mission")
#: Groups whose callers always want the compiled kernels: asking for them loads numba in
#: ``auto`` mode. A mission steps its motion, sensing and OMS kernels thousands of times
#: even on a small instance; :mod:`creds.greedy` and :mod:`creds.cbba` start their
#: ``runtime_s`` clock before :func:`creds.costs.build_problem` would load numba, so they
#: load it at their import (only ``creds``/``baseline`` plans, whose clock starts after
#: :func:`prepare`, take the plain Python path).
COMPILED_GROUPS = frozenset({"mission", "greedy", "consensus", "cbba"})
#: UAV-fire pairs (``n_uavs * n_fires``, summed over a process's planning calls, this
#: one included) from which numba is loaded (``auto`` mode; :func:`prepare`). Below it
#: the kernels run as plain Python: CREDS plans the paper's 2 x 6 example in about 1 ms
#: that way (5 x 12 in 4 ms, 5 x 25 in 13 ms), where loading numba and the kernels costs
#: 0.5-1 s per process (compiling them, the first time on a machine, 15-20 s). Summed,
#: so that a process planning many small instances (a campaign) times all but its first
#: few plans with the compiled kernels; a 5 x 25 plan (the paper's size, ``runtime_s``
#: target 3 ms) is always compiled.
PYTHON_WORK = 64
MODES = ("auto", "python", "numba")
#: The environment variable that sets the process's initial mode (default ``auto``).
MODE_ENV = "CREDS_KERNELS"

_PACKAGE = __name__.rsplit(".", 1)[0]
_JIT: dict[str, Any] = {}  # name -> numba dispatcher, once built (:func:`compiled`)
_wanted: set[str] = set()  # warm-up groups asked for so far
_warmed: set[str] = set()  # warm-up groups loaded in compiled form
_mode = "auto"
_bound = "python"  # what the kernels' names are bound to now
_work_done = 0  # UAV-fire pairs of the planning calls so far (prepare(count=True))


def _modules() -> list[Any]:
    """The loaded modules of the package (its ``__init__`` first)."""
    return [mod for name, mod in list(sys.modules.items())
            if mod is not None and (name == _PACKAGE or name.startswith(_PACKAGE + "."))]


def _build() -> dict[str, Any]:
    """Import numba and wrap every kernel (``njit(cache=True)``); nothing is compiled yet.

    Each dispatcher compiles a copy of the plain function whose globals (a copy of its
    module's) name the other dispatchers (numba resolves a kernel's callees when it
    compiles it), so the compiled kernels never depend on what the modules' names are
    bound to. The copy has the same code, file, name and line, so numba's on-disk cache
    (keyed by them and the source file's stamp) is the one the decorated functions used.
    The physics is compiled from its own module (:mod:`creds.kernels.physics`).
    """
    if _JIT:
        return _JIT
    import types

    from numba import njit

    built: dict[str, Any] = {}
    scopes: dict[str, dict[str, Any]] = {}
    for name, fn in PLAIN.items():
        if not fn.__module__.startswith(_PACKAGE + "."):
            built[name] = njit(cache=True)(fn)
            continue
        scope = scopes.get(fn.__module__)
        if scope is None:
            scope = scopes[fn.__module__] = dict(sys.modules[fn.__module__].__dict__)
        copy = types.FunctionType(fn.__code__, scope, fn.__name__, fn.__defaults__,
                                  fn.__closure__)
        copy.__qualname__ = fn.__qualname__
        copy.__doc__ = fn.__doc__
        copy.__module__ = fn.__module__
        copy.__annotations__ = fn.__annotations__
        built[name] = njit(cache=True)(copy)
    for scope in scopes.values():
        for key, val in scope.items():
            if key in PLAIN and val is PLAIN[key]:
                scope[key] = built[key]
    _JIT.update(built)
    return _JIT


def _bind(kind: str) -> None:
    """Bind the kernels' names, in every module of the package, to the plain or compiled forms."""
    global _bound
    table = _build() if kind == "numba" else PLAIN
    for mod in _modules():
        names = vars(mod)
        for key, val in list(names.items()):
            if key in table and (val is PLAIN[key] or val is _JIT.get(key)):
                names[key] = table[key]
    _bound = kind
    if kind == "numba" and _wanted - _warmed:
        _load(*sorted(_wanted - _warmed))


def _load(*groups: str) -> None:
    _warmed.update(groups)
    warm.load(*groups)


def compiled(name: str) -> Any:
    """The compiled form of the kernel ``name`` (imports numba; binds nothing)."""
    return _build()[name]


def plain(name: str) -> Any:
    """The plain Python function of the kernel ``name``."""
    return PLAIN[name]


def active() -> str:
    """``"numba"`` when the kernels' names call the compiled kernels now, else ``"python"``."""
    return _bound


def current_mode() -> str:
    """The process's mode: ``"auto"``, ``"python"`` or ``"numba"`` (see :class:`mode`)."""
    return _mode


class mode:  # noqa: N801 - used like a function: kernels.mode("python")
    """Set the process's kernel mode; as a context manager, restore the previous one on exit.

    * ``"auto"`` (the default, or :data:`MODE_ENV`): plain Python until the planning
      calls' UAV-fire pairs reach :data:`PYTHON_WORK` (:func:`prepare`) or a compiled
      group is asked for (:func:`warm_up`); from then on, the compiled kernels;
    * ``"python"``: the plain Python functions, numba never imported (slow on large
      instances; the same results bit for bit: the kernels do only IEEE arithmetic and
      the C library's ``log1p``/``exp``/``sqrt``, which CPython's :mod:`math` calls too);
    * ``"numba"``: the compiled kernels now (numba imported, the kernels loaded from its
      cache or compiled).
    """

    def __init__(self, name: str) -> None:
        if name not in MODES:
            raise ValueError(f"unknown kernel mode {name!r}; choose one of {', '.join(MODES)}")
        self._previous = (_mode, _bound)
        _set_mode(name)

    def __enter__(self) -> mode:
        return self

    def __exit__(self, *exc: object) -> None:
        global _mode
        prev_mode, prev_bound = self._previous
        _mode = prev_mode
        if prev_bound != _bound:
            _bind(prev_bound)


def _set_mode(name: str) -> None:
    global _mode
    _mode = name
    if name == "numba":
        _bind("numba")
    elif name == "python":
        _bind("python")


def prepare(work: int, *, count: bool = False) -> str:
    """Choose the kernels for a planning call of ``work`` UAV-fire pairs; return which.

    In ``auto`` mode, numba and the kernels are loaded (once per process; every later
    call uses them) when the pairs planned so far plus ``work`` reach
    :data:`PYTHON_WORK`; below that the plain Python functions run. ``count``: the
    call is made now (:func:`creds.costs.build_problem`); without it only the choice is
    made, as :func:`creds.planner.plan_creds` does before its clock starts.
    """
    global _work_done
    if _mode == "auto" and _bound == "python" and _work_done + work >= PYTHON_WORK:
        _bind("numba")
    if count:
        _work_done += work
    return _bound


def warm_up(*groups: str) -> None:
    """Load (or, the first time on a machine, compile) kernels, with the types their callers use.

    Loading one kernel from numba's cache costs some 10 ms, so each module
    asks only for what it calls, at its import, and no call it makes pays for
    it: ``planner`` (:mod:`creds.planner`: the schedules and the iterations,
    which hold the bundle phase, the consensus rounds and the release),
    ``greedy`` (:mod:`creds.greedy`), ``consensus`` and ``cbba`` (the rounds,
    the path times and the gains, :mod:`creds.cbba`) and ``mission`` (motion,
    sensing and the OMS steps, :mod:`creds.mission`). ``costs`` (the kernels
    of :func:`creds.costs.schedule` and :func:`creds.costs.insertion_costs`
    on their own) is asked for by no module: their first call loads them. No
    argument: every group.

    While the plain Python kernels are bound (``auto`` mode before any large call,
    or ``python`` mode) the groups are remembered and loaded when numba is
    (:func:`prepare`); in ``auto`` mode a group of :data:`COMPILED_GROUPS` loads
    numba now.
    """
    want = set(groups or GROUPS)
    unknown = want - set(GROUPS)
    if unknown:
        raise ValueError(f"unknown kernel groups {sorted(unknown)}; choose from {GROUPS}")
    _wanted.update(want)
    if _bound == "python":
        if _mode == "auto" and want & COMPILED_GROUPS:
            _bind("numba")  # loads every group asked for so far
        return
    _load(*sorted(want))


def start() -> None:
    """Set the process's initial mode from :data:`MODE_ENV` (once every kernel is registered).

    Raises
    ------
    ValueError
        If the variable names no mode of :data:`MODES`.
    """
    name = os.environ.get(MODE_ENV, "auto").strip().lower() or "auto"
    if name not in MODES:
        raise ValueError(f"{MODE_ENV}={name!r}: choose one of {', '.join(MODES)}")
    _set_mode(name)
