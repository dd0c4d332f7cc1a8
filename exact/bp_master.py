"""Branch-and-price's restricted master LP over route columns (highspy, warm-started as columns arrive)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from .labelling import _route_cost
from .problem import Prepared
from .solvers import quiet

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class MasterLP:
    """The master LP's optimum (:meth:`Master.solve`): value, column values and duals as penalties.

    ``y`` (per fire, ``>= 0``) and ``sigma`` (the count row, ``>= 0``; 0 in
    the count phase) price a route; ``mu`` are the per-UAV convexity duals;
    ``x`` the real columns' values and ``artificial`` the artificial
    columns' total.
    """

    value: float
    y: FloatArray
    sigma: float
    mu: FloatArray
    x: FloatArray
    artificial: float


class Master:
    """Restricted master LP over route columns (highspy, warm-started as columns arrive).

    Rows: one per fire (``<= 1``), one per UAV (``<= 1``) and, in the figure
    phase, the count row ``sum |r| x_r >= k``. The objective is the route
    figure (figure phase) or ``-|r|`` (count phase).
    """

    def __init__(self, prep: Prepared, k_min: int | None):
        import highspy

        self.prep, self.k_min = prep, k_min
        self.count_phase = k_min is None
        with quiet():
            self.h = highspy.Highs()
        for key, val in (("output_flag", False), ("presolve", "off"), ("threads", 1),
                         ("primal_feasibility_tolerance", 1e-9), ("dual_feasibility_tolerance", 1e-9)):
            self.h.setOptionValue(key, val)
        nf, m = prep.nf, prep.m
        n_rows = nf + m + (0 if self.count_phase else 1)
        lo = np.full(n_rows, -highspy.kHighsInf)
        hi = np.ones(n_rows)
        if not self.count_phase:
            lo[-1], hi[-1] = float(k_min or 0), highspy.kHighsInf
        self.h.addRows(n_rows, lo, hi, 0, np.zeros(0, dtype=np.int32), np.zeros(0, dtype=np.int32),
                       np.zeros(0))
        self.cols: list[tuple[int, tuple[int, ...]]] = []
        self.cost: list[float] = []
        self.index: dict[tuple[int, tuple[int, ...]], int] = {}
        self.n_art = 0
        if not self.count_phase and (k_min or 0) > 0:
            # artificial column covering the count row at a prohibitive cost: the LP is
            # feasible at every node before the right columns are generated; the
            # Lagrangian bound is valid for any duals, so it is unaffected
            self.big = 1e3 * (1.0 + float(np.sum(prep.area(np.arange(nf), prep.deadline.max(axis=0)))
                                            if prep.objective == "area" else
                                            float(nf * prep.deadline.max(initial=1.0))))
            self.h.addCols(1, np.array([self.big]), np.zeros(1), np.array([highspy.kHighsInf]), 1,
                           np.array([0], dtype=np.int32), np.array([nf + m], dtype=np.int32),
                           np.array([float(k_min or 0)]))
            self.n_art = 1

    def integral_plan(self, x: npt.NDArray[np.float64] | None) -> list[list[int]] | None:
        """The plan of LP values ``x`` when they are integral (one route per UAV), else ``None``.

        The caller checks the plan (elementary routes, each fire once) before using it.
        """
        if x is None:
            return None
        pos = np.flatnonzero(x[: len(self.cols)] > 1e-9)
        if not len(pos) or np.any(np.abs(x[pos] - 1.0) > 1e-6):
            return None
        routes: list[list[int]] = [[] for _ in range(self.prep.m)]
        for n in pos.tolist():
            i, r = self.cols[n]
            if routes[i]:
                return None
            routes[i] = list(r)
        return routes

    def add(self, columns: list[tuple[int, tuple[int, ...]]],
            known: dict[tuple[int, tuple[int, ...]], float] | None = None) -> int:
        """Add the new columns (UAV, route); returns how many were new.

        ``known`` may give route costs already computed (by the pricing); they only
        shape the LP's duals, and every bound is recomputed from the duals.
        """
        new = [c for c in dict.fromkeys(columns) if c not in self.index]
        if not new:
            return 0
        nf = self.prep.nf
        costs: list[float] = []
        starts: list[int] = []
        idx: list[int] = []
        vals: list[float] = []
        for i, r in new:
            self.index[(i, r)] = len(self.cols)
            self.cols.append((i, r))
            if self.count_phase:
                c = -float(len(r))
            elif known is not None and (i, r) in known:
                c = known[(i, r)]
            else:
                c = _route_cost(self.prep, i, r)
            self.cost.append(c)
            costs.append(c)
            starts.append(len(idx))
            visits: dict[int, int] = {}
            for k in r:
                visits[k] = visits.get(k, 0) + 1
            for k, v in sorted(visits.items()):
                idx.append(k)
                vals.append(float(v))
            idx.append(nf + i)
            vals.append(1.0)
            if not self.count_phase:
                idx.append(nf + self.prep.m)
                vals.append(float(len(r)))
        n = len(new)
        self.h.addCols(n, np.array(costs), np.zeros(n), np.ones(n), len(idx),
                       np.array(starts, dtype=np.int32), np.array(idx, dtype=np.int32),
                       np.array(vals))
        return n

    def solve(self, time_limit: float) -> MasterLP | None:
        """Solve the LP; ``None`` unless optimal. Duals as penalties ``y >= 0``, ``sigma >= 0``."""
        import highspy

        self.h.setOptionValue("time_limit", max(0.05, float(time_limit)))
        self.h.run()
        if self.h.getModelStatus() != highspy.HighsModelStatus.kOptimal:
            return None
        sol = self.h.getSolution()
        dual = np.asarray(sol.row_dual)
        nf = self.prep.nf
        y = np.maximum(-dual[:nf], 0.0)
        sigma = 0.0 if self.count_phase else max(0.0, float(dual[-1]))
        x = np.asarray(sol.col_value)
        return MasterLP(value=float(self.h.getInfo().objective_function_value), y=y, sigma=sigma,
                        mu=dual[nf:nf + self.prep.m], x=x[self.n_art:],
                        artificial=float(x[: self.n_art].sum()))
