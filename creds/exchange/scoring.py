"""Route scoring: the kernel arrays of a planning call, and each route's cached move tables.

:class:`Scorer` holds the arrays the exchange's kernels read
(:mod:`creds.exchange.kernels`, :mod:`creds.exchange.pair_dp`), built from
the public fields of :class:`creds.costs.Problem` and
:class:`creds.costs.AgentView`, and the figure that scores the moves: the
objective's own figure where it is a sum of per-fire terms along a path, the
area for the makespan (:func:`scored_by`). :func:`tables` computes each
route's :class:`Route`: its figure, removal savings, insertion tables and
best re-order, from which every single-fire move is scored
(:mod:`creds.exchange.moves`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from instances import objectives, physics
from instances.objectives import Objective

from ..costs import AgentView, Problem
from . import kernels
from .jit import load

#: The objectives the exchange supports (any other is refused by :func:`scored_by`).
SUPPORTED = (objectives.AREA.name, objectives.SUM_START.name, objectives.MAKESPAN.name)
#: Largest route length for which a UAV also tries every 2-opt segment reversal.
TWO_OPT_MAX = 12


def scored_by(objective: str | Objective) -> Objective:
    """The objective whose per-fire term scores the moves for ``objective``.

    An additive objective of :data:`SUPPORTED` scores itself (a path's figure
    is the sum of its fires' terms); the makespan, a maximum over the routes,
    is improved through the area (and the result checked with the makespan:
    :func:`creds.exchange.planner.solve`). Any other objective raises
    :func:`instances.objectives.unsupported`.
    """
    obj = objectives.get(objective)
    if obj.name not in SUPPORTED:
        raise objectives.unsupported("creds-exchange", obj)
    return obj if obj.additive else objectives.AREA


@dataclass
class Route:
    """One UAV's plannable path with its cached move tables."""

    path: list[int]
    figure: float
    rem: npt.NDArray[np.float64]  # rem[p]: figure saved by removing path[p]
    ins: npt.NDArray[np.float64]  # (n,) marginal cost of inserting each fire (inf if not allowed)
    eta: npt.NDArray[np.int64]  # (n,) its best position
    ins_minus: npt.NDArray[np.float64]  # (L, n): the same into path without path[p]
    eta_minus: npt.NDArray[np.int64]
    rev: tuple[float, list[int]]  # best 2-opt / or-opt re-order of the path: (gain, new path)
    arr: npt.NDArray[np.int64]  # the path as an array (for the kernels)
    bef: npt.NDArray[np.float64]  # time free before each task (relative), and after the last
    accs: npt.NDArray[np.float64]  # figure of the tasks before each position (locked included)


class Scorer:
    """The kernel arrays of one planning call and the figure the moves are scored with.

    ``K`` holds, in the kernels' order: the fire-to-fire distances; per UAV
    and fire the distance from the UAV's origin, the deadline minus
    ``FEAS_TOL``, the critical radius, ``r_c / s`` and the quench rate; per
    fire the ignition, initial radius and spread rate; per UAV the speed.
    ``cand_mask[i, j]``: UAV ``i`` may take fire ``j``; ``t0``, ``base``:
    each UAV's origin time and the figure of its locked task; ``lo[i, j]``: a
    lower bound of fire ``j``'s term on UAV ``i``'s path (flown to first,
    from its origin; ``inf`` if ``i`` may not take ``j`` or cannot start it in
    time even so). ``area``: the moves are scored with the area at the start
    (else with the start time), per :func:`scored_by`. Building one loads
    the kernels if no plan did yet (:func:`creds.exchange.jit.load`).
    """

    def __init__(self, prob: Problem, objective: str | Objective) -> None:
        load()
        agents = prob.agents
        kp = prob.kp
        self.area = scored_by(objective) == objectives.AREA
        self.v = [a.speed for a in agents]
        self.t0 = [a.origin_time for a in agents]
        self.base = [float(a.base[0]) if len(a.base) else 0.0 for a in agents]
        self.t0_arr = np.array(self.t0, dtype=float)
        self.base_arr = np.array(self.base, dtype=float)
        q = np.array([a.quench_rate for a in agents], dtype=float)
        v = np.array(self.v, dtype=float)
        d0 = np.array([a.origin_dist for a in agents], dtype=float)
        dl = np.array([a.deadline for a in agents], dtype=float)
        ign = np.array(prob.ign, dtype=float)
        r0 = np.array(prob.r0, dtype=float)
        s = np.array(prob.s, dtype=float)
        self.K = (np.asarray(prob.dist, dtype=float), d0, dl, np.array(kp.crit, dtype=float),
                  np.array(kp.coef, dtype=float), np.repeat(q[:, None], prob.n_fires, axis=1),
                  ign, r0, s, v)
        self.cand_mask = np.zeros((len(agents), prob.n_fires), dtype=bool)
        for a in agents:
            self.cand_mask[a.i, a.candidates] = True
        with np.errstate(invalid="ignore"):
            ts = physics.start_times(self.t0_arr[:, None] + d0 / v[:, None], ign)
            r = physics.radius_at(r0, s, ign, ts)
            lo = np.pi * r * r if self.area else ts
        self.lo = np.where(self.cand_mask & physics.in_times(ts, dl), lo, np.inf)

    def figure(self, i: int, path: list[int]) -> float:
        """The figure of UAV ``i`` flying ``path`` (``inf`` if a task starts too late):
        :func:`creds.costs.schedule`'s cost, bit for bit, compiled."""
        return float(kernels.path_figure(self.K, i, float(self.t0[i]), -1, float(self.base[i]),
                                         np.array(path, dtype=np.int64), len(path), self.area))


def tables(ev: Scorer, agents: list[AgentView], paths: list[list[int]], n: int,
           reorder: bool) -> list[Route]:
    """Figure, removal savings, insertion tables and best re-order of the given UAVs' paths.

    One compiled pass per path (:func:`creds.exchange.kernels.move_tables`);
    the best re-order (2-opt reversal or or-opt) only with ``reorder``, for
    paths of 3 to :data:`TWO_OPT_MAX` tasks.
    """
    out: list[Route] = []
    for a, path in zip(agents, paths, strict=True):
        L = len(path)
        i = a.i
        ins = np.empty((L + 1, n))
        eta = np.empty((L + 1, n), dtype=np.int64)
        rem = np.empty(L)
        bef = np.empty(L + 1)
        accs = np.empty(L + 1)
        arr = np.array(path, dtype=np.int64)
        fig = float(kernels.move_tables(ev.K, ev.cand_mask, i, arr, float(ev.t0[i]),
                                        float(ev.base[i]), ev.area, ins, eta, rem, bef, accs))
        rt = Route(path=list(path), figure=fig, rem=rem, ins=ins[0], eta=eta[0],
                   ins_minus=ins[1:], eta_minus=eta[1:], rev=(0.0, []), arr=arr, bef=bef,
                   accs=accs)
        if reorder and 3 <= L <= TWO_OPT_MAX:
            rt.rev = _best_reorder(ev, i, rt)
        out.append(rt)
    return out


def _best_reorder(ev: Scorer, i: int, rt: Route) -> tuple[float, list[int]]:
    """Best 2-opt reversal or or-opt move (segment of 2 or 3 tasks elsewhere) of one path."""
    L = len(rt.path)
    out = np.empty(L, dtype=np.int64)
    g = float(kernels.reorder_gain(ev.K, i, rt.arr, L, rt.bef, rt.accs, ev.area, out))
    return (g, out.tolist()) if g > 0 else (0.0, [])
