"""Products of Gaussians (Eqs. 3.5-3.7), Cholesky with jitter and sampling (Algorithm A.1)."""

from __future__ import annotations

import numpy as np
import pytest

from lfd_sim.core.errors import InputError, NumericalError
from lfd_sim.learn.gaussian import cholesky_jitter, gaussian_product, sample_gp_posterior, sample_mvn
from lfd_sim.learn.gp import GaussianProcess


def _spd(rng: np.random.Generator, d: int) -> np.ndarray:
    a = rng.standard_normal((d, d))
    return a @ a.T + 0.5 * np.eye(d)


def _log_mvn(x: np.ndarray, mean: np.ndarray, cov: np.ndarray) -> float:
    d = x - mean
    _, logdet = np.linalg.slogdet(cov)
    return float(-0.5 * d @ np.linalg.solve(cov, d) - 0.5 * logdet - 0.5 * len(x) * np.log(2 * np.pi))


def test_two_gaussians_match_eq_3_6_and_3_7() -> None:
    rng = np.random.default_rng(0)
    m1, m2, s1, s2 = rng.standard_normal(3), rng.standard_normal(3), _spd(rng, 3), _spd(rng, 3)
    res = gaussian_product([m1, m2], [s1, s2])
    s3 = np.linalg.inv(np.linalg.inv(s1) + np.linalg.inv(s2))  # Eq. 3.6c (reference only)
    m3 = s3 @ (np.linalg.solve(s1, m1) + np.linalg.solve(s2, m2))  # Eq. 3.6b
    np.testing.assert_allclose(res.cov, s3, atol=1e-12)
    np.testing.assert_allclose(res.mean, m3, atol=1e-12)
    np.testing.assert_allclose(res.precision @ res.cov, np.eye(3), atol=1e-10)
    assert res.log_normalizer == pytest.approx(_log_mvn(m1, m2, s1 + s2), abs=1e-10)  # Eq. 3.7
    mean, cov = res  # unpacks as a pair
    assert mean is res.mean and cov is res.cov


def test_product_identity_pointwise() -> None:
    rng = np.random.default_rng(1)
    ms, ss = [rng.standard_normal(2) for _ in range(3)], [_spd(rng, 2) for _ in range(3)]
    res = gaussian_product(ms, ss)
    x = rng.standard_normal(2)
    lhs = sum(_log_mvn(x, m, s) for m, s in zip(ms, ss))
    assert lhs == pytest.approx(res.log_normalizer + _log_mvn(x, res.mean, res.cov), abs=1e-10)


def test_symmetric_and_associative() -> None:
    rng = np.random.default_rng(2)
    ms, ss = [rng.standard_normal(4) for _ in range(3)], [_spd(rng, 4) for _ in range(3)]
    ab = gaussian_product(ms[:2], ss[:2])
    ba = gaussian_product(ms[1::-1], ss[1::-1])
    np.testing.assert_allclose(ab.mean, ba.mean, atol=1e-12)
    np.testing.assert_allclose(ab.cov, ba.cov, atol=1e-12)
    abc = gaussian_product(ms, ss)
    ab_c = gaussian_product([ab.mean, ms[2]], [ab.cov, ss[2]])
    np.testing.assert_allclose(ab_c.mean, abc.mean, atol=1e-10)
    np.testing.assert_allclose(ab_c.cov, abc.cov, atol=1e-10)
    assert ab.log_normalizer + ab_c.log_normalizer == pytest.approx(abc.log_normalizer, abs=1e-10)


def test_rank_deficient_precisions() -> None:
    rng = np.random.default_rng(3)
    j1, j2 = rng.standard_normal((3, 5)), rng.standard_normal((2, 5))  # task-space Jacobians
    s1, s2 = _spd(rng, 3), _spd(rng, 2)
    p1, p2 = j1.T @ np.linalg.solve(s1, j1), j2.T @ np.linalg.solve(s2, j2)  # ranks 3 and 2
    assert np.linalg.matrix_rank(p1) == 3 and np.linalg.matrix_rank(p2) == 2
    m1, m2 = rng.standard_normal(5), rng.standard_normal(5)
    res = gaussian_product([m1, m2], precisions=[p1, p2])
    np.testing.assert_allclose((p1 + p2) @ res.mean, p1 @ m1 + p2 @ m2, atol=1e-10)
    np.testing.assert_allclose(res.cov @ (p1 + p2), np.eye(5), atol=1e-9)
    assert res.log_normalizer is None
    # full-rank precisions give the same as the covariances they invert
    c1, c2 = _spd(rng, 5), _spd(rng, 5)
    a = gaussian_product([m1, m2], [c1, c2])
    b = gaussian_product([m1, m2], precisions=[np.linalg.inv(c1), np.linalg.inv(c2)])
    np.testing.assert_allclose(a.mean, b.mean, atol=1e-10)


def test_singular_sum_and_bad_input() -> None:
    p = np.diag([1.0, 0.0])
    with pytest.raises(NumericalError, match="singular"):
        gaussian_product([np.zeros(2), np.ones(2)], precisions=[p, p])
    with pytest.raises(InputError, match="exactly one"):
        gaussian_product([np.zeros(2)])
    with pytest.raises(InputError, match=r"covariances\[1\]"):
        gaussian_product([np.zeros(2), np.zeros(2)], [np.eye(2), np.eye(3)])
    with pytest.raises(InputError, match=r"means\[0\]"):
        gaussian_product([np.array([np.nan, 0.0])], [np.eye(2)])
    with pytest.raises(InputError, match="symmetric"):
        gaussian_product([np.zeros(2)], [np.array([[1.0, 0.5], [0.0, 1.0]])])


def test_cholesky_jitter() -> None:
    v = np.array([1.0, 2.0, 3.0])
    low_rank = np.outer(v, v)  # PSD, singular
    chol = cholesky_jitter(low_rank)
    np.testing.assert_allclose(chol @ chol.T, low_rank, atol=1e-6)
    with pytest.raises(NumericalError, match="jitter"):
        cholesky_jitter(-np.eye(3))
    with pytest.raises(NumericalError, match="NaN"):
        cholesky_jitter(np.full((2, 2), np.nan))


def test_sample_mvn_moments_and_determinism() -> None:
    rng = np.random.default_rng(4)
    mean, cov = rng.standard_normal(3), _spd(rng, 3)
    x = sample_mvn(mean, cov, 40_000, np.random.default_rng(5))
    assert x.shape == (40_000, 3)
    np.testing.assert_allclose(x.mean(0), mean, atol=0.05)
    np.testing.assert_allclose(np.cov(x.T), cov, atol=0.1 * np.abs(cov).max())
    np.testing.assert_array_equal(sample_mvn(mean, cov, 5, 7), sample_mvn(mean, cov, 5, 7))
    assert not np.array_equal(sample_mvn(mean, cov, 5, 7), sample_mvn(mean, cov, 5, 8))
    singular = sample_mvn(np.zeros(3), np.ones((3, 3)), 10, 0)  # rank one: all components equal
    np.testing.assert_allclose(singular[:, 0], singular[:, 2], atol=1e-4)
    with pytest.raises(InputError):
        sample_mvn(np.zeros(2), np.eye(3), 1, 0)


def test_sample_gp_posterior() -> None:
    x = np.linspace(0, 5, 20)
    gp = GaussianProcess(1.0, 1.0, 1e-4).fit(x, np.sin(x), optimize=False)
    xs = np.linspace(0, 5, 200)  # dense grid: posterior covariance singular to rounding
    f = sample_gp_posterior(gp, xs, 3, np.random.default_rng(0))
    assert f.shape == (3, 200)
    np.testing.assert_allclose(f[:, ::20].mean(0), np.sin(xs[::20]), atol=0.1)
