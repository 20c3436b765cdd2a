"""Baselines: nearest-demo choice, the replay ceiling's determinism, GMR as a policy."""

import numpy as np
import pytest

from lfd_sim import InputError, tasks
from lfd_sim.methods.baselines import learn_nearest_demo, nearest_demo, object_distance


@pytest.fixture(scope="module")
def demos():
    from lfd_sim.tasks.grasp_empty.teacher import demonstrations

    return demonstrations(2, seed=11)


def test_nearest_demo_picks_the_closest_placement(demos):
    for i, d in enumerate(demos.demos):
        assert object_distance(d.objects, d.objects) == 0.0
        moved = {"cup": d.objects["cup"] + 0.001, "trash": d.objects["trash"] - 0.001}
        assert nearest_demo(demos, moved) == i


def test_object_distance_is_the_stacked_norm_of_the_horizontal_offsets():
    a = {"cup": np.array([0.5, 0.1, 0.0]), "trash": np.array([0.5, -0.2, 0.0])}
    b = {"cup": np.array([0.53, 0.14, 0.3]), "trash": np.array([0.5, -0.2, 0.0])}
    assert object_distance(a, b) == pytest.approx(0.05)
    assert object_distance({}, {}) == 0.0
    with pytest.raises(InputError, match="same object names"):
        object_distance(a, {"cup": a["cup"]})


@pytest.mark.slow
def test_replay_ceiling_is_bit_for_bit_deterministic(demos):
    """The same plan played twice at the demonstration's own placement: identical logs and records (no
    state leaks between trials through the shared model)."""
    task = tasks.get("grasp-empty")
    condition = task.demonstrated_conditions(demos)[0]
    plan = learn_nearest_demo(demos)(task.objects_for(condition))
    assert plan.info == {"replayed_demo": 0}
    first, second = (task.play(plan, condition, demos) for _ in range(2))
    assert first.record == second.record
    for f in ("time", "joints", "gripper", "tcp_pos", "tcp_quat"):
        assert np.array_equal(getattr(first.log, f), getattr(second.log, f)), f
    assert all(np.array_equal(first.log.bodies[k], second.log.bodies[k]) for k in first.log.bodies)


def test_gmr_policy_has_the_policy_shapes(demos):
    pytest.importorskip("gmr")
    from lfd_sim.methods.baselines import learn_gmr

    policy = learn_gmr(demos, T=50, n_components=4, seed=0)
    assert policy.joint_mean.shape == (50, 6) and policy.rel_mean.shape == (2, 50, 3)
    assert np.all(policy.joint_var > 0) and np.all(policy.rel_var > 0)
    again = learn_gmr(demos, T=50, n_components=4, seed=0)
    assert np.array_equal(policy.rel_mean, again.rel_mean)  # seeded
