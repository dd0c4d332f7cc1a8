"""The statistics of method comparisons: exact paired tests, a two-sample test, Holm, Wilson.

:func:`mcnemar_exact` is the exact McNemar test on paired binary outcomes (e.g.
mission success of two planners on the same missions): only the discordant
pairs count, and under the null hypothesis (both methods succeed equally
often) each discordant pair is a fair coin, so the two-sided p-value is that
of an exact binomial test of ``b`` successes in ``b + c`` trials at 1/2.
:func:`wilcoxon_paired` tests paired values (scipy), :func:`two_sample_exact`
two independent success rates, :func:`holm` adjusts a family of p-values and
:func:`wilson` is the score interval of a success rate.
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


def two_sample_exact(k1: int, n1: int, k2: int, n2: int, *, method: str = "fisher") -> float:
    """Two-sided exact p-value that two success rates ``k1/n1`` and ``k2/n2`` are equal.

    For comparing our runs of a cell with the paper's own runs of it (the
    paper's percentage of 100 runs is ``k2`` of ``n2 = 100``): both samples
    carry sampling error, so a one-sample check of our interval against the
    paper's point value overstates differences.

    Parameters
    ----------
    k1, n1, k2, n2
        Successes and runs of the two samples (``0 <= k <= n``, ``n >= 1``).
    method
        ``"fisher"`` (Fisher's exact test, conditional on the margins) or
        ``"barnard"`` (Barnard's unconditional exact test, more powerful).

    Returns
    -------
    float
        The two-sided p-value (1.0 when both samples are all successes or all failures).
    """
    for k, n, name in ((k1, n1, "first"), (k2, n2, "second")):
        if not (int(n) >= 1 and 0 <= int(k) <= int(n)):
            raise ValueError(f"{name} sample: need 0 <= successes <= runs and runs >= 1, "
                             f"got {k} of {n}")
    table = [[int(k1), int(n1) - int(k1)], [int(k2), int(n2) - int(k2)]]
    if (k1 + k2) in (0, n1 + n2):
        return 1.0
    from scipy import stats

    if method == "fisher":
        return float(stats.fisher_exact(table, alternative="two-sided").pvalue)
    if method == "barnard":
        return float(stats.barnard_exact(table, alternative="two-sided").pvalue)
    raise ValueError(f"unknown method {method!r}; choose fisher or barnard")


def holm(p_values: Iterable[float]) -> list[float]:
    """Holm's step-down adjustment of a family of p-values (same order as given).

    A difference is significant at level ``alpha`` with the family-wise error
    controlled when its adjusted p-value is below ``alpha``. ``nan`` entries
    (no test) are kept as ``nan`` and do not count in the family.
    """
    ps = [float(p) for p in p_values]
    idx = sorted((i for i, p in enumerate(ps) if not math.isnan(p)), key=lambda i: ps[i])
    m = len(idx)
    out = [math.nan] * len(ps)
    running = 0.0
    for rank, i in enumerate(idx):
        running = max(running, min(1.0, (m - rank) * ps[i]))
        out[i] = running
    return out


def wilson(k: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """The Wilson score interval (in %) of a success rate ``k / n``; ``(nan, nan)`` when ``n = 0``.

    ``z`` is the normal quantile of the level (default: 95 %).
    """
    if n == 0:
        return math.nan, math.nan
    p = k / n
    den = 1 + z * z / n
    mid = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return 100.0 * max(0.0, mid - half), 100.0 * min(1.0, mid + half)


__all__ = ["McNemar", "PairedTest", "discordant", "holm", "mcnemar_exact", "mcnemar_paired",
           "two_sample_exact", "wilcoxon_paired", "wilson"]
