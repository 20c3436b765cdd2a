"""Baselines: nearest-demo choice, the replay ceiling's determinism, GMR as a policy."""

import numpy as np
import pytest

from lfd_sim.methods.baselines import nearest_demo, placement_distance, placement_of, replay_is_deterministic
from lfd_sim.tasks.grasp_empty import Placement


@pytest.fixture(scope="module")
def demos():
    from lfd_sim.teach.grasp_empty import demonstrations

    return demonstrations(2, seed=11)


def test_nearest_demo_picks_the_closest_placement(demos):
    for i, d in enumerate(demos.demos):
        p = placement_of(d)
        assert placement_distance(p, p) == 0.0
        assert nearest_demo(demos, Placement(p.cup_xy + 0.001, p.trash_xy - 0.001)) == i


def test_placement_distance_is_the_stacked_norm():
    a = Placement(np.array([0.5, 0.1]), np.array([0.5, -0.2]))
    b = Placement(np.array([0.53, 0.14]), np.array([0.5, -0.2]))
    assert placement_distance(a, b) == pytest.approx(0.05)


@pytest.mark.slow
def test_replay_ceiling_is_bit_for_bit_deterministic(demos):
    from lfd_sim.sim.model import load_model

    assert replay_is_deterministic(load_model("cup_trash"), demos.demos[0])


def test_gmr_policy_has_the_policy_shapes(demos):
    pytest.importorskip("gmr")
    from lfd_sim.methods.baselines import learn_gmr

    policy = learn_gmr(demos, T=50, n_components=4, seed=0)
    assert policy.joint_mean.shape == (50, 6) and policy.rel_mean.shape == (2, 50, 3)
    assert np.all(policy.joint_var > 0) and np.all(policy.rel_var > 0)
    again = learn_gmr(demos, T=50, n_components=4, seed=0)
    assert np.array_equal(policy.rel_mean, again.rel_mean)  # seeded
