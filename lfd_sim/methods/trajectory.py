"""Five ways to learn a trajectory distribution from aligned demonstrations, side by side (Experiment III).

Each method takes the training demonstrations already resampled and DTW-aligned to one time base,
``train: (n, T, D)`` [recorded units], and returns a :class:`~lfd_sim.learn.predictive.Prediction`-like
object over the T steps: ``mean`` (T, D), ``interval(level)`` and ``log_density(y)`` for a *new*
demonstration. Registered in :data:`METHODS` by name; the experiment never branches on a name.

- ``hgp``: the thesis pipeline, a heteroscedastic GP per dimension (:func:`~lfd_sim.learn.multi.fit_independent`),
  its Student-t band with n - 1 degrees of freedom (:mod:`lfd_sim.learn.predictive`).
- ``gp``: the same with a homoscedastic GP.
- ``mean``: the aligned sample mean with the sample spread as its band: N(mean, s^2), s the
  standard deviation across demonstrations (ddof 1).
- ``gmr``: Gaussian mixture regression over time (the ``gmr`` package fits the joint GMM of
  (step, position) by EM; conditioning on the step is done here, vectorised).
- ``promp``: a probabilistic movement primitive (``movement_primitives``' RBF basis): weights per
  demonstration by ridge regression, their mean and covariance, plus the residual noise.
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np
import scipy.special
import scipy.stats
from numpy.typing import NDArray

from lfd_sim.core.errors import InputError
from lfd_sim.learn.multi import fit_independent
from lfd_sim.learn.predictive import Prediction, band_multiplier

Array = NDArray[np.float64]

GMR_COMPONENTS = 8  # Gaussian components of the (step, position) mixture, every shape alike
PROMP_WEIGHTS = 20  # RBF weights per dimension
PROMP_RIDGE = 1e-6  # ridge coefficient of the per-demonstration weight fit (relative to the basis Gram)
WEIGHT_JITTER = 1e-8  # added to the weight covariance's diagonal, relative to its mean variance
MEAN_VAR_FLOOR = 1e-4  # the sample variance's floor, relative to its mean over steps (LASA's demonstrations
                       # all end exactly at the origin: a zero spread there would be a point mass)


def _standardise(train: Array) -> tuple[Array, Array, Array]:
    """(n T, D) standardised outputs, their means (D,) and standard deviations (D,), as the policy does."""
    n, t, d = train.shape
    y = train.reshape(n * t, d)
    mu, sd = y.mean(axis=0), y.std(axis=0)
    sd = np.where(sd > 1e-12, sd, 1.0)
    return (y - mu) / sd, mu, sd


def _gp(train: Array, seed: int, heteroscedastic: bool) -> Prediction:
    n, t, _ = train.shape
    y, mu, sd = _standardise(train)
    x = np.tile(np.arange(t, dtype=float), n)  # (n T,)
    p = fit_independent(x, y, heteroscedastic=heteroscedastic, seed=seed).predict(np.arange(t, dtype=float))
    return Prediction(p.mean * sd + mu, p.variance * sd**2, p.dof, p.observation_noise * sd**2)


def fit_hgp(train: Array, seed: int = 0) -> Prediction:
    """The thesis pipeline's GP stage: heteroscedastic GP per dimension (Alg. 3.1)."""
    return _gp(train, seed, True)


def fit_gp(train: Array, seed: int = 0) -> Prediction:
    """A homoscedastic GP per dimension (ML-II), noise included in the band."""
    return _gp(train, seed, False)


def fit_mean(train: Array, seed: int = 0) -> Prediction:
    """The aligned mean; band: mean +- z s with the sample standard deviation s (ddof 1), Gaussian."""
    var = train.var(axis=0, ddof=1)  # (T, D)
    return Prediction(train.mean(axis=0), np.maximum(var, MEAN_VAR_FLOOR * var.mean(axis=0)))


class MixturePrediction:
    """Per step a mixture of Gaussians over each dimension (GMR's conditional), marginally.

    weights: (T, K); means, variances: (T, K, D). ``mean``/``variance`` are the moments; the band
    is that of the moment-matched Gaussian, the density the exact mixture's.
    """

    def __init__(self, weights: Array, means: Array, variances: Array) -> None:
        self.weights, self.means, self.variances = weights, means, variances
        w = weights[:, :, None]
        self.mean = np.sum(w * means, axis=1)  # (T, D)
        self.variance = np.sum(w * (variances + means**2), axis=1) - self.mean**2  # (T, D)
        self.dof = math.inf

    def interval(self, level: float = 0.95) -> tuple[Array, Array]:
        half = band_multiplier(level) * np.sqrt(np.maximum(self.variance, 0.0))
        return self.mean - half, self.mean + half

    def log_density(self, y: Array) -> Array:
        comp = scipy.stats.norm.logpdf(y[:, None, :], self.means, np.sqrt(self.variances))  # (T, K, D)
        return scipy.special.logsumexp(comp + np.log(np.maximum(self.weights, 1e-300))[:, :, None], axis=1)


def condition_on_time(priors: Array, means: Array, covariances: Array, t: Array) -> MixturePrediction:
    """GMR: p(y | t) of a joint GMM over (t, y), for every t at once (Gaussian conditioning per component).

    Component k gives ``N(y; mu_y + S_yt / S_tt (t - mu_t), S_yy - S_yt S_ty / S_tt)`` with weight
    ``prior_k N(t; mu_t, S_tt)``, normalised over k. Only the marginal variances of y are kept.
    priors (K,), means (K, 1 + D), covariances (K, 1 + D, 1 + D), t (T,).
    """
    mt, my = means[:, 0], means[:, 1:]  # (K,), (K, D)
    stt, syt = covariances[:, 0, 0], covariances[:, 1:, 0]  # (K,), (K, D)
    syy = np.diagonal(covariances[:, 1:, 1:], axis1=1, axis2=2)  # (K, D)
    gain = syt / stt[:, None]  # (K, D)
    cond_mean = my[None] + gain[None] * (t[:, None, None] - mt[None, :, None])  # (T, K, D)
    cond_var = np.maximum(syy - gain * syt, 1e-12)  # (K, D)
    logw = np.log(np.maximum(priors, 1e-300))[None] + scipy.stats.norm.logpdf(t[:, None], mt[None], np.sqrt(stt)[None])
    w = np.exp(logw - scipy.special.logsumexp(logw, axis=1, keepdims=True))  # (T, K)
    return MixturePrediction(w, cond_mean, np.broadcast_to(cond_var, cond_mean.shape))


def fit_gmr(train: Array, seed: int = 0) -> MixturePrediction:
    """GMR over time: a GMM of (step, position) fitted by EM (``gmr``), conditioned on the step."""
    from gmr import GMM

    n, t, d = train.shape
    y, mu, sd = _standardise(train)
    steps = np.tile(np.linspace(-1.0, 1.0, t), n)  # (n T,) scaled like the outputs
    gmm = GMM(n_components=GMR_COMPONENTS, random_state=np.random.RandomState(seed))
    gmm.from_samples(np.column_stack([steps, y]), init_params="kmeans++")
    p = condition_on_time(gmm.priors, gmm.means, gmm.covariances, np.linspace(-1.0, 1.0, t))
    return MixturePrediction(p.weights, p.means * sd + mu, p.variances * sd**2)


def fit_promp(train: Array, seed: int = 0) -> Prediction:
    """ProMP: ridge-regressed RBF weights per demonstration, their Gaussian, plus the fit's residual noise."""
    from movement_primitives.promp import ProMP

    n, t, d = train.shape
    y, mu, sd = _standardise(train)
    y = y.reshape(n, t, d)
    s = np.linspace(0.0, 1.0, t)
    promp = ProMP(n_dims=d, n_weights_per_dim=PROMP_WEIGHTS)
    phi = promp._rbfs_nd_sequence(s).T  # (T D, W D) the package's basis, block diagonal per dimension
    gram = phi.T @ phi
    lam = PROMP_RIDGE * float(np.trace(gram)) / gram.shape[0]
    chol = np.linalg.cholesky(gram + lam * np.eye(gram.shape[0]))
    w = np.stack([np.linalg.solve(chol.T, np.linalg.solve(chol, phi.T @ yi.T.ravel())) for yi in y])  # (n, W D)
    resid = np.stack([(phi @ wi).reshape(d, t).T - yi for wi, yi in zip(w, y)])  # (n, T, D)
    noise = np.mean(resid**2, axis=(0, 1))  # (D,)
    cov = np.cov(w, rowvar=False) if n > 1 else np.zeros((w.shape[1],) * 2)
    cov += WEIGHT_JITTER * max(float(np.mean(np.diag(cov))), 1e-12) * np.eye(cov.shape[0])
    promp.from_weight_distribution(w.mean(axis=0), cov)
    mean, var = promp.mean_trajectory(s), promp.var_trajectory(s) + noise  # (T, D)
    return Prediction(mean * sd + mu, var * sd**2)


#: name -> fit(train (n, T, D), seed) -> prediction over the T steps
METHODS: dict[str, Callable[[Array, int], Prediction | MixturePrediction]] = {
    "hgp": fit_hgp, "gp": fit_gp, "mean": fit_mean, "gmr": fit_gmr, "promp": fit_promp,
}
LABELS = {"hgp": "heteroscedastic GP (thesis)", "gp": "homoscedastic GP", "mean": "aligned mean",
          "gmr": f"GMR ({GMR_COMPONENTS} components)", "promp": f"ProMP ({PROMP_WEIGHTS} RBFs)"}


def get_method(name: str) -> Callable[[Array, int], Prediction | MixturePrediction]:
    if name not in METHODS:
        raise InputError(f"method {name!r} is unknown; expected one of {', '.join(METHODS)}")
    return METHODS[name]
