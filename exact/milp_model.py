"""The arc-flow model of ``milp``: its index maps, rows, tangent cuts and one solve (see :mod:`exact.milp`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import scipy.sparse as sp

from instances import physics

from .driver import Phase
from .incumbent import Routes
from .milp_solvers import DEFAULT_SOLVER, solve_mip
from .network_plans import PlanWindows
from .problem import DEADLINE_EPS, Prepared
from .solvers import MilpOutcome
from .time_network import TimeNetwork


@dataclass(frozen=True)
class Solved:
    """One solve of the model: the outcome, the routes, the start times, the count bound."""

    outcome: MilpOutcome
    routes: Routes | None
    starts: npt.NDArray[np.float64] | None
    count_ub: int | None


class Rows:
    """Accumulates sparse rows ``lo <= Ab xb + Ac xc <= hi``."""

    def __init__(self) -> None:
        self.rb: list[int] = []
        self.cb: list[int] = []
        self.vb: list[float] = []
        self.rc: list[int] = []
        self.cc: list[int] = []
        self.vc: list[float] = []
        self.hi: list[float] = []
        self.n = 0

    def add(self, b: dict[int, float], c: dict[int, float], hi: float) -> None:
        """Add ``sum b x_b + sum c x_c <= hi``."""
        for k, v in b.items():
            self.rb.append(self.n)
            self.cb.append(k)
            self.vb.append(v)
        for k, v in c.items():
            self.rc.append(self.n)
            self.cc.append(k)
            self.vc.append(v)
        self.hi.append(hi)
        self.n += 1

    def matrices(self, nb: int, nc: int) -> tuple[sp.csr_matrix, sp.csr_matrix, npt.NDArray[np.float64]]:
        Ab = sp.csr_matrix((self.vb, (self.rb, self.cb)), shape=(self.n, nb))
        Ac = sp.csr_matrix((self.vc, (self.rc, self.cc)), shape=(self.n, nc))
        return Ab, Ac, np.asarray(self.hi, dtype=float)


class Model:
    """The arc-flow model's index maps, static rows and the growing set of cuts."""

    def __init__(self, prep: Prepared, windows: PlanWindows | None = None,
                 net: TimeNetwork | None = None):
        self.prep = prep
        self.windows = windows
        self.net = net
        m, nf = prep.m, prep.nf
        # per pair the start window [lo, tmax]: from the deadlines, or tightened by the
        # windows of every plan within the cutoff (exact.time_network.plan_windows)
        lo: dict[tuple[int, int], float] = {}
        tmax: dict[tuple[int, int], float] = {}
        for i in range(m):
            for j in range(nf):
                if not prep.allowed[i, j]:
                    continue
                a, b = float(prep.earliest[i, j]), float(prep.deadline[i, j]) - DEADLINE_EPS
                if windows is not None:
                    if (i, j) not in windows.earliest:
                        continue  # no plan within the cutoff has UAV i serve fire j
                    a = max(a, windows.earliest[(i, j)])
                    b = min(b, self._latest_start(j, windows.max_cost[(i, j)]))
                if a <= b:
                    lo[(i, j)], tmax[(i, j)] = a, b
        self._cap_unbounded(lo, tmax)
        self.pairs = sorted(lo)
        self.lo = lo
        self.y = {p: k for k, p in enumerate(self.pairs)}
        nb = len(self.pairs)
        self.arcs: dict[tuple[int, int, int], int] = {}  # (i, a, b), a/b = -1 origin, -2 end
        for i in range(m):
            served = [j for j in range(nf) if (i, j) in lo]
            for b in served:
                if windows is None or (i, -1, b) in windows.arcs:
                    self.arcs[(i, -1, b)] = nb
                    nb += 1
                self.arcs[(i, b, -2)] = nb
                nb += 1
            for a in served:
                ca = lo[(i, a)] + float(prep.quench(i, a, lo[(i, a)]))
                for b in served:
                    if a == b or (windows is not None and (i, a, b) not in windows.arcs):
                        continue
                    if physics.start_time(float(ca + prep.travel[i, a, b]),
                                          float(prep.t0[b])) <= tmax[(i, b)]:
                        self.arcs[(i, a, b)] = nb
                        nb += 1
        self.nb = nb
        self.T = {p: k for k, p in enumerate(self.pairs)}
        self.Q = {p: len(self.pairs) + k for k, p in enumerate(self.pairs)}
        self.A = {j: 2 * len(self.pairs) + j for j in range(nf)}
        self.z = 2 * len(self.pairs) + nf
        self.zn = self.z + 1  # first network-arc flow column (continuous, in [0, 1])
        self.nc = self.zn + (net.n_arcs if net is not None else 0)
        self.tmax = tmax
        self.qmax = {p: float(prep.quench(p[0], p[1], self.tmax[p])) for p in self.pairs}
        self.static = self._static_rows()
        self.q_points: dict[tuple[int, int], list[float]] = {p: [] for p in self.pairs}
        self.a_points: dict[int, list[float]] = {j: [] for j in range(nf)}
        self.nogoods: list[list[int]] = []
        for p in self.pairs:
            t_lo, t_hi = self.lo[p], self.tmax[p]
            for f in (0.0, 0.1, 0.2, 0.35, 0.5, 0.65, 0.8, 0.9, 0.95, 0.99):
                self.add_q_point(p, t_lo + f * (t_hi - t_lo))
        for j in range(nf):
            ps = [p for p in self.pairs if p[1] == j]
            if ps:
                t_lo = min(self.lo[p] for p in ps)
                t_hi = max(self.tmax[p] for p in ps)
                for f in np.linspace(0.0, 1.0, 9):
                    self.add_a_point(j, t_lo + f * (t_hi - t_lo))

    def _cap_unbounded(self, lo: dict[tuple[int, int], float],
                       tmax: dict[tuple[int, int], float]) -> None:
        """Give a finite latest start to the pairs without a deadline (fires that do not spread).

        A plan's UAV starts each fire on arrival or at its ignition (the evaluator's
        rule, no idle waiting), so every start is at most the latest of its origin time
        and the ignitions, plus, per fire it may serve, the longest flight and the
        longest quench (at the latest start of a fire with a deadline). Without the cap
        the big-Ms and the tangent points are infinite (``milp`` returned no plan).
        """
        prep = self.prep
        for i in range(prep.m):
            mine = [j for (u, j) in tmax if u == i]
            free = [j for j in mine if not math.isfinite(tmax[(i, j)])]
            if not free:
                continue
            fly = float(max(np.max(prep.travel[i], initial=0.0), np.max(prep.travel0[i], initial=0.0)))
            quench = [float(prep.quench(i, j, tmax[(i, j)] if math.isfinite(tmax[(i, j)]) else lo[(i, j)]))
                      for j in mine]
            ignitions = np.asarray(prep.t0, dtype=float)[mine]
            top = max(float(prep.origin_t[i]), float(np.max(ignitions)))  # not the timing rule: a horizon
            for j in free:
                tmax[(i, j)] = max(lo[(i, j)], top + len(mine) * fly + sum(quench))

    def reserve(self) -> float:
        """Seconds kept back from HiGHS's limit: cvxpy's compilation and the model set-up
        run outside it (0.1-0.3 s per 1,000 binaries measured, plus a margin)."""
        return 0.3 + 5e-4 * self.nb

    def _latest_start(self, j: int, cap: float) -> float:
        """The latest start at which fire ``j``'s figure is at most ``cap``."""
        prep = self.prep
        if prep.objective == "sum_start":
            return cap
        if prep.objective != "area":
            return math.inf
        s, r0 = float(prep.spread[j]), float(prep.radius[j])
        if s <= 0:  # a constant area: any start or none
            return math.inf if cap >= math.pi * r0 * r0 else -math.inf
        # pi (r0 + s (t - t0))^2 <= cap; below t0 the window is empty (every start is >= t0)
        return float(prep.t0[j]) + (math.sqrt(max(cap, 0.0) / math.pi) - r0) / s

    def _static_rows(self) -> Rows:
        prep, R = self.prep, Rows()
        m, nf = prep.m, prep.nf
        out_of: dict[tuple[int, int], list[int]] = {}
        into: dict[tuple[int, int], list[int]] = {}
        for (i, a, b), k in self.arcs.items():
            out_of.setdefault((i, a), []).append(k)
            into.setdefault((i, b), []).append(k)
        for i in range(m):
            if out_of.get((i, -1)):
                R.add({k: 1.0 for k in out_of[(i, -1)]}, {}, 1.0)
        for p in self.pairs:
            yk = self.y[p]
            for group in (into.get(p, []), out_of.get(p, [])):
                row = {k: 1.0 for k in group}
                row[yk] = row.get(yk, 0.0) - 1.0
                R.add(row, {}, 0.0)
                R.add({k: -v for k, v in row.items()}, {}, 0.0)
            # e y <= T <= (D - eps) y ; Q <= qmax y
            R.add({yk: -self.tmax[p]}, {self.T[p]: 1.0}, 0.0)
            R.add({yk: float(self.lo[p])}, {self.T[p]: -1.0}, 0.0)
            R.add({yk: -self.qmax[p]}, {self.Q[p]: 1.0}, 0.0)
        for j in range(nf):
            ys = {self.y[p]: 1.0 for p in self.pairs if p[1] == j}
            if ys:
                R.add(ys, {}, 1.0)
        for (i, a, b), k in self.arcs.items():
            if a < 0 or b < 0:
                continue
            tau = float(prep.travel[i, a, b])
            eb = float(self.lo[(i, b)])
            # T_b >= T_a + Q_a + tau - M (1 - x) - e_b (1 - y_b) with the least M the windows
            # allow, M = latest start of a + its largest quench + tau - earliest start of b:
            # x = 0, y_b = 1 leaves T_a + Q_a - T_b <= tmax_a + qmax_a - e_b, and y_b = 0 (T_b = 0)
            # T_a + Q_a <= tmax_a + qmax_a: both hold for every solution
            M = self.tmax[(i, a)] + self.qmax[(i, a)] + tau - eb
            if M <= 0:
                continue  # b always starts after a's latest completion: T_b >= e_b suffices
            # T_a + Q_a - T_b + M x + e_b y_b <= M - tau + e_b
            R.add({k: M, self.y[(i, b)]: eb},
                  {self.T[(i, a)]: 1.0, self.Q[(i, a)]: 1.0, self.T[(i, b)]: -1.0}, M - tau + eb)
        # 2-cycles: a fire is entered once and left once, never both from and to the same fire
        for (i, a, b), k in self.arcs.items():
            if 0 <= a < b and (i, b, a) in self.arcs:
                kk = self.arcs[(i, b, a)]
                R.add({k: 1.0, kk: 1.0, self.y[(i, a)]: -1.0}, {}, 0.0)
                R.add({k: 1.0, kk: 1.0, self.y[(i, b)]: -1.0}, {}, 0.0)
        # T[i,b] >= sum_a (earliest completion of a + tau_ab) x[i,a,b]: valid without big-M
        # (exactly one arc enters b when it is served) and much tighter in the LP relaxation
        rows_in: dict[tuple[int, int], dict[int, float]] = {}
        for (i, a, b), k in self.arcs.items():
            if b < 0:
                continue
            if a < 0:
                lb = float(self.lo[(i, b)])
            else:
                ea = float(self.lo[(i, a)])
                lb = max(ea + float(prep.quench(i, a, ea)) + float(prep.travel[i, a, b]),
                         float(self.lo[(i, b)]))
            rows_in.setdefault((i, b), {})[k] = lb
        for p, row in rows_in.items():
            R.add(row, {self.T[p]: -1.0}, 0.0)
        for p in self.pairs:  # makespan
            R.add({}, {self.T[p]: 1.0, self.Q[p]: 1.0, self.z: -1.0}, 0.0)
        if self.net is not None:
            self._network_rows(R)
        return R

    def _network_rows(self, R: Rows) -> None:
        """The time-expanded network as a flow that strengthens the LP relaxation.

        Flow ``z_e`` on every network arc: each leg's binary is the sum of its
        network arcs' flows, a node is left at most as often as it is entered,
        and a fire's start and figure are at least the flow-weighted relaxed
        start and figure of the arcs entering it. A plan within the cutoff
        satisfies all of it with ``z`` = its canonical walk (one arc per leg,
        relaxed starts and figures at most the true ones:
        :mod:`exact.time_network`), so the model stays a relaxation of those
        plans; its LP, however, is about as tight as the network's (within about
        one per cent on the paper instances) instead of the big-M one's.
        """
        net = self.net
        assert net is not None
        fire_to, fire_from = net.arc_fire(), net.arc_from_fire()
        legs: dict[tuple[int, int, int], dict[int, float]] = {}
        into_pair: dict[tuple[int, int], list[int]] = {}
        outs: dict[int, list[int]] = {}
        ins: dict[int, list[int]] = {}
        for e in range(net.n_arcs):
            i, a, b = int(net.arc_uav[e]), int(fire_from[e]), int(fire_to[e])
            col = self.zn + e
            if (i, a, b) not in self.arcs:
                R.add({}, {col: 1.0}, 0.0)  # a leg the windows ruled out: no flow
                continue
            legs.setdefault((i, a, b), {})[col] = -1.0
            into_pair.setdefault((i, b), []).append(e)
            ins.setdefault(int(net.arc_head[e]), []).append(col)
            if net.arc_tail[e] >= 0:
                outs.setdefault(int(net.arc_tail[e]), []).append(col)
        for key, row in legs.items():  # x_leg = sum of its arcs' flows
            k = self.arcs[key]
            R.add({k: 1.0}, row, 0.0)
            R.add({k: -1.0}, {c: -v for c, v in row.items()}, 0.0)
        for (i, a, b), k in self.arcs.items():
            if b >= 0 and (i, a, b) not in legs:
                R.add({k: 1.0}, {}, 0.0)  # a leg without a network arc is used by no plan
        for v, cols in outs.items():
            row = {c: 1.0 for c in cols}
            for c in ins.get(v, []):
                row[c] = row.get(c, 0.0) - 1.0
            R.add({}, row, 0.0)
        area = self.prep.objective == "area"
        for p, es in into_pair.items():
            if p not in self.T:
                continue
            R.add({}, {**{self.zn + e: float(net.arc_start[e]) for e in es}, self.T[p]: -1.0}, 0.0)
        if area:
            per_fire: dict[int, list[int]] = {}
            for (_, b), es in into_pair.items():
                per_fire.setdefault(b, []).extend(es)
            for b, es in per_fire.items():
                R.add({}, {**{self.zn + e: float(net.arc_cost[e]) for e in es}, self.A[b]: -1.0}, 0.0)

    # ---------------------------------------------------------------- cuts
    def add_q_point(self, p: tuple[int, int], t: float) -> bool:
        if p not in self.lo:
            return False
        t = min(max(t, float(self.lo[p])), self.tmax[p])
        pts = self.q_points[p]
        if any(abs(t - u) <= 1e-9 * max(1.0, abs(t)) for u in pts):
            return False
        pts.append(t)
        return True

    def add_a_point(self, j: int, t: float) -> bool:
        t = physics.start_time(t, float(self.prep.t0[j]))
        pts = self.a_points[j]
        if any(abs(t - u) <= 1e-9 * max(1.0, abs(t)) for u in pts):
            return False
        pts.append(t)
        return True

    def cut_rows(self) -> Rows:
        prep, R = self.prep, Rows()
        for p, pts in self.q_points.items():
            i, j = p
            for t in pts:
                g = float(prep.quench(i, j, t))
                beta = prep.quench_slope(i, j, t)
                # Q >= (g - beta t) y + beta T  ->  (g - beta t) y + beta T - Q <= 0
                R.add({self.y[p]: g - beta * t}, {self.T[p]: beta, self.Q[p]: -1.0}, 0.0)
        for j, pts in self.a_points.items():
            ps = [p for p in self.pairs if p[1] == j]
            for t in pts:
                a = float(prep.area(j, t))
                d = prep.area_slope(j, t)
                R.add({self.y[p]: a - d * t for p in ps}, {**{self.T[p]: d for p in ps},
                                                           self.A[j]: -1.0}, 0.0)
        for arcs in self.nogoods:
            R.add({k: 1.0 for k in arcs}, {}, float(len(arcs) - 1))
        return R

    # ---------------------------------------------------------------- solve
    def solve(self, phase: Phase, k_min: int, time_limit: float, seed: int,
              cutoff: float | None = None, solver: str = DEFAULT_SOLVER) -> Solved:
        """Solve ``phase``'s model (the figure at count ``>= k_min`` under ``cutoff``) with ``solver``."""
        import cvxpy as cp

        if not self.pairs and phase is Phase.FIGURE and k_min > 0:
            # no pair left: no plan of that count lies within the windows' cutoff
            return Solved(MilpOutcome(False, False, math.inf, math.inf, "infeasible", 0.0),
                          None, None, None)

        prep = self.prep
        xb = cp.Variable(self.nb, boolean=True)
        xc = cp.Variable(self.nc, nonneg=True)
        Ab, Ac, hi = self.static.matrices(self.nb, self.nc)
        Cb, Cc, chi = self.cut_rows().matrices(self.nb, self.nc)
        cons = [Ab @ xb + Ac @ xc <= hi]
        if Cb.shape[0]:
            cons.append(Cb @ xb + Cc @ xc <= chi)
        ny = len(self.pairs)
        ysum = np.zeros(self.nb)
        ysum[:ny] = 1.0
        tsum = np.zeros(self.nc)
        tsum[:ny] = 1.0
        if phase is Phase.COUNT:
            obj = -ysum @ xb
        else:
            cons.append(ysum @ xb >= k_min)
            if prep.objective == "area":
                asum = np.zeros(self.nc)
                asum[2 * ny: 2 * ny + prep.nf] = 1.0
                obj = asum @ xc
            elif prep.objective == "sum_start":
                obj = tsum @ xc
            else:  # makespan
                cons.append(xc[self.z] >= prep.base)
                obj = xc[self.z]
        prob = cp.Problem(cp.Minimize(obj), cons)
        out = solve_mip(prob, obj, solver, time_limit, seed=seed, cutoff=cutoff,
                        integral_objective=phase is Phase.COUNT)
        routes = self.extract(np.asarray(xb.value)) if out.has_solution else None
        starts = np.asarray(xc.value) if out.has_solution else None
        # the count objective is -(fires) exactly: every plan has at most floor(-bound) fires
        ub = (int(math.floor(-out.bound + 1e-6))
              if phase is Phase.COUNT and math.isfinite(out.bound) else None)
        return Solved(out, routes, starts, ub)

    def extract(self, xv: npt.NDArray[np.float64]) -> Routes:
        """The routes of a solution's arc values."""
        routes: list[list[int]] = [[] for _ in range(self.prep.m)]
        succ: dict[tuple[int, int], int] = {}
        for (i, a, b), k in self.arcs.items():
            if xv[k] > 0.5:
                succ[(i, a)] = b
        for i in range(self.prep.m):
            cur, seen = succ.get((i, -1), -2), set()
            while cur >= 0 and cur not in seen:
                routes[i].append(cur)
                seen.add(cur)
                cur = succ.get((i, cur), -2)
        return routes

    def refine(self, routes: Routes, T: npt.NDArray[np.float64] | None) -> bool:
        """Add tangents at the true and model start times of ``routes``; no-goods on missed prefixes."""
        prep, added = self.prep, False
        for i, r in enumerate(routes):
            starts, ok = prep.route_schedule(i, r)
            for j, ts in zip(r, starts, strict=False):
                added |= self.add_q_point((i, j), ts)
                added |= self.add_a_point(j, ts)
                if T is not None:
                    tm = float(T[self.T[(i, j)]])
                    added |= self.add_q_point((i, j), tm)
                    added |= self.add_a_point(j, tm)
            if not ok:
                L = len(starts) + 1
                seq = [-1] + list(r[:L])
                arcs = [self.arcs[(i, a, b)] for a, b in zip(seq[:-1], seq[1:], strict=True)
                        if (i, a, b) in self.arcs]
                if len(arcs) == L and arcs not in self.nogoods:
                    self.nogoods.append(arcs)
                    added = True
        return added
