"""fit_independent: one call for D outputs, exact collapse of repeated time stamps, speed."""

from __future__ import annotations


from functools import partial

import numpy as np
import pytest

from lfd_sim.core.parallel import parallel_map

from lfd_sim.core.errors import InputError
from lfd_sim.learn.gp import GaussianProcess
from lfd_sim.learn.multi import fit_independent


def _demos(n_demos: int = 4, t: int = 100, d: int = 12, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    x = np.tile(np.linspace(0, 1, t), n_demos)
    cols = [np.sin((2 + k) * x + k) + (0.01 + 0.1 * x * (1 + k % 3)) * rng.standard_normal(x.size) for k in range(d)]
    return x, np.stack(cols, axis=1)


def test_shapes_and_per_column_models() -> None:
    x, y = _demos(d=3)
    res = fit_independent(x, y, seed=0)
    xs = np.linspace(0, 1, 17)
    m, v = res.predict(xs)
    assert m.shape == v.shape == (17, 3) and res.n_outputs == 3
    assert res.noise_variance(xs).shape == (17, 3) and np.all(v >= res.noise_variance(xs))
    m1, v1 = res.models[1].predict(xs)
    np.testing.assert_allclose(m[:, 1], m1)
    np.testing.assert_allclose(v[:, 1], v1)
    assert res.lengthscale_.shape == res.signal_variance_.shape == (3,)
    assert res.log_marginal_likelihood().shape == (3,)


def test_homoscedastic_variance_includes_constant_noise() -> None:
    x, y = _demos(d=2)
    res = fit_independent(x, y, heteroscedastic=False)
    xs = np.linspace(0, 1, 5)
    _, v = res.predict(xs)
    _, lv = res.predict_latent(xs)
    noise = np.array([m.noise_variance_ for m in res.models])
    np.testing.assert_allclose(v, lv + noise)
    np.testing.assert_allclose(res.noise_variance(xs), np.tile(noise, (5, 1)))


def test_collapsed_equals_uncollapsed() -> None:
    x, y = _demos(n_demos=3, t=40, d=2)
    xs = np.linspace(0, 1, 11)
    a = fit_independent(x, y, heteroscedastic=False)
    b = fit_independent(x, y, heteroscedastic=False, collapse_repeats=False)
    np.testing.assert_allclose(a.lengthscale_, b.lengthscale_, rtol=1e-5)
    np.testing.assert_allclose(a.predict(xs).mean, b.predict(xs).mean, atol=1e-6)
    for ma, mb in zip(a.models, b.models):  # same hyperparameters: identical to ~1e-8
        assert isinstance(ma, GaussianProcess) and isinstance(mb, GaussianProcess)
        ref = GaussianProcess(kernel=ma.kernel_, noise_variance=ma.noise_variance_, collapse_repeats=False)
        full = ref.fit(x, mb.y_train_, optimize=False)
        np.testing.assert_allclose(ma.predict(xs).variance, full.predict(xs).variance, atol=1e-8)
        assert ma.log_marginal_likelihood() == pytest.approx(full.log_marginal_likelihood(), abs=1e-8)


def test_seed_determinism() -> None:
    x, y = _demos(d=2)
    xs = np.linspace(0, 1, 5)
    a, b = fit_independent(x, y, seed=1), fit_independent(x, y, seed=1)
    np.testing.assert_array_equal(a.predict(xs).variance, b.predict(xs).variance)
    c = fit_independent(x, y, seed=2)
    assert not np.array_equal(a.predict(xs).variance, c.predict(xs).variance)


def test_twelve_outputs_converge() -> None:
    """N = 400: 4 demonstrations x T = 100, D = 12 (timed in benchmarks/bench_gp.py, not here)."""
    x, y = _demos()
    res = fit_independent(x, y, seed=0)
    assert all(m.converged_ for m in res.models)


def test_single_column_and_bad_input() -> None:
    x, y = _demos(d=1)
    assert fit_independent(x, y[:, 0], seed=0).n_outputs == 1
    y2 = _demos(d=3)[1]
    y2[5, 2] = np.inf
    with pytest.raises(InputError, match=r"Y\[5, 2\]"):
        fit_independent(x, y2)
    with pytest.raises(InputError, match="shape"):
        fit_independent(x, y2[:10])


@pytest.mark.parametrize("heteroscedastic", [True, False])
def test_worker_processes_give_the_same_fit(heteroscedastic: bool) -> None:
    """Each column is fitted alone with its own child generator: two processes give the same bits as one."""
    x, y = _demos(d=3)
    xs = np.linspace(0, 1, 9)
    one = fit_independent(x, y, heteroscedastic=heteroscedastic, seed=3).predict(xs)
    two = fit_independent(x, y, heteroscedastic=heteroscedastic, seed=3, map_fn=partial(parallel_map, workers=2)).predict(xs)
    np.testing.assert_array_equal(one.mean, two.mean)
    np.testing.assert_array_equal(one.variance, two.variance)
