"""Rates over demonstration sets (lfd_sim.stats.clustered): intervals that know the sets, stratified tests.

References: statsmodels' Clopper-Pearson and Mantel-Haenszel, scipy's t-test; coverage by simulation.
"""

import re

import numpy as np
import pytest
from statsmodels.stats.contingency_tables import StratifiedTable
from statsmodels.stats.proportion import proportion_confint

from lfd_sim.core.errors import InputError
from lfd_sim.stats.clustered import (_cmh_p_many, draw_set_rates, between_set_sd, cluster_variance, clustered_interval,
                                    cmh_test, power, set_t_test)
from lfd_sim.eval.report import method_summary
from lfd_sim.stats.proportions import wilson_interval


def test_one_set_is_clopper_pearson_and_equal_sets_cost_only_the_degrees_of_freedom():
    one = clustered_interval([7], [10])
    assert (one.low, one.high) == pytest.approx(proportion_confint(7, 10, method="beta"))
    same = clustered_interval([7, 7, 7, 7, 7], [10] * 5)
    assert same.design_effect == 1.0 and same.estimate == 0.7
    assert same.low <= 0.7 <= same.high


def test_sets_that_differ_widen_the_interval_beyond_wilsons():
    spread = clustered_interval([9, 7, 9, 7, 4], [10] * 5)  # the thesis method's per-set rates at hard
    w = wilson_interval(36, 50)
    assert spread.design_effect > 1 and spread.low < w.low and spread.high > w.high
    assert spread.low <= spread.estimate == 0.72 <= spread.high


def test_the_ends_stay_exact_and_bad_counts_are_refused():
    assert clustered_interval([10, 10], [10, 10]).high == 1.0
    assert clustered_interval([0, 0, 0], [5, 5, 5]).low == 0.0
    for bad in (([11], [10]), ([1, 2], [3]), ([-1], [3]), ([], [])):
        with pytest.raises(InputError, match="per-set counts"):
            clustered_interval(*bad)


def test_cluster_variance_is_the_sandwich_of_the_pooled_rate():
    y, n = np.array([9, 7, 9, 7, 4]), np.array([10] * 5)
    p = y.sum() / n.sum()
    assert cluster_variance(y, n) == pytest.approx(5 / 4 * np.sum((y - p * n) ** 2) / n.sum() ** 2)
    # equal set sizes: the variance of the per-set rates over K
    assert cluster_variance(y, n) == pytest.approx(np.var(y / n, ddof=1) / 5)


def test_the_interval_covers_the_mean_rate_of_new_sets_where_wilson_does_not():
    # sets whose true rates spread by 0.15 around 0.72 (as measured at hard), 5 sets of 10 placements:
    # measured with 1000 studies, Korn-Graubard covered 98.5% and the pooled Wilson interval 84%
    rng = np.random.default_rng(7)
    covered = wilson = 0
    studies = 300
    for _ in range(studies):
        y = rng.binomial(10, draw_set_rates(0.72, 0.15, 5, rng))
        ci = clustered_interval(y, [10] * 5)
        w = wilson_interval(int(y.sum()), 50)
        covered += ci.low <= 0.72 <= ci.high
        wilson += w.low <= 0.72 <= w.high
    assert covered / studies >= 0.95 > wilson / studies  # margin: 3.5 points under the measured 98.5%


def test_cmh_matches_statsmodels_and_needs_informative_sets():
    a = [[True] * 8 + [False] * 2, [True] * 5 + [False] * 5, [True] * 10]
    b = [[True] * 4 + [False] * 6, [True] * 3 + [False] * 7, [True] * 10]
    tables = np.array([[[8, 2], [4, 6]], [[5, 5], [3, 7]]], dtype=float).transpose(1, 2, 0)
    expected = StratifiedTable(tables).test_null_odds(correction=True).pvalue
    assert cmh_test(a, b) == pytest.approx(expected)
    many = np.array([[[[8, 2], [4, 6]], [[5, 5], [3, 7]], [[10, 0], [10, 0]]]], dtype=float)
    assert _cmh_p_many(many)[0] == pytest.approx(expected)
    assert cmh_test([[True] * 5] * 3, [[True] * 5] * 3) == 1.0  # every set 100% for both: nothing to test
    assert cmh_test([[True, False]], [[True, False]]) == 1.0  # no excess at all
    with pytest.raises(InputError, match="same number"):
        cmh_test(a, b[:2])


def test_t_over_sets_is_scipys_and_handles_equal_differences():
    from scipy.stats import ttest_1samp

    d = [0.0, 0.1, -0.1, 0.2, 0.6]
    r = set_t_test(d)
    assert r.p_value == pytest.approx(ttest_1samp(d, 0.0).pvalue) and r.low < np.mean(d) < r.high
    with pytest.raises(InputError, match="finite"):
        set_t_test([0.1, float("nan")])


@pytest.mark.parametrize("d, why", [([0.0, 0.0, 0.0], "same difference \\(\\+0 pp\\)"),
                                    ([0.4, 0.4], "same difference \\(\\+40 pp\\)"),
                                    ([0.4 - 1.0, 0.2 - 0.8, 0.4 - 1.0], "same difference \\(-60 pp\\)"),  # rounding
                                    ([0.1], "needs at least 2")])
def test_t_over_sets_says_when_the_sets_cannot_tell(d, why):
    """No between-set variance (every set the same difference) or one set: no p of 0 or 1 and no
    interval of zero width, but None and the reason."""
    r = set_t_test(d)
    assert (r.p_value, r.low, r.high) == (None, None, None)
    assert re.search(why, r.reason)


def test_between_set_spread_by_moments():
    assert between_set_sd([5, 5, 5, 5], [10] * 4) == 0.0
    assert between_set_sd([10, 0, 10, 0], [10] * 4) > 0.4


def test_power_grows_with_sets_and_with_the_difference():
    rng = np.random.default_rng(0)
    small = power(0.7, 0.2, 0.15, sets=3, trials=10, rng=rng, studies=400)
    large = power(0.7, 0.2, 0.15, sets=10, trials=20, rng=rng, studies=400)
    none = power(0.7, 0.0, 0.15, sets=5, trials=20, rng=rng, studies=400)
    assert small.cmh < large.cmh and small.t_over_sets < large.t_over_sets
    assert none.cmh <= 0.08 and none.t_over_sets <= 0.08  # no difference: the tests' level, about 5%
    with pytest.raises(InputError, match="sets >= 2"):
        power(0.7, 0.1, 0.1, sets=1, trials=10, rng=rng)


def test_method_summary_over_sets():
    def recs(per_set):
        return [{"set": k, "trial": i, "success": i < s, "failure": None if i < s else "dropped", "wall_time_s": 1.0}
                for k, s in enumerate(per_set) for i in range(10)]

    s = method_summary(recs([9, 7, 9, 7, 4]))
    assert s["sets"] == 5 and s["per_set"] == [0.9, 0.7, 0.9, 0.7, 0.4] and s["rate"] == 0.72
    assert s["interval95"][0] < s["wilson95"][0] and s["interval95"][1] > s["wilson95"][1]
    one = method_summary(recs([7]))
    assert one["interval95"] == one["wilson95"] and one["per_set"] == [0.7]
    two = method_summary(recs([10, 10]))  # two sets: an interval over sets would span 0-100%, 10/10 included
    assert two["interval95"] is None and "needs 3" in two["interval95_why"] and two["per_set"] == [1.0, 1.0]


def test_interval_cell_counts_the_sets_of_a_suite_cell():
    # a suite's cell carries its per-set rates, not the harness's "sets" count: the sentence still names them
    from lfd_sim.stats.clustered import interval_cell

    assert interval_cell({"interval95": None, "wilson95": [0.0, 0.5], "per_set": [1.0, 1.0]}) == "no interval: 2 sets"
    assert interval_cell({"interval95": [0.31, 1.0], "per_set": [1.0, 1.0, 1.0]}, unit="") == "31-100"
