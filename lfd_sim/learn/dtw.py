"""Dynamic time warping (thesis section 3.5.1, Algorithms B.1 and B.2).

The cumulative distance gamma (Eqs. 3.13-3.15) is computed along anti-diagonals: every
cell on the anti-diagonal ``i + j = k`` depends only on anti-diagonals ``k-1`` and
``k-2`` (``k-3`` for the slope-constrained pattern), so each anti-diagonal is one
vectorised numpy operation and the Python loop runs ``n + m`` times, not ``n m``.
The matrices are stored *skewed*, row ``k`` holding anti-diagonal ``k`` indexed by
``i``, so that every neighbour is a contiguous slice (see :func:`_skew`).

Pure numpy/scipy; never imports MuJoCo.
"""

from __future__ import annotations

from typing import Callable, NamedTuple

import numpy as np
from numpy.lib.stride_tricks import as_strided
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.distance import cdist

from lfd_sim.core.errors import InputError
from lfd_sim.learn.resample import as_trajectory

__all__ = ["DTWResult", "dtw", "dtw_distances", "STEP_PATTERNS"]

#: Valid values of ``step_pattern``.
STEP_PATTERNS = ("symmetric", "slope")

LocalCost = Callable[[NDArray[np.float64], NDArray[np.float64]], ArrayLike]


class DTWResult(NamedTuple):
    """Result of :func:`dtw`.

    Attributes:
        distance: gamma(n, m), the cumulative distance of the optimal warping path
            [unit of the local cost; Euclidean: unit of the samples].
        path: (L, 2) int array of 0-based index pairs ``(i, j)`` (``i`` into ``a``,
            ``j`` into ``b``) from ``(0, 0)`` to ``(n-1, m-1)``, monotone and continuous.
        cumulative: (n, m) cumulative distance matrix gamma (inf where a cell is outside
            the global constraint or unreachable), only if ``return_cost=True``.
    """

    distance: float
    path: NDArray[np.int64]
    cumulative: NDArray[np.float64] | None = None


def dtw(
    a: ArrayLike,
    b: ArrayLike,
    window: int | None = None,
    slope_weight: float = 1.0,
    step_pattern: str = "symmetric",
    distance: LocalCost | None = None,
    itakura: float | None = None,
    return_cost: bool = False,
) -> DTWResult:
    """Dynamic time warping of two sequences sampled at equal time steps.

    With the defaults this is exactly Algorithm B.1 / Eqs. 3.13-3.15: ``gamma(1, j)`` and
    ``gamma(i, 1)`` are running sums of the local cost along the first row and column and
    ``gamma(i, j) = d(i, j) + min(gamma(i-1, j-1), gamma(i-1, j), gamma(i, j-1))``;
    ``distance = gamma(n, m)``. The path is found by Algorithm B.2's backtracking from
    ``(n, m)`` to ``(1, 1)`` (ties go to the diagonal, then to ``(i-1, j)``), with the
    loop condition read as "until both indices are 1" and the end cell included.

    Improvements of section 3.5.1:

    * ``window`` -- Sakoe-Chiba band: only cells with ``|i - j| <= window`` [samples].
    * ``itakura`` -- Itakura parallelogram with maximum local slope ``s = itakura > 1``:
      cells ``(i, j)`` (0-based) with ``i/s - 1 <= j <= s i + 1`` seen from the start and
      the same seen from the end ``(n-1, m-1)``. The slack of one sample keeps the
      discrete region connected for unequal lengths.
    * ``slope_weight`` eta (Eq. 3.16): eta multiplies the two axis-parallel
      predecessors, ``min(gamma(i-1, j-1), eta gamma(i-1, j), eta gamma(i, j-1))``;
      eta > 1 favours diagonal paths, eta < 1 avoids them. The first row and column stay
      the plain sums of Eqs. 3.13-3.14.
    * ``step_pattern="slope"`` -- Figure 3.7b: every step parallel to an axis must be
      followed by a diagonal step, i.e. ``gamma(i, j) = d(i, j) + min(gamma(i-1, j-1),
      d(i-1, j-1) + eta gamma(i-2, j-1), d(i-1, j-1) + eta gamma(i-1, j-2))`` with
      ``gamma(1, 1) = d(1, 1)``. Local slopes are then between 1/2 and 2, so it needs
      ``m - 1 <= 2 (n - 1)`` and ``n - 1 <= 2 (m - 1)``.

    Allowed combinations: any ``step_pattern`` with any ``slope_weight`` and
    ``distance``, and with at most one global constraint -- ``window`` *or*
    ``itakura``, not both (they are the two alternatives of Figure 3.6).

    For ``slope_weight == 1`` the sum of the local costs along ``path`` equals
    ``distance`` (both patterns).

    Args:
        a: (n,) or (n, D) first sequence (a 1-D sequence has D = 1).
        b: (m,) or (m, D) second sequence, same D.
        window: Sakoe-Chiba half-width [samples], an integer >= |n - m|; None: no band.
        slope_weight: eta > 0 of Eq. 3.16.
        step_pattern: one of :data:`STEP_PATTERNS`: ``"symmetric"`` (Fig. 3.7a) or
            ``"slope"`` (Fig. 3.7b).
        distance: local cost ``d``; a callable taking the point arrays ``(n, D)`` and
            ``(m, D)`` and returning the ``(n, m)`` matrix of non-negative costs. Default:
            Euclidean distance between points.
        itakura: maximum slope ``s > 1`` of the Itakura parallelogram; None: none.
        return_cost: also return the (n, m) cumulative distance matrix.

    Returns:
        :class:`DTWResult`.

    Raises:
        InputError: empty sequences, mismatched D, NaN/inf, a window or parallelogram
            too narrow for the lengths (the end cell unreachable), both ``window`` and
            ``itakura``, an unknown ``step_pattern``, a bad ``slope_weight``, or a
            local cost of the wrong shape, negative or non-finite.
    """
    x, y, eta = _validated(a, b, window, slope_weight, step_pattern, itakura)
    n, m = x.shape[0], y.shape[0]
    mask = _band_mask(n, m, window, itakura)  # (n, m) bool or None
    cost = _local_cost(x, y, distance)  # (n, m)
    if mask is not None:
        cost = np.where(mask, cost, np.inf)

    cs = _skew(cost)  # (n+m+1, n+1): cs[i+j, i] = d(i, j), 1-based
    if step_pattern == "symmetric":
        g = _accumulate_symmetric(cs, n, m, eta, window)
    else:
        g = _accumulate_slope(cs, n, m, eta, window)
    total = float(g[n + m, n])
    _check_total(total, n, m, window, itakura)
    if step_pattern == "symmetric":
        path = _backtrack_symmetric(g, n, m, eta)
    else:
        path = _backtrack_slope(g, cs, n, m, eta)
    cumulative = _unskew(g, n, m) if return_cost else None
    return DTWResult(total, path, cumulative)


def dtw_distances(a: ArrayLike, b: ArrayLike, window: int | None = None, slope_weight: float = 1.0,
                  step_pattern: str = "symmetric") -> NDArray[np.float64]:
    """The DTW distances of many pairs of sequences of one shape at once, without their paths.

    ``dtw_distances(a, b, ...)[p]`` is exactly ``dtw(a[p], b[p], ...).distance`` (the same operations on
    every cell, bit for bit), with the anti-diagonals of all pairs swept together: choosing the medoid
    of many demonstrations needs only distances (:mod:`lfd_sim.learn.align`).

    Args:
        a, b: (P, n, D) and (P, m, D): the first and second sequence of each of P pairs.
        window, slope_weight, step_pattern: as :func:`dtw` (Euclidean local cost, no Itakura band).

    Returns:
        (P,) distances.

    Raises:
        InputError: as :func:`dtw`, naming the first pair that fails.
    """
    xs, ys = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    if xs.ndim != 3 or ys.ndim != 3 or xs.shape[0] != ys.shape[0]:
        raise InputError(f"a, b: expected (P, n, D) and (P, m, D) arrays of as many pairs, got shapes "
                         f"{xs.shape} and {ys.shape}")
    if xs.shape[0] == 0:
        return np.zeros(0)
    x, y, eta = _validated(xs[0], ys[0], window, slope_weight, step_pattern, None)
    if not (np.all(np.isfinite(xs)) and np.all(np.isfinite(ys))):
        raise InputError("a, b: expected finite values (no NaN or inf)")
    n, m = x.shape[0], y.shape[0]
    _band_mask(n, m, window, None)  # validates the window
    cs = _skew_pairs(xs, ys)  # (n+m+1, n+1, P)
    if step_pattern == "symmetric":
        g = _accumulate_symmetric(cs, n, m, eta, window)
    else:
        g = _accumulate_slope(cs, n, m, eta, window)
    totals = g[n + m, n].copy()
    for total in totals:
        _check_total(float(total), n, m, window, None)
    return totals


def _validated(a: ArrayLike, b: ArrayLike, window: int | None, slope_weight: float, step_pattern: str,
               itakura: float | None) -> tuple[NDArray[np.float64], NDArray[np.float64], float]:
    """The two sequences as (n, D) and (m, D) arrays and eta, or the :func:`dtw` error."""
    x = as_trajectory(a, "a")  # (n, D)
    y = as_trajectory(b, "b")  # (m, D)
    n, m = x.shape[0], y.shape[0]
    if x.shape[1] != y.shape[1]:
        raise InputError(f"b: expected {x.shape[1]} columns like a, got {y.shape[1]} (mismatched dimensions)")
    if step_pattern not in STEP_PATTERNS:
        raise InputError(f"step_pattern: unknown {step_pattern!r}; valid choices are {', '.join(STEP_PATTERNS)}")
    eta = float(slope_weight)
    if not np.isfinite(eta) or eta <= 0:
        raise InputError(f"slope_weight: expected a finite eta > 0, got {slope_weight!r}")
    if window is not None and itakura is not None:
        raise InputError("window, itakura: expected at most one global path constraint, got both")
    if step_pattern == "slope" and (m - 1 > 2 * (n - 1) or n - 1 > 2 * (m - 1)):
        raise InputError(
            f"step_pattern: 'slope' allows local slopes 1/2..2, so lengths n={n}, m={m} cannot be aligned "
            "(expected m-1 <= 2(n-1) and n-1 <= 2(m-1))"
        )
    return x, y, eta


def _check_total(total: float, n: int, m: int, window: int | None, itakura: float | None) -> None:
    if not np.isfinite(total):
        if window is None and itakura is None:  # unconstrained paths always reach the end
            raise InputError("a, b: the cumulative distance overflowed; expected values of moderate magnitude")
        what = f"window={window}" if window is not None else f"itakura={itakura}"
        raise InputError(f"{what}: the end cell ({n-1}, {m-1}) is unreachable; expected a wider constraint")


def _local_cost(x: NDArray[np.float64], y: NDArray[np.float64], distance: LocalCost | None) -> NDArray[np.float64]:
    """Local cost matrix C (Algorithm B.1, lines 5-10), (n, m)."""
    if distance is None:
        return cdist(x, y, "euclidean")  # exact differences: identical points give 0
    c = np.asarray(distance(x, y), dtype=np.float64)
    if c.shape != (x.shape[0], y.shape[0]):
        raise InputError(f"distance: expected a ({x.shape[0]}, {y.shape[0]}) cost matrix, got shape {c.shape}")
    if not np.all(np.isfinite(c)) or np.any(c < 0):
        raise InputError("distance: expected finite, non-negative local costs")
    return c


def _band_mask(n: int, m: int, window: int | None, itakura: float | None) -> NDArray[np.bool_] | None:
    """Cells allowed by the global constraint (Figure 3.6), (n, m) bool, or None.

    The Sakoe-Chiba band is only validated here (None is returned): the accumulation
    visits just the band's cells (:func:`_rows`), which is cheaper than masking C.
    """
    i = np.arange(n)[:, None]  # (n, 1)
    j = np.arange(m)[None, :]  # (1, m)
    if window is not None:
        if isinstance(window, bool) or not isinstance(window, (int, np.integer)) or window < 0:
            raise InputError(f"window: expected an integer >= 0 [samples], got {window!r}")
        if abs(n - m) > window:
            raise InputError(
                f"window: {window} is too narrow for lengths n={n}, m={m}; expected window >= |n - m| = {abs(n - m)}"
            )
        return None
    if itakura is not None:
        s = float(itakura)
        if not np.isfinite(s) or s <= 1:
            raise InputError(f"itakura: expected a finite maximum slope > 1, got {itakura!r}")
        ri, rj = (n - 1) - i, (m - 1) - j  # distances to the end cell
        return (j <= s * i + 1) & (i <= s * j + 1) & (rj <= s * ri + 1) & (ri <= s * rj + 1)
    return None


def _skew(c: NDArray[np.float64]) -> NDArray[np.float64]:
    """Store C (n, m) by anti-diagonals: ``S[i + j, i] = C[i-1, j-1]`` for 1-based i, j.

    Trick: in the flat buffer of S, shape (n+m+1, n+1), cell (k, i) sits at
    ``k (n+1) + i``; with 0-based ``i', j'`` that is ``2n+3 + i' (n+2) + j' (n+1)``, an
    affine function of ``(i', j')``, so C is written through one strided view. All
    other cells are inf.
    """
    n, m = c.shape
    flat = np.full((n + m + 1) * (n + 1), np.inf)
    step = flat.itemsize
    view = as_strided(flat[2 * n + 3 :], shape=(n, m), strides=((n + 2) * step, (n + 1) * step))
    view[...] = c
    return flat.reshape(n + m + 1, n + 1)


def _skew_pairs(xs: NDArray[np.float64], ys: NDArray[np.float64]) -> NDArray[np.float64]:
    """:func:`_skew` of the Euclidean cost matrix of each pair ``(xs[p], ys[p])``, the pairs on a trailing
    axis: ``S[i + j, i, p] = C_p[i-1, j-1]``, (n+m+1, n+1, P). Cell (k, i, p) sits at ``(k (n+1) + i) P + p``
    in the flat buffer, with 0-based ``i', j'`` at ``(2n+3) P + i' (n+2) P + j' (n+1) P + p``."""
    count, n, m = xs.shape[0], xs.shape[1], ys.shape[1]
    flat = np.full((n + m + 1) * (n + 1) * count, np.inf)
    step = flat.itemsize
    view = as_strided(flat[(2 * n + 3) * count :], shape=(n, m, count),
                      strides=((n + 2) * count * step, (n + 1) * count * step, step))
    for p in range(count):
        view[:, :, p] = cdist(xs[p], ys[p], "euclidean")
    return flat.reshape(n + m + 1, n + 1, count)


def _unskew(g: NDArray[np.float64], n: int, m: int) -> NDArray[np.float64]:
    """Inverse of :func:`_skew`: the (n, m) matrix of 1-based cells (1..n, 1..m)."""
    step = g.itemsize
    flat = g.reshape(-1)
    return as_strided(flat[2 * n + 3 :], shape=(n, m), strides=((n + 2) * step, (n + 1) * step)).copy()


def _rows(k: int, n: int, m: int, first: int, window: int | None) -> tuple[int, int]:
    """Range ``lo:hi`` of 1-based i on anti-diagonal k with ``i, j >= first`` (and in the band)."""
    lo, hi = max(first, k - m), min(n, k - first) + 1
    if window is not None:
        lo, hi = max(lo, (k - window + 1) // 2), min(hi, (k + window) // 2 + 1)
    return lo, hi


def _accumulate_symmetric(cs: NDArray[np.float64], n: int, m: int, eta: float, window: int | None) -> NDArray[np.float64]:
    """Eqs. 3.13-3.16 along anti-diagonals; returns skewed gamma (n+m+1, n+1, ...). Trailing axes of ``cs``
    are independent pairs (contiguous per cell), each computed with exactly the operations of a single one."""
    g = np.full(cs.shape, np.inf)
    d_row = cs[np.arange(2, m + 2), 1]  # (m, ...) first row of C
    d_col = cs[np.arange(2, n + 2), np.arange(1, n + 1)]  # (n, ...) first column of C
    if window is not None:  # the band is applied here and by _rows, not by masking C
        d_row[window + 1 :] = np.inf
        d_col[window + 1 :] = np.inf
    g[np.arange(2, m + 2), 1] = np.cumsum(d_row, axis=0)  # Eq. 3.13: gamma(1, j)
    g[np.arange(2, n + 2), np.arange(1, n + 1)] = np.cumsum(d_col, axis=0)  # Eq. 3.14: gamma(i, 1)
    tmp = np.empty((n + 1,) + cs.shape[2:])
    for k in range(4, n + m + 1):
        lo, hi = _rows(k, n, m, 2, window)
        if lo >= hi:
            continue
        t = tmp[: hi - lo]
        prev = g[k - 1]
        np.minimum(prev[lo - 1 : hi - 1], prev[lo:hi], out=t)  # gamma(i-1, j), gamma(i, j-1)
        if eta != 1.0:
            t *= eta
        np.minimum(t, g[k - 2, lo - 1 : hi - 1], out=t)  # gamma(i-1, j-1)
        np.add(cs[k, lo:hi], t, out=g[k, lo:hi])
    return g


def _accumulate_slope(cs: NDArray[np.float64], n: int, m: int, eta: float, window: int | None) -> NDArray[np.float64]:
    """Step pattern of Figure 3.7b along anti-diagonals; returns skewed gamma (trailing axes of
    independent pairs as :func:`_accumulate_symmetric`'s)."""
    g = np.full(cs.shape, np.inf)
    g[2, 1] = cs[2, 1]  # gamma(1, 1) = d(1, 1)
    tmp = np.empty((n + 1,) + cs.shape[2:])
    for k in range(4, n + m + 1):
        lo, hi = _rows(k, n, m, 2, window)
        if lo >= hi:
            continue
        t = tmp[: hi - lo]
        prev3 = g[k - 3]
        np.minimum(prev3[lo - 2 : hi - 2], prev3[lo - 1 : hi - 1], out=t)  # gamma(i-2, j-1), gamma(i-1, j-2)
        if eta != 1.0:
            t *= eta
        t += cs[k - 2, lo - 1 : hi - 1]  # + d(i-1, j-1), the forced diagonal's start
        np.minimum(t, g[k - 2, lo - 1 : hi - 1], out=t)  # gamma(i-1, j-1)
        np.add(cs[k, lo:hi], t, out=g[k, lo:hi])
    return g


def _backtrack_symmetric(g: NDArray[np.float64], n: int, m: int, eta: float) -> NDArray[np.int64]:
    """Algorithm B.2 on skewed gamma: from (n, m) back to (1, 1); 0-based (L, 2) path."""
    at = g.item  # Python floats: faster than numpy scalar indexing
    i, j = n, m
    path = [(i - 1, j - 1)]
    while i > 1 or j > 1:
        if i == 1:
            j -= 1
        elif j == 1:
            i -= 1
        else:
            k = i + j
            diag = at(k - 2, i - 1)
            up = eta * at(k - 1, i - 1)
            left = eta * at(k - 1, i)
            if diag <= up and diag <= left:
                i, j = i - 1, j - 1
            elif up <= left:
                i -= 1
            else:
                j -= 1
        path.append((i - 1, j - 1))
    return np.array(path[::-1], dtype=np.int64)


def _backtrack_slope(g: NDArray[np.float64], cs: NDArray[np.float64], n: int, m: int, eta: float) -> NDArray[np.int64]:
    """Backtracking for the Figure 3.7b pattern, inserting the intermediate cells."""
    at = g.item
    inf = float("inf")
    i, j = n, m
    path = [(i - 1, j - 1)]
    while i > 1 or j > 1:
        k = i + j
        diag = at(k - 2, i - 1)
        mid = cs.item(k - 2, i - 1)
        up = mid + eta * at(k - 3, i - 2) if i >= 3 else inf
        left = mid + eta * at(k - 3, i - 1) if j >= 3 else inf
        if diag <= up and diag <= left:
            i, j = i - 1, j - 1
        elif up <= left:
            path.append((i - 2, j - 2))  # (i-1, j-1), 1-based
            i, j = i - 2, j - 1
        else:
            path.append((i - 2, j - 2))
            i, j = i - 1, j - 2
        path.append((i - 1, j - 1))
    return np.array(path[::-1], dtype=np.int64)
