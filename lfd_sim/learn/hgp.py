"""Heteroscedastic GP regression: thesis Algorithm 3.1 (Kersting et al. 2007).

A standard GP is fitted, its predictive distribution is sampled at the training inputs to
estimate the log noise there (ESTIMATELOGNOISE), a second GP (GP_z) smooths those log
noises, and the GP is refitted with input-dependent noise ``R(X) = diag(exp(GP_z(X)))``
(Eq. 3.3). The last three steps repeat until the noise estimates stop changing.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from lfd_sim.errors import InputError
from lfd_sim.learn.gp import GaussianProcess, Prediction, as_inputs, as_targets, group_inputs
from lfd_sim.learn.kernels import Kernel, SquaredExponential

Array = NDArray[np.float64]

__all__ = ["HeteroscedasticGP", "estimate_log_noise"]

_TINY = np.finfo(float).tiny


def estimate_log_noise(y: Array, mean: Array, variance: Array, standard_normals: Array) -> Array:
    """ESTIMATELOGNOISE of Algorithm 3.1 (lines 13-23), from given standard normal draws.

    ``y~_ik = mean_i + sqrt(variance_i) u_ik`` are samples of the predictive distribution,
    and ``z_i = log(S^-1 sum_k 1/2 (y_i - y~_ik)^2)``. Passing the draws ``u`` in (common
    random numbers across EM iterations) makes every iteration the same deterministic
    map, so the EM can converge instead of jittering with Monte-Carlo noise.

    Args:
        y: (N,) observations.
        mean: (N,) predictive means at the training inputs.
        variance: (N,) predictive variances (latent + noise) [y units^2].
        standard_normals: (N, S) draws u_ik ~ N(0, 1).

    Returns:
        (N,) log noise estimates z [log y units^2].
    """
    resid = (y - mean)[:, None] - np.sqrt(variance)[:, None] * standard_normals  # (N, S)
    v = 0.5 * np.mean(resid * resid, axis=1)
    return np.log(np.maximum(v, _TINY))


class HeteroscedasticGP:
    """GP with input-dependent noise r(x) = exp(z(x)), z modelled by a second GP (Alg. 3.1).

    Args:
        lengthscale: initial l [input units] of the default squared-exponential kernel.
        signal_variance: initial sigma_f^2 [y units^2].
        initial_noise_variance: initial sigma_n^2 of the first, homoscedastic GP.
        kernel: kernel of the GP on y (overrides the two arguments above).
        noise_kernel: kernel of GP_z on log noise; default squared exponential started at the
            first GP's lengthscale.
        n_samples: S, samples per training point in ESTIMATELOGNOISE.
        max_iter: most EM iterations.
        tol: stop when the log noise at every distinct training input changes by less than
            this (0.05 = 5% relative change of r).
        n_restarts: extra ML-II starts of the first GP and of the first GP_z (later
            iterations are warm-started from the previous hyperparameters).
        jitter: first relative Cholesky jitter.
        collapse_repeats: exact O(T^3) collapse of repeated inputs (see :mod:`~lfd_sim.learn.gp`).
        seed: int or ``numpy.random.Generator``; all randomness of the fit comes from it.

    Fitted attributes: ``gp_`` (final GP on y, with fixed R(X)), ``noise_gp_`` (GP_z),
    ``gp0_`` (the homoscedastic start), ``log_noise_`` (N,) last ESTIMATELOGNOISE output,
    ``n_iter_``, ``converged_``, ``kernel_``, ``lengthscale_``, ``signal_variance_``.
    """

    def __init__(
        self,
        lengthscale: float = 1.0,
        signal_variance: float = 1.0,
        initial_noise_variance: float = 0.1,
        kernel: Kernel | None = None,
        noise_kernel: Kernel | None = None,
        *,
        n_samples: int = 100,
        max_iter: int = 30,
        tol: float = 0.05,
        n_restarts: int = 2,
        jitter: float = 1e-10,
        collapse_repeats: bool = True,
        seed: int | np.random.Generator | None = None,
    ) -> None:
        if int(n_samples) < 1:
            raise InputError(f"HeteroscedasticGP: n_samples must be >= 1, got {n_samples}")
        if int(max_iter) < 1:
            raise InputError(f"HeteroscedasticGP: max_iter must be >= 1, got {max_iter}")
        if not (tol > 0.0):
            raise InputError(f"HeteroscedasticGP: tol must be > 0, got {tol!r}")
        self.lengthscale = lengthscale
        self.signal_variance = signal_variance
        self.initial_noise_variance = initial_noise_variance
        self.kernel = kernel
        self.noise_kernel = noise_kernel
        self.n_samples = int(n_samples)
        self.max_iter = int(max_iter)
        self.tol = tol
        self.n_restarts = int(n_restarts)
        self.jitter = jitter
        self.collapse_repeats = collapse_repeats
        self.seed = seed

    def fit(self, x: ArrayLike, y: ArrayLike) -> HeteroscedasticGP:
        """Run the EM of Algorithm 3.1 on inputs x (N,) or (N, d) and observations y (N,)."""
        where = "HeteroscedasticGP.fit"
        xa = as_inputs(x, where)
        ya = as_targets(y, xa.shape[0], where)
        rng = self.seed if isinstance(self.seed, np.random.Generator) else np.random.default_rng(self.seed)
        groups = group_inputs(xa, self.collapse_repeats)
        u, inv = groups.inputs, groups.inverse  # (T, d), (N,)
        common = dict(jitter=self.jitter, collapse_repeats=self.collapse_repeats)

        gp = GaussianProcess(
            self.lengthscale, self.signal_variance, self.initial_noise_variance, self.kernel,
            n_restarts=self.n_restarts, **common,
        ).fit(xa, ya, groups=groups)  # GP_0, ML-II
        self.gp0_ = gp
        noise_at_x = gp.noise_  # (N,) noise of the current GP at the training inputs
        draws = rng.standard_normal((xa.shape[0], self.n_samples))  # (N, S) common random numbers
        z_kernel = self.noise_kernel or SquaredExponential(max(gp.lengthscale_, 1e-300) if math.isfinite(gp.lengthscale_) else 1.0, 1.0)
        gpz: GaussianProcess | None = None
        log_r_prev: Array | None = None
        self.converged_ = False
        for it in range(1, self.max_iter + 1):
            mean_u, var_u = gp.predict(u)  # latent posterior at the distinct inputs, (T,)
            z = estimate_log_noise(ya, mean_u[inv], var_u[inv] + noise_at_x, draws)
            if gpz is None:
                gpz = GaussianProcess(kernel=z_kernel, noise_variance=0.1, n_restarts=self.n_restarts, center_y=True, **common)
            else:  # warm start from the previous GP_z
                gpz = GaussianProcess(kernel=gpz.kernel_, noise_variance=gpz.noise_variance_, n_restarts=0, center_y=True, **common)
            gpz.fit(xa, z, groups=groups)
            log_r = gpz.predict(u).mean  # (T,) log noise at the distinct inputs
            noise_at_x = np.exp(log_r)[inv]
            gp = GaussianProcess(kernel=gp.kernel_, n_restarts=0, **common).fit(
                xa, ya, noise=noise_at_x, groups=groups
            )
            self.log_noise_ = z
            self.n_iter_ = it
            if log_r_prev is not None and float(np.max(np.abs(log_r - log_r_prev))) < self.tol:
                self.converged_ = True
                break
            log_r_prev = log_r
        assert gpz is not None
        self.gp_, self.noise_gp_ = gp, gpz
        self.kernel_ = gp.kernel_
        self.lengthscale_, self.signal_variance_ = gp.lengthscale_, gp.signal_variance_
        return self

    def _check_fitted(self, where: str) -> None:
        if not hasattr(self, "gp_"):
            raise InputError(f"{where}: this HeteroscedasticGP is not fitted yet; call fit(x, y) first")

    def noise_variance(self, x_star: ArrayLike) -> Array:
        """Most likely noise variance r(x*) = exp(GP_z mean at x*), (M,) [y units^2]."""
        self._check_fitted("HeteroscedasticGP.noise_variance")
        return np.exp(self.noise_gp_.predict(x_star).mean)

    def predict(self, x_star: ArrayLike, full_cov: bool = False) -> Prediction:
        """Predictive distribution of y at x_star, noise included (Eq. 3.3).

        Returns:
            :class:`~lfd_sim.learn.gp.Prediction` of mean (M,) and variance
            ``V[f*] + r(x*)`` (M,) -- or the covariance ``cov[f*] + R(X*)`` (M, M) with
            ``full_cov`` (Eq. 3.3b).
        """
        self._check_fitted("HeteroscedasticGP.predict")
        mean, var = self.gp_.predict(x_star, full_cov=full_cov)
        r = self.noise_variance(x_star)
        return Prediction(mean, var + np.diag(r) if full_cov else var + r)

    def predict_latent(self, x_star: ArrayLike, full_cov: bool = False) -> Prediction:
        """Posterior of the latent f at x_star (Eq. 3.3 without R(X*))."""
        self._check_fitted("HeteroscedasticGP.predict_latent")
        return self.gp_.predict(x_star, full_cov=full_cov)

    def log_marginal_likelihood(self) -> float:
        """log p(y | X, theta, R(X)) of the final GP with the estimated noise fixed (Eq. 2.35)."""
        self._check_fitted("HeteroscedasticGP.log_marginal_likelihood")
        return float(self.gp_.log_marginal_likelihood())
