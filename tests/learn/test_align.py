"""Tests of lfd_sim.learn.align: DTW alignment of several demonstrations."""

from __future__ import annotations

from functools import partial

import numpy as np
import pytest

from lfd_sim import InputError, align, dtw, resample
from lfd_sim.core.parallel import parallel_map


def motion(s: np.ndarray) -> np.ndarray:
    """A smooth 4-D motion of phase s in [0, 1]: 3 'joints' and one derived Cartesian column."""
    q = np.stack([np.sin(2 * np.pi * s), np.cos(3 * s) - s, 0.5 * np.sin(5 * s + 1.0)], axis=1)  # (n, 3)
    return np.c_[q, q[:, 0] * q[:, 1]]  # (n, 4)


def delayed_demos(rng: np.random.Generator, n_demos: int = 4, n: int = 200) -> tuple[list[np.ndarray], np.ndarray]:
    """Demonstrations that wait a random delay (up to 20% of n) and then move with a
    random smooth local stretch; samples at 1 per time unit, lengths differ."""
    delays = rng.integers(0, int(0.2 * n) + 1, n_demos)
    demos = []
    for d in delays:
        u = np.linspace(0.0, 1.0, n)
        s = u + rng.uniform(-0.06, 0.06) * np.sin(np.pi * u)  # monotone local stretch
        x = motion(s)  # (n, 4)
        demos.append(np.r_[np.repeat(x[:1], d, axis=0), x] + 0.002 * rng.standard_normal((n + d, 4)))
    return demos, delays


def spread(x: np.ndarray) -> float:
    """Mean over time steps and columns of the standard deviation across demonstrations."""
    return float(x.std(axis=0).mean())


def test_alignment_shrinks_spread_of_delayed_demonstrations() -> None:
    rng = np.random.default_rng(0)
    demos, delays = delayed_demos(rng)
    assert delays.max() > 20  # the case is not trivial
    before = spread(np.stack([resample(d, 100).values for d in demos]))  # linear time normalisation only
    r = align(demos, T=100, by=[0, 1, 2])
    after = spread(r.aligned)
    # measured: before 0.082, after 0.0028 (29x smaller; 19x-30x over seeds 0-5,
    # the residual is the added noise); require at least 10x
    assert after * 10 < before, (before, after)
    assert r.aligned.shape == (4, 100, 4) and r.time.shape == (100,)
    # the column not used for DTW is carried along in step with the others
    assert spread(r.aligned[:, :, 3]) * 8 < spread(np.stack([resample(d, 100).values[:, 3] for d in demos]))


def test_medoid_reference_and_outputs() -> None:
    rng = np.random.default_rng(1)
    demos, _ = delayed_demos(rng, n=80)
    r = align(demos, T=50)
    n_work = max(len(d) for d in demos)
    assert r.working_length == n_work
    work = [resample(d, n_work).values for d in demos]
    totals = [sum(dtw(work[p], work[q]).distance for q in range(4) if q != p) for p in range(4)]
    assert r.reference == int(np.argmin(totals))
    assert r.distances[r.reference] == 0.0
    for q, path in enumerate(r.paths):
        assert tuple(path[0]) == (0, 0) and tuple(path[-1]) == (n_work - 1, n_work - 1)
        steps = np.diff(path, axis=0)
        assert np.all((steps >= 0) & (steps <= 1))
        assert r.distances[q] == pytest.approx(dtw(work[r.reference], work[q]).distance, rel=1e-9)
    # the reference itself is only resampled (to the working length, then to T)
    expected = resample(resample(demos[r.reference], n_work).values, 50).values
    np.testing.assert_allclose(r.aligned[r.reference], expected, atol=1e-12)
    assert r.time[0] == 0.0 and r.time[-1] == len(demos[r.reference]) - 1


def test_given_reference_times_and_window() -> None:
    rng = np.random.default_rng(2)
    demos, _ = delayed_demos(rng, n=60)
    times = [0.01 * np.arange(len(d)) for d in demos]  # 100 Hz [s]
    r = align(demos, reference=2, T=30, times=times, window=20)
    assert r.reference == 2
    assert r.time[-1] == pytest.approx(0.01 * (len(demos[2]) - 1))
    for path in r.paths:
        assert np.all(np.abs(path[:, 0] - path[:, 1]) <= 20)


def test_identical_demonstrations_and_1d() -> None:
    x = np.sin(np.linspace(0, 4, 70))
    r = align([x, x, x], T=40)
    assert r.aligned.shape == (3, 40)
    np.testing.assert_array_equal(r.distances, 0.0)
    np.testing.assert_allclose(r.aligned, np.tile(resample(x, 40).values, (3, 1)), atol=1e-12)
    single = align([x], T=10)
    assert single.reference == 0 and single.aligned.shape == (1, 10)


@pytest.mark.parametrize(
    ("demos", "kwargs", "match"),
    [
        ([], {}, "at least one"),
        ([np.zeros((5, 2)), np.zeros((6, 3))], {}, "columns"),
        ([np.zeros((5, 2)), np.full((6, 2), np.nan)], {}, "NaN"),
        ([np.zeros((5, 2)), np.zeros((0, 2))], {}, "empty"),
        ([np.zeros((5, 2)), np.zeros(5)], {}, "mixture"),
        ([np.zeros((5, 2))] * 2, {"reference": 2}, "reference"),
        ([np.zeros((5, 2))] * 2, {"by": [3]}, "by"),
        ([np.zeros((5, 2))] * 2, {"T": 1}, "T"),
        ([np.zeros((5, 2))] * 2, {"times": [np.arange(5.0)]}, "times"),
        ([np.zeros((5, 2))] * 2, {"step_pattern": "nope"}, "valid choices"),
    ],
)
def test_bad_input(demos: list[np.ndarray], kwargs: dict, match: str) -> None:
    with pytest.raises(InputError, match=match):
        align(demos, **kwargs)


@pytest.mark.parametrize("reference", [None, 2])
def test_worker_processes_give_the_same_alignment(reference: int | None) -> None:
    demos, _ = delayed_demos(np.random.default_rng(4))
    one = align(demos, T=50, by=[0, 1, 2], reference=reference)
    two = align(demos, T=50, by=[0, 1, 2], reference=reference, map_fn=partial(parallel_map, workers=2))
    assert one.reference == two.reference
    np.testing.assert_array_equal(one.aligned, two.aligned)
    np.testing.assert_array_equal(one.distances, two.distances)


def test_many_demonstrations_choose_the_medoid_on_coarse_copies_and_agree_with_the_exact_one(monkeypatch) -> None:
    """Beyond EXACT_MEDOID_MAX the medoid comes from DTWs on MEDOID_LENGTH-sample copies (k(k-1)/2 cheap
    DTWs, then k - 1 at the working length); on delayed demonstrations it is the exact medoid."""
    import lfd_sim.learn.align as A

    demos, _ = delayed_demos(np.random.default_rng(8), n_demos=24, n=300)
    coarse = align(demos, T=50)
    assert 24 > A.EXACT_MEDOID_MAX
    monkeypatch.setattr(A, "EXACT_MEDOID_MAX", 100)  # the exact medoid, as for few demonstrations
    exact = align(demos, T=50)
    assert coarse.reference == exact.reference
    np.testing.assert_array_equal(coarse.aligned, exact.aligned)
    monkeypatch.setattr(A, "MEDOID_LENGTH", 40)
    fine, coarse_pairs = [], []
    batch = A._dtw_batch
    monkeypatch.setattr(A, "_dtw_pair", lambda job: fine.append(job.a.shape[0]) or dtw(job.a, job.b))
    monkeypatch.setattr(A, "_dtw_batch", lambda job: coarse_pairs.extend([job.a.shape[1]] * len(job.a)) or batch(job))
    monkeypatch.setattr(A, "EXACT_MEDOID_MAX", 20)
    align(demos, T=50)
    assert coarse_pairs == [40] * (24 * 23 // 2) and len(fine) == 23 and min(fine) > 40


def test_batched_distances_are_each_pairs_own_dtw_bit_for_bit() -> None:
    """dtw_distances (the coarse medoid's sweep of many pairs at once) gives every pair's dtw() distance
    exactly, for both step patterns, a band and a slope weight; bad input is refused as dtw() refuses it."""
    from lfd_sim.core.errors import InputError
    from lfd_sim.learn.dtw import dtw_distances

    rng = np.random.default_rng(3)
    a, b = np.cumsum(rng.normal(size=(2, 9, 60, 3)), axis=2)
    for window, eta, pattern in ((None, 1.0, "symmetric"), (6, 1.3, "symmetric"), (None, 0.7, "slope"), (5, 1.0, "slope")):
        one = [dtw(x, y, window=window, slope_weight=eta, step_pattern=pattern).distance for x, y in zip(a, b)]
        np.testing.assert_array_equal(dtw_distances(a, b, window, eta, pattern), one)
    with pytest.raises(InputError, match="window"):
        dtw_distances(a, b[:, :40], window=3)
    with pytest.raises(InputError, match="pairs"):
        dtw_distances(a, b[:4])
    bad = a.copy()
    bad[2, 5, 1] = np.nan
    with pytest.raises(InputError, match="finite"):
        dtw_distances(bad, b)
