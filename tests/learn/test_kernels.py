"""Kernels: values, symmetry/PSD, and gradients w.r.t. log-hyperparameters vs finite differences."""

from __future__ import annotations

import numpy as np
import pytest

from lfd_sim.core.errors import InputError
from lfd_sim.learn.kernels import Kernel, Matern32, Matern52, SquaredExponential, squared_distances

KERNELS = [SquaredExponential, Matern32, Matern52]


def _fd_gradient(kernel: Kernel, x: np.ndarray, h: float = 1e-6) -> np.ndarray:
    theta = kernel.theta
    out = []
    for j in range(theta.size):
        e = np.zeros_like(theta)
        e[j] = h
        out.append((kernel.with_theta(theta + e)(x) - kernel.with_theta(theta - e)(x)) / (2 * h))
    return np.stack(out)


@pytest.mark.parametrize("cls", KERNELS)
def test_gradient_matches_finite_differences(cls: type) -> None:
    rng = np.random.default_rng(0)
    for _ in range(5):
        kernel = cls(*np.exp(rng.uniform(-1.5, 1.5, 2)))
        x = rng.uniform(-3, 3, (15, 1))
        k, dk = kernel.gradient(x)
        np.testing.assert_allclose(k, kernel(x), atol=1e-14)
        np.testing.assert_allclose(dk, _fd_gradient(kernel, x), rtol=1e-5, atol=1e-8)


def test_composite_gradients_and_names() -> None:
    rng = np.random.default_rng(1)
    x = rng.uniform(0, 5, (12, 2))
    for kernel in (SquaredExponential(0.7, 2.0) + Matern52(3.0, 0.5), Matern32(1.3, 1.1) * SquaredExponential(2.0, 0.8)):
        assert kernel.n_params == 4
        assert kernel.hyperparameter_names[0] == "k1__lengthscale"
        _, dk = kernel.gradient(x)
        np.testing.assert_allclose(dk, _fd_gradient(kernel, x), rtol=1e-5, atol=1e-8)
        np.testing.assert_allclose(kernel.with_theta(kernel.theta).theta, kernel.theta)


@pytest.mark.parametrize("cls", KERNELS)
def test_symmetric_psd_and_diag(cls: type) -> None:
    rng = np.random.default_rng(2)
    x = np.sort(rng.uniform(0, 10, 60))
    kernel = cls(1.5, 2.5)
    k = kernel(x)
    np.testing.assert_allclose(k, k.T)
    assert np.linalg.eigvalsh(k).min() > -1e-9 * 2.5
    np.testing.assert_allclose(np.diag(k), kernel.diag(x))
    np.testing.assert_allclose(kernel.diag(x), 2.5)


def test_closed_form_values() -> None:
    a, b = np.array([0.0]), np.array([2.0])  # r = 2
    ell, sf2 = 1.5, 0.7
    r = 2.0 / ell
    assert SquaredExponential(ell, sf2)(a, b)[0, 0] == pytest.approx(sf2 * np.exp(-0.5 * r * r))
    s3 = np.sqrt(3) * r
    assert Matern32(ell, sf2)(a, b)[0, 0] == pytest.approx(sf2 * (1 + s3) * np.exp(-s3))
    s5 = np.sqrt(5) * r
    assert Matern52(ell, sf2)(a, b)[0, 0] == pytest.approx(sf2 * (1 + s5 + s5**2 / 3) * np.exp(-s5))


def test_squared_distances_multi_dim() -> None:
    rng = np.random.default_rng(3)
    a, b = rng.standard_normal((5, 3)), rng.standard_normal((4, 3))
    ref = ((a[:, None, :] - b[None]) ** 2).sum(-1)
    np.testing.assert_allclose(squared_distances(a, b), ref)


@pytest.mark.parametrize("bad", [0.0, -1.0, np.nan, np.inf])
def test_bad_hyperparameters_raise(bad: float) -> None:
    with pytest.raises(InputError, match="lengthscale"):
        SquaredExponential(bad, 1.0)
    with pytest.raises(InputError, match="signal_variance"):
        Matern52(1.0, bad)
