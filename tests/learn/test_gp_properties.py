"""Property-based tests of the GP on random, degenerate and adversarial inputs (hypothesis)."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from lfd_sim.core.errors import InputError, NumericalError
from lfd_sim.learn.gp import GaussianProcess
from lfd_sim.learn.multi import fit_independent

finite = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False)
positive = st.floats(1e-4, 1e3)


@settings(max_examples=60, deadline=None)
@given(x=arrays(np.float64, st.integers(2, 40), elements=st.floats(-50, 50)), data=st.data(),
       ell=positive, sf2=positive, sn2=st.floats(1e-8, 10.0))
def test_fixed_hyperparameters_give_finite_nonnegative_variances(x, data, ell, sf2, sn2):
    y = data.draw(arrays(np.float64, x.shape, elements=finite))
    try:
        gp = GaussianProcess(lengthscale=ell, signal_variance=sf2, noise_variance=sn2).fit(x, y, optimize=False)
    except NumericalError:
        return  # a named error with advice is an allowed outcome, nothing else
    mean, var = gp.predict(np.linspace(-60, 60, 17))
    assert np.all(np.isfinite(mean)) and np.all(np.isfinite(var)) and np.all(var >= 0)
    assert np.isfinite(gp.log_marginal_likelihood())


@settings(max_examples=25, deadline=None)
@given(n=st.integers(2, 6), T=st.integers(3, 12), data=st.data())
def test_ml2_on_repeated_inputs_never_crashes(n, T, data):
    """Aligned demonstrations: n copies of T time stamps, possibly constant or duplicated outputs."""
    x = np.tile(np.arange(T, dtype=float), n)
    kind = data.draw(st.sampled_from(["random", "constant", "identical_demos"]))
    if kind == "constant":
        Y = np.full((n * T, 2), data.draw(finite))
    elif kind == "identical_demos":
        Y = np.tile(data.draw(arrays(np.float64, (T, 2), elements=st.floats(-5, 5))), (n, 1))
    else:
        Y = data.draw(arrays(np.float64, (n * T, 2), elements=st.floats(-5, 5)))
    try:
        model = fit_independent(x, Y, heteroscedastic=data.draw(st.booleans()), seed=0)
    except NumericalError:
        return
    mean, var = model.predict(np.arange(T, dtype=float))
    assert mean.shape == (T, 2) and np.all(np.isfinite(mean)) and np.all(var >= 0)


@settings(max_examples=30, deadline=None)
@given(x=arrays(np.float64, st.integers(2, 20), elements=st.floats(-5, 5)), bad=st.sampled_from([np.nan, np.inf, -np.inf]),
       where=st.integers(0, 19))
def test_non_finite_data_is_refused_with_input_error(x, bad, where):
    y = np.sin(x)
    y[where % len(y)] = bad
    try:
        GaussianProcess().fit(x, y)
    except InputError as exc:
        assert "y" in str(exc)
    else:
        raise AssertionError("non-finite y was accepted")
