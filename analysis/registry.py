"""Registry of solution methods, by name, with plug-ins through entry points.

This is where the heuristic planners of :mod:`creds` and the exact solvers of
:mod:`exact` are joined: the only layer above both (``analysis``).

Every method is a function with the signature::

    solve(instance, *, objective="area", time_limit=None, seed=0,
          state=None, observed=None, **options) -> instances.Result

``state`` is an optional :class:`instances.MissionState` (plan from mid-mission),
``observed`` an optional ``(m, n)`` boolean mask of the fires each UAV knows
(partial observability; ``x_ij = 0`` where False). Methods that cannot honour
an argument raise ``ValueError`` saying so.

Methods are registered through the entry-point group ``creds_toolkit.methods``
(:data:`GROUP`): the toolkit declares its own methods there in its
``pyproject.toml``, and any installed package can add its own the same way::

    [project.entry-points."creds_toolkit.methods"]
    mymethod = "mypackage.solver:solve"

The entry point names either a solve function (its ``kind`` attribute, if set,
says ``"heuristic"`` or ``"exact"``; its ``description`` attribute or the first
line of its docstring describes it) or a :class:`MethodSpec` (which imports its
target only when the method is used). :func:`register` adds a method in the
running process (notebooks, tests). The entry-point name is the method name; a
plug-in cannot replace a built-in method (it is listed as unavailable, with the
reason, by :func:`problem`).

:func:`get` returns the method ready to call. For an ``exact`` method it is
wrapped (see :mod:`analysis.runner`): the heuristics of :data:`START_HEURISTICS`
run first and their plans are handed to the backend as
``start_plans``, and the backend runs under a watchdog that returns within the
time limit plus ``max(1 s, 5 %)``. An exact method whose solve function takes
the keywords ``start_plans`` (a list of :class:`instances.Plan`),
``on_incumbent`` (called with each better plan) and ``on_bound`` (called with
each bound proven on the way), as every built-in one does, says so with
:func:`exact.progress.reports_progress`; it then gets them, and the watchdog
keeps its last incumbent and bound. Any other exact method is called without
them (its plan is still never returned when a start plan is better).
"""

from __future__ import annotations

import importlib
import inspect
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # importing the registry stays cheap (creds --help lists method names)
    from instances import Result

#: The entry-point group through which methods are registered.
GROUP = "creds_toolkit.methods"

#: The distribution that ships the built-in methods.
DIST = "creds-toolkit"

KINDS = ("heuristic", "exact")


@dataclass(frozen=True)
class MethodSpec:
    """A registered method.

    Parameters
    ----------
    name
        Method name (what ``--method`` takes).
    target
        ``"module:function"`` (imported when the method is first used) or the
        solve function itself.
    kind
        ``"heuristic"`` or ``"exact"`` (exact methods get the heuristics' plans
        as ``start_plans`` and the ``on_incumbent``/``on_bound`` callbacks, and
        run under the watchdog).
    description
        One line for ``creds methods``.
    origin
        Where it came from: ``"built-in"``, an entry point's distribution, or
        ``"register()"``.
    """

    name: str
    target: str | Callable[..., Result]
    kind: str = "heuristic"
    description: str = ""
    origin: str = "built-in"


# The built-in methods. pyproject.toml declares each one in the entry-point
# group (``edf = "analysis.registry:EDF"``); this list is also the fallback when
# the toolkit runs from a source tree that was never installed.
EDF = MethodSpec("edf", "creds.edf:solve", "heuristic",
                 "earliest-deadline-first: each fire, by deadline, to the UAV that starts it first")
CREDS = MethodSpec("creds", "creds.planner:solve_creds", "heuristic",
                   "CREDS: REDS auction with the DPMC cost and conflict-aware consensus (the paper)")
BASELINE = MethodSpec("baseline", "creds.planner:solve_baseline", "heuristic",
                      "the paper's baseline: REDS + consensus with the sum-of-execution-times cost")
GREEDY = MethodSpec("greedy", "creds.greedy:solve", "heuristic",
                    "centralized sequential greedy insertion over all UAVs with the DPMC cost")
EXCHANGE = MethodSpec("creds-exchange", "creds.exchange:solve", "heuristic",
                      "CREDS, then decentralized pairwise moves/swaps/re-orders between linked UAVs")
CBBA = MethodSpec("cbba", "creds.cbba:solve", "heuristic",
                  "CBBA (bundles + timestamped consensus) with a time-discounted reward, the field's peer")
MILP = MethodSpec("milp", "exact.milp:solve", "exact",
                  "arc-flow MILP (cvxpy + HiGHS) with tangent cuts on the quench time")
CPSAT = MethodSpec("cpsat", "exact.cpsat:solve", "exact",
                   "OR-Tools CP-SAT with one circuit per UAV and tangent envelopes")
ROUTES = MethodSpec("routes", "exact.routes:solve", "exact",
                    "route enumeration + set packing; branch-and-price beyond 16 fires")
ENUMERATE = MethodSpec("enumerate", "exact.enumeration:solve", "exact",
                       "brute force over assignments and orders (at most 8 fires)")

BUILTINS: tuple[MethodSpec, ...] = (EDF, CREDS, BASELINE, GREEDY, EXCHANGE, CBBA, MILP, CPSAT,
                                    ROUTES, ENUMERATE)

#: Heuristics whose plans start every exact method (those registered here): every built-in
#: heuristic, so that an exact method's plan is never lexicographically worse than any of
#: theirs. The cheap ones first (milliseconds even at 500 fires, no compiled kernels), then
#: the strongest, then the rest (:func:`analysis.runner.start_plans`).
START_HEURISTICS = ("greedy", "edf", "creds-exchange", "creds", "baseline", "cbba")

_specs: dict[str, MethodSpec] | None = None
_problems: dict[str, str] = {}
_extra: dict[str, MethodSpec] = {}
_loaded: dict[str, Callable[..., Result]] = {}


def _spec_from_object(name: str, obj: Any, origin: str) -> MethodSpec:
    if isinstance(obj, MethodSpec):
        return MethodSpec(name, obj.target, obj.kind, obj.description, origin)
    if callable(obj):
        doc = (inspect.getdoc(obj) or "").strip().splitlines()
        desc = str(getattr(obj, "description", "") or (doc[0] if doc else ""))
        return MethodSpec(name, obj, str(getattr(obj, "kind", "heuristic")), desc, origin)
    raise TypeError(f"entry point {name!r} is neither a MethodSpec nor a callable "
                    f"(got {type(obj).__name__})")


def _check_kind(spec: MethodSpec) -> None:
    if spec.kind not in KINDS:
        raise ValueError(f"method {spec.name!r}: kind must be one of {', '.join(KINDS)}, "
                         f"got {spec.kind!r}")


def _discover() -> dict[str, MethodSpec]:
    """Built-ins first (in their order), then plug-ins by name, then :func:`register` ones."""
    global _specs
    if _specs is not None:
        return _specs
    builtin = {s.name: s for s in BUILTINS}
    declared: dict[str, MethodSpec] = {}
    plugins: dict[str, MethodSpec] = {}
    for ep in sorted(_group_entry_points(), key=lambda e: e.name):
        dist = getattr(getattr(ep, "dist", None), "name", None) or "?"
        if _normalize(dist) == _normalize(DIST):
            try:
                obj = ep.load()
            except Exception:  # noqa: BLE001 - the code list below stands in
                continue
            declared[ep.name] = _spec_from_object(ep.name, obj, "built-in")
            continue
        if ep.name in builtin:
            _problems[ep.name] = (f"plug-in {ep.value!r} from {dist} ignored: "
                                  f"{ep.name!r} is a built-in method")
            continue
        try:
            sp = _spec_from_object(ep.name, ep.load(), dist)
            _check_kind(sp)
        except Exception as exc:  # noqa: BLE001 - a broken plug-in must not break the CLI
            _problems[ep.name] = (f"plug-in {ep.value!r} from {dist} failed to load: "
                                  f"{type(exc).__name__}: {' '.join(str(exc).split())}")
            sp = MethodSpec(ep.name, ep.value, "heuristic", "(failed to load)", dist)
        plugins[ep.name] = sp
    # the toolkit's own entry points, in the built-in order; the code list when the
    # toolkit runs from a source tree whose metadata does not declare them
    specs: dict[str, MethodSpec] = {}
    for b in BUILTINS:
        specs[b.name] = declared.pop(b.name, b)
    specs.update(declared)
    specs.update(plugins)
    specs.update(_extra)
    _specs = specs
    return specs


class _Dist:
    """The distribution of a :class:`_EntryPoint`: its ``Name`` (``METADATA``)."""

    def __init__(self, folder: str) -> None:
        self._folder = folder
        self._name: str | None = None

    @property
    def name(self) -> str | None:
        if self._name is None:
            import os

            for meta in ("METADATA", "PKG-INFO"):  # the first header lines hold the name
                try:
                    with open(os.path.join(self._folder, meta), encoding="utf-8") as fh:
                        for line in fh:
                            if not line.strip():
                                break
                            key, sep, val = line.partition(":")
                            if sep and key.strip().lower() == "name":
                                self._name = val.strip()
                                return self._name
                except OSError:
                    continue
        return self._name


@dataclass(frozen=True)
class _EntryPoint:
    """What :func:`_discover` uses of an ``importlib.metadata.EntryPoint``."""

    name: str
    value: str
    dist: _Dist

    def load(self) -> Any:
        """The named object, as ``importlib.metadata.EntryPoint.load`` finds it."""
        import functools
        import re

        match = re.match(r"(?P<module>[\w.]+)\s*(:\s*(?P<attr>[\w.]+)\s*)?"
                         r"((?P<extras>\[.*\])\s*)?$", self.value)
        if match is None:
            raise ValueError(f"malformed entry point value {self.value!r}")
        module = importlib.import_module(match.group("module"))
        attrs = filter(None, (match.group("attr") or "").split("."))
        return functools.reduce(getattr, attrs, module)


def _normalize(name: str) -> str:
    """A distribution name as ``importlib.metadata`` compares them (PEP 503, ``_``)."""
    import re

    return re.sub(r"[-_.]+", "-", name).lower().replace("-", "_")


def _group_entry_points() -> list[Any]:
    """The entry points of :data:`GROUP` of the distributions on ``sys.path``.

    What ``importlib.metadata.entry_points(group=GROUP)`` returns (the first
    distribution of each name in path order; each one's entry points in file
    order), read straight from the ``*.dist-info``/``*.egg-info`` folders: that
    module's import and its reading of every distribution's ``METADATA`` cost
    some 0.1 s of every ``creds`` command (whose help lists the method names).
    Where ``sys.path`` holds something other than folders (a zip, an egg) or a
    finder on ``sys.meta_path`` other than the standard one lists
    distributions, ``importlib.metadata`` is asked instead.
    """
    import os
    import sys
    from importlib.machinery import PathFinder

    def fallback() -> list[Any]:
        from importlib.metadata import entry_points

        return list(entry_points(group=GROUP))

    for finder in sys.meta_path:
        if (getattr(finder, "find_distributions", None) is not None
                and finder is not PathFinder):
            return fallback()
    seen: set[str] = set()
    out: list[Any] = []
    for entry in sys.path:
        root = entry or "."
        try:
            children = os.listdir(root)
        except OSError:
            if os.path.exists(root):
                return fallback()  # a zip or another file on the path
            continue
        for child in children:
            low = child.lower()
            if low.endswith(".egg"):
                return fallback()
            stem, ext = os.path.splitext(child)
            if ext.lower() not in (".dist-info", ".egg-info"):
                continue
            key = _normalize(stem.partition("-")[0])
            if key in seen:
                continue
            seen.add(key)
            folder = os.path.join(root, child)
            try:
                with open(os.path.join(folder, "entry_points.txt"), encoding="utf-8") as fh:
                    text = fh.read()
            except OSError:
                continue
            if GROUP not in text:
                continue
            dist = _Dist(folder)
            section = None
            for raw in text.splitlines():
                line = raw.strip()
                if not line or line.startswith("#"):
                    continue
                if line.startswith("[") and line.endswith("]"):
                    section = line.strip("[]")
                    continue
                if section == GROUP:
                    name, _, value = line.partition("=")
                    out.append(_EntryPoint(name.strip(), value.strip(), dist))
    return out


def refresh() -> None:
    """Forget the discovered entry points (after installing a plug-in in this process)."""
    global _specs
    _specs = None
    _problems.clear()
    _loaded.clear()


def register(name: str, method: Callable[..., Result] | str | MethodSpec, *,
             kind: str | None = None, description: str | None = None) -> MethodSpec:
    """Register a method in this process (the entry point does it for installed packages).

    Parameters
    ----------
    name
        The method name; it may not be a built-in one.
    method
        The solve function, a ``"module:function"`` target, or a :class:`MethodSpec`.
    kind, description
        Override the function's ``kind``/``description`` attributes.

    Returns
    -------
    MethodSpec
        What was registered.

    Raises
    ------
    ValueError
        A built-in name, or an unknown kind.
    """
    if name in {s.name for s in BUILTINS}:
        raise ValueError(f"{name!r} is a built-in method and cannot be replaced")
    if isinstance(method, str):
        spec = MethodSpec(name, method, kind or "heuristic", description or "", "register()")
    else:
        base = _spec_from_object(name, method, "register()")
        spec = MethodSpec(name, base.target, kind or base.kind,
                          base.description if description is None else description, "register()")
    _check_kind(spec)
    _extra[name] = spec
    _problems.pop(name, None)
    _loaded.pop(name, None)
    if _specs is not None:
        _specs[name] = spec
    return spec


def unregister(name: str) -> None:
    """Remove a method added by :func:`register` (no effect on other methods)."""
    if name in _extra:
        del _extra[name]
        _loaded.pop(name, None)
        if _specs is not None:
            _specs.pop(name, None)


def methods() -> dict[str, MethodSpec]:
    """Every registered method by name (built-ins first)."""
    return dict(_discover())


def names(kind: str | None = None) -> list[str]:
    """Registered method names, optionally of one kind (``heuristic``/``exact``)."""
    return [s.name for s in _discover().values() if kind is None or s.kind == kind]


def spec(name: str) -> MethodSpec:
    """The :class:`MethodSpec` of ``name`` (``KeyError`` naming the known ones)."""
    specs = _discover()
    if name not in specs:
        raise KeyError(f"unknown method {name!r}; choose one of {', '.join(specs)}")
    return specs[name]


def kind(name: str) -> str | None:
    """``"heuristic"``/``"exact"`` for a registered method, ``None`` for an unknown one."""
    s = _discover().get(name)
    return None if s is None else s.kind


def problem(name: str) -> str | None:
    """Why a registered plug-in is unavailable or ignored, if it is."""
    _discover()
    return _problems.get(name)


def available(name: str) -> bool:
    """Whether the method can be imported and used here."""
    try:
        get(name)
    except (KeyError, ImportError):
        return False
    return True


def _import_target(name: str, target: str) -> Callable[..., Result]:
    module, _, func = target.partition(":")
    try:
        mod = importlib.import_module(module)
    except ModuleNotFoundError as exc:
        if exc.name and module.startswith(exc.name):
            raise ImportError(f"method {name!r} is not available ({module} cannot be imported)") from None
        raise
    try:
        return getattr(mod, func)  # type: ignore[no-any-return]
    except AttributeError:
        raise ImportError(f"method {name!r} is not available ({module}.{func} missing)") from None


def backend(name: str) -> Callable[..., Result]:
    """The method's own solve function, without the exact-method wrapper.

    Raises
    ------
    KeyError
        Unknown name (the message lists the known ones).
    ImportError
        The method is registered but cannot be imported here.
    """
    s = spec(name)
    if name in _problems and s.origin != "built-in":
        raise ImportError(f"method {name!r} is not available: {_problems[name]}")
    if callable(s.target):
        return s.target
    return _import_target(name, s.target)


def get(name: str) -> Callable[..., Result]:
    """The solve function of method ``name``, ready to call.

    The returned function is named after the method (``__name__``; the
    registered function is its ``__wrapped__``). Heuristics are called as they
    are registered. Exact methods come wrapped by
    :func:`analysis.runner.exact_method`: started from the heuristics' plans
    and run under the time-limit watchdog.

    Raises
    ------
    KeyError
        Unknown name (the message lists the known ones).
    ImportError
        The method is registered but cannot be imported here.
    """
    if name in _loaded:
        return _loaded[name]
    fn = backend(name)
    if spec(name).kind == "exact":
        from .runner import exact_method

        fn = exact_method(name, fn)
    else:
        fn = _named(name, fn)
    _loaded[name] = fn
    return fn


def _named(name: str, fn: Callable[..., Result]) -> Callable[..., Result]:
    def method(instance: Any, /, **kwargs: Any) -> Result:
        import logging

        log = logging.getLogger(f"analysis.methods.{name}")
        if log.isEnabledFor(logging.INFO):
            log.info("%s: planning %d UAVs x %d fires", name, instance.n_uavs, instance.n_fires)
        res = fn(instance, **kwargs)
        if log.isEnabledFor(logging.INFO):
            log_progress(log, name, res)
        return res

    method.__name__ = method.__qualname__ = name
    method.__doc__ = fn.__doc__
    method.__wrapped__ = fn  # type: ignore[attr-defined]
    return method


def log_progress(log: Any, name: str, res: Result) -> None:
    """Log a heuristic's run: one line per consensus iteration (from ``info["stats"]``, when
    the planner records them) and one line for the result (``--log``)."""
    stats = res.info.get("stats") if isinstance(res.info, dict) else None
    if isinstance(stats, dict):
        added = list(stats.get("added", []))
        conflicts = list(stats.get("conflicts", []))
        for k in range(max(len(added), len(conflicts))):
            a = added[k] if k < len(added) else "-"
            c = conflicts[k] if k < len(conflicts) else "-"
            log.info("%s: iteration %d: %s tasks added, %s conflicts", name, k + 1, a, c)
    extra = ""
    if "iterations" in res.info:
        extra = (f", {res.info['iterations']} iterations, converged "
                 f"{bool(res.info.get('converged'))}")
    log.info("%s: %s, %s fires planned%s, %.3f s", name, res.status,
             res.figures.get("mitigated"), extra, res.runtime_s)


def __getattr__(attr: str) -> Any:
    # ``METHODS``: every registered method by name, as :func:`methods` gives it
    if attr == "METHODS":
        return _discover()
    raise AttributeError(f"module {__name__!r} has no attribute {attr!r}")
