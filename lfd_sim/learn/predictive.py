"""The predictive distribution of a new demonstration, and the bands it gives.

``predict(x)`` of every GP here returns a :class:`Prediction`: a (mean, variance) pair -- so
``mean, var = model.predict(x)`` works as it always has, with the same numbers -- that also
knows how wide the band of a *new demonstration* is at a chosen level (:meth:`Prediction.interval`).

Why a Student-t and not mean +- 1.96 sd
---------------------------------------
The variance a GP learns from n aligned demonstrations is the spread between them, and n is
small (3 to 8). A demonstration deviates from the mean by one smooth function of time, so
the hundreds of time steps do not make hundreds of independent samples of that spread: at
any instant it is estimated from about n - 1 independent deviations, whatever the GP's
smoothing over neighbouring steps (the neighbours' deviations are the same functions a few
steps later). The predictive density of a new draw from a normal population whose variance
is known only through n samples -- the posterior predictive under the Jeffreys prior, or the
classical prediction interval -- is a Student-t with n - 1 degrees of freedom, centred on the
mean, with scale ``s sqrt(1 + 1/n)``. The GP's predictive variance ``V[f*] + r(x*)`` is that
scale squared if ``V[f*]`` is the uncertainty of the mean, r / n. The GP's ``V[f*]`` is
smaller: it pools the neighbouring steps as if their deviations were independent. They are not
(the same smooth deviation functions), so the band uses ``max(V[f*], r / n)``
(:func:`correlated_mean_correction`, carried as :attr:`Prediction.observation_noise`):

    mean +- t_{n-1}((1 + level) / 2) sqrt(max(V[f*], r(x*) / n) + r(x*))

For 6 demonstrations the 95% multiplier is 2.57 instead of 1.96; for 3 it is 4.30; for 2 it
is 12.7 (a Cauchy: two demonstrations say little about their spread); as n grows it tends to
1.96. Measured (leave-one-out over LASA's 30 shapes, 6 training demonstrations): 50 / 82 / 95%
of held-out points inside the 50 / 80 / 95% bands, against 89% inside mean +- 1.96 sd.

The variance itself is unchanged: the product of Gaussians of Algorithm 3.2 still weighs
constraints by ``1 / var``, and a common factor of all variances (the multiplier at one n
is the same for every dimension and step) does not move the fused mean.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from lfd_sim.core.errors import InputError

Array = NDArray[np.float64]

__all__ = ["Prediction", "replicate_dof", "band_multiplier", "correlated_mean_correction"]


def replicate_dof(counts: Array) -> float:
    """Degrees of freedom of a spread estimated from repeated observations: mean count - 1.

    ``counts``: (T,) observations per distinct input (n demonstrations at each aligned step).
    Without repeats (every count 1) the noise is learned from all N points as in ordinary
    regression and the predictive is taken as Gaussian: infinity.
    """
    c = float(np.mean(counts)) if np.size(counts) else 1.0
    return c - 1.0 if c > 1.0 + 1e-12 else math.inf


def correlated_mean_correction(latent_variance: ArrayLike, noise: ArrayLike, dof: float) -> Array:
    """Variance to add so that the mean's uncertainty is at least ``r / n`` (correlated deviations).

    The GP's latent variance ``V[f*]`` treats the n deviations at neighbouring steps as independent
    evidence, so smoothing over k correlated steps shrinks it to about ``r / (n k)``. But a
    demonstration's deviation is one smooth function: its neighbours carry the same deviation, and the
    mean of n demonstrations is uncertain by ``r / n`` however many steps it pools. The band therefore
    uses ``max(V[f*], r / n)``; this returns the difference ``max(0, r / n - V[f*])`` (0 without
    repeats, ``dof`` infinite). Shapes broadcast; [y units^2].
    """
    lv = np.asarray(latent_variance, dtype=float)
    r = np.asarray(noise, dtype=float)
    if not math.isfinite(dof):
        return np.zeros(np.broadcast(lv, r).shape)
    return np.maximum(r / (dof + 1.0) - lv, 0.0)


def _check_level(level: float, where: str) -> float:
    lv = float(level)
    if not (0.0 < lv < 1.0):
        raise InputError(f"{where}: level must be in (0, 1), e.g. 0.95, got {level!r}")
    return lv


def band_multiplier(level: float, dof: float | ArrayLike = math.inf) -> Array | float:
    """Half-width of the central ``level`` band in predictive standard deviations.

    Student-t quantile ``t_dof((1 + level) / 2)``; the normal one (1.96 at 0.95) for
    infinite ``dof``. ``dof`` may be an array (one per output).
    """
    lv = _check_level(level, "band_multiplier")
    p = 0.5 * (1.0 + lv)
    d = np.asarray(dof, dtype=float)
    if np.any(~(d > 0.0)):
        raise InputError(f"band_multiplier: dof must be > 0 (inf for Gaussian), got {dof!r}")
    import scipy.stats  # here, not at the top: 0.3 s of import a command's critical path need not pay

    q = np.where(np.isinf(d), scipy.stats.norm.ppf(p), scipy.stats.t.ppf(p, np.where(np.isinf(d), 1.0, d)))
    return float(q) if q.ndim == 0 else q


class _MeanVariance(NamedTuple):
    mean: Array
    variance: Array


class Prediction(_MeanVariance):
    """Predictive mean (M,) and variance (M,) -- or covariance (M, M) with ``full_cov``.

    A NamedTuple of exactly (mean, variance): unpacking, indexing and the values are what they
    were before bands were added. Two attributes say how a new demonstration is distributed:

    Attributes:
        dof: degrees of freedom of the Student-t predictive (scalar, or one per output
            column for (M, D) means); ``inf`` is Gaussian. See the module docstring.
        observation_noise: variance [y units^2] to add to ``variance`` for a new observation:
            0 where ``variance`` already includes the noise (heteroscedastic GP,
            :class:`~lfd_sim.learn.multi.IndependentGPs`), sigma_n^2 for the latent
            posterior of a plain :class:`~lfd_sim.learn.gp.GaussianProcess`.
    """

    dof: float | Array = math.inf
    observation_noise: float | Array = 0.0

    def __new__(cls, mean: Array, variance: Array, dof: float | ArrayLike = math.inf,
                observation_noise: float | ArrayLike = 0.0) -> "Prediction":
        self = super().__new__(cls, mean, variance)
        self.dof = dof if np.ndim(dof) == 0 else np.asarray(dof, dtype=float)
        self.observation_noise = observation_noise if np.ndim(observation_noise) == 0 else np.asarray(
            observation_noise, dtype=float)
        return self

    def scale(self) -> Array:
        """Scale of the new-demonstration predictive: sqrt(variance (diagonal) + observation_noise)."""
        v = np.asarray(self.variance)
        m = np.asarray(self.mean)
        if v.ndim == 2 and m.ndim == 1 and v.shape == (m.shape[0], m.shape[0]):
            v = np.diag(v)  # full covariance: the marginal variances
        return np.sqrt(np.maximum(v + self.observation_noise, 0.0))

    def interval(self, level: float = 0.95) -> tuple[Array, Array]:
        """(lower, upper), each shaped like ``mean``: where a new demonstration lies with
        probability ``level`` at each input (marginally), Student-t with :attr:`dof`."""
        half = band_multiplier(level, self.dof) * self.scale()
        m = np.asarray(self.mean)
        return m - half, m + half

    def log_density(self, y: ArrayLike) -> Array:
        """Pointwise log predictive density of observations ``y`` (shaped like ``mean``) [log 1/y units]."""
        ya = np.asarray(y, dtype=float)
        m = np.asarray(self.mean)
        if ya.shape != m.shape:
            raise InputError(f"Prediction.log_density: y must have the mean's shape {m.shape}, got {ya.shape}")
        import scipy.stats  # as in band_multiplier

        s = self.scale()
        d = np.broadcast_to(np.asarray(self.dof, dtype=float), m.shape)
        gauss = scipy.stats.norm.logpdf(ya, m, s)
        student = scipy.stats.t.logpdf(ya, np.where(np.isinf(d), 1.0, d), m, s)
        return np.where(np.isinf(d), gauss, student)
