"""Input validation and the exact collapse of repeated inputs, shared by the GP modules.

After alignment, n demonstrations share the same T time stamps, so N = nT observations sit
at only T distinct inputs. A GP's likelihood and posterior depend on the observations at one
input only through their precision-weighted mean and a within-group term
(:func:`collapse_repeats`), which turns every O(N^3) solve into an O(T^3) one.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from lfd_sim.core.errors import InputError

Array = NDArray[np.float64]

__all__ = ["Grouping", "Collapsed", "group_inputs", "collapse_repeats", "as_inputs", "as_targets"]

_LOG_2PI = math.log(2.0 * math.pi)


def _first_bad(a: Array) -> tuple[int, ...] | None:
    bad = np.argwhere(~np.isfinite(a))
    return tuple(int(i) for i in bad[0]) if bad.size else None


def as_inputs(x: ArrayLike, where: str, name: str = "x") -> Array:
    """Validate inputs: (N,) or (N, d) finite floats, returned as (N, d)."""
    a = np.asarray(x, dtype=float)
    if a.ndim == 1:
        a = a[:, None]
    if a.ndim != 2 or a.shape[0] == 0 or a.shape[1] == 0:
        raise InputError(f"{where}: {name} must have shape (N,) or (N, d) with N >= 1, got {np.shape(x)}")
    idx = _first_bad(a)
    if idx is not None:
        at = idx[0] if a.shape[1] == 1 else idx
        raise InputError(f"{where}: {name}[{at}] is {a[idx]}; inputs must be finite (no NaN/inf)")
    return a


def as_targets(y: ArrayLike, n: int, where: str, name: str = "y") -> Array:
    """Validate targets: (n,) (or (n, 1)) finite floats, returned as (n,)."""
    a = np.asarray(y, dtype=float)
    if a.ndim == 2 and a.shape[1] == 1:
        a = a[:, 0]
    if a.shape != (n,):
        raise InputError(f"{where}: {name} must have shape ({n},) to match the inputs, got {np.shape(y)}")
    idx = _first_bad(a)
    if idx is not None:
        raise InputError(f"{where}: {name}[{idx[0]}] is {a[idx]}; values must be finite (no NaN/inf)")
    return a


class Grouping(NamedTuple):
    """Distinct inputs and where each observation sits among them.

    Attributes:
        inputs: (T, d) distinct inputs.
        inverse: (N,) index of each observation's input in ``inputs``.
        counts: (T,) number of observations at each distinct input (float).
    """

    inputs: Array
    inverse: NDArray[np.intp]
    counts: Array

    @property
    def has_repeats(self) -> bool:
        return self.inverse.shape[0] > self.inputs.shape[0]


def group_inputs(x: Array, collapse: bool = True) -> Grouping:
    """Repeated-input collapse, step 1: find the T distinct rows of x (N, d).

    Without repeats (or with ``collapse=False``) the grouping is the identity and keeps
    the original order, so the plain Algorithm 2.1 runs unchanged.
    """
    n = x.shape[0]
    identity = Grouping(x, np.arange(n), np.ones(n))
    if not collapse or n < 2:
        return identity
    if x.shape[1] == 1:
        uniq, inv, cnt = np.unique(x[:, 0], return_inverse=True, return_counts=True)
        uniq = uniq[:, None]
    else:
        uniq, inv, cnt = np.unique(x, axis=0, return_inverse=True, return_counts=True)
    if uniq.shape[0] == n:
        return identity
    return Grouping(uniq, np.ravel(inv).astype(np.intp), cnt.astype(float))


class Collapsed(NamedTuple):
    """Sufficient statistics of observations at repeated inputs (see :func:`collapse_repeats`).

    Attributes:
        mean: (T,) precision-weighted mean of the observations at each distinct input.
        noise: (T,) noise variance of that mean, ``1 / sum_i 1/r_i``.
        log_correction: within-group term: ``log p(y) = log N(mean; 0, K + diag(noise)) + this``.
    """

    mean: Array
    noise: Array
    log_correction: float


def collapse_repeats(groups: Grouping, y: Array, noise: Array) -> Collapsed:
    """Repeated-input collapse, step 2: exact sufficient statistics per distinct input.

    At one input, ``prod_i N(y_i; f, r_i) = N(ybar; f, s) * C`` with precision-weighted mean
    ``ybar = s sum_i y_i / r_i``, ``s = 1 / sum_i 1/r_i`` and a constant C free of f:
    ``log C = -1/2 sum_i (y_i - ybar)^2 / r_i - 1/2 sum_i log(2 pi r_i) + 1/2 log(2 pi s)``.
    So the posterior of f and the marginal likelihood need only (ybar, s) and ``sum log C``.

    Args:
        groups: from :func:`group_inputs`.
        y: (N,) observations.
        noise: (N,) noise variances r_i > 0 [y units^2].
    """
    t = groups.inputs.shape[0]
    if not groups.has_repeats:
        return Collapsed(y[groups.inverse], noise[groups.inverse], 0.0)
    inv = groups.inverse
    w = 1.0 / noise  # (N,) precisions
    wsum = np.bincount(inv, weights=w, minlength=t)  # (T,)
    ybar = np.bincount(inv, weights=w * y, minlength=t) / wsum
    s = 1.0 / wsum
    resid = y - ybar[inv]
    corr = -0.5 * float(np.sum(w * resid * resid)) - 0.5 * float(np.sum(np.log(noise))) + 0.5 * float(
        np.sum(np.log(s))
    ) - 0.5 * (inv.shape[0] - t) * _LOG_2PI
    return Collapsed(ybar, s, corr)
