"""Learning a policy from demonstrations: shapes, variances, save/load, refusals."""

import warnings

import numpy as np
import pytest

from lfd_sim.core.errors import InputError, PolicyFileError
from lfd_sim.methods.gp_policy import Policy, learn
from lfd_sim.tasks.figure_eight import teacher as figure_eight


@pytest.fixture(scope="module")
def demos():
    return figure_eight.demonstrations(4, seed=3)


@pytest.fixture(scope="module")
def policy(demos):
    return learn(demos, T=60)


def test_shapes_and_variances(policy, demos):
    assert policy.joint_mean.shape == (60, 6) and policy.joint_var.shape == (60, 6)
    assert policy.frames == () and policy.rel_mean.shape[0] == 0
    assert np.all(policy.joint_var >= 0)
    # the mean lies among the demonstrations
    lo = min(d.joints.min(axis=0)[0] for d in demos.demos)
    hi = max(d.joints.max(axis=0)[0] for d in demos.demos)
    assert lo - 0.01 <= policy.joint_mean[:, 0].min() and policy.joint_mean[:, 0].max() <= hi + 0.01
    assert abs(policy.duration - np.mean([d.duration for d in demos.demos])) < 1e-9


def test_same_seed_same_policy(demos, policy):
    again = learn(demos, T=60)
    np.testing.assert_array_equal(again.joint_mean, policy.joint_mean)
    np.testing.assert_array_equal(again.joint_var, policy.joint_var)


def test_save_load_round_trip(tmp_path, policy):
    path = policy.save(tmp_path / "p.npz")
    back = Policy.load(path)
    np.testing.assert_array_equal(back.joint_mean, policy.joint_mean)
    assert back.info == policy.info and back.task == policy.task


def test_bad_policy_files(tmp_path):
    bad = tmp_path / "bad.npz"
    bad.write_text("not a policy")
    with pytest.raises(PolicyFileError, match="bad.npz"):
        Policy.load(bad)
    with pytest.raises(PolicyFileError, match="missing.npz"):
        Policy.load(tmp_path / "missing.npz")


def test_one_demonstration_refused_two_warned(demos):
    from dataclasses import replace

    with pytest.raises(InputError, match="at least 2"):
        learn(replace(demos, demos=demos.demos[:1]))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        learn(replace(demos, demos=demos.demos[:2]), T=30)
    assert any("unreliable" in str(w.message) for w in caught)
