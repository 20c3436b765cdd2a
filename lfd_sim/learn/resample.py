"""Uniform resampling of a trajectory by linear interpolation over time.

DTW (thesis section 3.5.1) needs samples that are equally spaced in time; the thesis'
footnote names resampling as the straightforward way to get there. :func:`resample`
maps a trajectory with arbitrary (strictly increasing) time stamps onto ``T`` equally
spaced instants spanning the same interval. Pure numpy.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from lfd_sim.core.errors import InputError

__all__ = ["Resampled", "resample", "as_trajectory", "as_time"]


class Resampled(NamedTuple):
    """A trajectory on a uniform time grid.

    Attributes:
        time: (T,) array, equally spaced from the first to the last input time stamp
            [same unit as the input ``time``; samples when it was not given].
        values: (T, D) array, or (T,) when the input trajectory was 1-D.
    """

    time: NDArray[np.float64]
    values: NDArray[np.float64]


def as_trajectory(trajectory: ArrayLike, name: str = "trajectory") -> NDArray[np.float64]:
    """Validate a trajectory and return it as a float (n, D) array.

    Args:
        trajectory: (n,) or (n, D) array-like with n >= 1, D >= 1, all finite.
        name: the argument's name, used in error messages.

    Raises:
        InputError: wrong number of dimensions, no samples or columns, NaN/inf.
    """
    try:
        x = np.asarray(trajectory, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name}: expected a numeric (n,) or (n, D) array ({exc})") from exc
    if x.ndim == 1:
        x = x[:, None]  # (n, 1)
    if x.ndim != 2:
        raise InputError(f"{name}: expected a (n,) or (n, D) array, got shape {x.shape}")
    if x.shape[0] == 0:
        raise InputError(f"{name}: expected at least one sample, got an empty sequence")
    if x.shape[1] == 0:
        raise InputError(f"{name}: expected at least one column, got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        raise InputError(f"{name}: contains NaN or inf; expected finite values")
    return x


def as_time(time: ArrayLike | None, n: int, name: str = "time") -> NDArray[np.float64]:
    """Validate time stamps for ``n`` samples; ``None`` gives ``0, 1, ..., n-1``.

    Args:
        time: (n,) strictly increasing finite time stamps [s], or None.
        n: number of samples they must match.
        name: the argument's name, used in error messages.

    Raises:
        InputError: wrong shape, NaN/inf, or not strictly increasing.
    """
    if time is None:
        return np.arange(n, dtype=np.float64)
    try:
        t = np.asarray(time, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name}: expected a numeric (n,) array ({exc})") from exc
    if t.shape != (n,):
        raise InputError(f"{name}: expected shape ({n},) to match the samples, got {t.shape}")
    if not np.all(np.isfinite(t)):
        raise InputError(f"{name}: contains NaN or inf; expected finite time stamps")
    if n > 1 and not np.all(np.diff(t) > 0):
        raise InputError(f"{name}: expected strictly increasing time stamps")
    return t


def resample(trajectory: ArrayLike, T: int, time: ArrayLike | None = None) -> Resampled:
    """Resample a trajectory to ``T`` equally spaced instants by linear interpolation.

    The new grid runs from ``time[0]`` to ``time[-1]`` inclusive, so the first and the
    last sample are kept exactly. Input and output lengths may differ freely (down- or
    up-sampling). A single-sample input gives ``T`` copies of it.

    Args:
        trajectory: (n,) or (n, D) array, finite.
        T: number of output samples, an integer >= 1.
        time: (n,) strictly increasing time stamps [s]; default ``0, 1, ..., n-1``
            (i.e. the unit is one sample).

    Returns:
        :class:`Resampled` with ``time`` (T,) and ``values`` (T, D), or (T,) for a 1-D
        input.

    Raises:
        InputError: empty or non-finite trajectory, bad ``time``, or ``T`` < 1.
    """
    raw_ndim = np.ndim(trajectory)
    x = as_trajectory(trajectory)  # (n, D)
    if isinstance(T, bool) or not isinstance(T, (int, np.integer)) or T < 1:
        raise InputError(f"T: expected an integer >= 1, got {T!r}")
    n = x.shape[0]
    t = as_time(time, n)
    new_t = np.linspace(t[0], t[-1], int(T))  # (T,)
    if n == 1:
        values = np.repeat(x, int(T), axis=0)  # (T, D)
    else:
        values = _lerp(t, x, new_t)
    return Resampled(new_t, values[:, 0] if raw_ndim == 1 else values)


def _lerp(t: NDArray[np.float64], x: NDArray[np.float64], new_t: NDArray[np.float64]) -> NDArray[np.float64]:
    """Piecewise-linear interpolation of every column of ``x`` (n, D) at ``new_t`` (T,).

    Uses ``x0 + w (x1 - x0)`` so that constant segments stay exactly constant, and sets
    the end points exactly (``w = 1`` may miss ``x1`` by one ulp).
    """
    n = t.shape[0]
    idx = np.clip(np.searchsorted(t, new_t, side="right") - 1, 0, n - 2)  # (T,)
    w = (new_t - t[idx]) / (t[idx + 1] - t[idx])  # (T,)
    x0 = x[idx]  # (T, D)
    values = x0 + w[:, None] * (x[idx + 1] - x0)  # (T, D)
    values[new_t <= t[0]] = x[0]
    values[new_t >= t[-1]] = x[-1]
    return values
