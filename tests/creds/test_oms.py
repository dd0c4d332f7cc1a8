"""OMS search: temperature field, Lévy step law, level switching, staying inside the area."""

from __future__ import annotations

import math

import numpy as np
import pytest

from creds.mission import SEARCH, simulate
from creds.mission.oms import (
    BROWNIAN,
    DDB,
    LEVY,
    OMSParams,
    OMSState,
    TemperatureField,
    distance_to_boundary,
    levy_lengths,
    oms_step,
)
from instances import Instance

W = H = 1000.0


def test_levy_lengths_follow_a_truncated_power_law_with_exponent_2() -> None:
    rng = np.random.default_rng(0)
    l_min, l_max = 20.0, 1e7
    x = levy_lengths(rng, 200_000, 2.0, l_min, l_max)
    assert x.min() >= l_min and x.max() <= l_max
    # maximum-likelihood exponent of a Pareto tail: 1 + n / sum(ln(x / l_min))
    mu_hat = 1.0 + x.size / np.log(x / l_min).sum()
    assert mu_hat == pytest.approx(2.0, abs=0.02)
    # truncation: with l_max = 10 l_min, the empirical CDF matches the truncated law
    y = levy_lengths(rng, 100_000, 2.0, 20.0, 200.0)
    assert y.max() <= 200.0
    for q in (30.0, 50.0, 100.0):
        cdf = (1 - 20.0 / q) / (1 - 20.0 / 200.0)
        assert np.mean(y <= q) == pytest.approx(cdf, abs=0.01)


def test_distance_to_boundary() -> None:
    pos = np.array([[100.0, 500.0], [100.0, 500.0], [500.0, 500.0]])
    head = np.array([[-1.0, 0.0], [1.0, 0.0], [math.sqrt(0.5), math.sqrt(0.5)]])
    d = distance_to_boundary(pos, head, W, H)
    np.testing.assert_allclose(d, [100.0, 900.0, 500.0 * math.sqrt(2)])


def test_temperature_and_gradient() -> None:
    f = TemperatureField()
    c = np.array([[500.0, 500.0], [100.0, 900.0]])
    r = np.array([10.0, 20.0])
    p = np.array([[800.0, 520.0], [505.0, 500.0], [300.0, 300.0]])
    T = f.temperature(p, c, r)
    d = np.linalg.norm(p[:, None, :] - c[None], axis=-1)
    expect = f.ambient + f.rise * np.exp(-np.maximum(d - r, 0) / f.length).sum(axis=1)
    np.testing.assert_allclose(T, expect)
    # inside a fire the temperature is the front's (ambient + rise + the other fire's share)
    assert T[1] > f.ambient + f.rise
    g = f.gradient(p, c, r)
    eps = 1e-4
    for k in (0, 2):
        num = [(f.temperature(p[k] + e, c, r) - f.temperature(p[k] - e, c, r))[0] / (2 * eps)
               for e in (np.array([eps, 0]), np.array([0, eps]))]
        np.testing.assert_allclose(g[k], num, rtol=1e-5)
    # the gradient points to the nearer fire; a mask removes a fire's heat
    assert np.dot(g[0], c[0] - p[0]) > 0
    masked = f.temperature(p, c, r, mask=np.array([[False, True]] * 3))
    np.testing.assert_allclose(masked, f.ambient + f.rise * np.exp(-np.maximum(d[:, 1] - r[1], 0) / f.length))
    assert f.reach(310.0) == pytest.approx(100.0 * math.log(60.0))


def _step(state: OMSState, pos: np.ndarray, rng: np.random.Generator, params: OMSParams,
          centres: np.ndarray, radii: np.ndarray, step: float = 20.0) -> tuple[np.ndarray, np.ndarray]:
    k = len(pos)
    return oms_step(state, np.arange(k), pos, np.full(k, step), rng, params, W, H, centres, radii,
                    np.ones((k, len(centres)), dtype=bool))


def test_cold_uavs_fly_levy_flights_inside_the_area() -> None:
    rng = np.random.default_rng(1)
    params = OMSParams()
    state = OMSState(4)
    pos = np.array([[0.0, 0.0], [1000.0, 1000.0], [500.0, 0.0], [500.0, 500.0]])
    no_fire = np.zeros((0, 2))
    headings, visited = [], set()
    for _ in range(2000):
        new, lev = _step(state, pos, rng, params, no_fire, np.zeros(0))
        assert np.all(lev == LEVY)
        assert np.all((new >= 0) & (new <= 1000))
        assert np.all(np.linalg.norm(new - pos, axis=1) <= 20.0 + 1e-9)
        headings.append(state.heading.copy())
        visited.add((int(new[3, 0] // 100), int(new[3, 1] // 100)))
        pos = new
    # a flight keeps its heading for several steps (a power-law flight, not a random walk)
    h = np.array(headings)[:, 3]
    same = np.all(np.isclose(h[1:], h[:-1]), axis=1)
    assert same.mean() > 0.5
    # and the UAV covers the area (100 m cells visited) rather than staying in a corner
    assert len(visited) >= 30


def test_levels_switch_on_temperature_and_its_rise() -> None:
    params = OMSParams()
    reach = params.field.reach(params.threshold)
    centre = np.array([[500.0, 500.0]])
    radius = np.array([10.0])
    rng = np.random.default_rng(2)
    state = OMSState(1)
    far = np.array([[500.0 + radius[0] + reach + 50.0, 500.0]])
    _, lev = _step(state, far, rng, params, centre, radius)
    assert lev[0] == LEVY
    warm = np.array([[500.0 + radius[0] + reach - 50.0, 500.0]])
    state = OMSState(1)
    p1, lev = _step(state, warm, rng, params, centre, radius)
    assert lev[0] == BROWNIAN  # hot, no previous reading: exploitation
    # force a rise: measure once far-ish, then closer -> DDB along the gradient, smaller step
    state = OMSState(1)
    state.last_temp[0] = params.field.temperature(warm + [[30.0, 0.0]], centre, radius)[0]
    p2, lev = _step(state, warm, rng, params, centre, radius)
    assert lev[0] == DDB
    assert np.linalg.norm(p2 - warm) == pytest.approx(params.ddb_scale * 20.0)


def test_ddb_climbs_to_the_fire() -> None:
    """Started in the warm ring, exploitation brings the UAV within 300 m of the fire."""
    params = OMSParams()
    centre = np.array([[500.0, 500.0]])
    radius = np.array([10.0])
    reached = 0
    for seed in range(20):
        rng = np.random.default_rng(seed)
        state = OMSState(1)
        pos = np.array([[500.0 + 380.0, 500.0]])
        for _ in range(300):
            pos, _ = _step(state, pos, rng, params, centre, radius)
            if np.linalg.norm(pos - centre) < 300.0:
                reached += 1
                break
    assert reached >= 18


def test_oms_is_reproducible() -> None:
    params = OMSParams()
    centre = np.array([[700.0, 300.0]])
    radius = np.array([10.0])
    runs = []
    for _ in range(2):
        rng = np.random.default_rng(9)
        state = OMSState(3)
        pos = np.array([[10.0, 10.0], [900.0, 200.0], [400.0, 990.0]])
        for _ in range(200):
            pos, _ = _step(state, pos, rng, params, centre, radius)
        runs.append(pos)
    np.testing.assert_array_equal(runs[0], runs[1])


def test_bad_parameters() -> None:
    with pytest.raises(ValueError):
        OMSParams(levy_exponent=1.0)
    with pytest.raises(ValueError):
        OMSParams(ddb_scale=2.0)


def test_search_finds_a_hidden_fire_in_a_mission() -> None:
    """A lone UAV in the far corner finds the only fire by OMS, across seeds."""
    inst = Instance(name="hidden", width=W, height=H, uav_ids=("U1",), uav_xy=[[50.0, 50.0]],
                    speed=[20.0], quench_rate=[30.0], sensing_radius=[150.0], fire_ids=("f",),
                    fire_xy=[[850.0, 800.0]], radius=[5.0], spread_rate=[0.01], ignition_time=[0.0])
    found = 0
    for seed in range(8):
        res = simulate(inst, "edf", "partial", seed=seed, horizon=3000.0, record_trace=False)
        segs = res.segments[0]
        assert np.any(segs[:, 6] == SEARCH)
        found += res.success
    assert found >= 7


def test_steps_from_the_mission_kernels_are_the_reference_steps() -> None:
    """oms_step given the kernels' temperatures and heat terms (as the mission calls it) moves
    every UAV exactly as when it computes the field itself, with the same random draws.

    Six UAVs search for 400 steps among fires they partly know, often in the warm ring (all
    three levels occur); the levels follow the documented rule at every step.
    """
    from creds import kernels

    params = OMSParams()
    f = params.field
    rng_setup = np.random.default_rng(11)
    n, m = 12, 6
    fxy = rng_setup.uniform(100, 900, (n, 2))
    r0 = rng_setup.uniform(5, 15, n)
    spread = np.full(n, 0.05)
    t0 = np.zeros(n)
    status = np.zeros(n, dtype=np.int8)
    r_start = np.full(n, np.nan)
    known = rng_setup.random((m, n)) < 0.5
    idx = np.arange(m, dtype=np.int64)
    ref_state, fast_state = OMSState(m), OMSState(m)
    ref_rng, fast_rng = np.random.default_rng(3), np.random.default_rng(3)
    pos = fxy[:m] + 350.0  # warm ring of their fires, or near it
    pos = np.clip(pos, 0, W)
    seen = set()
    for it in range(400):
        t = float(it)
        radii = r0 + spread * t
        step = np.full(m, 15.0)
        mask = ~known
        last = ref_state.last_temp.copy()
        ref_new, ref_lev = oms_step(ref_state, idx, pos, step, ref_rng, params, W, H, fxy, radii,
                                    mask)
        temp, exact, blind = np.empty(m), np.empty(m, dtype=bool), np.empty(m, dtype=bool)
        cj, rad, arg = np.empty(n, dtype=np.int64), np.empty(n), np.empty(m * n)
        _, ncj = kernels.search_heat(pos, idx, known, status, t0, fxy, r0, spread, r_start, t,
                                     f.ambient, f.rise, f.length, params.threshold, 1e-6, temp,
                                     exact, blind, cj, rad, arg)
        assert ncj == n
        heat = f.rise * np.exp(arg.reshape(m, n))
        temp[exact] = (f.ambient + heat.sum(axis=1))[exact]
        new, lev = oms_step(fast_state, idx, pos, step, fast_rng, params, W, H, fxy, radii, None,
                            temp, heat)
        np.testing.assert_array_equal(new, ref_new)
        np.testing.assert_array_equal(lev, ref_lev)
        for a in ("level", "heading", "remaining"):
            np.testing.assert_array_equal(getattr(fast_state, a), getattr(ref_state, a))
        assert fast_rng.bit_generator.state == ref_rng.bit_generator.state
        # the documented rule of the levels
        ref_t = f.temperature(pos, fxy, radii, mask)
        hot = ref_t >= params.threshold
        rising = hot & np.isfinite(last) & (ref_t > last)
        np.testing.assert_array_equal(ref_lev, np.where(hot, np.where(rising, DDB, BROWNIAN), LEVY))
        seen.update(ref_lev.tolist())
        if it % 97 == 96:  # learn a fire now and then: the field changes under the UAVs
            known[it % m, (it // 97) % n] = True
        pos = new
    assert seen == {LEVY, BROWNIAN, DDB}
