"""GaussianProcess: Algorithm 2.1 closed forms, LML gradient, ML-II, exact collapse, robustness."""

from __future__ import annotations

import numpy as np
import pytest

from lfd_sim.core.errors import InputError
from lfd_sim.learn.gp import GaussianProcess
from lfd_sim.learn.kernels import Matern52, SquaredExponential
from lfd_sim.learn.repeats import collapse_repeats, group_inputs


def _se(a: np.ndarray, b: np.ndarray, ell: float, sf2: float) -> np.ndarray:
    return sf2 * np.exp(-0.5 * (a[:, None] - b[None]) ** 2 / ell**2)


def _reference(x, y, xs, ell, sf2, sn2):  # textbook formulas with np.linalg.solve
    ky = _se(x, x, ell, sf2) + sn2 * np.eye(len(x))
    ks = _se(xs, x, ell, sf2)
    mean = ks @ np.linalg.solve(ky, y)
    cov = _se(xs, xs, ell, sf2) - ks @ np.linalg.solve(ky, ks.T)
    _, logdet = np.linalg.slogdet(ky)
    lml = -0.5 * y @ np.linalg.solve(ky, y) - 0.5 * logdet - 0.5 * len(x) * np.log(2 * np.pi)
    return mean, cov, lml


def _data(n: int = 40, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    x = np.sort(rng.uniform(0, 6, n))
    return x, np.cos(2 * x) + 0.05 * rng.standard_normal(n)


def test_matches_textbook_formulas() -> None:
    x, y = _data()
    xs = np.linspace(-1, 7, 25)
    gp = GaussianProcess(0.7, 1.2, 0.01).fit(x, y, optimize=False)
    mean, cov, lml = _reference(x, y, xs, 0.7, 1.2, 0.01)
    m, v = gp.predict(xs)
    np.testing.assert_allclose(m, mean, atol=1e-9)
    np.testing.assert_allclose(v, np.diag(cov), atol=1e-9)
    np.testing.assert_allclose(gp.predict(xs, full_cov=True).variance, cov, atol=1e-9)
    assert gp.log_marginal_likelihood() == pytest.approx(lml, rel=1e-10)


def test_one_training_point_closed_form() -> None:
    ell, sf2, sn2, x1, y1 = 0.8, 2.0, 0.3, 1.0, 1.7
    gp = GaussianProcess(ell, sf2, sn2).fit([x1], [y1], optimize=False)
    xs = np.array([0.0, 1.0, 2.5])
    k = sf2 * np.exp(-0.5 * (xs - x1) ** 2 / ell**2)
    m, v = gp.predict(xs)
    np.testing.assert_allclose(m, k * y1 / (sf2 + sn2))
    np.testing.assert_allclose(v, sf2 - k**2 / (sf2 + sn2))
    ref = -0.5 * y1**2 / (sf2 + sn2) - 0.5 * np.log(2 * np.pi * (sf2 + sn2))
    assert gp.log_marginal_likelihood() == pytest.approx(ref)


def test_two_training_points_closed_form() -> None:
    ell, sf2, sn2 = 1.0, 1.0, 0.1
    x, y = np.array([0.0, 1.0]), np.array([1.0, -1.0])
    c = np.exp(-0.5)
    a, det = sf2 + sn2, (sf2 + sn2) ** 2 - c**2  # K_y = [[a, c], [c, a]]
    kinv = np.array([[a, -c], [-c, a]]) / det
    xs = np.array([0.3])
    ks = np.exp(-0.5 * (xs[:, None] - x[None]) ** 2)
    m, v = GaussianProcess(ell, sf2, sn2).fit(x, y, optimize=False).predict(xs)
    np.testing.assert_allclose(m, ks @ kinv @ y, atol=1e-14)
    np.testing.assert_allclose(v, sf2 - np.einsum("ij,jk,ik->i", ks, kinv, ks), atol=1e-14)


def test_noise_free_limit_interpolates() -> None:
    x = np.linspace(0, 3, 7)
    y = np.sin(x)
    gp = GaussianProcess(1.0, 1.0, 0.0).fit(x, y, optimize=False)
    m, v = gp.predict(x)
    np.testing.assert_allclose(m, y, atol=1e-6)
    assert np.all(v < 1e-6) and np.all(v >= 0)


@pytest.mark.parametrize("repeats", [1, 4])
def test_lml_gradient_matches_finite_differences(repeats: int) -> None:
    rng = np.random.default_rng(1)
    x = np.tile(np.sort(rng.uniform(0, 5, 30)), repeats)
    y = np.sin(x) + 0.2 * rng.standard_normal(x.size)
    for kernel in (SquaredExponential(), Matern52()):
        gp = GaussianProcess(kernel=kernel).fit(x, y, optimize=False)
        for _ in range(4):
            theta = rng.uniform(-2.0, 1.0, 3)
            _, grad = gp.log_marginal_likelihood(theta, eval_gradient=True)
            h, fd = 1e-6, np.zeros(3)
            for j in range(3):
                e = np.zeros(3)
                e[j] = h
                fd[j] = (gp.log_marginal_likelihood(theta + e) - gp.log_marginal_likelihood(theta - e)) / (2 * h)
            np.testing.assert_allclose(grad, fd, rtol=1e-5, atol=1e-5)


def test_lml_gradient_with_fixed_per_point_noise() -> None:
    rng = np.random.default_rng(2)
    x = np.tile(np.linspace(0, 1, 25), 3)
    noise = 0.01 + 0.1 * x
    y = np.cos(4 * x) + np.sqrt(noise) * rng.standard_normal(x.size)
    gp = GaussianProcess().fit(x, y, optimize=False, noise=noise)
    theta = np.array([-1.0, 0.3])
    _, grad = gp.log_marginal_likelihood(theta, eval_gradient=True)
    e = 1e-6 * np.eye(2)
    fd = [(gp.log_marginal_likelihood(theta + d) - gp.log_marginal_likelihood(theta - d)) / 2e-6 for d in e]
    np.testing.assert_allclose(grad, fd, rtol=1e-5, atol=1e-6)


def test_ml2_recovers_known_gp() -> None:
    rng = np.random.default_rng(3)
    x = np.sort(rng.uniform(0, 10, 300))
    ell, sf2, sn2 = 0.8, 1.5, 0.04
    cov = _se(x, x, ell, sf2) + 1e-9 * np.eye(x.size)
    f = np.linalg.cholesky(cov) @ rng.standard_normal(x.size)
    y = f + np.sqrt(sn2) * rng.standard_normal(x.size)
    gp = GaussianProcess(lengthscale=5.0, signal_variance=0.1, noise_variance=1.0).fit(x, y)
    assert abs(np.log(gp.lengthscale_ / ell)) < 0.2
    assert abs(np.log(gp.noise_variance_ / sn2)) < 0.3
    assert gp.log_marginal_likelihood() >= GaussianProcess(ell, sf2, sn2).fit(x, y, optimize=False).log_marginal_likelihood()


def test_ml2_escapes_bad_initial_guess() -> None:
    x, y = _data(60, seed=5)
    ref = GaussianProcess(0.7, 1.2, 0.01).fit(x, y, optimize=False).log_marginal_likelihood()
    gp = GaussianProcess(lengthscale=20.0, signal_variance=0.01, noise_variance=1.0).fit(x, y)
    assert gp.log_marginal_likelihood() > ref


def test_collapse_statistics_brute_force() -> None:
    rng = np.random.default_rng(4)
    x = np.repeat(np.arange(5.0), [1, 3, 2, 4, 1])[:, None]
    y, r = rng.standard_normal(11), rng.uniform(0.1, 1.0, 11)
    g = group_inputs(x)
    c = collapse_repeats(g, y, r)
    for t in range(5):
        sel = g.inverse == t
        w = 1 / r[sel]
        assert c.mean[t] == pytest.approx(np.sum(w * y[sel]) / np.sum(w))
        assert c.noise[t] == pytest.approx(1 / np.sum(w))


@pytest.mark.parametrize("noise", [False, True])
def test_collapsed_equals_uncollapsed(noise: bool) -> None:
    rng = np.random.default_rng(6)
    t = np.linspace(0, 2, 40)
    x = np.concatenate([np.tile(t, 5), rng.uniform(0, 2, 7)])  # repeats plus a few singles
    y = np.sin(3 * x) + 0.1 * rng.standard_normal(x.size)
    r = 0.005 + 0.02 * x if noise else None
    xs = np.linspace(-0.5, 2.5, 33)
    fits = [GaussianProcess(0.4, 1.0, 0.02, collapse_repeats=c).fit(x, y, optimize=False, noise=r) for c in (True, False)]
    assert fits[0].groups_.inputs.shape[0] == 47 and fits[1].groups_.inputs.shape[0] == x.size
    (m1, v1), (m2, v2) = fits[0].predict(xs, full_cov=True), fits[1].predict(xs, full_cov=True)
    np.testing.assert_allclose(m1, m2, atol=1e-8)
    np.testing.assert_allclose(v1, v2, atol=1e-8)
    assert fits[0].log_marginal_likelihood() == pytest.approx(fits[1].log_marginal_likelihood(), abs=1e-8)
    theta = fits[0].theta_ + 0.2
    l1, g1 = fits[0].log_marginal_likelihood(theta, eval_gradient=True)
    l2, g2 = fits[1].log_marginal_likelihood(theta, eval_gradient=True)
    assert l1 == pytest.approx(l2, abs=1e-8)
    np.testing.assert_allclose(g1, g2, atol=1e-7)
    opt = [GaussianProcess(collapse_repeats=c).fit(x, y, noise=r) for c in (True, False)]
    np.testing.assert_allclose(opt[0].theta_, opt[1].theta_, atol=1e-5)


@pytest.mark.parametrize(
    "case",
    ["duplicates", "constant", "zeros", "tiny", "huge", "n2", "all_same_x", "many_repeats", "multi_dim"],
)
def test_robustness(case: str) -> None:
    rng = np.random.default_rng(7)
    x = np.sort(rng.uniform(0, 1, 50))
    y = np.sin(6 * x) + 0.1 * rng.standard_normal(50)
    if case == "duplicates":
        x, y = np.concatenate([x, x[:10]]), np.concatenate([y, y[:10]])
    elif case == "constant":
        y = np.full(50, 3.0)
    elif case == "zeros":
        y = np.zeros(50)
    elif case == "tiny":
        x, y = 1e-6 * x, 1e-8 * y
    elif case == "huge":
        x, y = 1e6 * x, 1e5 * y
    elif case == "n2":
        x, y = x[:2], y[:2]
    elif case == "all_same_x":
        x = np.full(50, 0.5)
    elif case == "many_repeats":
        x = np.tile(np.linspace(0, 1, 100), 40)  # N = 4000, T = 100
        y = np.sin(6 * x) + 0.1 * rng.standard_normal(x.size)
    elif case == "multi_dim":
        x = rng.uniform(0, 1, (50, 2))
    gp = GaussianProcess().fit(x, y)
    xs = np.linspace(x.min(), x.max(), 11) if np.ndim(x) == 1 else rng.uniform(0, 1, (11, 2))
    m, v = gp.predict(xs)
    assert np.all(np.isfinite(m)) and np.all(v >= 0)
    assert np.isfinite(gp.log_marginal_likelihood())
    cov = gp.predict(xs, full_cov=True).variance
    np.testing.assert_allclose(cov, cov.T)
    assert np.all(np.diag(cov) >= 0)


def test_large_distinct_inputs() -> None:
    rng = np.random.default_rng(8)
    x = rng.uniform(0, 100, 3000)
    y = np.sin(x) + 0.1 * rng.standard_normal(3000)
    m, v = GaussianProcess(1.0, 1.0, 0.01).fit(x, y, optimize=False).predict(np.linspace(0, 100, 50))
    assert np.all(np.isfinite(m)) and np.all(v >= 0)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_input_raises(bad: float) -> None:
    x, y = _data(10)
    y[3] = bad
    with pytest.raises(InputError, match=r"y\[3\]"):
        GaussianProcess().fit(x, y)
    x[4] = bad
    with pytest.raises(InputError, match=r"x\[4\]"):
        GaussianProcess().fit(x, np.zeros(10))
    gp = GaussianProcess().fit(*_data(10), optimize=False)
    with pytest.raises(InputError, match="x_star"):
        gp.predict(np.array([0.0, bad]))


def test_shape_and_state_errors() -> None:
    with pytest.raises(InputError, match="shape"):
        GaussianProcess().fit(np.zeros(5), np.zeros(4))
    with pytest.raises(InputError, match="not fitted"):
        GaussianProcess().predict([0.0])
    with pytest.raises(InputError, match="noise_variance"):
        GaussianProcess(noise_variance=-1.0)
    with pytest.raises(InputError, match="noise"):
        GaussianProcess().fit(np.zeros(3), np.zeros(3), noise=np.array([1.0, 0.0, 1.0]))


def test_deterministic() -> None:
    x, y = _data(50)
    a, b = GaussianProcess().fit(x, y), GaussianProcess().fit(x, y)
    np.testing.assert_array_equal(a.theta_, b.theta_)


def test_outputs_constant_at_nearly_zero_fit_without_a_math_error():
    """Found by hypothesis: y = 3.5e-162 everywhere made the ML-II grid take log(0)."""
    x = np.tile(np.arange(3, dtype=float), 2)
    y = np.full(6, 3.519077329621538e-162)
    gp = GaussianProcess().fit(x, y)
    assert np.all(np.isfinite(gp.predict(np.arange(3.0)).mean))
