"""Tests of lfd_sim.learn.resample: linear interpolation onto a uniform time grid."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lfd_sim import InputError, resample


def test_shapes_and_endpoints() -> None:
    rng = np.random.default_rng(0)
    x = rng.standard_normal((37, 4))
    r = resample(x, 100)
    assert r.time.shape == (100,) and r.values.shape == (100, 4)
    np.testing.assert_array_equal(r.values[0], x[0])
    np.testing.assert_array_equal(r.values[-1], x[-1])
    assert r.time[0] == 0.0 and r.time[-1] == 36.0
    r1 = resample(x[:, 0], 10)
    assert r1.values.shape == (10,)


def test_linear_signal_is_reproduced_on_nonuniform_times() -> None:
    rng = np.random.default_rng(1)
    t = np.cumsum(rng.uniform(0.01, 0.2, 50))  # (50,) strictly increasing [s]
    x = np.c_[2.0 * t - 1.0, -0.5 * t]  # (50, 2), linear in time
    r = resample(x, 77, t)
    np.testing.assert_allclose(np.diff(r.time), (t[-1] - t[0]) / 76, rtol=1e-9)
    np.testing.assert_allclose(r.values, np.c_[2.0 * r.time - 1.0, -0.5 * r.time], atol=1e-12)


def test_same_length_uniform_is_identity_and_up_down_sampling() -> None:
    rng = np.random.default_rng(2)
    x = rng.standard_normal((25, 3))
    np.testing.assert_array_equal(resample(x, 25).values, x)
    up = resample(x, 49).values  # every second sample is an original one
    np.testing.assert_allclose(up[::2], x, atol=1e-12)
    np.testing.assert_allclose(up[1::2], 0.5 * (x[:-1] + x[1:]), atol=1e-12)


def test_single_sample() -> None:
    r = resample(np.array([[1.0, 2.0]]), 5)
    np.testing.assert_array_equal(r.values, np.tile([1.0, 2.0], (5, 1)))


@pytest.mark.parametrize(
    ("trajectory", "T", "time", "match"),
    [
        (np.zeros((0, 3)), 10, None, "empty"),
        (np.array([0.0, np.nan, 1.0]), 10, None, "NaN"),
        (np.array([0.0, np.inf, 1.0]), 10, None, "NaN or inf"),
        (np.zeros((3, 2)), 10, [0.0, 2.0, 1.0], "strictly increasing"),
        (np.zeros((3, 2)), 10, [0.0, 1.0], "shape"),
        (np.zeros((3, 2)), 0, None, "T"),
        (np.zeros((3, 2)), 2.5, None, "T"),
        (np.zeros((3, 2, 2)), 10, None, "shape"),
    ],
)
def test_bad_input(trajectory: np.ndarray, T: int, time: list[float] | None, match: str) -> None:
    with pytest.raises(InputError, match=match):
        resample(trajectory, T, time)


@settings(max_examples=50, deadline=None)
@given(
    n=st.integers(2, 40),
    d=st.integers(1, 4),
    T=st.integers(1, 60),
    seed=st.integers(0, 2**32 - 1),
)
def test_property_values_stay_within_segment_bounds(n: int, d: int, T: int, seed: int) -> None:
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.1, 1.0, n))
    x = rng.standard_normal((n, d))
    r = resample(x, T, t)
    assert r.values.shape == (T, d)
    assert np.all(np.isfinite(r.values))
    assert np.all(r.values >= x.min(axis=0) - 1e-12) and np.all(r.values <= x.max(axis=0) + 1e-12)
    assert np.all(np.diff(r.time) >= 0)


@settings(max_examples=50, deadline=None)
@given(n=st.integers(1, 30), T=st.integers(1, 60), c=st.floats(-1e6, 1e6))
def test_property_constant_stays_exactly_constant(n: int, T: int, c: float) -> None:
    r = resample(np.full((n, 2), c), T)
    assert np.all(r.values == c)
