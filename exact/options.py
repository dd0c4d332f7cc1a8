"""The options of each exact backend: one frozen dataclass per backend, with the defaults.

``solve(instance, ..., **options)`` of a backend builds its dataclass from the
mapping (:meth:`BackendOptions.from_mapping`): the same names, defaults and
meanings that ``analysis/options.py`` declares for the command line (a test
compares them), an unknown name refused with a ``ValueError`` naming the
known ones. The network defaults are shared by ``milp`` and ``cpsat``: one
time-expanded network (:mod:`exact.time_network`) guides both cutoff loops
(:mod:`exact.driver`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar, TypeVar

import numpy as np

#: s per tick of the time-expanded network (exact.time_network).
NETWORK_RESOLUTION = 0.1
#: Largest network kept after pruning; beyond, it is rebuilt at 5, then 10 times the
#: resolution, and dropped if still too large. One value for ``milp`` and ``cpsat``.
NETWORK_MAX_ARCS = 150_000
#: First guessed cutoff: the network's Lagrangian bound plus this relative margin.
NETWORK_GUESS = 0.002
#: Guessed cutoffs of the middle and fine levels of a large network, relative to the bound
#: of the level before (exact.time_network.pruned_network).
NETWORK_MARGINS = (0.08, 0.03)

#: CP-SAT: s per tick of the model's times.
RESOLUTION = 0.01
#: CP-SAT: linearization_level (None: the solver's default).
LINEARIZATION: int | None = None

T = TypeVar("T", bound="BackendOptions")


def check_common_args(seed: int, options: Mapping[str, Any], known: Sequence[str], method: str) -> None:
    """Reject unknown options with a ``ValueError`` naming them, and a seed that is no integer."""
    bad = [k for k in options if k not in known]
    if bad:
        raise ValueError(f"{method} does not take option(s) {', '.join(bad)}; "
                         f"known: {', '.join(known) or 'none'}")
    if not isinstance(seed, (int, np.integer)):
        raise ValueError(f"seed must be an integer, got {seed!r}")


#: The exact pricings of ``routes``' branch-and-price (``RoutesOptions.pricing``).
PRICINGS = ("auto", "compiled", "vectorised")


@dataclass(frozen=True)
class BackendOptions:
    """Base of the backends' options: building from the ``**options`` mapping."""

    method: ClassVar[str] = ""

    @classmethod
    def names(cls) -> tuple[str, ...]:
        """The option names, in declaration order."""
        return tuple(f.name for f in dataclasses.fields(cls))

    @classmethod
    def from_mapping(cls: type[T], options: Mapping[str, Any], seed: int = 0) -> T:
        """The options of ``options`` (defaults for the others), converted and checked."""
        check_common_args(seed, options, cls.names(), cls.method)
        types = {f.name: f.default for f in dataclasses.fields(cls)}
        values = {k: _convert(types[k], v) for k, v in options.items()}
        out = cls(**values)
        out.check()
        return out

    def check(self) -> None:
        """Refuse values the backend cannot use (``ValueError``)."""


def _convert(default: Any, value: Any) -> Any:
    """``value`` in the type of the option's default (``None`` stays ``None``)."""
    if value is None:
        return None
    if isinstance(default, bool):
        return bool(value)
    if isinstance(default, int):
        return int(value)
    if isinstance(default, float):
        return float(value)
    if isinstance(default, tuple):
        return tuple(float(x) for x in value)
    return value


def _positive(name: str, value: float) -> None:
    if not (value > 0 and math.isfinite(value)):
        raise ValueError(f"{name} must be positive, got {value!r}")


@dataclass(frozen=True)
class NetworkOptions(BackendOptions):
    """The time-expanded network's options, shared by ``milp`` and ``cpsat``."""

    network: bool = True
    network_resolution: float = NETWORK_RESOLUTION
    network_max_arcs: int = NETWORK_MAX_ARCS
    network_guess: float = NETWORK_GUESS

    def check(self) -> None:
        _positive("network_resolution", self.network_resolution)
        if not self.network_guess > 0:
            raise ValueError("network_guess must be positive")


@dataclass(frozen=True)
class MilpOptions(NetworkOptions):
    """``milp``: cut rounds per phase, the routes warm start, the network, the MIP solver,
    the cutoff certificate and a start plan's file."""

    method: ClassVar[str] = "milp"
    max_rounds: int = 50
    warm_start: bool = False
    network_flow_arcs: int = 20_000
    solver: str = "HIGHS"
    cutoff: bool = False
    start: str | None = None

    @classmethod
    def from_mapping(cls, options: Mapping[str, Any], seed: int = 0) -> MilpOptions:
        """As :meth:`BackendOptions.from_mapping`; ``solver`` upper-cased and checked installed."""
        opts = {k: v for k, v in options.items() if not (k == "solver" and v is None)}
        if "solver" in opts:
            from .milp_solvers import check_solver

            opts["solver"] = check_solver(opts["solver"])
        return super().from_mapping(opts, seed)

    def check(self) -> None:
        if self.start is not None and not isinstance(self.start, str):
            raise ValueError(f"milp: start must be a path to a solution file, got {self.start!r}")
        super().check()


@dataclass(frozen=True)
class CpsatOptions(NetworkOptions):
    """``cpsat``: time resolution, tolerance, threads, rounds, warm start, the network, cutoff mode."""

    method: ClassVar[str] = "cpsat"
    resolution: float = RESOLUTION
    tolerance: float = 1e-3
    workers: int = 2
    max_rounds: int = 30
    warm_start: bool = False
    linearization_level: int | None = LINEARIZATION
    # the middle level for the incumbent itself (2 x the bound): the first level's bound,
    # at 30 x the resolution, is too far below the optimum to guess from at 5x25
    network_margins: tuple[float, float] = (1.0, NETWORK_MARGINS[1])
    network_memory: bool = True
    cutoff: bool = False

    def check(self) -> None:
        _positive("resolution", self.resolution)
        super().check()


@dataclass(frozen=True)
class RoutesOptions(BackendOptions):
    """``routes``: the label cap, the mode (enumerate, branch-and-price or auto) and its sizes."""

    method: ClassVar[str] = "routes"
    max_labels: int = 1_500_000
    force_cg: bool = False
    mode: str = "auto"
    max_columns: int = 400_000
    ng_size: int = 8
    count_only: bool = False
    beam: int = 0
    pricing: str = "auto"

    @classmethod
    def from_mapping(cls, options: Mapping[str, Any], seed: int = 0) -> RoutesOptions:
        """As :meth:`BackendOptions.from_mapping`; ``force_cg`` without ``mode`` means ``mode=cg``."""
        opts = dict(options)
        if "mode" not in opts and opts.get("force_cg"):
            opts["mode"] = "cg"
        if "mode" in opts:
            opts["mode"] = str(opts["mode"])
        return super().from_mapping(opts, seed)

    def check(self) -> None:
        if self.mode not in ("auto", "enumerate", "cg"):
            raise ValueError(f"routes: mode must be auto, enumerate or cg, got {self.mode!r}")
        if self.pricing not in PRICINGS:
            raise ValueError(f"routes: pricing must be {' or '.join(PRICINGS)}, got {self.pricing!r}")


@dataclass(frozen=True)
class EnumerateOptions(BackendOptions):
    """``enumerate``: the size guard."""

    method: ClassVar[str] = "enumerate"
    max_fires: int = 8


#: Each exact backend's options, by registry name.
OPTIONS: dict[str, type[BackendOptions]] = {
    "milp": MilpOptions, "cpsat": CpsatOptions, "routes": RoutesOptions,
    "enumerate": EnumerateOptions,
}
