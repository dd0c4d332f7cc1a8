"""Physics against the reference values of docs/design.md and numerical ODE integration."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from instances import physics

K = 2.0 * math.sqrt(math.pi)


@pytest.mark.parametrize(
    ("r0", "q", "s", "expected"),
    [(10, 20, 0.10, 20.03779), (15, 16, 0.05, 55.36927), (5, 26, 0.20, 3.61703)],
)
def test_reference_quench_times(r0: float, q: float, s: float, expected: float) -> None:
    assert physics.quench_time(r0, s, 0.0, q, 0.0) == pytest.approx(expected, abs=5e-6)


def ode_quench_time(r: float, q: float, s: float) -> float:
    """Integrate da/dt = K s sqrt(a) - q from a = pi r^2 until a = 0."""
    a0 = math.pi * r * r

    def rhs(_t: float, y: np.ndarray) -> list[float]:
        return [K * s * math.sqrt(max(y[0], 0.0)) - q]

    def empty(_t: float, y: np.ndarray) -> float:
        return y[0]

    empty.terminal = True  # type: ignore[attr-defined]
    empty.direction = -1  # type: ignore[attr-defined]
    horizon = 10.0 * physics.quench_time_from_radius(r, q, s) + 10.0
    sol = solve_ivp(rhs, (0.0, horizon), [a0], events=empty, rtol=1e-12, atol=1e-12,
                    method="DOP853", max_step=horizon / 50)
    assert sol.t_events[0].size == 1, "the fire must go out"
    return float(sol.t_events[0][0])


@settings(max_examples=40, deadline=None)
@given(
    q=st.floats(5.0, 40.0),
    s=st.floats(0.005, 0.3),
    rho=st.floats(0.01, 0.95),
)
def test_closed_form_matches_ode(q: float, s: float, rho: float) -> None:
    rc = q / (2 * math.pi * s)
    r = rho * rc
    closed = float(physics.quench_time_from_radius(r, q, s))
    numeric = ode_quench_time(r, q, s)
    assert closed == pytest.approx(numeric, rel=1e-7)


@settings(max_examples=30, deadline=None)
@given(r0=st.floats(0.5, 40.0), s=st.floats(0.001, 0.5), t0=st.floats(0, 300), q=st.floats(1, 50))
def test_deadline_is_when_radius_reaches_critical(r0: float, s: float, t0: float, q: float) -> None:
    d = float(physics.deadline(r0, s, t0, q))
    rc = float(physics.critical_radius(q, s))
    if d > t0:
        assert float(physics.radius_at(r0, s, t0, d)) == pytest.approx(rc, rel=1e-9)
    # critical area is where growth balances quenching: K s sqrt(a_c) = q
    assert K * s * math.sqrt(float(physics.critical_area(q, s))) == pytest.approx(q, rel=1e-12)


def test_quench_time_infinite_at_and_beyond_critical() -> None:
    q, s = 20.0, 0.1
    rc = float(physics.critical_radius(q, s))
    assert math.isinf(physics.quench_time_from_radius(rc, q, s))
    assert math.isinf(physics.quench_time_from_radius(2 * rc, q, s))
    assert math.isfinite(physics.quench_time_from_radius(0.999 * rc, q, s))


def test_zero_spread_rate_never_grows() -> None:
    assert math.isinf(physics.deadline(10.0, 0.0, 0.0, 20.0))
    assert math.isinf(physics.critical_radius(20.0, 0.0))
    assert physics.radius_at(10.0, 0.0, 0.0, 1e6) == 10.0
    assert physics.quench_time_from_radius(10.0, 20.0, 0.0) == pytest.approx(math.pi * 100 / 20)


def test_small_spread_rate_tends_to_static_quench_time() -> None:
    r, q = 10.0, 20.0
    static = math.pi * r * r / q
    for s in (1e-3, 1e-6, 1e-9):
        assert physics.quench_time_from_radius(r, q, s) == pytest.approx(static, rel=3 * s * 50)
    # the series branch and the log branch agree where they meet
    s = 0.05
    rc = q / (2 * math.pi * s)
    lo, hi = (physics.quench_time_from_radius(x * rc, q, s) for x in (0.01 - 1e-12, 0.01 + 1e-12))
    assert lo == pytest.approx(hi, rel=1e-8)


def test_vectorised_over_uavs_and_fires() -> None:
    q = np.array([[16.0], [26.0]])
    r0 = np.array([5.0, 10.0, 15.0])
    s = np.array([0.05, 0.07, 0.1])
    d = physics.deadline(r0, s, 0.0, q)
    tq = physics.quench_time(r0, s, 0.0, q, 0.0)
    assert d.shape == (2, 3) and tq.shape == (2, 3)
    for i in range(2):
        for j in range(3):
            assert tq[i, j] == pytest.approx(physics.quench_time(r0[j], s[j], 0.0, q[i, 0], 0.0))
            assert d[i, j] == pytest.approx(physics.deadline(r0[j], s[j], 0.0, q[i, 0]))


def test_growth_before_ignition_is_held() -> None:
    assert physics.radius_at(5.0, 0.1, 100.0, 50.0) == 5.0
    assert physics.radius_at(5.0, 0.1, 100.0, 150.0) == pytest.approx(10.0)


@settings(max_examples=20, deadline=None)
@given(q=st.floats(5.0, 40.0), s=st.floats(0.01, 0.3), rho=st.floats(0.05, 0.9), frac=st.floats(0.05, 0.95))
def test_radius_during_quench_matches_ode(q: float, s: float, rho: float, frac: float) -> None:
    rc = q / (2 * math.pi * s)
    r = rho * rc
    total = float(physics.quench_time_from_radius(r, q, s))
    t = frac * total
    sol = solve_ivp(lambda _t, y: [K * s * math.sqrt(max(y[0], 0.0)) - q], (0.0, t),
                    [math.pi * r * r], rtol=1e-12, atol=1e-10, method="DOP853")
    r_ode = math.sqrt(max(sol.y[0, -1], 0.0) / math.pi)
    assert float(physics.radius_during_quench(r, q, s, t)) == pytest.approx(r_ode, rel=1e-6, abs=1e-6)
    assert float(physics.radius_during_quench(r, q, s, total * 1.01)) == 0.0
    assert float(physics.radius_during_quench(r, q, s, 0.0)) == pytest.approx(r)


def test_timing_rule_scalar_and_array_agree() -> None:
    """The one timing rule: start = max(arrival, ignition), kept only strictly before the deadline."""
    rng = np.random.default_rng(3)
    arrival, ignition, deadline = rng.uniform(0, 100, (3, 500))
    ignition[::7] = arrival[::7]  # ties
    deadline[::5] = np.maximum(arrival[::5], ignition[::5])  # a start exactly at its deadline is missed
    starts = physics.start_times(arrival, ignition)
    kept = physics.in_times(starts, deadline)
    for a, g, d, s, k in zip(arrival, ignition, deadline, starts, kept, strict=True):
        assert physics.start_time(float(a), float(g)) == s == max(a, g)
        assert physics.in_time(float(s), float(d)) == bool(k) == (s < d)
    assert not kept[::5].any()
