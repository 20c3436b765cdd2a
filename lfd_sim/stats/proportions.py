"""Statistics for success rates: Wilson intervals, McNemar's exact test, paired differences.

Pure numpy/scipy. Two methods evaluated on the same placements give *paired* outcomes; the
2x2 table of a paired comparison is

    =================  ==============  ==============
                       B succeeds      B fails
    A succeeds         ``both``        ``only_a``
    A fails            ``only_b``      ``neither``
    =================  ==============  ==============

and only the discordant cells (``only_a``, ``only_b``) carry evidence of a difference.
"""

from __future__ import annotations

from typing import NamedTuple, Sequence

import numpy as np
from scipy.stats import binom, norm

from lfd_sim.core.errors import InputError


class Interval(NamedTuple):
    """A confidence interval [low, high] around ``estimate``."""

    estimate: float
    low: float
    high: float


class PairedTable(NamedTuple):
    """Counts of a paired comparison of A and B (see the module docstring)."""

    both: int
    only_a: int
    only_b: int
    neither: int

    @property
    def n(self) -> int:
        return self.both + self.only_a + self.only_b + self.neither


class PairedComparison(NamedTuple):
    """A vs B on the same trials: the table, McNemar's exact p-value and rate(B) - rate(A) with its interval."""

    table: PairedTable
    p_value: float
    difference: Interval


def _z(confidence: float) -> float:
    if not 0.0 < confidence < 1.0:
        raise InputError(f"confidence: expected a value in (0, 1), got {confidence}")
    return float(norm.ppf(0.5 + confidence / 2.0))


def _counts(successes: int, n: int) -> tuple[int, int]:
    if int(n) != n or int(successes) != successes or n < 0 or not 0 <= successes <= n:
        raise InputError(f"successes/n: expected integers with 0 <= successes <= n, got {successes}/{n}")
    return int(successes), int(n)


def wilson_interval(successes: int, n: int, confidence: float = 0.95) -> Interval:
    """Wilson score interval for a binomial proportion (Wilson 1927).

    centre = (k + z^2/2) / (n + z^2), half width = z / (n + z^2) * sqrt(k (n - k) / n + z^2 / 4).
    Unlike the Wald interval it stays inside [0, 1] and does not collapse at k = 0 or k = n.
    n = 0 gives the uninformative (nan, 0, 1).
    """
    k, n = _counts(successes, n)
    if n == 0:
        return Interval(float("nan"), 0.0, 1.0)
    z = _z(confidence)
    centre = (k + z**2 / 2.0) / (n + z**2)
    half = z / (n + z**2) * np.sqrt(k * (n - k) / n + z**2 / 4.0)
    low = 0.0 if k == 0 else float(max(0.0, centre - half))  # exact ends: centre - half is 0 up to rounding
    high = 1.0 if k == n else float(min(1.0, centre + half))
    return Interval(k / n, low, high)


def paired_table(a: Sequence[bool], b: Sequence[bool]) -> PairedTable:
    """The 2x2 table of two outcome sequences (n,) on the same trials."""
    a, b = np.asarray(a, dtype=bool), np.asarray(b, dtype=bool)
    if a.shape != b.shape or a.ndim != 1:
        raise InputError(f"paired outcomes: expected two sequences of equal length, got shapes {a.shape}, {b.shape}")
    return PairedTable(int(np.sum(a & b)), int(np.sum(a & ~b)), int(np.sum(~a & b)), int(np.sum(~a & ~b)))


def mcnemar_exact(only_a: int, only_b: int) -> float:
    """Two-sided exact McNemar p-value from the discordant counts.

    Under H0 (equal success rates) each discordant pair is A's with probability 1/2, so
    p = min(1, 2 P[X <= min(only_a, only_b)]) with X ~ Binomial(only_a + only_b, 1/2); the
    binomial is symmetric, so this equals scipy.stats.binomtest's two-sided p-value.
    No discordant pair gives p = 1.
    """
    b, _ = _counts(only_a, only_a + only_b)
    c = int(only_b)
    m = b + c
    if m == 0:
        return 1.0
    return float(min(1.0, 2.0 * binom.cdf(min(b, c), m, 0.5)))


def newcombe_paired_difference(table: PairedTable, confidence: float = 0.95) -> Interval:
    """rate(B) - rate(A) on paired data with Newcombe's hybrid score interval (1998, method 10).

    Each marginal rate gets its Wilson interval (l_a, u_a), (l_b, u_b); the limits combine them
    with the correlation phi of the paired outcomes:
    low = D - sqrt((p_b - l_b)^2 - 2 phi (p_b - l_b)(u_a - p_a) + (u_a - p_a)^2), high likewise
    with the other ends. phi = (both * neither - only_a * only_b) / sqrt(product of the margins),
    0 where a margin is empty. It behaves well at small n and near 0 or 1, where the Wald interval
    on paired differences (:func:`wald_paired_difference`) is too narrow or leaves [-1, 1].
    """
    n = table.n
    if n == 0:
        return Interval(float("nan"), -1.0, 1.0)
    a, b, c, d = table.both, table.only_a, table.only_b, table.neither
    k_a, k_b = a + b, a + c
    p_a, p_b = k_a / n, k_b / n
    _, l_a, u_a = wilson_interval(k_a, n, confidence)
    _, l_b, u_b = wilson_interval(k_b, n, confidence)
    margins = float(k_a) * (c + d) * k_b * (b + d)
    phi = (a * d - b * c) / np.sqrt(margins) if margins > 0 else 0.0
    diff = p_b - p_a
    low = diff - np.sqrt(max(0.0, (p_b - l_b) ** 2 - 2 * phi * (p_b - l_b) * (u_a - p_a) + (u_a - p_a) ** 2))
    high = diff + np.sqrt(max(0.0, (u_b - p_b) ** 2 - 2 * phi * (u_b - p_b) * (p_a - l_a) + (p_a - l_a) ** 2))
    return Interval(float(diff), float(max(-1.0, low)), float(min(1.0, high)))


def wald_paired_difference(table: PairedTable, confidence: float = 0.95) -> Interval:
    """rate(B) - rate(A) with the Wald interval: D +- z sqrt(b + c - (c - b)^2 / n) / n (for comparison)."""
    n = table.n
    if n == 0:
        return Interval(float("nan"), -1.0, 1.0)
    b, c = table.only_a, table.only_b
    diff = (c - b) / n
    half = _z(confidence) * np.sqrt(max(0.0, b + c - (c - b) ** 2 / n)) / n
    return Interval(float(diff), float(diff - half), float(diff + half))


def compare_paired(a: Sequence[bool], b: Sequence[bool], confidence: float = 0.95) -> PairedComparison:
    """B against A on the same trials: McNemar's exact test and Newcombe's interval of rate(B) - rate(A)."""
    table = paired_table(a, b)
    return PairedComparison(table, mcnemar_exact(table.only_a, table.only_b),
                            newcombe_paired_difference(table, confidence))
