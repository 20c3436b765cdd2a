"""Covariance functions (kernels) for the Gaussian processes in :mod:`lfd_sim.learn.gp`.

A kernel is a small immutable object that knows three things: its value ``k(a, b)``, its
hyperparameters in log space (``theta``), and the derivative of its Gram matrix with
respect to each log-hyperparameter (for the ML-II gradient, thesis Eq. 2.37). The GP code
only ever talks to this interface, so a different kernel -- or a sum or product of
kernels (thesis Eqs. 2.13a-c, written ``k1 + k2`` and ``k1 * k2``) -- needs no change there.

All kernels here are isotropic and stationary: functions of the Euclidean distance
``r = |a - b|`` between inputs of shape ``(n, d)`` (a 1-D input of shape ``(n,)`` is read
as ``(n, 1)``).
"""

from __future__ import annotations

import dataclasses
import math
from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from lfd_sim.core.errors import InputError

Array = NDArray[np.float64]

__all__ = [
    "Kernel",
    "Stationary",
    "SquaredExponential",
    "Matern32",
    "Matern52",
    "Sum",
    "Product",
    "squared_distances",
]


#: Correlations below this are set to exactly 0 (the denormal guard). Far-apart inputs give
#: exp(-r^2 / 2 l^2) values that underflow into subnormal floats, which make BLAS/LAPACK
#: 100-1000x slower; a change of 1e-30 relative to the diagonal is invisible in float64.
CORRELATION_FLOOR = 1e-30


def _floor(g: Array, dg: Array | None = None) -> None:
    """Denormal guard: zero (in place) correlations g < CORRELATION_FLOOR and their derivatives."""
    small = g < CORRELATION_FLOOR
    if small.any():
        g[small] = 0.0
        if dg is not None:
            dg[small] = 0.0


def _as_2d(x: ArrayLike) -> Array:
    """Inputs as a float array of shape (n, d); (n,) becomes (n, 1)."""
    a = np.asarray(x, dtype=float)
    return a[:, None] if a.ndim == 1 else a


def squared_distances(a: ArrayLike, b: ArrayLike | None = None) -> Array:
    """Pairwise squared Euclidean distances.

    Args:
        a: (n, d) or (n,) inputs.
        b: (m, d) or (m,) inputs; ``a`` when omitted.

    Returns:
        (n, m) array of ``|a_i - b_j|^2`` [input units^2], exactly 0 on repeated inputs.
    """
    a2 = _as_2d(a)
    b2 = a2 if b is None else _as_2d(b)
    if a2.shape[1] == 1:  # the usual case (time inputs): exact and fast
        diff = a2[:, 0, None] - b2[None, :, 0]  # (n, m)
        return diff * diff
    diff3 = a2[:, None, :] - b2[None, :, :]  # (n, m, d)
    return np.einsum("ijk,ijk->ij", diff3, diff3)


class Kernel(ABC):
    """Interface of a covariance function with log-space hyperparameters."""

    @property
    @abstractmethod
    def theta(self) -> Array:
        """(p,) natural logarithms of the hyperparameters, in ``hyperparameter_names`` order."""

    @property
    @abstractmethod
    def hyperparameter_names(self) -> tuple[str, ...]:
        """Names of the p hyperparameters (composite kernels prefix ``k1__``/``k2__``)."""

    @abstractmethod
    def with_theta(self, theta: ArrayLike) -> Kernel:
        """A copy of this kernel with the log-hyperparameters ``theta`` (p,)."""

    @abstractmethod
    def __call__(self, a: ArrayLike, b: ArrayLike | None = None) -> Array:
        """Gram matrix (n, m) between inputs ``a`` (n, d) and ``b`` (m, d) (``a`` if omitted)."""

    @abstractmethod
    def diag(self, a: ArrayLike) -> Array:
        """(n,) diagonal of ``self(a)`` without forming the matrix."""

    @abstractmethod
    def gradient(self, a: ArrayLike) -> tuple[Array, Array]:
        """Gram matrix and its derivatives w.r.t. the log-hyperparameters.

        Returns:
            ``(K, dK)``: K (n, n) and dK (p, n, n) with ``dK[j] = dK/dtheta_j``.
        """

    @property
    def n_params(self) -> int:
        """Number p of hyperparameters."""
        return len(self.hyperparameter_names)

    def __add__(self, other: Kernel) -> Sum:
        return Sum(self, other)

    def __mul__(self, other: Kernel) -> Product:
        return Product(self, other)


def _positive(value: float, name: str, kernel: str) -> float:
    v = float(value)
    if not (math.isfinite(v) and v > 0.0):
        raise InputError(f"{kernel}: {name} must be a finite number > 0, got {value!r}")
    return v


@dataclass(frozen=True)
class Stationary(Kernel):
    """Isotropic stationary kernel ``k(r) = signal_variance * g(r / lengthscale)``.

    Attributes:
        lengthscale: characteristic length l [input units], > 0.
        signal_variance: prior variance sigma_f^2 = k(x, x) [output units^2], > 0.
    """

    lengthscale: float = 1.0
    signal_variance: float = 1.0

    def __post_init__(self) -> None:
        name = type(self).__name__
        object.__setattr__(self, "lengthscale", _positive(self.lengthscale, "lengthscale", name))
        object.__setattr__(
            self, "signal_variance", _positive(self.signal_variance, "signal_variance", name)
        )

    @abstractmethod
    def _shape(self, r2: Array) -> Array:
        """Correlation g as a function of the scaled squared distance r2 = r^2 / l^2."""

    @abstractmethod
    def _shape_and_dlogl(self, r2: Array) -> tuple[Array, Array]:
        """g and d g / d log(l) at the scaled squared distance r2 (sharing one exp)."""

    @property
    def theta(self) -> Array:
        return np.log([self.lengthscale, self.signal_variance])

    @property
    def hyperparameter_names(self) -> tuple[str, ...]:
        return ("lengthscale", "signal_variance")

    def with_theta(self, theta: ArrayLike) -> Stationary:
        t = np.asarray(theta, dtype=float)
        if t.shape != (2,):
            raise InputError(f"{type(self).__name__}.with_theta: theta must have shape (2,), got {t.shape}")
        with np.errstate(over="ignore"):
            ell, sf2 = np.exp(t)
        return dataclasses.replace(self, lengthscale=float(ell), signal_variance=float(sf2))

    def __call__(self, a: ArrayLike, b: ArrayLike | None = None) -> Array:
        r2 = squared_distances(a, b) / self.lengthscale**2
        g = self._shape(r2)
        _floor(g)
        return self.signal_variance * g

    def diag(self, a: ArrayLike) -> Array:
        return np.full(_as_2d(a).shape[0], self.signal_variance)

    def gradient(self, a: ArrayLike) -> tuple[Array, Array]:
        r2 = squared_distances(a) / self.lengthscale**2  # (n, n)
        g, dg = self._shape_and_dlogl(r2)
        _floor(g, dg)
        dk = np.empty((2, *g.shape))  # (2, n, n)
        np.multiply(g, self.signal_variance, out=dk[1])  # d k / d log(sigma_f^2) = k
        np.multiply(dg, self.signal_variance, out=dk[0])
        return dk[1].copy(), dk


@dataclass(frozen=True)
class SquaredExponential(Stationary):
    """Squared exponential kernel (thesis Fig. 2.10): ``sf2 * exp(-r^2 / (2 l^2))``."""

    def _shape(self, r2: Array) -> Array:
        return np.exp(-0.5 * r2)

    def _shape_and_dlogl(self, r2: Array) -> tuple[Array, Array]:
        e = np.exp(-0.5 * r2)
        return e, r2 * e


@dataclass(frozen=True)
class Matern32(Stationary):
    """Matern nu=3/2 kernel: ``sf2 * (1 + a) exp(-a)`` with ``a = sqrt(3) r / l``."""

    def _shape(self, r2: Array) -> Array:
        a = np.sqrt(3.0 * r2)
        return (1.0 + a) * np.exp(-a)

    def _shape_and_dlogl(self, r2: Array) -> tuple[Array, Array]:
        a = np.sqrt(3.0 * r2)
        e = np.exp(-a)
        return (1.0 + a) * e, (3.0 * r2) * e


@dataclass(frozen=True)
class Matern52(Stationary):
    """Matern nu=5/2 kernel: ``sf2 * (1 + a + a^2/3) exp(-a)`` with ``a = sqrt(5) r / l``."""

    def _shape(self, r2: Array) -> Array:
        a = np.sqrt(5.0 * r2)
        return (1.0 + a + a * a / 3.0) * np.exp(-a)

    def _shape_and_dlogl(self, r2: Array) -> tuple[Array, Array]:
        a = np.sqrt(5.0 * r2)
        e = np.exp(-a)
        return (1.0 + a + a * a / 3.0) * e, (5.0 / 3.0) * r2 * (1.0 + a) * e


@dataclass(frozen=True)
class _Composite(Kernel):
    """Two kernels combined; hyperparameters are k1's followed by k2's."""

    k1: Kernel
    k2: Kernel

    @property
    def theta(self) -> Array:
        return np.concatenate([self.k1.theta, self.k2.theta])

    @property
    def hyperparameter_names(self) -> tuple[str, ...]:
        return tuple(f"k1__{n}" for n in self.k1.hyperparameter_names) + tuple(
            f"k2__{n}" for n in self.k2.hyperparameter_names
        )

    def with_theta(self, theta: ArrayLike) -> _Composite:
        t = np.asarray(theta, dtype=float)
        p1 = self.k1.n_params
        if t.shape != (self.n_params,):
            raise InputError(
                f"{type(self).__name__}.with_theta: theta must have shape ({self.n_params},), got {t.shape}"
            )
        return type(self)(self.k1.with_theta(t[:p1]), self.k2.with_theta(t[p1:]))


@dataclass(frozen=True)
class Sum(_Composite):
    """``k1 + k2`` (thesis Eq. 2.13b)."""

    def __call__(self, a: ArrayLike, b: ArrayLike | None = None) -> Array:
        return self.k1(a, b) + self.k2(a, b)

    def diag(self, a: ArrayLike) -> Array:
        return self.k1.diag(a) + self.k2.diag(a)

    def gradient(self, a: ArrayLike) -> tuple[Array, Array]:
        k1, d1 = self.k1.gradient(a)
        k2, d2 = self.k2.gradient(a)
        return k1 + k2, np.concatenate([d1, d2])


@dataclass(frozen=True)
class Product(_Composite):
    """``k1 * k2`` elementwise (thesis Eq. 2.13c)."""

    def __call__(self, a: ArrayLike, b: ArrayLike | None = None) -> Array:
        return self.k1(a, b) * self.k2(a, b)

    def diag(self, a: ArrayLike) -> Array:
        return self.k1.diag(a) * self.k2.diag(a)

    def gradient(self, a: ArrayLike) -> tuple[Array, Array]:
        k1, d1 = self.k1.gradient(a)
        k2, d2 = self.k2.gradient(a)
        return k1 * k2, np.concatenate([d1 * k2, k1 * d2])
