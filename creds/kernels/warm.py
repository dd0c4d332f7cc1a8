"""The warm-up: every kernel run once on a tiny problem, with the types its callers use.

Running a compiled kernel once loads it from numba's cache (or, the first
time on a machine, compiles it). :func:`load` runs the kernels of the groups
of :data:`creds.kernels.lazy.GROUPS` it is given; :mod:`creds.kernels.lazy`
calls it once the compiled kernels are bound.
"""

from __future__ import annotations

import numpy as np

from .cbba import cbba_gains, cbba_times
from .consensus import cbba_round, paper_round
from .costs import insertion, path_schedule
from .motion import (
    detection_times,
    ended,
    next_times,
    open_unknown,
    segment_positions,
    set_segments,
    stepping,
)
from .oms import (
    boundary_room,
    field_gradient,
    flights_finish,
    levy_chain,
    oms_finish,
    oms_levels,
    search_heat,
)
from .planner import rounds
from .problem import KProblem, new_state
from .reds import greedy, reset_schedules
from .registry import NONE


def _tiny_problem() -> KProblem:
    n, m = 2, 2
    f = np.ones((m, n))
    return KProblem(dist=np.ones((n, n)), ign=np.zeros(n), r0=np.ones(n), s=np.full(n, 0.05),
                    d0=f * 10.0, dl=f * 1e4, crit=f * 50.0, coef=f * 1000.0, rc=f * 50.0,
                    v=np.ones(m) * 10.0,
                    q=np.ones(m) * 20.0, origin_time=np.zeros(m), base=np.zeros((m, 2)),
                    cand=np.array([[0, 1], [0, 1]], dtype=np.int64),
                    ncand=np.array([2, 2], dtype=np.int64), kind=0)


def load(*groups: str) -> None:
    """Run the kernels of ``groups`` once on a tiny problem (load or compile them)."""
    want = set(groups)
    P = _tiny_problem()
    m, n = P.d0.shape
    S = new_state(m, n, 2)
    Y = np.full((m, n), np.inf)
    Z = np.full((m, n), NONE, dtype=np.int64)
    rows = np.ones(m, dtype=np.bool_)
    indptr = np.array([0, 1, 2], dtype=np.int64)
    indices = np.array([1, 0], dtype=np.int64)
    St = np.zeros((m, m + 1))
    if "planner" in want:
        reset_schedules(P, S)
        rec = np.zeros((3, 8), dtype=np.int64)
        rounds(P, S, Y, Z, rows, True, -1, True, False, Y.copy(), Z.copy(), St, St.copy(),
               indptr, indices, Z.copy(), np.zeros(m, dtype=np.int64), n, 0, 0, 1, 3, rec)
    if "greedy" in want:
        S2 = new_state(m, n, 2)
        reset_schedules(P, S2)
        greedy(P, S2)
    if "consensus" in want:
        paper_round(Y, Z, Y.copy(), Z.copy(), indptr, indices, rows)
        cbba_round(Y, Z, St, Y.copy(), Z.copy(), St.copy(), indptr, indices, 1.0, rows)
    if "cbba" in want:
        path = np.zeros(1, dtype=np.int64)
        before, starts = np.zeros(2), np.zeros(1)
        cbba_times(P, 0, path, 1, before, starts)
        cbba_gains(P, 0, path, 1, before, starts, -0.001, np.zeros(n, dtype=np.bool_),
                   np.zeros(2), np.zeros(2, dtype=np.int64))
    if "costs" in want:
        C = np.zeros(2)
        eta = np.zeros(2, dtype=np.int64)
        S3 = new_state(m, n, 2)
        reset_schedules(P, S3)
        insertion(P, 0, S3.path[0], 0, S3.before[0], S3.prefix[0], 0.0, S3.inb[0], C, eta)
        L = 0
        path_schedule(P, 0, np.zeros(L, dtype=np.int64), L, np.zeros(L + 1), np.zeros((2, L + 1)),
                      np.zeros(L), np.zeros(L))
    if "mission" in want:
        _warm_mission(m, n)


def _warm_mission(m: int, n: int) -> None:
    xy = np.zeros((m, 2))
    span = np.zeros(m)
    segment_positions(xy, xy, span, span, 0.0, xy.copy())
    detection_times(xy, xy, xy, span, span, xy, span, span, np.ones((m, m), dtype=np.bool_),
                    0.0, np.zeros((m, m)))
    open_unknown(np.zeros((m, n), dtype=np.bool_), np.zeros(n, dtype=np.int8),
                 np.zeros((m, n), dtype=np.bool_))
    uav_rows = np.zeros(1, dtype=np.int64)
    flags = np.zeros(1, dtype=np.bool_)
    one = np.zeros(1)
    search_heat(xy, uav_rows, np.zeros((m, n), dtype=np.bool_), np.zeros(n, dtype=np.int8),
                span[:n], xy[:n], span[:n], span[:n], span[:n], 0.0, 300.0, 600.0, 100.0, 310.0,
                1e-6, one, flags, flags.copy(), np.zeros(n, dtype=np.int64), np.zeros(n),
                np.zeros(n))
    lev = np.zeros(1, dtype=np.int8)
    oms_levels(one, uav_rows, one, lev, one, 310.0, lev.copy(), flags)
    oms_finish(xy[:1], xy[:1].copy(), one, uav_rows, lev, one, xy[:1].copy(), one, lev.copy(),
               one, 1.0, 1.0)
    field_gradient(xy[:1], xy[:1], one, np.zeros((1, 1)), 100.0, xy[:1].copy())
    room = np.zeros(1)
    boundary_room(xy[:1], xy[:1].copy(), 1.0, 1.0, room)
    flights_finish(xy[:1], xy[:1].copy(), one, uav_rows, 20.0, 1.0, 1.0, xy.copy(), span.copy(),
                   lev.copy())
    levy_chain(0.0, 0.0, one, one, one, 20.0, 1.0, 1.0, np.zeros((2, 2)))
    mode = np.zeros(m, dtype=np.int8)
    stepping(mode, span, 0.0, 1, np.zeros(m, dtype=np.int64))
    set_segments(uav_rows, xy[:1], xy[:1], 0.0, 1.0, 1, xy.copy(), xy.copy(), span.copy(),
                 span.copy(), mode)
    next_times(np.zeros(n, dtype=np.int8), span[:n], span, 0)
    ended(span, 0.0, np.zeros(m, dtype=np.int64))
