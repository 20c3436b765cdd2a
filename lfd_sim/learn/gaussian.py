"""Multivariate Gaussians: Cholesky with jitter, products (thesis Sec. 3.3), sampling (App. A.3.4).

Products are formed in information form -- precisions add, precision-weighted means add --
so a factor may be rank-deficient (e.g. a task-space constraint projected into joint space,
``J^T S^-1 J`` for a 3x5 Jacobian J) as long as the summed precision is not.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from lfd_sim.core.errors import InputError, NumericalError

Array = NDArray[np.float64]

__all__ = [
    "GaussianProduct",
    "cholesky_jitter",
    "gaussian_product",
    "sample_mvn",
    "sample_gp_posterior",
]

_LOG_2PI = math.log(2.0 * math.pi)
_potrf = scipy.linalg.lapack.dpotrf


def cholesky_jitter(a: Array, jitter: float = 1e-10, max_tries: int = 8, what: str = "matrix") -> Array:
    """Lower Cholesky factor of a symmetric matrix, retried with growing diagonal jitter.

    The jitter trick: a positive semi-definite matrix that rounding made slightly
    indefinite is factorised as ``a + eps I``. The first attempt adds nothing (so exact
    results stay exact); attempt k adds ``eps = jitter * 10**k * mean(|diag a|)``.

    Args:
        a: (n, n) symmetric matrix.
        jitter: first relative jitter, > 0.
        max_tries: number of jittered attempts after the plain one.
        what: name of the matrix for the error message.

    Returns:
        (n, n) lower-triangular L with ``L @ L.T ~= a``.

    Raises:
        NumericalError: ``a`` is not finite, or no attempt succeeded.
    """
    if not np.all(np.isfinite(a)):
        raise NumericalError(f"Cholesky of the {what}: it contains NaN/inf (hyperparameters overflowed?)")
    chol, info = _potrf(a, lower=1, clean=1)  # raw LAPACK: ~5x less overhead than the wrapper
    if info == 0:
        return chol
    n = a.shape[0]
    scale = float(np.mean(np.abs(np.diag(a)))) if n else 1.0
    scale = scale if scale > 0.0 else 1.0
    eps = 0.0
    for k in range(max_tries):
        eps = jitter * 10.0**k * scale
        chol, info = _potrf(a + eps * np.eye(n), lower=1, clean=1)
        if info == 0:
            return chol
    raise NumericalError(
        f"Cholesky of the {what} ({n}x{n}) failed even with jitter {eps:.1e}: it is not positive "
        "definite. Increase the noise variance or the `jitter` parameter, remove repeated inputs "
        "that have zero noise, or rescale inputs/outputs to order one."
    )


@dataclass(frozen=True)
class GaussianProduct:
    """Result of :func:`gaussian_product`; unpacks as ``mean, cov = gaussian_product(...)``.

    Attributes:
        mean: (d,) mean of the normalised product (Eq. 3.6b).
        cov: (d, d) covariance (Eq. 3.6c), the inverse of ``precision``.
        precision: (d, d) summed precision ``sum_i Sigma_i^-1``.
        log_normalizer: ``log Z^-1`` of Eq. 3.7 (its M-factor generalisation), i.e. the log of
            the constant c in ``prod_i N(x; mu_i, Sigma_i) = c N(x; mean, cov)``; ``None`` when
            the factors were given as precisions (their determinants may be zero).
    """

    mean: Array
    cov: Array
    precision: Array
    log_normalizer: float | None

    def __iter__(self) -> Any:
        return iter((self.mean, self.cov))


def _square(m: ArrayLike, d: int, name: str) -> Array:
    a = np.asarray(m, dtype=float)
    if a.shape != (d, d):
        raise InputError(f"gaussian_product: {name} must have shape ({d}, {d}), got {a.shape}")
    bad = np.argwhere(~np.isfinite(a))
    if bad.size:
        raise InputError(f"gaussian_product: {name}[{tuple(int(i) for i in bad[0])}] is not finite")
    scale = max(float(np.max(np.abs(a))), 1e-300)
    if np.max(np.abs(a - a.T)) > 1e-8 * scale:
        raise InputError(f"gaussian_product: {name} is not symmetric")
    return 0.5 * (a + a.T)


def gaussian_product(
    means: Sequence[ArrayLike],
    covariances: Sequence[ArrayLike] | None = None,
    precisions: Sequence[ArrayLike] | None = None,
    *,
    jitter: float = 1e-10,
) -> GaussianProduct:
    """Normalised product of M Gaussians N(mu_i, Sigma_i) (thesis Eqs. 3.5-3.7).

    Information form: ``Lambda = sum_i Lambda_i``, ``mean = Lambda^-1 sum_i Lambda_i mu_i``.
    Give either ``covariances`` (each positive definite; factorised with
    :func:`cholesky_jitter`) or ``precisions`` (each only positive semi-definite -- rank
    deficient factors such as ``J.T @ inv(S) @ J`` are exact here); not both.

    Args:
        means: M arrays of shape (d,).
        covariances: M arrays (d, d), or None.
        precisions: M arrays (d, d), or None.
        jitter: relative jitter for factorising the covariances.

    Returns:
        :class:`GaussianProduct` (mean (d,), cov (d, d), precision (d, d), log_normalizer).

    Raises:
        InputError: wrong shapes, non-finite entries, asymmetric matrices, or both/neither
            of covariances and precisions.
        NumericalError: the summed precision is singular (some direction is constrained by
            no factor), so the product is not a proper Gaussian.
    """
    if (covariances is None) == (precisions is None):
        raise InputError("gaussian_product: give exactly one of `covariances` or `precisions`")
    mus = [np.asarray(m, dtype=float) for m in means]
    if not mus:
        raise InputError("gaussian_product: `means` is empty; need at least one Gaussian")
    d = mus[0].shape[0] if mus[0].ndim == 1 else -1
    for i, m in enumerate(mus):
        if m.ndim != 1 or m.shape[0] != d:
            raise InputError(f"gaussian_product: means[{i}] must have shape ({max(d, 0)},), got {m.shape}")
        if not np.all(np.isfinite(m)):
            raise InputError(f"gaussian_product: means[{i}] has NaN/inf")
    mats = covariances if covariances is not None else precisions
    assert mats is not None
    if len(mats) != len(mus):
        raise InputError(f"gaussian_product: {len(mus)} means but {len(mats)} matrices")
    kind = "covariances" if covariances is not None else "precisions"
    eye = np.eye(d)
    lam = np.zeros((d, d))
    eta = np.zeros(d)
    quad = 0.0  # sum_i mu_i^T Lambda_i mu_i
    logdet = 0.0  # sum_i log|Sigma_i|
    for i, (m, mat) in enumerate(zip(mus, mats)):
        a = _square(mat, d, f"{kind}[{i}]")
        if covariances is not None:
            chol = cholesky_jitter(a, jitter, what=f"covariances[{i}]")
            lam_i = scipy.linalg.cho_solve((chol, True), eye, check_finite=False)
            logdet += 2.0 * float(np.sum(np.log(np.diag(chol))))
        else:
            lam_i = a
        lam_m = lam_i @ m  # (d,)
        lam += lam_i
        eta += lam_m
        quad += float(m @ lam_m)
    lam = 0.5 * (lam + lam.T)
    try:
        chol = scipy.linalg.cholesky(lam, lower=True, check_finite=False)
    except np.linalg.LinAlgError:
        raise NumericalError(
            "gaussian_product: the summed precision is singular, so some direction is constrained "
            "by no factor and the product is improper. Add a weak prior factor (e.g. precision "
            "1e-6 * I) or check the projected constraints."
        ) from None
    cov = scipy.linalg.cho_solve((chol, True), eye, check_finite=False)
    cov = 0.5 * (cov + cov.T)
    mean = scipy.linalg.cho_solve((chol, True), eta, check_finite=False)
    log_norm: float | None = None
    if covariances is not None:
        logdet_prod = -2.0 * float(np.sum(np.log(np.diag(chol))))
        m_count = len(mus)
        log_norm = (
            -0.5 * (quad - float(mean @ eta))
            - 0.5 * (m_count * d * _LOG_2PI + logdet)
            + 0.5 * (d * _LOG_2PI + logdet_prod)
        )
    return GaussianProduct(mean=mean, cov=cov, precision=lam, log_normalizer=log_norm)


def _as_rng(rng: np.random.Generator | int | None) -> np.random.Generator:
    return rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)


def sample_mvn(
    mean: ArrayLike,
    cov: ArrayLike,
    n: int,
    rng: np.random.Generator | int | None,
    *,
    jitter: float = 1e-10,
) -> Array:
    """Draw n samples of N(mean, cov) by Algorithm A.1: ``x = mean + L u``, ``L L^T = cov``.

    Args:
        mean: (d,) mean.
        cov: (d, d) positive semi-definite covariance (a GP posterior covariance on a dense
            grid is singular to rounding; :func:`cholesky_jitter` handles that).
        n: number of samples, >= 0.
        rng: the randomness: a Generator, or a seed for a new one.
        jitter: relative jitter for the Cholesky factorisation.

    Returns:
        (n, d) samples.
    """
    mu = np.asarray(mean, dtype=float)
    c = np.asarray(cov, dtype=float)
    if mu.ndim != 1 or c.shape != (mu.shape[0], mu.shape[0]):
        raise InputError(f"sample_mvn: need mean (d,) and cov (d, d), got {mu.shape} and {c.shape}")
    if not (np.all(np.isfinite(mu)) and np.all(np.isfinite(c))):
        raise InputError("sample_mvn: mean or cov has NaN/inf")
    if int(n) < 0:
        raise InputError(f"sample_mvn: n must be >= 0, got {n}")
    chol = cholesky_jitter(0.5 * (c + c.T), jitter, what="covariance to sample")
    u = _as_rng(rng).standard_normal((int(n), mu.shape[0]))  # (n, d)
    return mu + u @ chol.T


class _FullCovPredictor(Protocol):
    def predict(self, x_star: ArrayLike, full_cov: bool = ...) -> tuple[Array, Array]: ...


def sample_gp_posterior(
    model: _FullCovPredictor,
    x_star: ArrayLike,
    n: int,
    rng: np.random.Generator | int | None,
    *,
    jitter: float = 1e-10,
) -> Array:
    """Sample whole functions from a fitted GP's posterior at ``x_star`` (for plots).

    Args:
        model: fitted model with ``predict(x_star, full_cov=True) -> (mean, cov)``; for a
            :class:`~lfd_sim.learn.gp.GaussianProcess` these are latent functions f.
        x_star: (M,) or (M, d) test inputs.
        n: number of functions.
        rng: Generator or seed.
        jitter: relative jitter for the Cholesky factorisation.

    Returns:
        (n, M) sampled function values.
    """
    mean, cov = model.predict(x_star, full_cov=True)
    return sample_mvn(np.ravel(mean), cov, n, rng, jitter=jitter)
