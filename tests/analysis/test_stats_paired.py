"""analysis.stats.wilcoxon_paired: the paired test on the mission indices."""

from __future__ import annotations

import math

import pytest

from analysis.stats import mcnemar_exact, wilcoxon_paired


def test_hand_computed_exact_case() -> None:
    # differences 1, 2, 3, 4, 5 all positive: W- = 0, exact two-sided p = 2 / 2^5
    t = wilcoxon_paired([2, 4, 6, 8, 10], [1, 2, 3, 4, 5])
    assert t.n == 5
    assert t.median_diff == 3
    assert t.p_value == pytest.approx(2 / 32)


def test_mixed_signs_and_non_finite_pairs_dropped() -> None:
    # differences +1, -2, +3, +4 (ranks 1, 2, 3, 4): W- = 2; exact P(W <= 2) = 3/16, two-sided 6/16
    t = wilcoxon_paired([2, 1, 4, 5, math.nan], [1, 3, 1, 1, 0])
    assert t.n == 4
    assert t.p_value == pytest.approx(6 / 16)


def test_no_pairs_or_no_difference() -> None:
    assert wilcoxon_paired([], []).n == 0
    same = wilcoxon_paired([1.0, 2.0], [1.0, 2.0])
    assert same.n == 2 and math.isnan(same.p_value) and same.median_diff == 0.0
    with pytest.raises(ValueError, match="equal lengths"):
        wilcoxon_paired([1.0], [])


def test_mcnemar_hand_computed() -> None:
    # b = 1, c = 6: p = 2 * (C(7,0) + C(7,1)) / 2^7 = 16 / 128
    assert mcnemar_exact(1, 6).p_value == pytest.approx(16 / 128)
