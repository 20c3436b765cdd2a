"""Heteroscedastic GP regression: thesis Algorithm 3.1 (Kersting et al. 2007).

A standard GP is fitted, its predictive distribution is sampled at the training inputs to
estimate the log noise there (ESTIMATELOGNOISE), a second GP (GP_z) smooths those log
noises, and the GP is refitted with input-dependent noise ``R(X) = diag(exp(GP_z(X)))``
(Eq. 3.3). The last three steps repeat until the noise estimates stop changing.

Cost: ML-II of both GPs runs in the first EM iteration; later iterations keep those
hyperparameters while the noise settles (each is then a few O(T^3) factorisations), then
re-optimise them once, warm-started (``max_reoptimizations``), and stop when the noise has
settled under the final hyperparameters. At a fixed point this is Alg. 3.1 with ML-II in
every iteration, at a fraction of the likelihood evaluations. Three deliberate deviations,
all switchable: the log-noise estimates are debiased (``debias``), the fixed-point
iteration is over-relaxed (``relaxation``), and where inputs repeat (aligned demonstrations)
the noise is estimated from the scatter within each time step (``residuals="within"``),
not from the residuals to the GP mean, which also hold the mean's lack of fit.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from lfd_sim.core.errors import InputError
from lfd_sim.learn.gp import GaussianProcess, Prediction
from lfd_sim.learn.kernels import Kernel, SquaredExponential
from lfd_sim.learn.predictive import correlated_mean_correction, replicate_dof
from lfd_sim.learn.repeats import Grouping, as_inputs, as_targets, group_inputs

Array = NDArray[np.float64]

__all__ = ["HeteroscedasticGP", "estimate_log_noise", "within_group_residuals", "LOG_RESIDUAL_BIAS", "RESIDUALS"]

#: Choices of ``HeteroscedasticGP(residuals=...)``.
RESIDUALS = ("within", "posterior")

_TINY = np.finfo(float).tiny
_LOG_LIMIT = 700.0  # |log r| beyond this would overflow exp (r is then 1e+-304)

#: E[log((u^2 + 1) / 2)] for u ~ N(0, 1), by quadrature (checked in tests/learn/test_hgp.py).
#: At the EM's fixed point each ESTIMATELOGNOISE output is log(r (u^2 + 1) / 2) with u the
#: standardised residual, so GP_z, which averages logs, sees log r + this constant
#: (Jensen's inequality). Uncorrected, the EM settles near 0.65 r (std 20% low).
LOG_RESIDUAL_BIAS = -0.15969400071581136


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


def within_group_residuals(y: Array, groups: Grouping) -> tuple[Array, NDArray[np.bool_]]:
    """Within-group residuals: the part of each observation's deviation that is noise.

    At an input with n_g >= 2 repeated observations (n demonstrations at one aligned time
    step), the residual to the GP mean splits into ``(y_ik - ybar_i) + (ybar_i - m_i)``. The
    second term is shared by the whole group: it is the latent mean's lack of fit (a sharp
    corner smoothed by the kernel), not scatter between demonstrations. Scaled by
    ``sqrt(n_g / (n_g - 1))`` (Bessel's correction) the first term has variance r_i exactly,
    whatever the mean does -- the residual-maximum-likelihood idea applied per group.

    Args:
        y: (N,) observations.
        groups: their :func:`~lfd_sim.learn.repeats.group_inputs`.

    Returns:
        (N,) residuals (0 where the input does not repeat) and the (N,) mask of observations
        whose input repeats.
    """
    inv = groups.inverse
    counts = groups.counts[inv]  # (N,)
    repeated = counts > 1.0
    ybar = np.bincount(inv, weights=y, minlength=groups.inputs.shape[0]) / groups.counts  # (T,)
    scale = np.sqrt(np.where(repeated, counts / np.maximum(counts - 1.0, 1.0), 0.0))
    return (y - ybar[inv]) * scale, repeated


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
        tol: the noise has settled when the log noise at every distinct training input
            changes by less than this in one iteration (0.05 = 5% of r).
        n_restarts: extra ML-II starts of the first GP and of the first GP_z (later
            re-optimisations are warm-started).
        max_reoptimizations: most hyperparameter optimisations of GP_z and the GP (the
            first, in EM iteration 1, included). After the last one the EM runs until the
            noise settles under those hyperparameters. Each costs tens of likelihood
            evaluations, the frozen iterations one factorisation each.
        relaxation: omega of the over-relaxed step ``target <- target + omega (z - target)``
            for GP_z's targets; 1 is the plain EM. The plain map contracts by only ~0.7 per
            iteration (d z / d log r = E[1 / (u^2 + 1)] ~ 0.66 at the fixed point); 1.5 cuts
            that to ~0.5 without moving the fixed point. Must be in (0, 2).
        debias: subtract :data:`LOG_RESIDUAL_BIAS` from the log noise estimates (a deviation
            from the thesis, which would underestimate r by ~35%); False runs Alg. 3.1 as written.
        residuals: what ESTIMATELOGNOISE samples the noise from. ``"within"`` (default): at
            repeated inputs the :func:`within_group_residuals`, compared with the current
            noise r alone; at inputs seen once the residual to the GP mean, as in the thesis.
            ``"posterior"``: the residual to the GP mean everywhere, compared with
            ``V[f] + r`` (Alg. 3.1 as written). With few demonstrations the latter feeds on
            itself where the mean cannot follow the data: the lack of fit at a sharp turn is
            read as noise, the larger noise lets the mean smooth the turn further, and the
            estimate grows (with 3 figure-eight demonstrations r reached 100 times the
            scatter between them, and the mean missed the tip by 1 cm).
        predictive_dof: degrees of freedom of the Student-t band of a new demonstration; None:
            the number of demonstrations minus one (see :mod:`lfd_sim.learn.predictive`).
        jitter: first relative Cholesky jitter.
        collapse_repeats: exact O(T^3) collapse of repeated inputs (:mod:`lfd_sim.learn.repeats`).
        seed: int or ``numpy.random.Generator`` (default 0: the same data give the same fit); all randomness of the fit comes from it.

    Fitted attributes: ``gp_`` (final GP on y, with fixed R(X)), ``noise_gp_`` (GP_z),
    ``gp0_`` (the homoscedastic start), ``log_noise_`` (N,) last ESTIMATELOGNOISE output,
    ``n_iter_``, ``n_reoptimizations_``, ``converged_`` (the noise settled under the final
    hyperparameters), ``changes_`` (max |change of log r| per iteration), ``kernel_``,
    ``lengthscale_``, ``signal_variance_``, ``dof_`` (of the predictive band).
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
        n_restarts: int = 1,
        max_reoptimizations: int = 2,
        relaxation: float = 1.5,
        debias: bool = True,
        residuals: str = "within",
        predictive_dof: float | None = None,
        jitter: float = 1e-10,
        collapse_repeats: bool = True,
        seed: int | np.random.Generator = 0,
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
        self.debias = debias
        self.max_reoptimizations = int(max_reoptimizations)
        if not (0.0 < relaxation < 2.0):
            raise InputError(f"HeteroscedasticGP: relaxation must be in (0, 2), got {relaxation!r}")
        self.relaxation = float(relaxation)
        if residuals not in RESIDUALS:
            raise InputError(f"HeteroscedasticGP: residuals must be one of {RESIDUALS}, got {residuals!r}")
        self.residuals = residuals
        if predictive_dof is not None and not (predictive_dof > 0.0):
            raise InputError(f"HeteroscedasticGP: predictive_dof must be > 0 or None, got {predictive_dof!r}")
        self.predictive_dof = predictive_dof
        self.jitter = jitter
        self.collapse_repeats = collapse_repeats
        self.seed = seed

    def fit(self, x: ArrayLike, y: ArrayLike, *, groups: Grouping | None = None) -> HeteroscedasticGP:
        """Run the EM of Algorithm 3.1 on inputs x (N,) or (N, d) and observations y (N,).

        ``groups`` is an optional precomputed :func:`~lfd_sim.learn.repeats.group_inputs` of x.
        """
        where = "HeteroscedasticGP.fit"
        xa = as_inputs(x, where)
        ya = as_targets(y, xa.shape[0], where)
        rng = self.seed if isinstance(self.seed, np.random.Generator) else np.random.default_rng(self.seed)
        if groups is None:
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
        ell0 = gp.lengthscale_ if math.isfinite(gp.lengthscale_) else 1.0
        z_kernel = self.noise_kernel or SquaredExponential(ell0, 1.0)
        z_noise, z_restarts = 0.1, self.n_restarts
        log_r_prev = np.log(noise_at_x[self._first_of_each(groups)])  # (T,)
        reoptimize, self.converged_, self.n_reoptimizations_ = True, False, 0
        target: Array | None = None  # (N,) what GP_z was last fitted to
        # the repeats, found even when the GP solves do not collapse them (collapse_repeats=False)
        repeats = groups if groups.has_repeats else group_inputs(xa, True)
        within, repeated = within_group_residuals(ya, repeats)  # (N,), (N,)
        if self.residuals != "within":
            repeated = np.zeros_like(repeated)
        self.changes_: list[float] = []
        for it in range(1, self.max_iter + 1):
            mean_u, var_u = gp.predict(u)  # latent posterior at the distinct inputs, (T,)
            centre = np.where(repeated, ya - within, mean_u[inv])  # y - centre: the residual that is noise
            spread = np.where(repeated, noise_at_x, var_u[inv] + noise_at_x)
            z = estimate_log_noise(ya, centre, spread, draws)
            if self.debias:
                z = z - LOG_RESIDUAL_BIAS
            if target is not None:  # over-relaxed fixed-point step (see `relaxation`)
                z = target + self.relaxation * (z - target)
            target = z
            gpz = GaussianProcess(
                kernel=z_kernel, noise_variance=z_noise, n_restarts=z_restarts, center_y=True, **common
            ).fit(xa, z, optimize=reoptimize, groups=groups)  # GP_z
            log_r = gpz.predict(u).mean  # (T,) log noise at the distinct inputs
            noise_at_x = np.exp(np.clip(log_r, -_LOG_LIMIT, _LOG_LIMIT))[inv]
            gp = GaussianProcess(kernel=gp.kernel_, n_restarts=0, **common).fit(
                xa, ya, optimize=reoptimize, noise=noise_at_x, groups=groups
            )
            self.log_noise_, self.n_iter_ = z, it
            change = float(np.max(np.abs(log_r - log_r_prev)))
            log_r_prev = log_r
            self.changes_.append(change)
            if reoptimize:
                self.n_reoptimizations_ += 1
                z_kernel, z_noise, z_restarts = gpz.kernel_, gpz.noise_variance_, 0
                reoptimize = False
                if self.n_reoptimizations_ > 1 and change < self.tol:
                    self.converged_ = True  # re-optimising moved nothing: a fixed point
                    break
            elif change < self.tol:  # settled under frozen hyperparameters
                if self.n_reoptimizations_ >= self.max_reoptimizations:
                    self.converged_ = True
                    break
                reoptimize = True
        self.gp_, self.noise_gp_ = gp, gpz
        self.dof_ = replicate_dof(groups.counts) if self.predictive_dof is None else float(self.predictive_dof)
        self.kernel_ = gp.kernel_
        self.lengthscale_, self.signal_variance_ = gp.lengthscale_, gp.signal_variance_
        return self

    @staticmethod
    def _first_of_each(groups: Grouping) -> NDArray[np.intp]:
        """(T,) index of one observation at each distinct input."""
        first = np.empty(groups.inputs.shape[0], dtype=np.intp)
        first[groups.inverse[::-1]] = np.arange(groups.inverse.shape[0])[::-1]
        return first

    def _check_fitted(self, where: str) -> None:
        if not hasattr(self, "gp_"):
            raise InputError(f"{where}: this HeteroscedasticGP is not fitted yet; call fit(x, y) first")

    def noise_variance(self, x_star: ArrayLike) -> Array:
        """Most likely noise variance r(x*) = exp(GP_z mean at x*), (M,) [y units^2]."""
        self._check_fitted("HeteroscedasticGP.noise_variance")
        return np.exp(np.clip(self.noise_gp_.predict(x_star).mean, -_LOG_LIMIT, _LOG_LIMIT))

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
        extra = correlated_mean_correction(np.diag(var) if full_cov else var, r, self.dof_)
        return Prediction(mean, var + np.diag(r) if full_cov else var + r, self.dof_, extra)

    def predict_latent(self, x_star: ArrayLike, full_cov: bool = False) -> Prediction:
        """Posterior of the latent f at x_star (Eq. 3.3 without R(X*)); its ``interval`` adds r(x*)."""
        self._check_fitted("HeteroscedasticGP.predict_latent")
        mean, var = self.gp_.predict(x_star, full_cov=full_cov)
        r = self.noise_variance(x_star)
        extra = correlated_mean_correction(np.diag(var) if full_cov else var, r, self.dof_)
        return Prediction(mean, var, self.dof_, r + extra)

    def log_marginal_likelihood(self) -> float:
        """log p(y | X, theta, R(X)) of the final GP with the estimated noise fixed (Eq. 2.35)."""
        self._check_fitted("HeteroscedasticGP.log_marginal_likelihood")
        return float(self.gp_.log_marginal_likelihood())
