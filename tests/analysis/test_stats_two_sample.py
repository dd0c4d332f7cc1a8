"""The two-sample exact test and Holm's adjustment against hand-computed cases."""

from __future__ import annotations

import math

import pytest

from analysis.stats import holm, two_sample_exact


def test_fisher_on_the_textbook_table() -> None:
    # [[1, 9], [11, 3]]: the two-sided p-value is 0.002759 (sum of the hypergeometric
    # probabilities of tables at most as likely as the observed one)
    assert two_sample_exact(1, 10, 11, 14) == pytest.approx(0.0027594, abs=1e-6)


def test_fisher_by_enumeration() -> None:
    # 3/5 against 1/5: margins 4 successes in 10; P(X = x) = C(5,x) C(5,4-x) / C(10,4)
    probs = {x: math.comb(5, x) * math.comb(5, 4 - x) / math.comb(10, 4) for x in range(5)}
    p_obs = probs[3]
    expected = sum(p for p in probs.values() if p <= p_obs + 1e-12)
    assert two_sample_exact(3, 5, 1, 5) == pytest.approx(expected)


def test_equal_rates_and_degenerate_tables() -> None:
    assert two_sample_exact(50, 100, 50, 100) == pytest.approx(1.0)
    assert two_sample_exact(100, 100, 100, 100) == 1.0
    assert two_sample_exact(0, 10, 0, 20) == 1.0


def test_barnard_is_not_less_powerful_here() -> None:
    # the paper's 84 of 100 against 61 of 100
    f = two_sample_exact(61, 100, 84, 100)
    b = two_sample_exact(61, 100, 84, 100, method="barnard")
    assert 0 < b <= f < 0.001


def test_bad_samples_are_refused() -> None:
    with pytest.raises(ValueError, match="second sample"):
        two_sample_exact(1, 10, 11, 10)
    with pytest.raises(ValueError, match="method"):
        two_sample_exact(1, 10, 1, 10, method="chi2")


def test_holm_step_down() -> None:
    # sorted 0.005*4 = 0.02, 0.01*3 = 0.03, 0.03*2 = 0.06, 0.04*1 = 0.04 -> monotone 0.06
    assert holm([0.01, 0.04, 0.03, 0.005]) == pytest.approx([0.03, 0.06, 0.06, 0.02])
    out = holm([0.2, math.nan, 0.01])
    assert out[0] == pytest.approx(0.2) and math.isnan(out[1]) and out[2] == pytest.approx(0.02)
    assert holm([0.6, 0.7]) == pytest.approx([1.0, 1.0])
