"""Tests of lfd_sim.learn.dtw against a brute-force transcription of Eqs. 3.13-3.16."""

from __future__ import annotations


import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lfd_sim import DTWResult, InputError, dtw


def brute(a: np.ndarray, b: np.ndarray, eta: float = 1.0, window: int | None = None,
          allowed: np.ndarray | None = None, pattern: str = "symmetric") -> float:
    """Cell-by-cell gamma(n, m): Eqs. 3.13-3.15 (3.16 with eta), or Figure 3.7b's pattern."""
    a, b = np.atleast_2d(a.T).T, np.atleast_2d(b.T).T
    n, m = len(a), len(b)
    ok = np.ones((n, m), bool) if allowed is None else allowed.copy()
    if window is not None:
        ok &= np.abs(np.arange(n)[:, None] - np.arange(m)[None, :]) <= window
    d = np.array([[np.linalg.norm(a[i] - b[j]) if ok[i, j] else np.inf for j in range(m)] for i in range(n)])
    g = np.full((n, m), np.inf)
    g[0, 0] = d[0, 0]
    for i in range(n):
        for j in range(m):
            if (i, j) == (0, 0) or not ok[i, j]:
                continue
            if pattern == "symmetric":
                if i == 0:
                    g[i, j] = g[i, j - 1] + d[i, j]  # Eq. 3.13
                elif j == 0:
                    g[i, j] = g[i - 1, j] + d[i, j]  # Eq. 3.14
                else:
                    g[i, j] = d[i, j] + min(g[i - 1, j - 1], eta * g[i - 1, j], eta * g[i, j - 1])  # Eq. 3.16
            elif i >= 1 and j >= 1:
                best = g[i - 1, j - 1]
                if i >= 2:
                    best = min(best, d[i - 1, j - 1] + eta * g[i - 2, j - 1])
                if j >= 2:
                    best = min(best, d[i - 1, j - 1] + eta * g[i - 1, j - 2])
                g[i, j] = d[i, j] + best
    return float(g[-1, -1])


def check_path(p: np.ndarray, n: int, m: int) -> None:
    assert p.dtype.kind == "i" and p.shape[1] == 2
    assert tuple(p[0]) == (0, 0) and tuple(p[-1]) == (n - 1, m - 1)
    steps = np.diff(p, axis=0)
    assert np.all(steps >= 0) and np.all(steps <= 1) and np.all(steps.sum(axis=1) >= 1)


def path_cost(a: np.ndarray, b: np.ndarray, p: np.ndarray) -> float:
    a, b = np.atleast_2d(a.T).T, np.atleast_2d(b.T).T
    return float(np.linalg.norm(a[p[:, 0]] - b[p[:, 1]], axis=1).sum())


def test_identical_sequences_distance_zero_on_diagonal() -> None:
    rng = np.random.default_rng(0)
    for x in (rng.standard_normal(50), rng.standard_normal((50, 3))):
        r = dtw(x, x)
        assert isinstance(r, DTWResult)
        assert r.distance == 0.0
        np.testing.assert_array_equal(r.path, np.c_[np.arange(50), np.arange(50)])


def test_recovers_known_shift_and_stretch() -> None:
    rng = np.random.default_rng(1)
    a = np.cumsum(rng.uniform(0.1, 1.0, 60))  # strictly increasing: the zero-cost path is unique
    steps = np.ones(79, int)  # b has 80 samples: 59 advancing steps and 20 holds
    steps[:15] = 0  # b holds a[0] for 15 extra samples: a time shift
    steps[rng.choice(np.arange(20, 79), 5, replace=False)] = 0  # 5 local stretches
    warp = np.r_[0, np.cumsum(steps)]  # (80,) known warp: b[j] = a[warp[j]]
    assert warp[-1] == 59
    b = a[warp]
    r = dtw(a, b)
    assert r.distance == 0.0
    np.testing.assert_array_equal(r.path, np.c_[warp, np.arange(len(b))])


@pytest.mark.parametrize("seed", range(8))
def test_agrees_with_brute_force(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n, m, dim = rng.integers(2, 25), rng.integers(2, 25), rng.integers(1, 5)
    a, b = rng.standard_normal((n, dim)), rng.standard_normal((m, dim))
    for eta in (1.0, 0.6, 1.7):
        assert dtw(a, b, slope_weight=eta).distance == pytest.approx(brute(a, b, eta), rel=1e-12)
        w = abs(n - m) + int(rng.integers(0, 4))
        r = dtw(a, b, window=w, slope_weight=eta)
        assert r.distance == pytest.approx(brute(a, b, eta, window=w), rel=1e-12)
        assert np.all(np.abs(r.path[:, 0] - r.path[:, 1]) <= w)  # never leaves the band
        check_path(r.path, n, m)


@pytest.mark.parametrize("seed", range(8))
def test_slope_pattern_agrees_with_brute_force_and_forces_diagonals(seed: int) -> None:
    rng = np.random.default_rng(100 + seed)
    n = int(rng.integers(3, 25))
    m = int(rng.integers((n + 1) // 2 + 1, 2 * n - 1))
    a, b = rng.standard_normal((n, 2)), rng.standard_normal((m, 2))
    for eta in (1.0, 1.5):
        r = dtw(a, b, step_pattern="slope", slope_weight=eta)
        assert r.distance == pytest.approx(brute(a, b, eta, pattern="slope"), rel=1e-12)
        check_path(r.path, n, m)
        steps = np.diff(r.path, axis=0)
        axis = steps.sum(axis=1) == 1
        assert not axis[-1] and not np.any(axis[:-1] & axis[1:])  # every axis step is followed by a diagonal
    r = dtw(a, b, step_pattern="slope")
    assert path_cost(a, b, r.path) == pytest.approx(r.distance, rel=1e-12)


@pytest.mark.parametrize("seed", range(6))
def test_itakura_agrees_with_brute_force_and_stays_inside(seed: int) -> None:
    rng = np.random.default_rng(200 + seed)
    n = int(rng.integers(5, 30))
    m = int(rng.integers(int(0.7 * n) + 1, int(1.4 * n)))
    a, b = rng.standard_normal((n, 3)), rng.standard_normal((m, 3))
    r = dtw(a, b, itakura=2.0, return_cost=True)
    i, j = np.arange(n)[:, None], np.arange(m)[None, :]
    ri, rj = n - 1 - i, m - 1 - j
    allowed = (j <= 2 * i + 1) & (i <= 2 * j + 1) & (rj <= 2 * ri + 1) & (ri <= 2 * rj + 1)
    assert r.distance == pytest.approx(brute(a, b, allowed=allowed), rel=1e-12)
    check_path(r.path, n, m)
    assert np.all(allowed[r.path[:, 0], r.path[:, 1]])
    rs = dtw(a, b, itakura=2.0, step_pattern="slope")
    check_path(rs.path, n, m)
    assert rs.distance >= r.distance - 1e-12


def test_path_cost_equals_distance_and_cumulative_matrix() -> None:
    rng = np.random.default_rng(3)
    a, b = rng.standard_normal((40, 5)), rng.standard_normal((33, 5))
    r = dtw(a, b, return_cost=True)
    assert path_cost(a, b, r.path) == pytest.approx(r.distance, rel=1e-12)
    assert r.cumulative is not None and r.cumulative.shape == (40, 33)
    assert r.cumulative[-1, -1] == r.distance
    np.testing.assert_allclose(r.cumulative[0], np.cumsum(np.linalg.norm(a[0] - b, axis=1)))  # Eq. 3.13
    assert dtw(a, b).cumulative is None
    rw = dtw(a, b, window=8, return_cost=True)
    off = np.abs(np.arange(40)[:, None] - np.arange(33)[None, :]) > 8
    assert np.all(np.isinf(rw.cumulative[off])) and np.all(np.isfinite(rw.cumulative[~off]))


def test_custom_local_cost() -> None:
    rng = np.random.default_rng(4)
    a, b = rng.standard_normal((12, 2)), rng.standard_normal((15, 2))
    manhattan = lambda x, y: np.abs(x[:, None, :] - y[None, :, :]).sum(axis=2)  # noqa: E731
    r = dtw(a, b, distance=manhattan)
    assert r.distance == pytest.approx(_brute_cost(manhattan(a, b)), rel=1e-12)


def _brute_cost(c: np.ndarray) -> float:
    g = np.full((c.shape[0] + 1, c.shape[1] + 1), np.inf)
    g[0, 0] = 0.0
    for i in range(1, c.shape[0] + 1):
        for j in range(1, c.shape[1] + 1):
            g[i, j] = c[i - 1, j - 1] + min(g[i - 1, j], g[i, j - 1], g[i - 1, j - 1])
    return float(g[-1, -1])


def test_slope_weighting_prefers_diagonal_for_eta_above_one() -> None:
    rng = np.random.default_rng(5)
    for _ in range(5):
        a, b = rng.standard_normal((60, 2)), rng.standard_normal((60, 2))
        n_diag = {eta: int(np.all(np.diff(dtw(a, b, slope_weight=eta).path, axis=0) == 1, axis=1).sum())
                  for eta in (0.8, 1.0, 1.5, 100.0)}
        assert n_diag[0.8] <= n_diag[1.0] < n_diag[1.5] <= n_diag[100.0] == 59


def test_large_case_gives_a_valid_path() -> None:
    """1000 x 1000 x 9 (its speed is measured in benchmarks/bench_dtw.py, not asserted here)."""
    rng = np.random.default_rng(6)
    a, b = rng.standard_normal((1000, 9)), rng.standard_normal((1000, 9))
    r = dtw(a, b)
    check_path(r.path, 1000, 1000)


@pytest.mark.parametrize(
    ("a", "b", "kwargs", "match"),
    [
        (np.zeros((0, 2)), np.zeros((3, 2)), {}, "a: .*empty"),
        (np.zeros(3), np.array([]), {}, "b: .*empty"),
        (np.zeros((3, 2)), np.zeros((3, 3)), {}, "mismatched"),
        (np.array([0.0, np.nan]), np.zeros(2), {}, "NaN"),
        (np.zeros(2), np.array([np.inf, 0.0]), {}, "inf"),
        (np.zeros(10), np.zeros(20), {"window": 5}, "too narrow"),
        (np.zeros(10), np.zeros(10), {"window": -1}, "window"),
        (np.zeros(5), np.zeros(5), {"step_pattern": "foo"}, "symmetric, slope"),
        (np.zeros(5), np.zeros(5), {"slope_weight": 0.0}, "slope_weight"),
        (np.zeros(5), np.zeros(5), {"window": 2, "itakura": 2.0}, "both"),
        (np.zeros(5), np.zeros(5), {"itakura": 1.0}, "itakura"),
        (np.zeros(5), np.zeros(30), {"itakura": 2.0}, "unreachable"),
        (np.zeros(5), np.zeros(12), {"step_pattern": "slope"}, "slope"),
        (np.zeros(5), np.zeros(4), {"distance": lambda x, y: np.zeros((2, 2))}, "distance"),
        (np.zeros(5), np.zeros(4), {"distance": lambda x, y: -np.ones((5, 4))}, "non-negative"),
    ],
)
def test_bad_input(a: np.ndarray, b: np.ndarray, kwargs: dict, match: str) -> None:
    with pytest.raises(InputError, match=match):
        dtw(a, b, **kwargs)


shapes = st.tuples(st.integers(1, 30), st.integers(1, 30), st.integers(1, 4))


@settings(max_examples=50, deadline=None)
@given(shape=shapes, seed=st.integers(0, 2**32 - 1), eta=st.floats(0.5, 2.0))
def test_property_valid_path_symmetry_and_bounds(shape: tuple[int, int, int], seed: int, eta: float) -> None:
    n, m, dim = shape
    rng = np.random.default_rng(seed)
    a, b = rng.standard_normal((n, dim)), rng.standard_normal((m, dim))
    r = dtw(a, b, slope_weight=eta)
    check_path(r.path, n, m)
    assert r.distance >= 0
    assert dtw(b, a, slope_weight=eta).distance == pytest.approx(r.distance, rel=1e-9)
    if eta == 1.0:
        assert path_cost(a, b, r.path) == pytest.approx(r.distance, rel=1e-9)


@settings(max_examples=50, deadline=None)
@given(shape=shapes, c1=st.floats(-100, 100), c2=st.floats(-100, 100))
def test_property_constant_sequences(shape: tuple[int, int, int], c1: float, c2: float) -> None:
    n, m, dim = shape
    r = dtw(np.full((n, dim), c1), np.full((m, dim), c2))
    # every path costs |c1 - c2| sqrt(D) per cell and the shortest has max(n, m) cells
    assert r.distance == pytest.approx(abs(c1 - c2) * np.sqrt(dim) * max(n, m), rel=1e-9, abs=1e-9)
    check_path(r.path, n, m)
    assert len(r.path) == max(n, m)
