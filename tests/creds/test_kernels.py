"""The compiled kernels against the reference formulas, on random inputs.

Each kernel is compared with a plain-Python statement of its rule: the
physics of ``instances.physics`` (and a numerical ODE integration), the
evaluator, Algorithm 2 written out, brute-force geometry for sensing.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from creds import kernels
from creds.consensus import NONE
from creds.costs import DPMC, build_problem, get_cost, schedule
from instances import MissionState, Plan, evaluate, generators, physics


@pytest.fixture(autouse=True, scope="module")
def _compiled() -> Iterator[None]:
    """These tests hold the compiled kernels to the references (whatever the size of their
    problems; ``tests/creds/test_python_path.py`` holds the plain Python path to the same)."""
    with kernels.mode("numba"):
        yield


@settings(max_examples=200, deadline=None)
@given(r=st.floats(0.0, 200.0), q=st.floats(1.0, 50.0), s=st.sampled_from([0.0, 0.01, 0.075, 0.3]))
def test_quench_kernel_is_the_physics_rule_bit_for_bit(r: float, q: float, s: float) -> None:
    rc = q / (2.0 * math.pi * s) if s > 0 else math.inf
    coef = rc / s if s > 0 else 0.0
    want = physics.quench_time_scalar(r, q, s)
    got = kernels.compiled("_quench")(r, rc, coef, q, s)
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
    assert len(a.candidates) * len(path) > kernels.PRUNE_WORK  # the bound is in use
    for k, j in enumerate(a.candidates):
        if j in path:
            continue
        best = min(schedule(prob, a, cost, path[:e] + [int(j)] + path[e:]).cost
                   for e in range(len(path) + 1))
        assert (C[k] + sc.cost == best) or (math.isinf(C[k]) and math.isinf(best))


# ------------------------------------------------------------------ the OMS search's kernels
def _field_case(seed: int) -> dict:
    """A random mission-like fire state seen by a few searching UAVs (up to 500 fires)."""
    rng = np.random.default_rng(seed)
    m = int(rng.integers(1, 7))
    n = int(rng.choice([1, 3, 25, 120, 500]))
    side = 2000.0
    t = float(rng.uniform(0, 600))
    status = rng.choice(np.array([0, 0, 1, 2, 3], dtype=np.int8), size=n)
    t0 = np.where(rng.random(n) < 0.8, 0.0, rng.uniform(0, 1200, n))
    r0 = rng.uniform(5, 15, n)
    spread = rng.uniform(0.01, 0.2, n)
    r_start = np.where(status == 1, rng.uniform(5, 60, n), np.nan)
    known = rng.random((m, n)) < rng.uniform(0, 1)
    if m > 1:
        known[0] |= status != 2  # one UAV knows every fire that is not out: blind
    fxy = rng.uniform(0, side, (n, 2))
    pos = rng.uniform(0, side, (m, 2))
    near = rng.random(m) < 0.5  # some UAVs near a fire, where it is hot
    pos[near] = fxy[rng.integers(n, size=near.sum())] + rng.normal(0, 150, (near.sum(), 2))
    idx = rng.permutation(m)[: int(rng.integers(1, m + 1))].astype(np.int64)
    return dict(pos=pos, idx=idx, known=known, status=status, t0=t0, fxy=fxy, r0=r0,
                spread=spread, r_start=r_start, t=t)


def _reference_field(c: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Centres, radii (cj order) and the mask of the searching rows, as the mission builds them."""
    cj = np.flatnonzero((c["status"] != 2) & (c["t0"] <= c["t"]))
    radii = physics.radius_at(c["r0"][cj], c["spread"][cj], c["t0"][cj], c["t"])
    radii = np.where(c["status"][cj] == 1, c["r_start"][cj], radii)
    mask = ~c["known"][np.ix_(c["idx"], cj)]
    return cj, c["fxy"][cj], radii, mask


def _search_heat(c: dict, field: Any) -> tuple:
    k, n = c["idx"].size, c["fxy"].shape[0]
    temp, exact, blind = np.empty(k), np.empty(k, dtype=bool), np.empty(k, dtype=bool)
    cj, radii, arg = np.empty(n, dtype=np.int64), np.empty(n), np.empty(k * n)
    n_exact, ncj = kernels.search_heat(c["pos"], c["idx"], c["known"], c["status"], c["t0"],
                                       c["fxy"], c["r0"], c["spread"], c["r_start"], c["t"],
                                       field.ambient, field.rise, field.length,
                                       310.0, 1e-6, temp, exact, blind, cj, radii, arg)
    return n_exact, temp, exact, blind, cj[:ncj], radii[:ncj], arg[:k * ncj].reshape(k, ncj)


@pytest.mark.parametrize("seed", range(40))
def test_search_heat_is_the_temperature_field(seed: int) -> None:
    """Temperatures to 1e-9 K, the blind test, the rows sent to the reference, the fires."""
    from creds.mission.oms import TemperatureField

    c = _field_case(seed)
    field = TemperatureField()
    n_exact, temp, exact, blind, cj, radii, _ = _search_heat(c, field)
    ref_cj, centres, ref_radii, mask = _reference_field(c)
    np.testing.assert_array_equal(cj, ref_cj)
    np.testing.assert_array_equal(radii, ref_radii)  # the physics' radius, bit for bit
    ref = field.temperature(c["pos"][c["idx"]], centres, radii, mask)
    np.testing.assert_allclose(temp, ref, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(exact, temp >= 310.0 - 1e-6)
    assert n_exact == exact.sum()
    assert not (ref[~exact] >= 310.0).any()  # a row left out is cold with numpy's exp too
    sees = ~c["known"][c["idx"]] & (c["status"] != 2)[None, :]
    np.testing.assert_array_equal(blind, ~sees.any(axis=1))


@pytest.mark.parametrize("seed", range(40))
def test_heat_exponents_and_gradient_are_the_reference_bit_for_bit(seed: int) -> None:
    """``rise * exp(arg)`` is TemperatureField's masked heat; field_gradient its gradient."""
    from creds.mission.oms import TemperatureField

    c = _field_case(seed)
    field = TemperatureField()
    _, _, _, _, cj, radii, arg = _search_heat(c, field)
    _, centres, _, mask = _reference_field(c)
    pos = c["pos"][c["idx"]]
    heat = field.rise * np.exp(arg)
    np.testing.assert_array_equal(heat, field.heat(pos, centres, radii, mask))
    np.testing.assert_array_equal(field.ambient + heat.sum(axis=1),
                                  field.temperature(pos, centres, radii, mask))
    g = np.empty((pos.shape[0], 2))
    kernels.field_gradient(pos, centres, radii, heat, field.length, g)
    np.testing.assert_array_equal(g, field.gradient(pos, centres, radii, mask))
    if cj.size:
        inside = centres[:1] + 0.5  # a point in a fire (radii are at least 5 m)
        one = np.ones((1, cj.size), dtype=bool)
        h1 = field.heat(inside, centres, radii, one)
        g1 = np.empty((1, 2))
        kernels.field_gradient(inside, centres, radii, h1, field.length, g1)
        np.testing.assert_array_equal(g1, field.gradient(inside, centres, radii, one))


@pytest.mark.parametrize("seed", range(20))
def test_boundary_room_is_the_distance_to_the_border(seed: int) -> None:
    """Against the border crossing found by bisection along the heading."""
    from creds.mission.oms import distance_to_boundary

    rng = np.random.default_rng(seed)
    pos = rng.uniform(0, 1000, (50, 2))
    pos[:5, 0] = 0.0  # on the border
    ang = rng.uniform(0, 2 * np.pi, 50)
    head = np.column_stack([np.cos(ang), np.sin(ang)])
    head[5] = [1.0, 0.0]  # along an axis
    d = distance_to_boundary(pos, head, 1000.0, 1000.0)
    end = pos + head * d[:, None]
    assert np.all((end >= -1e-9) & (end <= 1000.0 + 1e-9))
    on_border = np.isclose(end, 0.0, atol=1e-7) | np.isclose(end, 1000.0, atol=1e-7)
    assert np.all(on_border.any(axis=1))
    beyond = pos + head * (d + 1e-6)[:, None]
    assert np.all(((beyond < 0) | (beyond > 1000.0)).any(axis=1))


def test_warm_up_loads_the_named_groups_only() -> None:
    kernels.warm_up("mission", "costs")  # loads without error (cached or compiled)
    with pytest.raises(ValueError, match="unknown kernel groups"):
        kernels.warm_up("planner", "bogus")


def _new_flights_reference(state: Any, uavs: np.ndarray, pos: np.ndarray,
                           rng: np.random.Generator, params: Any, width: float,
                           height: float) -> None:
    """The numpy new_flights the kernel replaced (written out, as it was)."""
    from creds.mission.oms import LEVY, levy_lengths

    l_max = params.levy_max if params.levy_max is not None else math.hypot(width, height)
    ang = rng.uniform(0.0, 2.0 * math.pi, size=uavs.size)
    head = np.column_stack([np.cos(ang), np.sin(ang)])

    def room_of(p: np.ndarray, h: np.ndarray) -> np.ndarray:
        with np.errstate(divide="ignore", invalid="ignore"):
            hx, hy = h[:, 0], h[:, 1]
            tx = np.where(hx > 0, (width - p[:, 0]) / hx, np.where(hx < 0, -p[:, 0] / hx, np.inf))
            ty = np.where(hy > 0, (height - p[:, 1]) / hy, np.where(hy < 0, -p[:, 1] / hy, np.inf))
        return np.maximum(np.minimum(tx, ty), 0.0)

    room = room_of(pos, head)
    tight = room < params.levy_min
    if np.any(tight):
        h = head[tight]
        pt = pos[tight]
        near_lo = pt < params.levy_min
        near_hi = pt > np.array([width, height]) - params.levy_min
        h = np.where(near_lo & (h < 0), -h, h)
        h = np.where(near_hi & (h > 0), -h, h)
        head[tight] = h
        room[tight] = room_of(pt, h)
    length = levy_lengths(rng, uavs.size, params.levy_exponent, params.levy_min, l_max)
    state.heading[uavs] = head
    state.remaining[uavs] = np.minimum(length, room)
    state.level[uavs] = LEVY


@pytest.mark.parametrize("seed", range(30))
def test_new_flights_kernel_is_the_numpy_rule(seed: int) -> None:
    """Headings, wall reflections, truncated lengths and the random draws, bit for bit."""
    from creds.mission.oms import OMSParams, OMSState, new_flights

    rng = np.random.default_rng(seed)
    m = 12
    pos = rng.uniform(0, 1000, (m, 2))
    pos[:6] = rng.choice([0.0, 5.0, 995.0, 1000.0], size=(6, 2))  # at or near walls, corners
    uavs = rng.permutation(m)[:8].astype(np.int64)
    params = OMSParams()
    a, b = OMSState(m), OMSState(m)
    ra, rb = np.random.default_rng(seed + 1), np.random.default_rng(seed + 1)
    new_flights(a, uavs, pos[uavs], ra, params, 1000.0, 1000.0)
    _new_flights_reference(b, uavs, pos[uavs], rb, params, 1000.0, 1000.0)
    for name in ("heading", "remaining", "level"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert ra.bit_generator.state == rb.bit_generator.state


@pytest.mark.parametrize("seed", range(10))
def test_mission_loop_kernels_are_their_numpy_expressions(seed: int) -> None:
    rng = np.random.default_rng(seed)
    m, n = 7, 30
    mode = rng.integers(0, 4, m).astype(np.int8)
    s1 = np.where(rng.random(m) < 0.2, np.inf, rng.uniform(0, 100, m))
    status = rng.integers(0, 4, n).astype(np.int8)
    lost_at = rng.uniform(0, 1000, n)
    known = rng.random((m, n)) < 0.5
    t = 50.0
    idx = np.empty(m, dtype=np.int64)
    k = kernels.stepping(mode, s1, t, 1, idx)
    np.testing.assert_array_equal(idx[:k], np.flatnonzero((mode == 1) & (s1 <= t)))
    k = kernels.ended(s1, t, idx)
    np.testing.assert_array_equal(idx[:k], np.flatnonzero(s1 <= t))
    t_loss, t_seg = kernels.next_times(status, lost_at, s1, 0)
    act = status == 0
    assert t_loss == (lost_at[act].min() if act.any() else math.inf)
    assert t_seg == s1.min()
    cand = np.empty((m, n), dtype=bool)
    count = kernels.open_unknown(known, status, cand)
    ref = ~known & (status != 2)[None, :]
    np.testing.assert_array_equal(cand, ref)
    assert count == ref.sum()
