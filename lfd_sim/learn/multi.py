"""Independent GPs for every output dimension of a demonstration set, in one call.

The pipeline learns up to 12 outputs (joint angles, task-space coordinates) against the
same aligned time stamps. :func:`fit_independent` groups the repeated inputs once and fits
one (heteroscedastic) GP per column of Y, each with the exact O(T^3) collapse of
:mod:`lfd_sim.learn.repeats`, and seeds each column with its own child generator.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from lfd_sim.core.errors import InputError
from lfd_sim.learn.gp import GaussianProcess, Prediction
from lfd_sim.learn.hgp import HeteroscedasticGP
from lfd_sim.learn.predictive import correlated_mean_correction
from lfd_sim.learn.repeats import as_inputs, group_inputs
from lfd_sim.learn.mapping import MapFn, map_in_order

Array = NDArray[np.float64]

__all__ = ["IndependentGPs", "fit_independent"]


@dataclass(frozen=True)
class IndependentGPs:
    """D fitted GPs, one per output dimension, sharing the inputs.

    Attributes:
        models: the D fitted models (all :class:`HeteroscedasticGP` or all
            :class:`GaussianProcess`).
        heteroscedastic: which of the two they are.
    """

    models: tuple[GaussianProcess | HeteroscedasticGP, ...]
    heteroscedastic: bool

    @property
    def n_outputs(self) -> int:
        """D, the number of output dimensions."""
        return len(self.models)

    def predict(self, x_star: ArrayLike) -> Prediction:
        """Predictive distribution of each output at x_star, observation noise included.

        For heteroscedastic models the variance is ``V[f*] + r_d(x*)`` (Eq. 3.3b); for
        homoscedastic ones ``V[f*] + sigma_n,d^2`` with the fitted constant noise, so both
        kinds describe where a new demonstration would lie.

        Args:
            x_star: (M,) or (M, d_in) test inputs.

        Returns:
            :class:`~lfd_sim.learn.gp.Prediction` of mean (M, D) and variance (M, D).
        """
        means, variances, extras = [], [], []
        for m in self.models:
            p = m.predict(x_star)
            mean, var = p
            if isinstance(m, GaussianProcess):  # the correlated-mean term on the latent variance, then the noise
                extra = correlated_mean_correction(var, m.noise_variance_, m.dof_)
                var = var + m.noise_variance_
            else:
                extra = np.broadcast_to(p.observation_noise, mean.shape)
            means.append(mean)
            variances.append(var)
            extras.append(extra)
        return Prediction(np.stack(means, axis=1), np.stack(variances, axis=1), self.dof_, np.stack(extras, axis=1))

    def predict_latent(self, x_star: ArrayLike) -> Prediction:
        """Posterior of the latent functions: mean (M, D) and variance (M, D), noise excluded."""
        outs = [
            m.predict(x_star) if isinstance(m, GaussianProcess) else m.predict_latent(x_star)
            for m in self.models
        ]
        return Prediction(np.stack([o.mean for o in outs], 1), np.stack([o.variance for o in outs], 1),
                          self.dof_, self.noise_variance(x_star))

    @property
    def dof_(self) -> Array:
        """(D,) degrees of freedom of each output's Student-t band (:mod:`lfd_sim.learn.predictive`)."""
        return np.array([m.dof_ for m in self.models])

    def noise_variance(self, x_star: ArrayLike) -> Array:
        """(M, D) noise variance of each output at x_star [output units^2]."""
        cols = []
        for m in self.models:
            if isinstance(m, HeteroscedasticGP):
                cols.append(m.noise_variance(x_star))
            else:
                n = as_inputs(x_star, "IndependentGPs.noise_variance", "x_star").shape[0]
                cols.append(np.full(n, m.noise_variance_))
        return np.stack(cols, axis=1)

    def log_marginal_likelihood(self) -> Array:
        """(D,) log marginal likelihood of each output's final GP (Eq. 2.35)."""
        return np.array([float(m.log_marginal_likelihood()) for m in self.models])

    @property
    def lengthscale_(self) -> Array:
        """(D,) fitted lengthscales of the GPs on the outputs [input units]."""
        return np.array([m.lengthscale_ for m in self.models])

    @property
    def signal_variance_(self) -> Array:
        """(D,) fitted signal variances [output units^2]."""
        return np.array([m.signal_variance_ for m in self.models])

    @property
    def noise_lengthscale_(self) -> Array:
        """(D,) lengthscales of the log-noise GPs (nan for homoscedastic models)."""
        return np.array(
            [m.noise_gp_.lengthscale_ if isinstance(m, HeteroscedasticGP) else np.nan for m in self.models]
        )


def fit_independent(
    x: ArrayLike,
    Y: ArrayLike,
    heteroscedastic: bool = True,
    seed: int | np.random.Generator = 0,
    map_fn: MapFn | None = None,
    **kw: Any,
) -> IndependentGPs:
    """Fit one GP per output column of Y on the shared inputs x.

    Args:
        x: (N,) or (N, d_in) inputs, typically n demonstrations x T aligned time stamps [s].
        Y: (N, D) outputs, or (N,) for D = 1.
        heteroscedastic: :class:`HeteroscedasticGP` (Alg. 3.1) if True, else
            :class:`GaussianProcess` with ML-II.
        seed: int or Generator; column d uses the d-th child generator (``Generator.spawn``),
            so results do not depend on how many columns there are before it.
        map_fn: runs the column fits: ``map_fn(fn, jobs) -> results in order`` (say, a process
            pool's map); None: the built-in ``map``, in this process. The result does not depend on it.
        **kw: passed to every model's constructor (e.g. ``n_restarts``, ``kernel``, ``tol``).

    Returns:
        :class:`IndependentGPs`.
    """
    where = "fit_independent"
    xa = as_inputs(x, where)
    ya = np.asarray(Y, dtype=float)
    if ya.ndim == 1:
        ya = ya[:, None]
    if ya.ndim != 2 or ya.shape[0] != xa.shape[0] or ya.shape[1] == 0:
        raise InputError(f"{where}: Y must have shape ({xa.shape[0]}, D) to match x, got {np.shape(Y)}")
    bad = np.argwhere(~np.isfinite(ya))
    if bad.size:
        i, j = (int(v) for v in bad[0])
        raise InputError(f"{where}: Y[{i}, {j}] is {ya[i, j]}; outputs must be finite (no NaN/inf)")
    if "seed" in kw:
        raise InputError(f"{where}: pass `seed` as the argument, not inside **kw")
    groups = group_inputs(xa, kw.get("collapse_repeats", True))
    if heteroscedastic:
        root = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
        children: Sequence[np.random.Generator | None] = root.spawn(ya.shape[1])
    else:
        children = [None] * ya.shape[1]
    jobs = [_Column(xa, ya[:, d], groups, children[d], kw) for d in range(ya.shape[1])]
    models = map_in_order(map_fn, _fit_column, jobs)  # each column alone: the same fit in any worker
    return IndependentGPs(tuple(models), heteroscedastic)


class _Column(NamedTuple):
    x: Array  # (N, d_in)
    y: Array  # (N,)
    groups: Any
    generator: np.random.Generator | None  # the column's own child generator; None: homoscedastic
    kw: dict[str, Any]


def _fit_column(job: _Column) -> GaussianProcess | HeteroscedasticGP:
    if job.generator is None:
        return GaussianProcess(**job.kw).fit(job.x, job.y, groups=job.groups)
    return HeteroscedasticGP(seed=job.generator, **job.kw).fit(job.x, job.y, groups=job.groups)
