"""analysis.stats: the exact McNemar test, against hand-computed values and scipy."""

from __future__ import annotations

import math

import pytest

from analysis.stats import discordant, mcnemar_exact, mcnemar_paired


def test_hand_computed_values():
    # b = 1, c = 7: n = 8, P(X <= 1) = (1 + 8) / 256, two-sided 18 / 256
    r = mcnemar_exact(1, 7)
    assert r.p_value == pytest.approx(18 / 256, rel=1e-15)
    assert (r.b, r.c, r.n) == (1, 7, 8)
    # b = 0, c = 5: 2 / 32
    assert mcnemar_exact(0, 5).p_value == pytest.approx(0.0625, rel=1e-15)
    # b = c = 3: 2 * 42 / 64 > 1 -> 1
    assert mcnemar_exact(3, 3).p_value == 1.0
    # no discordant pair: no evidence either way
    assert mcnemar_exact(0, 0).p_value == 1.0
    # symmetric in b and c
    assert mcnemar_exact(2, 9).p_value == mcnemar_exact(9, 2).p_value


def test_against_scipy_binomtest():
    stats = pytest.importorskip("scipy.stats")
    for b in range(0, 15):
        for c in range(0, 15):
            if b + c == 0:
                continue
            ref = stats.binomtest(b, b + c, 0.5, alternative="two-sided").pvalue
            assert math.isclose(mcnemar_exact(b, c).p_value, ref, rel_tol=1e-9, abs_tol=1e-12)


def test_paired_outcomes_and_validation():
    first = [True, True, False, False, True, False]
    second = [True, False, True, True, True, True]
    assert discordant(first, second) == (1, 3)
    assert mcnemar_paired(first, second) == mcnemar_exact(1, 3)
    with pytest.raises(ValueError, match="equal lengths"):
        discordant([True], [True, False])
    with pytest.raises(ValueError, match="non-negative"):
        mcnemar_exact(-1, 2)
    with pytest.raises(ValueError, match="non-negative"):
        mcnemar_exact(1.5, 2)  # type: ignore[arg-type]
