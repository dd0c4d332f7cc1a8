"""The compiled kernels against the reference formulas, on random inputs (issue 13).

Each kernel is compared with a plain-Python statement of its rule: the
physics of ``instances.physics`` (and a numerical ODE integration), the
evaluator, Algorithm 2 written out, brute-force geometry for sensing.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from creds import kernels
from creds.consensus import NONE
from creds.costs import DPMC, build_problem, get_cost, schedule
from instances import MissionState, Plan, evaluate, generators, physics


@settings(max_examples=200, deadline=None)
@given(r=st.floats(0.0, 200.0), q=st.floats(1.0, 50.0), s=st.sampled_from([0.0, 0.01, 0.075, 0.3]))
def test_quench_kernel_is_the_physics_rule_bit_for_bit(r: float, q: float, s: float) -> None:
    rc = q / (2.0 * math.pi * s) if s > 0 else math.inf
    coef = rc / s if s > 0 else 0.0
    want = physics.quench_time_scalar(r, q, s)
    got = kernels._quench(r, rc, coef, q, s)
    assert got == want or (math.isinf(got) and math.isinf(want))
    arr = float(physics.quench_time_from_radius(np.array([r]), q, s)[0])
    assert arr == want or (math.isinf(arr) and math.isinf(want))


@pytest.mark.parametrize("r0,q,s", [(5.0, 20.0, 0.075), (14.0, 16.0, 0.075), (0.3, 26.0, 0.09)])
def test_quench_time_against_the_ode(r0: float, q: float, s: float) -> None:
    """da/dt = 2 sqrt(pi) s sqrt(a) - q from a = pi r0^2 reaches 0 at the closed-form time."""
    tq = physics.quench_time_scalar(r0, q, s)

    def rhs(_t: float, a: np.ndarray) -> np.ndarray:
        return np.array([2.0 * math.sqrt(math.pi) * s * math.sqrt(max(a[0], 0.0)) - q])

    def out(_t: float, a: np.ndarray) -> float:
        return float(a[0])

    out.terminal = True  # type: ignore[attr-defined]
    sol = solve_ivp(rhs, (0.0, 10 * tq + 10), [math.pi * r0 * r0], events=out, rtol=1e-10,
                    atol=1e-10)
    assert sol.t_events[0][0] == pytest.approx(tq, rel=1e-6)


def _random_state(inst, rng: np.random.Generator) -> MissionState:
    m, n = inst.n_uavs, inst.n_fires
    order = rng.permutation(n)
    done = {int(j) for j in order[: n // 5]}
    free = [int(j) for j in order[n // 5:]]
    locked = [free.pop() if free and rng.random() < 0.5 else None for _ in range(m)]
    t = float(rng.uniform(1.0, 40.0))
    return MissionState(t, rng.uniform(0, 1000, (m, 2)), t + rng.uniform(0, 10, m),
                        frozenset(done), tuple(locked))


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000), cname=st.sampled_from(["dpmc", "baseline", "slack"]),
       mid=st.booleans())
def test_schedule_kernel_matches_the_evaluator(seed: int, cname: str, mid: bool) -> None:
    """Starts and completions of a feasible kernel schedule are the evaluator's (to rounding)."""
    inst = generators.popup(3, 10, seed, popup_fraction=0.3, horizon=200,
                            speed=[26.0, 20.0, 16.0], quench_rate=[26.0, 20.0, 16.0])
    rng = np.random.default_rng(seed)
    state = _random_state(inst, rng) if mid else None
    cost = get_cost(cname)
    prob = build_problem(inst, cost, state)
    routes = []
    used: set[int] = set()
    for a in prob.agents:
        path: list[int] = []
        for j in rng.permutation(a.candidates)[:4]:
            if int(j) not in used and schedule(prob, a, cost, path + [int(j)]).feasible:
                path.append(int(j))
                used.add(int(j))
        routes.append(([a.locked] if a.locked is not None else []) + path)
        sc = schedule(prob, a, cost, path)
        assert sc.feasible
    ev = evaluate(inst, Plan(routes), state)
    for a, route in zip(prob.agents, routes, strict=True):
        path = route[1:] if a.locked is not None else route
        sc = schedule(prob, a, cost, path)
        if path:
            np.testing.assert_allclose(sc.start, ev.fire_start[path], rtol=1e-12, atol=1e-9)
            np.testing.assert_allclose(sc.completion, ev.fire_completion[path], rtol=1e-12,
                                       atol=1e-9)


def _paper_round_reference(Y: np.ndarray, Z: np.ndarray, adj: np.ndarray) -> tuple[int, list]:
    """Algorithm 2 written out: messages of the round's start, senders in increasing order."""
    m, n = Y.shape
    Ys, Zs = Y.copy(), Z.copy()
    for k in range(m):
        for r in range(m):
            if not adj[r, k]:
                continue
            for j in range(n):
                if Zs[k, j] == k:
                    if (Z[r, j] == k or Z[r, j] == NONE or Ys[k, j] < Y[r, j]
                            or (Ys[k, j] == Y[r, j] and k < Z[r, j])):
                        Y[r, j], Z[r, j] = Ys[k, j], Zs[k, j]
                elif Z[r, j] == k:
                    Y[r, j], Z[r, j] = np.inf, NONE
    changed = (Z != Zs) | (Y != Ys)
    return int(changed.sum()), changed.any(axis=1).tolist()


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 100_000), m=st.integers(1, 6), n=st.integers(1, 8))
def test_paper_round_kernel_is_algorithm_2(seed: int, m: int, n: int) -> None:
    rng = np.random.default_rng(seed)
    Z = rng.integers(-1, m, size=(m, n))
    Y = np.where(Z >= 0, rng.choice([1.0, 2.0, 3.0], size=(m, n)), np.inf)
    adj = rng.random((m, m)) < 0.6
    adj = adj | adj.T
    np.fill_diagonal(adj, False)
    Y_ref, Z_ref = Y.copy(), Z.copy()
    want, want_rows = _paper_round_reference(Y_ref, Z_ref, adj)
    lists = [np.flatnonzero(adj[:, k]) for k in range(m)]
    indptr = np.concatenate([[0], np.cumsum([len(x) for x in lists])]).astype(np.int64)
    indices = (np.concatenate(lists) if m else np.zeros(0)).astype(np.int64)
    rows = np.zeros(m, dtype=bool)
    got = kernels.paper_round(Y, Z, np.empty_like(Y), np.empty_like(Z), indptr, indices, rows)
    assert got == want
    assert rows.tolist() == want_rows
    np.testing.assert_array_equal(Y, Y_ref)
    np.testing.assert_array_equal(Z, Z_ref)


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 100_000))
def test_detection_times_against_a_fine_time_grid(seed: int) -> None:
    """The first time a UAV on a straight segment comes within sensing range of a fire."""
    rng = np.random.default_rng(seed)
    m, n = 3, 6
    p0 = rng.uniform(0, 1000, (m, 2))
    p1 = rng.uniform(0, 1000, (m, 2))
    s0 = np.zeros(m)
    s1 = rng.uniform(10, 100, m)
    s1[0] = math.inf  # a hovering UAV
    fxy = rng.uniform(0, 1000, (n, 2))
    rsen = rng.uniform(100, 400, m)
    t0 = rng.choice([0.0, 0.0, 30.0], size=n)
    cand = rng.random((m, n)) < 0.8
    t = 5.0
    pos = np.empty((m, 2))
    kernels.segment_positions(p0, p1, s0, s1, t, pos)
    times = np.empty((m, n))
    tau = kernels.detection_times(pos, p0, p1, s0, s1, fxy, rsen, t0, cand, t, times)
    grid = np.linspace(t, 100.0, 200_001)
    for i in range(m):
        moving = math.isfinite(s1[i])
        w = (p1[i] - p0[i]) / (s1[i] - s0[i]) if moving else np.zeros(2)
        end = s1[i] if moving else math.inf
        for j in range(n):
            xy = pos[i][None, :] + (grid - t)[:, None] * w[None, :]
            inside = (np.hypot(*(xy - fxy[j]).T) <= rsen[i]) & (grid >= t0[j]) & (grid <= end)
            if not cand[i, j] or not inside.any():
                assert math.isinf(times[i, j]) or times[i, j] > 100.0 - 1e-3
            else:
                assert times[i, j] == pytest.approx(grid[np.argmax(inside)], abs=1e-3)
    assert tau == times.min()


def test_segment_positions_interpolate_and_clip() -> None:
    p0 = np.array([[0.0, 0.0], [10.0, 10.0], [5.0, 5.0]])
    p1 = np.array([[100.0, 0.0], [10.0, 10.0], [9.0, 9.0]])
    s0 = np.array([0.0, 0.0, 0.0])
    s1 = np.array([10.0, 0.0, math.inf])
    out = np.empty((3, 2))
    kernels.segment_positions(p0, p1, s0, s1, 2.5, out)
    np.testing.assert_array_equal(out, [[25.0, 0.0], [10.0, 10.0], [5.0, 5.0]])
    kernels.segment_positions(p0, p1, s0, s1, 50.0, out)
    np.testing.assert_array_equal(out[0], [100.0, 0.0])


def test_insertion_pruning_changes_no_cost() -> None:
    """The latest-start bound skips only insertions that the full propagation rejects."""
    inst = generators.paper(40, "heterogeneous", run=3)
    cost = DPMC()
    prob = build_problem(inst, cost)
    a = prob.agents[0]
    path: list[int] = []
    for j in a.candidates:
        for e in range(len(path) + 1):
            trial = path[:e] + [int(j)] + path[e:]
            if schedule(prob, a, cost, trial).feasible:
                path = trial
                break
        if len(path) == 8:
            break
    sc = schedule(prob, a, cost, path)
    C = np.empty(len(a.candidates))
    eta = np.zeros(len(a.candidates), dtype=np.int64)
    kernels.insertion(prob.kp, 0, np.array(path, dtype=np.int64), len(path), sc.before,
                      np.vstack([sc.prefix, np.zeros((2 - cost.n_terms, len(path) + 1))]),
                      sc.cost, np.isin(np.arange(inst.n_fires), path), C, eta)
    assert len(a.candidates) * len(path) > kernels._PRUNE_WORK  # the bound is in use
    for k, j in enumerate(a.candidates):
        if j in path:
            continue
        best = min(schedule(prob, a, cost, path[:e] + [int(j)] + path[e:]).cost
                   for e in range(len(path) + 1))
        assert (C[k] + sc.cost == best) or (math.isinf(C[k]) and math.isinf(best))
