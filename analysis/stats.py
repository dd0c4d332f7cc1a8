"""Small exact tests for paired comparisons of methods (no approximation, no scipy needed).

:func:`mcnemar_exact` is the exact McNemar test on paired binary outcomes (e.g.
mission success of two planners on the same missions): only the discordant
pairs count, and under the null hypothesis (both methods succeed equally
often) each discordant pair is a fair coin, so the two-sided p-value is that
of an exact binomial test of ``b`` successes in ``b + c`` trials at 1/2.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import NamedTuple


class McNemar(NamedTuple):
    """Result of :func:`mcnemar_exact`.

    Attributes
    ----------
    p_value
        Two-sided exact p-value (1.0 when there is no discordant pair).
    b
        Pairs where the first method succeeds and the second fails.
    c
        Pairs where the second method succeeds and the first fails.
    """

    p_value: float
    b: int
    c: int

    @property
    def n(self) -> int:
        """Number of discordant pairs."""
        return self.b + self.c


def mcnemar_exact(b: int, c: int) -> McNemar:
    """Exact two-sided McNemar test from the discordant counts ``b`` and ``c``.

    ``p = min(1, 2 * sum_{k <= min(b, c)} C(b + c, k) / 2^(b + c))``.

    Raises
    ------
    ValueError
        If ``b`` or ``c`` is negative or not an integer.
    """
    for name, v in (("b", b), ("c", c)):
        if isinstance(v, bool) or not isinstance(v, int) or v < 0:
            raise ValueError(f"{name} must be a non-negative integer, got {v!r}")
    n = b + c
    if n == 0:
        return McNemar(1.0, b, c)
    tail = sum(math.comb(n, k) for k in range(min(b, c) + 1))
    return McNemar(min(1.0, 2.0 * tail / 2.0 ** n), b, c)


def discordant(first: Iterable[bool], second: Iterable[bool]) -> tuple[int, int]:
    """``(b, c)`` of paired outcomes: first only succeeds, second only succeeds.

    Raises
    ------
    ValueError
        If the two sequences differ in length.
    """
    a, s = [bool(x) for x in first], [bool(x) for x in second]
    if len(a) != len(s):
        raise ValueError(f"paired outcomes need equal lengths, got {len(a)} and {len(s)}")
    return (sum(1 for x, y in zip(a, s, strict=True) if x and not y),
            sum(1 for x, y in zip(a, s, strict=True) if y and not x))


def mcnemar_paired(first: Iterable[bool], second: Iterable[bool]) -> McNemar:
    """:func:`mcnemar_exact` on paired outcomes (same missions, two methods)."""
    return mcnemar_exact(*discordant(first, second))


class PairedTest(NamedTuple):
    """Result of :func:`wilcoxon_paired`.

    Attributes
    ----------
    p_value
        Two-sided p-value of the Wilcoxon signed-rank test (``nan`` with no
        non-zero difference).
    n
        Number of pairs.
    median_diff
        Median of ``first - second`` over the pairs (``nan`` without pairs).
    """

    p_value: float
    n: int
    median_diff: float


def wilcoxon_paired(first: Iterable[float], second: Iterable[float]) -> PairedTest:
    """Two-sided Wilcoxon signed-rank test of paired values (e.g. completion times on the same missions).

    Pairs where either value is not finite are dropped. scipy's
    ``wilcoxon`` (exact distribution for small samples without ties, normal
    approximation otherwise; zero differences dropped, ``zero_method="wilcox"``).

    Raises
    ------
    ValueError
        If the two sequences differ in length.
    """
    a, b = [float(x) for x in first], [float(x) for x in second]
    if len(a) != len(b):
        raise ValueError(f"paired values need equal lengths, got {len(a)} and {len(b)}")
    pairs = [(x, y) for x, y in zip(a, b, strict=True) if math.isfinite(x) and math.isfinite(y)]
    n = len(pairs)
    if n == 0:
        return PairedTest(math.nan, 0, math.nan)
    diffs = sorted(x - y for x, y in pairs)
    med = diffs[n // 2] if n % 2 else 0.5 * (diffs[n // 2 - 1] + diffs[n // 2])
    if not any(d != 0.0 for d in diffs):
        return PairedTest(math.nan, n, med)
    from scipy.stats import wilcoxon

    res = wilcoxon([x for x, _ in pairs], [y for _, y in pairs], zero_method="wilcox",
                   alternative="two-sided")
    return PairedTest(float(res.pvalue), n, med)


__all__ = ["McNemar", "PairedTest", "discordant", "mcnemar_exact", "mcnemar_paired",
           "wilcoxon_paired"]
