"""Statistics against known values: Wilson intervals, McNemar's exact test, paired differences."""

import numpy as np
import pytest
from scipy.stats import binomtest

from lfd_sim.core.errors import InputError
from lfd_sim.stats.proportions import (PairedTable, compare_paired, mcnemar_exact, newcombe_paired_difference, paired_table,
                           wald_paired_difference, wilson_interval)

Z = 1.959963984540054


@pytest.mark.parametrize("k, n, low, high", [
    (0, 10, 0.0, 0.27753),  # z^2 / (n + z^2)
    (10, 10, 0.72247, 1.0),
    (5, 10, 0.23659, 0.76341),
    (1, 20, 0.00888, 0.23613),
    (15, 20, 0.53129, 0.88814),
])
def test_wilson_known_values(k, n, low, high):
    ci = wilson_interval(k, n)
    assert ci.estimate == pytest.approx(k / n)
    assert ci.low == pytest.approx(low, abs=1e-5)
    assert ci.high == pytest.approx(high, abs=1e-5)


def test_wilson_matches_the_formula_by_hand():
    for k, n in [(3, 7), (12, 40), (39, 40)]:
        p = k / n
        centre = (p + Z**2 / (2 * n)) / (1 + Z**2 / n)
        half = Z / (1 + Z**2 / n) * np.sqrt(p * (1 - p) / n + Z**2 / (4 * n**2))
        ci = wilson_interval(k, n)
        assert (ci.low, ci.high) == pytest.approx((centre - half, centre + half), abs=1e-12)


def test_wilson_empty_and_bad_input():
    ci = wilson_interval(0, 0)
    assert np.isnan(ci.estimate) and (ci.low, ci.high) == (0.0, 1.0)
    assert wilson_interval(0, 20).low == 0.0 and wilson_interval(20, 20).high == 1.0
    for bad in [(3, 2), (-1, 4), (1.5, 4)]:
        with pytest.raises(InputError, match="successes"):
            wilson_interval(*bad)
    with pytest.raises(InputError, match="confidence"):
        wilson_interval(1, 2, confidence=1.5)


@pytest.mark.parametrize("b, c", [(0, 1), (1, 9), (3, 3), (2, 7), (0, 6), (10, 4), (15, 30)])
def test_mcnemar_equals_binomtest(b, c):
    assert mcnemar_exact(b, c) == pytest.approx(binomtest(b, b + c, 0.5).pvalue, rel=1e-12)


def test_mcnemar_by_hand():
    assert mcnemar_exact(1, 9) == pytest.approx(22 / 1024)  # 2 (C(10,0) + C(10,1)) / 2^10
    assert mcnemar_exact(0, 5) == pytest.approx(2 / 32)
    assert mcnemar_exact(0, 0) == 1.0
    assert mcnemar_exact(4, 4) == 1.0


def test_paired_table_and_compare():
    a = [True, True, False, False, True, False]
    b = [True, False, True, True, True, False]
    assert paired_table(a, b) == PairedTable(both=2, only_a=1, only_b=2, neither=1)
    cmp = compare_paired(a, b)
    assert cmp.p_value == pytest.approx(1.0)
    assert cmp.difference.estimate == pytest.approx(1 / 6)
    with pytest.raises(InputError, match="equal length"):
        paired_table([True], [True, False])


def test_wald_paired_difference_by_hand():
    t = PairedTable(both=12, only_a=9, only_b=2, neither=21)  # n = 44
    ci = wald_paired_difference(t)
    half = Z * np.sqrt(11 - 49 / 44) / 44
    assert ci.estimate == pytest.approx(-7 / 44)
    assert (ci.low, ci.high) == pytest.approx((-7 / 44 - half, -7 / 44 + half))


def test_newcombe_reduces_to_the_unpaired_square_and_add_when_uncorrelated():
    t = PairedTable(both=4, only_a=4, only_b=6, neither=6)  # phi = (24 - 24) / ... = 0
    n = t.n
    pa, pb = 8 / n, 10 / n
    _, la, ua = wilson_interval(8, n)
    _, lb, ub = wilson_interval(10, n)
    ci = newcombe_paired_difference(t)
    assert ci.low == pytest.approx(pb - pa - np.hypot(pb - lb, ua - pa))
    assert ci.high == pytest.approx(pb - pa + np.hypot(ub - pb, pa - la))


def test_newcombe_properties():
    for t in [PairedTable(5, 0, 5, 0), PairedTable(0, 10, 0, 0), PairedTable(8, 1, 3, 8), PairedTable(20, 0, 0, 0)]:
        ci = newcombe_paired_difference(t)
        assert -1.0 <= ci.low <= ci.estimate <= ci.high <= 1.0
        swapped = newcombe_paired_difference(PairedTable(t.both, t.only_b, t.only_a, t.neither))
        assert (swapped.low, swapped.high) == pytest.approx((-ci.high, -ci.low))
    same = newcombe_paired_difference(PairedTable(7, 0, 0, 3))
    assert same.estimate == 0 and same.low < 0 < same.high
    # a positive correlation narrows the interval against the uncorrelated case
    # same margins (10/20 each): positively correlated outcomes give a narrower interval than uncorrelated
    wide, narrow = newcombe_paired_difference(PairedTable(5, 5, 5, 5)), newcombe_paired_difference(PairedTable(9, 1, 1, 9))
    assert narrow.high - narrow.low < wide.high - wide.low
    assert np.isnan(newcombe_paired_difference(PairedTable(0, 0, 0, 0)).estimate)
