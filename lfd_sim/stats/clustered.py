"""Success rates over demonstration sets: trials clustered in sets, intervals and tests that know it.

A level's rate depends on which demonstrations a seed drew: trials that share a set of demonstrations
are not independent, and the variation between sets is usually larger than the binomial noise of one
set's placements. Here a *set* is a cluster of trials (all the placements evaluated on one set of
demonstrations), and every method is played on the same sets and placements.

- :func:`clustered_interval`: the rate over sets and placements with the interval of Korn and Graubard
  (1998): the Clopper-Pearson interval at the effective sample size n / deff, where the design effect
  deff comes from the between-set variance (never below 1) and the degrees of freedom are the sets'
  (K - 1). It stays in [0, 1], contains the pooled rate, is as wide as the pooled Clopper-Pearson
  interval when the sets agree and wider when they differ. It is the interval the U.S. National Center
  for Health Statistics prescribes for proportions from clustered samples.
- :func:`cmh_test`: Cochran-Mantel-Haenszel's test of two methods stratified by set (statsmodels'
  ``StratifiedTable``): is there a difference on these sets, each set compared with itself.
- :func:`set_t_test`: the sets as replicates (scipy's one-sample t-test of the per-set differences):
  does the difference hold for sets not yet drawn. With K sets it has K - 1 degrees of freedom; it is
  the stricter of the two.

What each needs (:data:`MIN_SETS`), and what the harness reports where it is not met (None with the
reason, never a p of 0 or an interval of zero width):

- the interval over sets: at least :data:`MIN_SETS_FOR_INTERVAL` (3) sets. With 2 its variance has one
  degree of freedom (t_1 = 12.7 against 1.96) and the interval spans about 0-100% whatever the rates,
  10/10 in both sets included; with 1 set the trials are one set's and Wilson's interval is the one;
- the t-test over sets: at least 2 sets *and* per-set differences that are not all equal. Where every
  set gives the same difference the spread between sets is estimated as 0 and the t statistic is 0/0
  or infinite: the test cannot say whether the difference holds for sets not drawn;
- CMH: one set or more, of which one is informative (both methods neither always nor never successful).
- :func:`power`: how often each test finds a difference of a given size with K sets of N trials,
  simulated from a measured between-set spread (:func:`between_set_sd`).

Pure numpy/scipy/statsmodels; statsmodels is imported where it is used.
"""

from __future__ import annotations

from typing import Any, NamedTuple, Sequence

import numpy as np

from lfd_sim.core.errors import InputError

KG_METHOD = ("Korn-Graubard (1998): Clopper-Pearson at the effective sample size n/deff (deff from the "
             "between-set variance, at least 1), degrees of freedom K - 1")
CMH_METHOD = "Cochran-Mantel-Haenszel test stratified by demonstration set (statsmodels StratifiedTable)"
T_METHOD = "one-sample t-test of the per-set differences (scipy.stats.ttest_1samp), K - 1 degrees of freedom"

MIN_SETS_FOR_INTERVAL = 3
SAME_DIFFERENCE = 1e-9  # per-set differences whose SD is below this are the same difference (rounding aside)
"""The fewest demonstration sets for which the harness gives an interval over sets (Korn-Graubard)."""
MIN_SETS = {"interval over sets (Korn-Graubard)": MIN_SETS_FOR_INTERVAL,
            "t-test over sets": 2, "Cochran-Mantel-Haenszel": 1}
"""The fewest sets each statistic needs (the t-test also needs per-set differences that differ)."""


def too_few_sets_for_interval(sets: int) -> str:
    """Why there is no interval over ``sets`` (< :data:`MIN_SETS_FOR_INTERVAL`) sets, in a sentence."""
    return (f"{sets} demonstration sets: too few for an interval over sets (it needs {MIN_SETS_FOR_INTERVAL}; with 2 "
            "the between-set variance has one degree of freedom and the interval spans about 0-100% whatever the rates)")


def rate_interval(s: dict[str, Any]) -> list[float] | None:
    """The interval a table shows for a method's summary ``s``: over sets, Wilson's for one set (or a
    summary from before the sets), None where there are too few sets (``interval95_why`` says why)."""
    return s["interval95"] if "interval95" in s else s["wilson95"]


def interval_cell(s: dict[str, Any], unit: str = "%") -> str:
    """``rate_interval`` as "lo-hi%" (``unit`` after it) for the tables, or "no interval: K sets" where
    there is none."""
    ci = rate_interval(s)
    if ci is not None:
        return f"{100 * ci[0]:.0f}-{100 * ci[1]:.0f}{unit}"
    sets = s.get("sets", len(s.get("per_set") or []))
    return f"no interval: {sets} set{'' if sets == 1 else 's'}"


class ClusteredInterval(NamedTuple):
    """A rate over K sets: pooled estimate, [low, high], the design effect and the effective sample size."""

    estimate: float
    low: float
    high: float
    design_effect: float
    effective_n: float


class SetTest(NamedTuple):
    """The t-test over sets: the p-value and the mean difference's interval, or None for all three with
    ``reason`` saying why the sets cannot tell (too few, or no between-set variance to estimate)."""

    p_value: float | None
    low: float | None
    high: float | None
    reason: str | None = None


def _per_set(successes: Sequence[int], trials: Sequence[int]) -> tuple[np.ndarray, np.ndarray]:
    y = np.asarray(successes, dtype=float)
    n = np.asarray(trials, dtype=float)
    if y.ndim != 1 or y.shape != n.shape or y.size == 0:
        raise InputError(f"per-set counts: expected two equal non-empty 1-D sequences, got shapes {y.shape}, {n.shape}")
    if np.any(n < 1) or np.any(y < 0) or np.any(y > n) or np.any(y != np.round(y)) or np.any(n != np.round(n)):
        raise InputError(f"per-set counts: expected integers 0 <= successes <= trials, trials >= 1; "
                         f"got successes {y.tolist()}, trials {n.tolist()}")
    return y, n


def cluster_variance(successes: Sequence[int], trials: Sequence[int]) -> float:
    """The between-cluster (sandwich) variance of the pooled rate p = sum y / sum n over K >= 2 sets:
    K / (K - 1) * sum_k (y_k - p n_k)^2 / n^2 (the ratio estimator's linearised variance)."""
    y, n = _per_set(successes, trials)
    K = y.size
    if K < 2:
        raise InputError("cluster_variance: needs at least 2 sets")
    p = y.sum() / n.sum()
    return float(K / (K - 1) * np.sum((y - p * n) ** 2) / n.sum() ** 2)


def clustered_interval(successes: Sequence[int], trials: Sequence[int], confidence: float = 0.95) -> ClusteredInterval:
    """Korn and Graubard's (1998) interval of the pooled success rate of K sets of trials.

    successes, trials: (K,) per set. p = sum successes / sum trials; deff = var_cluster(p) / (p (1 - p) / n),
    at least 1 (and 1 where p is 0 or 1); the effective sample size n* = n / deff, times
    (t_{n-1} / t_{K-1})^2 for the K - 1 degrees of freedom of the variance; the interval is
    Clopper-Pearson's at x* = p n* successes of n* (statsmodels ``proportion_confint``, method "beta").
    K = 1 gives Clopper-Pearson on the one set's trials.
    """
    from scipy.stats import t as student_t
    from statsmodels.stats.proportion import proportion_confint

    if not 0.0 < confidence < 1.0:
        raise InputError(f"confidence: expected a value in (0, 1), got {confidence}")
    y, n = _per_set(successes, trials)
    total, k = float(n.sum()), float(y.sum())
    p = k / total
    K = y.size
    deff = 1.0
    if K >= 2 and 0.0 < p < 1.0:
        deff = max(1.0, cluster_variance(y, n) / (p * (1.0 - p) / total))
    n_eff = total / deff
    if K >= 2:
        q = 0.5 + confidence / 2.0
        n_eff *= (float(student_t.ppf(q, total - 1)) / float(student_t.ppf(q, K - 1))) ** 2 if total > 1 else 1.0
    low, high = proportion_confint(p * n_eff, n_eff, alpha=1.0 - confidence, method="beta")
    low = 0.0 if k == 0 else float(min(low, p))  # exact ends; the estimate always inside
    high = 1.0 if k == total else float(max(high, p))
    return ClusteredInterval(p, low, high, float(deff), float(n_eff))


def cmh_test(reference: Sequence[Sequence[bool]], other: Sequence[Sequence[bool]]) -> float:
    """Cochran-Mantel-Haenszel p-value of ``other`` against ``reference`` stratified by set.

    reference, other: per set, the outcomes of the set's trials (one 2 x 2 table of method x outcome
    per set). Treats the two methods' outcomes in a set as independent samples, which is conservative
    for outcomes paired on the same placements when they agree more often than chance. Sets where both
    methods always or never succeed carry no information; with none informative the p-value is 1.
    Continuity-corrected (statsmodels ``StratifiedTable.test_null_odds(correction=True)``).
    """
    from statsmodels.stats.contingency_tables import StratifiedTable

    if len(reference) != len(other) or not len(reference):
        raise InputError(f"cmh_test: expected the same number (>= 1) of sets, got {len(reference)} and {len(other)}")
    tables = []
    for k, (a, b) in enumerate(zip(reference, other)):
        a, b = np.asarray(a, dtype=bool), np.asarray(b, dtype=bool)
        if a.size == 0 or b.size == 0:
            raise InputError(f"cmh_test: set {k} has no trials")
        tables.append([[a.sum(), (~a).sum()], [b.sum(), (~b).sum()]])
    arr = np.asarray(tables, dtype=float)  # (K, 2, 2)
    excess, var = _cmh_terms(arr[None])
    if not var[0] > 0:
        return 1.0
    if abs(excess[0]) <= 0.5:  # within the continuity correction: no evidence (statsmodels would square a
        return 1.0             # negative |excess| - 0.5 into a small positive statistic)
    informative = arr[_hypergeometric_var(arr) > 0].transpose(1, 2, 0)  # (2, 2, K') as statsmodels wants
    return float(StratifiedTable(informative).test_null_odds(correction=True).pvalue)


def _hypergeometric_var(tables: np.ndarray) -> np.ndarray:
    """Variance (..., K) of each 2 x 2 table's top-left cell given its margins (tables (..., K, 2, 2))."""
    row, col, tot = tables.sum(axis=-1), tables.sum(axis=-2), tables.sum(axis=(-1, -2))
    return row[..., 0] * row[..., 1] * col[..., 0] * col[..., 1] / (tot**2 * np.maximum(tot - 1, 1))


def _cmh_terms(tables: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For studies of stratified tables (S, K, 2, 2): the summed excess of the top-left cells over their
    expectations (S,) and the summed hypergeometric variances (S,)."""
    row, col, tot = tables.sum(axis=-1), tables.sum(axis=-2), tables.sum(axis=(-1, -2))
    excess = np.sum(tables[..., 0, 0] - row[..., 0] * col[..., 0] / tot, axis=-1)
    return excess, np.sum(_hypergeometric_var(tables), axis=-1)


def _cmh_p_many(tables: np.ndarray) -> np.ndarray:
    """:func:`cmh_test`'s p-value for many studies at once (S, K, 2, 2) -> (S,) (the same numbers: a test
    compares them with statsmodels'; the power simulation needs thousands)."""
    from scipy.stats import chi2

    excess, var = _cmh_terms(tables)
    stat = np.where(var > 0, np.maximum(np.abs(excess) - 0.5, 0.0) ** 2 / np.where(var > 0, var, 1.0), 0.0)
    return np.where((var > 0) & (np.abs(excess) > 0.5), chi2.sf(stat, 1), 1.0)


def set_t_test(differences: Sequence[float], confidence: float = 0.95) -> SetTest:
    """The sets as replicates: the two-sided p-value of the mean per-set difference being 0 and its
    t interval (mean +- t_{K-1} sd / sqrt(K), clipped to [-1, 1]).

    With fewer than 2 sets, or where every set gives the same difference (no between-set variance to
    estimate: the statistic is 0/0 or infinite), the sets cannot tell: p-value and interval are None and
    ``reason`` says why. Raises :class:`InputError` for differences that are not a 1-D finite sequence.
    """
    from scipy.stats import t as student_t
    from scipy.stats import ttest_1samp

    d = np.asarray(differences, dtype=float)
    if d.ndim != 1 or not np.all(np.isfinite(d)):
        raise InputError(f"set_t_test: expected a 1-D sequence of finite per-set differences, got {d.tolist()}")
    if d.size < 2:
        return SetTest(None, None, None, f"{d.size} demonstration set: the t-test over sets needs at least 2")
    mean = float(d.mean())
    sd = float(d.std(ddof=1))
    if sd <= SAME_DIFFERENCE:  # equal up to rounding: 0.4 - 1.0 and 0.2 - 0.8 differ in the 16th digit
        return SetTest(None, None, None,
                       f"every one of the {d.size} sets gave the same difference ({100 * mean:+.0f} pp): no "
                       "between-set variance to estimate, so the t-test cannot say whether it holds for new sets")
    half = float(student_t.ppf(0.5 + confidence / 2.0, d.size - 1)) * sd / np.sqrt(d.size)
    p = float(ttest_1samp(d, 0.0).pvalue)
    return SetTest(p, float(max(-1.0, mean - half)), float(min(1.0, mean + half)))


def between_set_sd(successes: Sequence[int], trials: Sequence[int]) -> float:
    """The spread [rate] of the sets' true rates, by the method of moments: the observed variance of the
    per-set rates less their mean binomial variance p_k (1 - p_k) / (n_k - 1) (unbiased), floored at 0."""
    y, n = _per_set(successes, trials)
    if y.size < 2:
        raise InputError("between_set_sd: needs at least 2 sets")
    r = y / n
    within = np.mean(r * (1 - r) / np.maximum(n - 1, 1))
    return float(np.sqrt(max(0.0, r.var(ddof=1) - within)))


class Power(NamedTuple):
    """Share of simulated studies in which each test finds the difference (p < alpha)."""

    cmh: float
    t_over_sets: float
    sets: int
    trials: int


def draw_set_rates(mean: float, sd: float, K: int, rng: np.random.Generator) -> np.ndarray:
    """K set rates from a beta distribution of ``mean`` and ``sd`` (a point mass where sd is 0)."""
    if sd <= 0:
        return np.full(K, mean)
    m = float(np.clip(mean, 1e-6, 1 - 1e-6))
    var = min(sd**2, 0.99 * m * (1 - m))
    s = m * (1 - m) / var - 1
    return rng.beta(m * s, (1 - m) * s, K)


def power(reference_rate: float, difference: float, sd_between: float, sets: int, trials: int,
          rng: np.random.Generator, studies: int = 2000, alpha: float = 0.05) -> Power:
    """Simulated power of :func:`cmh_test` and :func:`set_t_test` to find ``other`` - ``reference`` =
    ``difference`` with ``sets`` sets of ``trials`` placements each.

    Each study draws every set's rate of the reference method from a beta distribution of mean
    ``reference_rate`` and spread ``sd_between``; the other method's rate in that set is the same
    shifted by ``difference`` (clipped to [0, 1]): the sets vary, the difference does not. Outcomes
    are independent Bernoulli draws (no pairing), so the power of a paired design is if anything higher.
    All studies are drawn at once: the CMH p-values by :func:`_cmh_p_many` (equal to :func:`cmh_test`'s).
    """
    if sets < 2 or trials < 1 or studies < 1:
        raise InputError(f"power: expected sets >= 2, trials >= 1, studies >= 1; got {sets}, {trials}, {studies}")
    from scipy.stats import t as student_t

    p_ref = np.stack([draw_set_rates(reference_rate, sd_between, sets, rng) for _ in range(studies)])  # (S, K)
    p_other = np.clip(p_ref + difference, 0.0, 1.0)
    a = rng.binomial(trials, p_ref)  # (S, K) successes of each method per set
    b = rng.binomial(trials, p_other)
    tables = np.stack([np.stack([a, trials - a], -1), np.stack([b, trials - b], -1)], -2).astype(float)  # (S, K, 2, 2)
    found_cmh = np.mean(_cmh_p_many(tables) < alpha)
    d = (b - a) / trials  # (S, K) per-set differences
    mean, sd = d.mean(axis=1), d.std(axis=1, ddof=1)
    spread = sd > SAME_DIFFERENCE
    t = np.abs(mean) / np.where(spread, sd, 1.0) * np.sqrt(sets)  # set_t_test's statistic, all studies at once
    p_t = np.where(spread, 2.0 * student_t.sf(t, sets - 1), 1.0)  # no spread: the test cannot tell (set_t_test: None)
    return Power(float(found_cmh), float(np.mean(p_t < alpha)), sets, trials)
