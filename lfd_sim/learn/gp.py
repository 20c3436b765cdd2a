"""Gaussian-process regression: thesis Algorithm 2.1 with ML-II (Eqs. 2.35, 2.37).

Inputs that repeat -- n aligned demonstrations sharing T time stamps, N = nT -- are
collapsed exactly (:mod:`lfd_sim.learn.repeats`): the likelihood and the posterior of the
latent f depend on the observations at one input only through their precision-weighted
mean and a within-group term, so every solve is O(T^3), not O(N^3).
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import scipy.linalg
import scipy.optimize
from numpy.typing import ArrayLike, NDArray

from lfd_sim.core.errors import InputError, NumericalError
from lfd_sim.learn.gaussian import cholesky_jitter
from lfd_sim.learn.kernels import Kernel, SquaredExponential
from lfd_sim.learn.predictive import Prediction, correlated_mean_correction, replicate_dof
from lfd_sim.learn.repeats import (
    Collapsed,
    Grouping,
    as_inputs,
    as_targets,
    collapse_repeats,
    group_inputs,
)

Array = NDArray[np.float64]

__all__ = [
    "GaussianProcess",
    "Prediction",
    "Grouping",
    "Collapsed",
    "group_inputs",
    "collapse_repeats",
    "as_inputs",
    "as_targets",
]

_LOG_2PI = math.log(2.0 * math.pi)
_potrs = scipy.linalg.lapack.dpotrs
_potri = scipy.linalg.lapack.dpotri
_BAD_OBJECTIVE = 1e25  # returned to L-BFGS-B where even the jittered Cholesky fails
_MIN_POWER = 1e-200  # [y units^2] the smallest mean square output taken as the data's scale
_FTOL = 1e-8  # L-BFGS-B relative change of -log p at which ML-II stops (|log p| ~ N)
_GTOL = 1e-4  # ... and largest projected gradient component

class _Evidence:
    """Log marginal likelihood (Eq. 2.35) and its gradient (Eq. 2.37) on collapsed data.

    With a learned homoscedastic noise sigma^2 the group means are plain means, the noise of
    group g is ``sigma^2 / n_g`` and the within-group term is
    ``-SSW / (2 sigma^2) - (N - T)/2 log(2 pi sigma^2) - 1/2 sum_g log n_g``.
    With fixed per-point noise (heteroscedastic GP) everything is collapsed once.
    """

    def __init__(self, groups: Grouping, y: Array, noise: Array | None) -> None:
        self.groups = groups
        self.n = y.shape[0]
        self.t = groups.inputs.shape[0]
        self.fixed = noise is not None
        if noise is not None:
            c = collapse_repeats(groups, y, noise)
            self.ybar, self._s, self._corr = c.mean, c.noise, c.log_correction
        else:
            inv, cnt = groups.inverse, groups.counts
            self.ybar = np.bincount(inv, weights=y, minlength=self.t) / cnt if groups.has_repeats else y[inv]
            resid = y - self.ybar[inv]
            self._ssw = float(resid @ resid)
            self._sum_log_counts = float(np.sum(np.log(cnt)))

    def noise_terms(self, sn2: float) -> tuple[Array, float, float]:
        """Group-mean noise s (T,), within-group term and its derivative w.r.t. log sigma^2."""
        if self.fixed:
            return self._s, self._corr, 0.0
        s = sn2 / self.groups.counts
        if not self.groups.has_repeats:
            return s, 0.0, 0.0
        extra = self.n - self.t
        corr = -0.5 * self._ssw / sn2 - 0.5 * extra * (_LOG_2PI + math.log(sn2)) - 0.5 * self._sum_log_counts
        return s, corr, 0.5 * self._ssw / sn2 - 0.5 * extra

    def evaluate(
        self, kernel: Kernel, sn2: float, jitter: float, eval_gradient: bool
    ) -> tuple[float, Array | None, Array, Array]:
        """Returns (log p(y), gradient w.r.t. [kernel.theta, log sigma^2 if learned], L, alpha)."""
        u = self.groups.inputs
        if eval_gradient:
            k, dk = kernel.gradient(u)  # (T, T), (p, T, T)
        else:
            k, dk = kernel(u), None
        s, corr, dcorr = self.noise_terms(sn2)
        ky = k.copy()
        ky.flat[:: self.t + 1] += s  # K + diag(s)
        chol = cholesky_jitter(ky, jitter, what="K(X, X) + noise")
        alpha, _ = _potrs(chol, self.ybar, lower=1)
        lml = -0.5 * float(self.ybar @ alpha) - float(np.sum(np.log(np.diag(chol)))) - 0.5 * self.t * _LOG_2PI
        lml += corr
        grad = None
        if dk is not None:
            # Eq. 2.37 as 1/2 <alpha alpha^T - K_y^-1, dK_j>. Only the lower triangle `low` of
            # K_y^-1 is formed (upper part zero); as dK_j is symmetric,
            # <K_y^-1, dK_j> = <2 low - diag(low), dK_j>.
            low, _ = _potri(chol, lower=1)
            w = np.outer(alpha, alpha)
            w -= 2.0 * low
            kinv_diag = np.diag(low).copy()
            w.flat[:: self.t + 1] += kinv_diag
            grad = 0.5 * (dk.reshape(dk.shape[0], -1) @ w.ravel())
            if not self.fixed:
                w_diag = alpha * alpha - kinv_diag
                grad = np.append(grad, 0.5 * float(w_diag @ s) + dcorr)
        return lml, grad, chol, alpha


class GaussianProcess:
    """Standard GP regression with a zero (or constant) mean, thesis Algorithm 2.1.

    Args:
        lengthscale: initial l [input units] of the default squared-exponential kernel.
        signal_variance: initial sigma_f^2 [y units^2] of the default kernel.
        noise_variance: initial (or, with ``optimize=False``, fixed) sigma_n^2 [y units^2], >= 0.
        kernel: any :class:`~lfd_sim.learn.kernels.Kernel`; overrides the two arguments above.
        jitter: first relative diagonal jitter of the Cholesky retries.
        n_restarts: ML-II runs besides one: the initial guess and a data-derived grid
            (lengthscales 0.03..1 times the input span, noise 1..50% of the output power)
            are screened by likelihood and L-BFGS-B runs from the best ``1 + n_restarts``.
        center_y: subtract the sample mean of y (a constant mean function) before fitting.
        collapse_repeats: use the exact O(T^3) collapse when inputs repeat.
        max_iter: iteration limit per L-BFGS-B run.
        predictive_dof: degrees of freedom of the Student-t band of a new demonstration
            (:meth:`~lfd_sim.learn.predictive.Prediction.interval`); None: the number of
            repeats per distinct input minus one (n demonstrations: n - 1), Gaussian without
            repeats (:func:`~lfd_sim.learn.predictive.replicate_dof`). Mean and variance do
            not depend on it.

    Fitted attributes: ``kernel_``, ``lengthscale_``, ``signal_variance_``, ``noise_variance_``
    (nan when per-point noise was given), ``noise_`` (N,), ``X_train_`` (N, d), ``y_train_``
    (N,), ``groups_``, ``chol_`` (T, T), ``alpha_`` (T,), ``y_offset_``,
    ``log_marginal_likelihood_value_``, ``optimizer_results_``, ``dof_``.
    """

    def __init__(
        self,
        lengthscale: float = 1.0,
        signal_variance: float = 1.0,
        noise_variance: float = 0.1,
        kernel: Kernel | None = None,
        *,
        jitter: float = 1e-10,
        n_restarts: int = 2,
        center_y: bool = False,
        collapse_repeats: bool = True,
        max_iter: int = 200,
        predictive_dof: float | None = None,
    ) -> None:
        if not (math.isfinite(noise_variance) and noise_variance >= 0.0):
            raise InputError(f"GaussianProcess: noise_variance must be finite and >= 0, got {noise_variance!r}")
        if int(n_restarts) < 0:
            raise InputError(f"GaussianProcess: n_restarts must be >= 0, got {n_restarts}")
        if not (jitter > 0.0):
            raise InputError(f"GaussianProcess: jitter must be > 0, got {jitter!r}")
        self.lengthscale = lengthscale
        self.signal_variance = signal_variance
        self.noise_variance = noise_variance
        self.kernel = kernel if kernel is not None else SquaredExponential(lengthscale, signal_variance)
        self.jitter = jitter
        self.n_restarts = int(n_restarts)
        self.center_y = center_y
        self.collapse_repeats = collapse_repeats
        self.max_iter = max_iter
        if predictive_dof is not None and not (predictive_dof > 0.0):
            raise InputError(f"GaussianProcess: predictive_dof must be > 0 or None, got {predictive_dof!r}")
        self.predictive_dof = predictive_dof

    # ------------------------------------------------------------------ fitting
    def fit(
        self,
        x: ArrayLike,
        y: ArrayLike,
        optimize: bool = True,
        *,
        noise: ArrayLike | None = None,
        groups: Grouping | None = None,
    ) -> GaussianProcess:
        """Condition on data, optionally choosing hyperparameters by ML-II first.

        Args:
            x: (N,) or (N, d) inputs.
            y: (N,) observations.
            optimize: maximise the log marginal likelihood over log-hyperparameters
                (L-BFGS-B, analytic gradient Eq. 2.37, several starts).
            noise: optional (N,) fixed per-point noise variances r_i > 0 (heteroscedastic
                GP, Eq. 3.3); then only the kernel hyperparameters are learned.
            groups: precomputed :func:`group_inputs` of x, to skip recomputing it.
        """
        where = "GaussianProcess.fit"
        xa = as_inputs(x, where)
        ya = as_targets(y, xa.shape[0], where)
        r = None
        if noise is not None:
            r = as_targets(noise, xa.shape[0], where, "noise")
            if np.any(r <= 0.0):
                raise InputError(f"{where}: noise[{int(np.argmax(r <= 0.0))}] must be > 0")
        g = groups if groups is not None else group_inputs(xa, self.collapse_repeats)
        if r is None and g.has_repeats and self.noise_variance == 0.0 and not optimize:
            raise InputError(f"{where}: noise_variance=0 with repeated inputs has no likelihood; use > 0")
        self.y_offset_ = float(np.mean(ya)) if self.center_y else 0.0
        yc = ya - self.y_offset_
        ev = _Evidence(g, yc, r)
        kernel, sn2 = self.kernel, float(self.noise_variance)
        self.optimizer_results_: list[scipy.optimize.OptimizeResult] = []
        if optimize:
            kernel, sn2 = self._ml2(ev, kernel, sn2, yc)
        lml, _, chol, alpha = ev.evaluate(kernel, sn2, self.jitter, eval_gradient=False)
        self.kernel_ = kernel
        self.lengthscale_ = float(getattr(kernel, "lengthscale", math.nan))
        self.signal_variance_ = float(getattr(kernel, "signal_variance", math.nan))
        self.noise_variance_ = math.nan if r is not None else sn2
        self.noise_ = r if r is not None else np.full(xa.shape[0], sn2)
        self.X_train_, self.y_train_, self.groups_ = xa, ya, g
        self.chol_, self.alpha_ = chol, alpha
        self.log_marginal_likelihood_value_ = lml
        self._evidence = ev
        self.dof_ = replicate_dof(g.counts) if self.predictive_dof is None else float(self.predictive_dof)
        return self

    def _bounds(self, kernel: Kernel, ev: _Evidence, m2: float) -> list[tuple[float, float]]:
        u = ev.groups.inputs
        span = float(np.max(np.ptp(u, axis=0)))
        log_span = math.log(span) if span > 0.0 else 0.0
        log_m2 = math.log(m2)
        out = []
        for name, t in zip(kernel.hyperparameter_names, kernel.theta):
            if name.endswith("lengthscale"):
                out.append((log_span - math.log(1e3), log_span + math.log(1e3)))
            elif name.endswith("variance"):
                out.append((log_m2 - math.log(1e6), log_m2 + math.log(1e4)))
            else:
                out.append((float(t) - 10.0, float(t) + 10.0))
        if not ev.fixed:
            out.append((log_m2 - math.log(1e10), log_m2 + math.log(10.0)))
        return out

    def _starts(self, kernel: Kernel, ev: _Evidence, m2: float, bounds: list[tuple[float, float]]) -> list[Array]:
        """Data-derived ML-II starting points (a small grid), before screening."""
        u = ev.groups.inputs
        span = float(np.max(np.ptp(u, axis=0))) or 1.0
        choices: list[list[float]] = []
        for name, t in zip(kernel.hyperparameter_names, kernel.theta):
            if name.endswith("lengthscale"):
                choices.append([math.log(f * span) for f in (0.03, 0.1, 0.3, 1.0)])
            elif name.endswith("variance"):
                choices.append([math.log(m2)])
            else:
                choices.append([float(t)])
        if not ev.fixed:
            choices.append([math.log(f * m2) for f in (0.01, 0.1, 0.5)])
        lo, hi = np.array(bounds).T
        return [np.clip(np.array(c), lo, hi) for c in itertools.product(*choices)]

    def _ml2(self, ev: _Evidence, kernel: Kernel, sn2: float, yc: Array) -> tuple[Kernel, float]:
        """ML-II: maximise Eq. 2.35 over log-hyperparameters from several starts."""
        p = kernel.n_params
        m2 = float(np.mean(yc * yc))
        # the output power sets the hyperparameters' scale; data constant at (nearly) zero has none, and
        # below _MIN_POWER the grid's fractions of it would underflow to 0 (found by hypothesis)
        m2 = m2 if (math.isfinite(m2) and m2 > _MIN_POWER) else 1.0
        bounds = self._bounds(kernel, ev, m2)
        lo, hi = np.array(bounds).T

        def split(theta: Array) -> tuple[Kernel, float]:
            return kernel.with_theta(theta[:p]), (sn2 if ev.fixed else math.exp(theta[p]))

        def objective(theta: Array) -> tuple[float, Array]:
            kern, s = split(theta)
            try:
                lml, grad, _, _ = ev.evaluate(kern, s, self.jitter, eval_gradient=True)
            except NumericalError:
                return _BAD_OBJECTIVE, np.zeros_like(theta)
            assert grad is not None
            return -lml, -grad

        def value(theta: Array) -> float:
            kern, s = split(theta)
            try:
                return -ev.evaluate(kern, s, self.jitter, eval_gradient=False)[0]
            except NumericalError:
                return _BAD_OBJECTIVE

        init = kernel.theta if ev.fixed else np.append(kernel.theta, math.log(max(sn2, 1e-300)))
        starts = [np.clip(init, lo, hi)]
        if self.n_restarts > 0:  # screen the initial guess and the grid; run from the best
            starts += self._starts(kernel, ev, m2, bounds)
            scores = [value(t) for t in starts]
            starts = [starts[i] for i in np.argsort(scores, kind="stable")[: self.n_restarts + 1]]
        best: scipy.optimize.OptimizeResult | None = None
        for t0 in starts:
            res = scipy.optimize.minimize(
                objective, t0, jac=True, method="L-BFGS-B", bounds=bounds, options={"maxiter": self.max_iter, "ftol": _FTOL, "gtol": _GTOL}
            )
            self.optimizer_results_.append(res)
            if best is None or res.fun < best.fun:
                best = res
        assert best is not None
        if best.fun >= _BAD_OBJECTIVE:
            raise NumericalError(
                "GaussianProcess.fit: every ML-II start failed to factorise K + noise; rescale the "
                "data to order one or raise `jitter`."
            )
        return split(np.asarray(best.x, dtype=float))

    # --------------------------------------------------------------- prediction
    def _check_fitted(self, where: str) -> None:
        if not hasattr(self, "alpha_"):
            raise InputError(f"{where}: this GaussianProcess is not fitted yet; call fit(x, y) first")

    def predict(self, x_star: ArrayLike, full_cov: bool = False) -> Prediction:
        """Posterior of the latent f at x_star: mean (Eq. 2.11b) and variance (diag of Eq. 2.11c).

        Args:
            x_star: (M,) or (M, d) test inputs.
            full_cov: return the full (M, M) covariance instead of its diagonal.

        Returns:
            :class:`~lfd_sim.learn.predictive.Prediction` of mean (M,) and variance (M,)
            clipped >= 0, or covariance (M, M) with its diagonal clipped >= 0. The noise is
            not included in them; the prediction's ``interval`` adds the learned sigma_n^2
            (band of a new demonstration, Student-t with ``dof_``), or nothing when per-point
            noise was given to ``fit`` (its value at new inputs is not known here).
        """
        where = "GaussianProcess.predict"
        self._check_fitted(where)
        xs = as_inputs(x_star, where, "x_star")
        if xs.shape[1] != self.X_train_.shape[1]:
            raise InputError(f"{where}: x_star has {xs.shape[1]} input dims, the GP was fitted on {self.X_train_.shape[1]}")
        ks = self.kernel_(xs, self.groups_.inputs)  # (M, T)
        mean = ks @ self.alpha_ + self.y_offset_
        v = scipy.linalg.solve_triangular(self.chol_, ks.T, lower=True, check_finite=False)  # (T, M)
        if full_cov:
            cov = self.kernel_(xs) - v.T @ v
            cov = 0.5 * (cov + cov.T)
            np.fill_diagonal(cov, np.maximum(np.diag(cov), 0.0))
            return Prediction(mean, cov, self.dof_, self._observation_noise(np.diag(cov)))
        var = np.maximum(self.kernel_.diag(xs) - np.einsum("ij,ij->j", v, v), 0.0)
        return Prediction(mean, var, self.dof_, self._observation_noise(var))

    def _observation_noise(self, latent_var: Array) -> Array | float:
        """What a new demonstration adds to the latent variance: sigma_n^2 and the correlated-mean term."""
        if self._evidence.fixed:
            return 0.0
        sn2 = float(self.noise_variance_)
        return sn2 + correlated_mean_correction(latent_var, sn2, self.dof_)

    @property
    def theta_(self) -> Array:
        """Fitted log-hyperparameters: kernel's, then log sigma_n^2 unless noise was fixed."""
        self._check_fitted("GaussianProcess.theta_")
        if self._evidence.fixed:
            return self.kernel_.theta
        return np.append(self.kernel_.theta, math.log(max(self.noise_variance_, 1e-300)))

    def log_marginal_likelihood(
        self, theta: ArrayLike | None = None, eval_gradient: bool = False
    ) -> float | tuple[float, Array]:
        """log p(y | X, theta) (Eq. 2.35), at the fitted or the given log-hyperparameters.

        Args:
            theta: log-hyperparameters laid out as :attr:`theta_`; the fitted ones if None.
            eval_gradient: also return d log p / d theta (Eq. 2.37).
        """
        self._check_fitted("GaussianProcess.log_marginal_likelihood")
        if theta is None and not eval_gradient:
            return self.log_marginal_likelihood_value_
        t = self.theta_ if theta is None else np.asarray(theta, dtype=float)
        if t.shape != self.theta_.shape:
            raise InputError(f"GaussianProcess.log_marginal_likelihood: theta must have shape {self.theta_.shape}, got {t.shape}")
        p = self.kernel_.n_params
        sn2 = self.noise_variance_ if self._evidence.fixed else math.exp(t[p])
        lml, grad, _, _ = self._evidence.evaluate(self.kernel_.with_theta(t[:p]), sn2, self.jitter, eval_gradient)
        return (lml, grad) if eval_gradient and grad is not None else lml
