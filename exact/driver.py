"""The shared driver of the lexicographic phases: count rounds and the network-guided cutoff loop.

**Count rounds** (:func:`count_rounds`). A model that bounds the count is
solved in rounds: each solve lowers the count bound and offers its routes; the
phase ends when the incumbent attains the bound, when a solve is not proven
(the budget), or when the model cannot be refined (its relaxation no longer
improves: *stalled*).

**Network-guided cutoff** (:class:`NetworkGuide`). For an additive figure
(``area``, ``sum_start``) the time-expanded network of
:mod:`exact.time_network` is built for every plan within the incumbent, coarser
(5, then 10 times the resolution) when it is too large, and gives a
Lagrangian bound ``L``; a *guessed* cutoff ``c = min(incumbent, held, L + g
max(|L|, 1))`` (``held``: the cutoff the network holds its plans within, ``g``
the guess) restricts the backend's model to what every plan within ``c``
satisfies. If nothing lies within ``c``, every plan's figure exceeds it (a
proven bound, :meth:`NetworkGuide.nothing_within`): the guess is doubled and,
when ``c`` reached the network's own guessed cutoff, the margins are doubled
and the network rebuilt. When ``c`` is the incumbent's figure, nothing within
it proves the incumbent optimal. ``milp`` and ``cpsat`` both run this loop with
their own model under the cutoff.
"""

from __future__ import annotations

import enum
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from .backend import Search
from .incumbent import Routes
from .options import NetworkOptions
from .time_network import TimeNetwork, lagrangian_prune, pruned_network


class Phase(enum.Enum):
    """The two phases of the lexicographic objective."""

    COUNT = 1  #: the most fires
    FIGURE = 2  #: the least figure at the count


@dataclass(frozen=True)
class Solve:
    """What one solve of a phase's model gave (figure phase; the count phase: :class:`CountSolve`).

    Attributes
    ----------
    status
        The solver's status name.
    routes
        Its plan's local routes (``None``: no solution).
    proven
        Whether the solve finished (optimal for its model).
    bound
        Its proven bound on the model's objective, in the model's units.
    starts
        The model's start times, for refining (backend-specific).
    """

    status: str
    routes: Routes | None
    proven: bool
    bound: float
    starts: Any = None


@dataclass(frozen=True)
class CountSolve:
    """What one solve of a count model gave.

    Attributes
    ----------
    count_ub
        Proven upper bound on the free fires any plan mitigates (``None``: none).
    routes
        Its plan's local routes (``None``: no solution).
    proven
        Whether the solve finished (optimal for its model).
    starts
        The model's start times, for refining (backend-specific).
    """

    count_ub: int | None
    routes: Routes | None
    proven: bool
    starts: Any = None


def count_rounds(search: Search, solve: Callable[[float], CountSolve],
                 refine: Callable[[CountSolve], bool], reserve: Callable[[], float],
                 max_rounds: int) -> None:
    """Solve the count model in rounds (module docstring); ``solve(seconds)``, ``refine(result)``."""
    prep, budget = search.prep, search.budget
    rounds = search.info.setdefault("rounds", [0, 0])
    for _ in range(0 if search.count_proven else max_rounds):
        if budget.expired(reserve()):
            search.timed_out = True
            break
        rounds[0] += 1
        r = solve(budget.remaining() - reserve())
        if r.count_ub is not None:
            search.count_ub = min(search.count_ub, prep.base_count + r.count_ub)
        search.inc.offer(r.routes)
        if search.count_closed():
            break
        if r.routes is None or not r.proven:
            search.timed_out = True
            break
        if not refine(r):
            search.stalled = True
            break


class NetworkGuide:
    """The network-guided cutoffs of a figure phase (module docstring).

    Parameters
    ----------
    search
        The solve.
    options
        The network options (resolution, arc cap, first guess).
    margins
        The guessed cutoffs of the finer levels of a large network.
    stop_reserve
        No coarser network is tried once the budget has less than this left.
    build_share
        The share of the time left a build may take.
    """

    def __init__(self, search: Search, options: NetworkOptions, margins: tuple[float, float],
                 stop_reserve: float, build_share: float = 0.5):
        self.search = search
        self.resolution = float(options.network_resolution)
        self.max_arcs = int(options.network_max_arcs)
        self.guess = float(options.network_guess)
        self.margins = margins
        self.stop_reserve = stop_reserve
        self.build_share = build_share
        #: fire-remembering walks (exact.network_memory), for a backend whose options ask for them
        self.memory = bool(getattr(options, "network_memory", False))
        self.cache: dict[float, dict[str, TimeNetwork]] = {}  # coarse levels, kept across rebuilds
        #: the network of every plan within the incumbent (or the cutoff it holds), or None
        self.net: TimeNetwork | None = None

    @property
    def info(self) -> dict[str, Any]:
        """``info["network"]`` of the solve."""
        return self.search.info.setdefault("network", {})

    def build(self, cutoff: float | None = None) -> TimeNetwork | None:
        """The network for the plans within the incumbent (``None``: too large, slow or cyclic).

        ``cutoff`` (free part, at most the incumbent's): the plans within it
        instead, built for it at every level (no guessed cutoffs).
        """
        s = self.search
        t = time.perf_counter()
        incumbent = s.inc.figure - s.prep.offset
        got = None
        for res in (self.resolution, 5.0 * self.resolution, 10.0 * self.resolution):
            got = pruned_network(s.prep, res, incumbent if cutoff is None else cutoff, s.k_goal,
                                 self.max_arcs, time_limit=s.budget.remaining() * self.build_share,
                                 margins=None if cutoff is not None else self.margins,
                                 cache=self.cache.setdefault(res, {}), memory=self.memory)
            if got is not None or s.budget.expired(self.stop_reserve):
                break
        if got is None or got.lagrangian_bound is None:
            s.info["network"] = {"used": False, "resolution_s": self.resolution,
                                 "reason": "too large, too slow or not acyclic"}
            self.net = None
            for level in self.cache.values():  # a bounded coarse level still bounds every plan
                c = level.get("coarse")
                if c is not None and c.lagrangian_bound is not None and c.cutoff is not None:
                    s.raise_lb(s.prep.offset + min(c.lagrangian_bound, c.cutoff))
        else:
            s.info["network"] = {
                "used": True, "resolution_s": got.resolution, "arcs_built": got.built_arcs,
                "arcs_kept": got.n_arcs, "lagrangian_bound": s.prep.offset + got.lagrangian_bound,
                "holds_within": s.prep.offset + self.held(incumbent, got),
                "builds": self.info.get("builds", 0) + 1}
            self.net = got
        s.info.setdefault("time_s", {})
        s.info["time_s"]["network"] = s.info["time_s"].get("network", 0.0) + time.perf_counter() - t
        return self.net

    @staticmethod
    def held(incumbent: float, net: TimeNetwork) -> float:
        """The cutoff within which ``net`` holds every plan."""
        return incumbent if net.cutoff is None else net.cutoff

    def bound(self) -> float:
        """The proven bound the network gives on every plan (offset included)."""
        assert self.net is not None and self.net.lagrangian_bound is not None
        incumbent = self.search.inc.figure - self.search.prep.offset
        return self.search.prep.offset + min(self.net.lagrangian_bound,
                                             self.held(incumbent, self.net))

    def cutoff(self) -> float:
        """The guessed cutoff ``min(incumbent, held, L + g max(|L|, 1))`` (free part)."""
        assert self.net is not None and self.net.lagrangian_bound is not None
        incumbent = self.search.inc.figure - self.search.prep.offset
        L = self.net.lagrangian_bound
        return min(incumbent, self.held(incumbent, self.net), L + self.guess * max(abs(L), 1.0))

    def prune(self, cut: float) -> TimeNetwork:
        """The network pruned to the plans within ``cut``."""
        assert self.net is not None
        return lagrangian_prune(self.net, self.search.prep, cut, self.search.k_goal)

    def nothing_within(self, cut: float, incumbent: float | None = None,
                       settle: bool = True) -> bool:
        """Record that no plan lies within ``cut``; whether that proves the incumbent optimal.

        Every plan's figure exceeds ``cut`` (a proven bound). At the incumbent
        that proves it optimal (with ``settle`` the bound is then the
        incumbent's figure itself; ``incumbent``: the free part of the figure
        the cutoff was guessed under, default the current one). Below the incumbent, the guess is doubled,
        and the margins too when ``cut`` reached the network's own guessed
        cutoff (the network is then dropped, to be rebuilt by the caller).
        """
        s = self.search
        if incumbent is None:
            incumbent = s.inc.figure - s.prep.offset
        s.raise_lb(s.prep.offset + cut)
        if cut >= incumbent:
            if settle:
                s.fig_lb = s.inc.figure
            s.fig_proven = True
            return True
        if self.net is not None and self.net.cutoff is not None and cut >= self.net.cutoff:
            self.margins = (2.0 * self.margins[0], 2.0 * self.margins[1])
            self.net = None
        self.guess *= 2.0
        return False
