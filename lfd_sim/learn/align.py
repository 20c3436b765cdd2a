"""Temporal alignment of several demonstrations with DTW (thesis section 3.5.1).

Method (:func:`align`):

1. *Linear time normalisation.* Each demonstration is resampled over its own time
   stamps to a common working length ``N`` of equally spaced samples (DTW needs equal
   time steps; this also removes the difference in overall duration).
2. *Reference.* Either the given index or the medoid: the demonstration with the least
   total DTW distance to all others (ties: the lowest index). The medoid costs k (k - 1) / 2
   DTWs; beyond :data:`EXACT_MEDOID_MAX` demonstrations it is chosen on the ``by`` columns
   resampled to :data:`MEDOID_LENGTH` samples (a DTW of 200 x 200 instead of, say, 1800 x 1800:
   80 times cheaper), and only the k - 1 warps to it are computed at the working length. For 200
   demonstrations that is 19 900 coarse DTWs instead of 19 900 fine ones (about an hour on one core);
   they need distances only, so :data:`MEDOID_BATCH` pairs are swept along their anti-diagonals at
   once (:func:`~lfd_sim.learn.dtw.dtw_distances`, each exactly its own DTW's distance): 23 s for 200
   demonstrations of 1650 samples on this project's 2-core machine, against about 100 s one pair at a time.
3. *Warping.* DTW between the reference and each demonstration, on the ``by`` columns
   only. For every reference sample, the demonstration's samples matched to it by the
   warping path are averaged -- all columns, so joints, gripper and Cartesian data stay
   in step. Every reference index occurs on a path (boundary and continuity
   conditions), so this is defined everywhere.
4. *Common time base.* The warped demonstrations, now on the reference's time base,
   are resampled to ``T`` points spanning the reference's duration.

Pure numpy; never imports MuJoCo.
"""

from __future__ import annotations

from typing import NamedTuple, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from lfd_sim.core.errors import InputError
from lfd_sim.learn.dtw import DTWResult, dtw, dtw_distances
from lfd_sim.learn.mapping import MapFn, map_in_order
from lfd_sim.learn.resample import as_time, as_trajectory, resample

EXACT_MEDOID_MAX = 20  # demonstrations up to which the medoid is chosen by DTWs at the working length
MEDOID_LENGTH = 200  # samples per demonstration for choosing the medoid of more than EXACT_MEDOID_MAX
MEDOID_BATCH = 64  # coarse DTWs swept together (at 200 samples 41 MB of skewed costs and as much of their sums)

__all__ = ["AlignResult", "align"]


class AlignResult(NamedTuple):
    """Demonstrations warped onto a reference, on a common time base.

    Attributes:
        aligned: (n_demos, T, D) array (or (n_demos, T) for 1-D demonstrations), all
            columns of every demonstration after warping.
        time: (T,) time base [s] (the reference's duration, equally spaced; in samples
            when no ``times`` were given).
        reference: index of the reference demonstration.
        paths: one (L_k, 2) int array per demonstration of ``(reference index,
            demonstration index)`` pairs in working samples (0..N-1).
        distances: (n_demos,) DTW distance of each demonstration to the reference
            (0 for the reference itself) [unit of the ``by`` columns].
        working_length: N, the number of samples DTW ran on.
    """

    aligned: NDArray[np.float64]
    time: NDArray[np.float64]
    reference: int
    paths: tuple[NDArray[np.int64], ...]
    distances: NDArray[np.float64]
    working_length: int


def align(
    demonstrations: Sequence[ArrayLike],
    reference: int | None = None,
    T: int = 100,
    by: Sequence[int] | None = None,
    times: Sequence[ArrayLike] | None = None,
    window: int | None = None,
    working_length: int | None = None,
    slope_weight: float = 1.0,
    step_pattern: str = "symmetric",
    map_fn: MapFn | None = None,
) -> AlignResult:
    """Align demonstrations in time with DTW and put them on a common time base.

    See the module docstring for the method.

    Args:
        demonstrations: n_demos >= 1 arrays, each (n_i, D) (or (n_i,)), lengths may
            differ, the same D for all; columns are whatever the caller records (joint
            angles [rad], gripper, Cartesian and object-relative positions [m], ...).
        reference: index of the reference demonstration; None: the medoid.
        T: number of output samples, >= 2.
        by: column indices that drive the alignment; None means all columns. (The
            learning pipeline passes the joint-angle columns by default.) Columns are
            compared as they are, without scaling, so choose ones with a common unit.
        times: per demonstration (n_i,) strictly increasing time stamps [s]; None: the
            sample index.
        window: Sakoe-Chiba half-width in *working* samples (see :func:`dtw`); None:
            unconstrained.
        working_length: N, the common length for DTW; None: the longest demonstration.
        slope_weight: eta of Eq. 3.16, passed to :func:`dtw`.
        step_pattern: ``"symmetric"`` or ``"slope"``, passed to :func:`dtw`.
        map_fn: runs the DTWs: ``map_fn(fn, jobs) -> results in order`` (say, a process
            pool's map); None: the built-in ``map``, in this process. The result does not depend on it.

    Returns:
        :class:`AlignResult`.

    Raises:
        InputError: no demonstrations, mismatched columns, NaN/inf, fewer than two
            samples in a demonstration, bad ``times``, ``by``, ``reference``, ``T`` or
            ``working_length``, or any error of :func:`dtw` (e.g. a too narrow window).
    """
    demos, one_d = _validate_demos(demonstrations)
    k = len(demos)
    stamps = _validate_times(times, demos)
    cols = _validate_by(by, demos[0].shape[1])
    n_work = _positive_int(max(d.shape[0] for d in demos) if working_length is None else working_length, 2, "working_length")
    n_out = _positive_int(T, 2, "T")
    if reference is not None:
        reference = _validate_reference(reference, k)

    work = np.stack([resample(d, n_work, t).values for d, t in zip(demos, stamps)])  # (k, N, D)
    keys = work[:, :, cols]  # (k, N, len(by))

    if reference is None and k > EXACT_MEDOID_MAX:  # the medoid on coarse copies, then warps to it alone
        reference = _coarse_medoid(keys, window, slope_weight, step_pattern, map_fn)
    # every DTW needed, computed at once (through ``map_fn``): all pairs for the medoid, else reference-demo
    pairs = [(p, q) for p in range(k) for q in range(p + 1, k)] if reference is None else \
        [(reference, q) for q in range(k) if q != reference]
    jobs = [_Pair(keys[p], keys[q], window, slope_weight, step_pattern) for p, q in pairs]
    results: dict[tuple[int, int], DTWResult] = dict(zip(pairs, map_in_order(map_fn, _dtw_pair, jobs)))
    if reference is None:
        totals = np.zeros(k)
        for (p, q), res in results.items():  # in the order of the pairs: the same sums as a double loop
            totals[p] += res.distance
            totals[q] += res.distance
        reference = int(np.argmin(totals))
    r = reference

    paths: list[NDArray[np.int64]] = []
    distances = np.zeros(k)
    warped = np.empty_like(work)  # (k, N, D)
    for q in range(k):
        if q == r:
            path = np.repeat(np.arange(n_work, dtype=np.int64)[:, None], 2, axis=1)  # (N, 2)
        elif (r, q) in results:
            path, distances[q] = results[r, q].path, results[r, q].distance
        else:  # (q, r): the same distance; swap the columns to (reference, demo)
            path, distances[q] = results[q, r].path[:, ::-1], results[q, r].distance
        paths.append(np.ascontiguousarray(path))
        warped[q] = _average_matches(work[q], path, n_work)

    t_ref = stamps[r] if stamps[r] is not None else np.arange(demos[r].shape[0], dtype=np.float64)
    time = np.linspace(t_ref[0], t_ref[-1], n_out)  # (T,)
    t_work = np.linspace(t_ref[0], t_ref[-1], n_work)  # (N,) the reference's working time
    aligned = np.stack([resample(w, n_out, t_work).values for w in warped])  # (k, T, D)
    if one_d:
        aligned = aligned[:, :, 0]  # (k, T)
    return AlignResult(aligned, time, r, tuple(paths), distances, n_work)


def _coarse_medoid(keys: NDArray[np.float64], window: int | None, slope_weight: float, step_pattern: str,
                   map_fn: MapFn | None) -> int:
    """The medoid of ``keys`` (k, N, len(by)) by DTW on copies resampled to :data:`MEDOID_LENGTH` samples
    (a ``window`` scaled alike, at least 1); ties: the lowest index. The pairs' distances are swept
    :data:`MEDOID_BATCH` at a time (:func:`~lfd_sim.learn.dtw.dtw_distances`: each exactly its own DTW's)."""
    k, n = keys.shape[0], keys.shape[1]
    m = min(MEDOID_LENGTH, n)
    coarse = np.stack([resample(x, m).values for x in keys])  # (k, m, len(by))
    w = None if window is None else max(1, int(np.ceil(window * m / n)))
    pairs = np.array([(p, q) for p in range(k) for q in range(p + 1, k)])  # (k (k-1) / 2, 2)
    jobs = [_Batch(coarse[chunk[:, 0]], coarse[chunk[:, 1]], w, slope_weight, step_pattern)
            for chunk in np.array_split(pairs, max(1, -(-len(pairs) // MEDOID_BATCH)))]
    distances = np.concatenate(map_in_order(map_fn, _dtw_batch, jobs))
    totals = np.zeros(k)
    for (p, q), d in zip(pairs, distances):  # in the order of the pairs: the same sums as a double loop
        totals[p] += d
        totals[q] += d
    return int(np.argmin(totals))


class _Batch(NamedTuple):
    a: NDArray[np.float64]  # (P, N, len(by))
    b: NDArray[np.float64]  # (P, N, len(by))
    window: int | None
    slope_weight: float
    step_pattern: str


def _dtw_batch(job: _Batch) -> NDArray[np.float64]:
    return dtw_distances(job.a, job.b, window=job.window, slope_weight=job.slope_weight, step_pattern=job.step_pattern)


class _Pair(NamedTuple):
    a: NDArray[np.float64]  # (N, len(by))
    b: NDArray[np.float64]  # (N, len(by))
    window: int | None
    slope_weight: float
    step_pattern: str


def _dtw_pair(job: _Pair) -> DTWResult:
    return dtw(job.a, job.b, window=job.window, slope_weight=job.slope_weight, step_pattern=job.step_pattern)


def _average_matches(x: NDArray[np.float64], path: NDArray[np.int64], n_ref: int) -> NDArray[np.float64]:
    """Mean of the samples ``x[path[:, 1]]`` matched to each reference index, (n_ref, D)."""
    counts = np.bincount(path[:, 0], minlength=n_ref).astype(np.float64)  # (n_ref,)
    sums = np.zeros((n_ref, x.shape[1]))
    np.add.at(sums, path[:, 0], x[path[:, 1]])
    return sums / counts[:, None]


def _validate_demos(demonstrations: Sequence[ArrayLike]) -> tuple[list[NDArray[np.float64]], bool]:
    """(n_i, D) float arrays, and whether the inputs were 1-D."""
    if isinstance(demonstrations, np.ndarray) and demonstrations.ndim >= 2 and demonstrations.dtype != object:
        demonstrations = list(demonstrations)
    if len(demonstrations) == 0:
        raise InputError("demonstrations: expected at least one demonstration, got none")
    ndims = {np.ndim(d) for d in demonstrations}
    if len(ndims) != 1:
        raise InputError("demonstrations: expected all 1-D or all 2-D arrays, got a mixture")
    demos = [as_trajectory(d, f"demonstrations[{i}]") for i, d in enumerate(demonstrations)]
    width = demos[0].shape[1]
    for i, d in enumerate(demos):
        if d.shape[1] != width:
            raise InputError(f"demonstrations[{i}]: expected {width} columns like demonstrations[0], got {d.shape[1]}")
        if d.shape[0] < 2:
            raise InputError(f"demonstrations[{i}]: expected at least 2 samples, got {d.shape[0]}")
    return demos, ndims == {1}


def _validate_times(times: Sequence[ArrayLike] | None, demos: list[NDArray[np.float64]]) -> list[NDArray[np.float64] | None]:
    """Per demonstration (n_i,) time stamps, or None entries when not given."""
    if times is None:
        return [None] * len(demos)
    if len(times) != len(demos):
        raise InputError(f"times: expected {len(demos)} arrays (one per demonstration), got {len(times)}")
    return [as_time(t, d.shape[0], f"times[{i}]") for i, (t, d) in enumerate(zip(times, demos))]


def _validate_by(by: Sequence[int] | None, width: int) -> NDArray[np.int64]:
    """Column indices for DTW."""
    if by is None:
        return np.arange(width)
    cols = np.asarray(by)
    if cols.ndim != 1 or cols.size == 0 or not np.issubdtype(cols.dtype, np.integer):
        raise InputError(f"by: expected a non-empty sequence of column indices, got {by!r}")
    if np.any(cols < -width) or np.any(cols >= width):
        raise InputError(f"by: expected column indices in 0..{width - 1}, got {list(cols)}")
    return cols.astype(np.int64)


def _validate_reference(reference: int, k: int) -> int:
    if isinstance(reference, bool) or not isinstance(reference, (int, np.integer)) or not 0 <= reference < k:
        raise InputError(f"reference: expected None or an index in 0..{k - 1}, got {reference!r}")
    return int(reference)


def _positive_int(value: int, minimum: int, name: str) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise InputError(f"{name}: expected an integer >= {minimum}, got {value!r}")
    return int(value)
