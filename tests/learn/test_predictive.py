"""Prediction: (mean, variance) unchanged, plus the Student-t band of a new demonstration."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest
import scipy.stats

from lfd_sim.core.errors import InputError
from lfd_sim.learn.gp import GaussianProcess
from lfd_sim.learn.hgp import HeteroscedasticGP
from lfd_sim.learn.multi import fit_independent
from lfd_sim.learn.predictive import Prediction, band_multiplier, correlated_mean_correction, replicate_dof


def _demos(n: int = 6, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    t = np.linspace(0, 1, 40)
    x = np.tile(t, n)
    return x, np.sin(3 * x) + 0.05 * rng.standard_normal(x.size)


def test_prediction_is_the_old_pair() -> None:
    m, v = np.arange(3.0), np.ones(3)
    p = Prediction(m, v, dof=4.0)
    mean, var = p
    assert mean is m and var is v and p[0] is m and len(p) == 2 and p == (m, v)
    assert p.mean is m and p.variance is v and p.dof == 4.0
    q = pickle.loads(pickle.dumps(p))
    assert q.dof == 4.0 and np.array_equal(q.mean, m)
    assert p._replace(mean=m + 1).dof == math.inf  # replaced pairs fall back to the Gaussian band


def test_interval_is_student_t() -> None:
    p = Prediction(np.array([1.0, 2.0]), np.array([4.0, 1.0]), dof=5.0, observation_noise=0.0)
    lo, hi = p.interval(0.95)
    q = scipy.stats.t.ppf(0.975, 5)
    np.testing.assert_allclose(hi, [1 + 2 * q, 2 + q])
    np.testing.assert_allclose(lo, [1 - 2 * q, 2 - q])
    g = Prediction(np.zeros(1), np.ones(1)).interval(0.95)
    assert g[1][0] == pytest.approx(1.959964, abs=1e-6)
    assert band_multiplier(0.5, 1.0) == pytest.approx(1.0)  # Cauchy quartile
    y = np.array([0.3, 2.5])
    np.testing.assert_allclose(p.log_density(y), scipy.stats.t.logpdf(y, 5, p.mean, np.sqrt(p.variance)))


def test_full_cov_interval_uses_the_diagonal() -> None:
    cov = np.array([[4.0, 1.0], [1.0, 9.0]])
    lo, hi = Prediction(np.zeros(2), cov).interval(0.5)
    np.testing.assert_allclose(hi, scipy.stats.norm.ppf(0.75) * np.array([2.0, 3.0]))


def test_correlated_mean_correction() -> None:
    np.testing.assert_allclose(correlated_mean_correction([0.01, 0.5], [1.0, 1.0], 4.0), [0.19, 0.0])
    assert np.all(correlated_mean_correction([0.01], [1.0], math.inf) == 0.0)


def test_mean_and_variance_are_those_of_before() -> None:
    """The bands add attributes only: predict's pair is the latent posterior / predictive of Alg. 2.1 / 3.1."""
    x, y = _demos(4)
    t = np.linspace(0, 1, 5)
    gp = GaussianProcess().fit(x, y)
    mean, var = gp.predict(t)
    ks = gp.kernel_(t[:, None], gp.groups_.inputs)
    np.testing.assert_allclose(mean, ks @ gp.alpha_, rtol=1e-12)
    h = HeteroscedasticGP(seed=0).fit(x, y)
    m2, v2 = h.predict(t)
    lm, lv = h.gp_.predict(t)
    np.testing.assert_array_equal(m2, lm)
    np.testing.assert_array_equal(v2, lv + h.noise_variance(t))


def test_replicate_dof() -> None:
    assert replicate_dof(np.full(10, 6.0)) == 5.0
    assert replicate_dof(np.ones(10)) == math.inf


def test_models_carry_dof_and_keep_their_numbers() -> None:
    x, y = _demos(6)
    t = np.linspace(0, 1, 9)
    gp = GaussianProcess().fit(x, y)
    p = gp.predict(t)
    sn2 = gp.noise_variance_
    assert gp.dof_ == 5.0 and p.dof == 5.0
    # a new demonstration: the noise, and the mean uncertain by at least sigma_n^2 / n
    np.testing.assert_allclose(p.observation_noise, sn2 + np.maximum(sn2 / 6 - p.variance, 0.0))
    lo, hi = p.interval(0.8)
    half = scipy.stats.t.ppf(0.9, 5) * np.sqrt(np.maximum(p.variance, sn2 / 6) + sn2)
    np.testing.assert_allclose(hi - p.mean, half)
    h = HeteroscedasticGP(seed=0).fit(x, y)
    ph = h.predict(t)
    r = h.noise_variance(t)
    assert ph.dof == 5.0
    np.testing.assert_allclose(ph.observation_noise, correlated_mean_correction(ph.variance - r, r, 5.0))
    lat = h.predict_latent(t)
    np.testing.assert_allclose(lat.interval(0.95)[1], ph.interval(0.95)[1])
    both = fit_independent(x, np.column_stack([y, 2 * y]), heteroscedastic=True, seed=0)
    pm = both.predict(t)
    np.testing.assert_array_equal(pm.dof, [5.0, 5.0])
    mean, var = pm
    assert mean.shape == (9, 2) and pm.interval(0.95)[0].shape == (9, 2)
    assert GaussianProcess().fit(np.linspace(0, 1, 20), np.sin(np.linspace(0, 1, 20))).dof_ == math.inf
    assert GaussianProcess(predictive_dof=3.0).fit(x, y).predict(t).dof == 3.0


def test_bad_level_and_dof_raise() -> None:
    p = Prediction(np.zeros(2), np.ones(2), dof=3.0)
    for bad in (0.0, 1.0, 1.5, -0.1):
        with pytest.raises(InputError, match="level must be in"):
            p.interval(bad)
    with pytest.raises(InputError, match="predictive_dof"):
        GaussianProcess(predictive_dof=0.0)
    with pytest.raises(InputError, match="shape"):
        p.log_density(np.zeros(3))
