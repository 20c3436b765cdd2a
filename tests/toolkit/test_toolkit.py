"""The toolkit for outside methods (lfd_sim.toolkit): IK along a path with an axis and a posture, events."""

import numpy as np
import pytest

from lfd_sim import tasks, toolkit
from lfd_sim.core.errors import InputError


@pytest.fixture(scope="module")
def demo():
    return tasks.get("grasp-empty").demonstrations(1, seed=0).demos[0]


@pytest.fixture(scope="module")
def kin():
    return toolkit.arm("grasp-empty")


def test_follow_path_keeps_the_gripper_level_along_a_demonstrated_path(kin, demo):
    phases = toolkit.phases(demo)
    before_pour = next(p for p in phases if p.name == "rolled").start
    path = demo.tcp_pos[:before_pour:10]  # (T, 3) the teacher's path up to the pour
    res = toolkit.follow_path(kin, path, demo.joints[0], axis=toolkit.LEVEL)
    assert res.converged.all() and res.position_error.max() < 1e-4 and res.axis_error.max() < 1e-3
    assert np.all(res.joints >= kin.lower) and np.all(res.joints <= kin.upper)
    x_axis = np.array([kin.pose(q).rotation[:, 0] for q in res.joints])
    assert np.degrees(np.arccos(np.clip(x_axis[:, 2], -1, 1))).max() < 0.1  # the TCP's x axis points up


def test_a_free_axis_step_lets_the_posture_roll_the_wrist(kin, demo):
    rolled = next(p for p in toolkit.phases(demo) if p.name == "rolled")
    mid = (rolled.start + rolled.end) // 2
    idx = np.arange(mid - 20, mid + 1, 5)
    axis = np.tile(toolkit.LEVEL, (len(idx), 1))
    axis[-1] = np.nan  # the last step: free, as while pouring
    res = toolkit.follow_path(kin, demo.tcp_pos[idx], demo.joints[idx[0]], axis=axis, posture=demo.joints[idx])
    assert res.position_error.max() < 1e-3
    assert res.axis_error[-1] == 0.0  # not asked
    assert abs(res.joints[-1, 4] - demo.joints[idx[-1], 4]) < 0.05  # the roll followed the posture


def test_bad_inputs_name_the_argument(kin):
    q0 = (kin.lower + kin.upper) / 2
    with pytest.raises(InputError, match="positions"):
        toolkit.follow_path(kin, np.zeros((3, 2)), q0)
    with pytest.raises(InputError, match="q0"):
        toolkit.follow_path(kin, np.zeros((3, 3)), np.zeros(4))
    with pytest.raises(InputError, match="tcp_axis"):
        toolkit.follow_path(kin, np.zeros((3, 3)), q0, axis=toolkit.LEVEL, tcp_axis="w")
    with pytest.raises(InputError, match="zero direction"):
        toolkit.follow_path(kin, np.zeros((3, 3)), q0, axis=np.zeros(3))
    with pytest.raises(InputError, match="posture"):
        toolkit.follow_path(kin, np.zeros((3, 3)), q0, posture=np.zeros((2, 5)))


def test_gripper_events_and_excursions_on_known_signals():
    t = np.linspace(0, 10, 1001)
    g = np.where(t < 3, 0.045, np.where(t < 3.5, 0.045 - (t - 3) / 0.5 * 0.012, 0.033))
    g = np.where(t > 8, 0.033 + np.minimum((t - 8) / 0.5, 1) * 0.012, g)
    ev = toolkit.gripper_events(t, g)
    assert ev.close_start == pytest.approx(3.1, abs=0.02) and ev.closed == pytest.approx(3.4, abs=0.02)
    assert ev.open_start == pytest.approx(8.1, abs=0.02) and ev.opened == pytest.approx(8.4, abs=0.02)
    assert toolkit.gripper_events(t, np.full_like(t, 0.045) + 1e-4 * np.sin(t)) == (None,) * 4  # noise only
    roll = np.where((t > 4) & (t < 6), -2.0, 0.0)
    assert toolkit.excursions(t, roll, 0.5) == [(pytest.approx(4.01), pytest.approx(5.99))]
    with pytest.raises(InputError, match="threshold"):
        toolkit.excursions(t, roll, 0.0)


def test_phases_cover_a_grasp_demonstration_in_order(demo):
    ph = toolkit.phases(demo)
    assert [p.name for p in ph] == ["approach", "closing", "holding", "rolled", "holding"]
    assert ph[0].start == 0 and ph[-1].end == len(demo.time) - 1
    assert all(b.start == a.end + 1 for a, b in zip(ph, ph[1:]))


def test_a_demonstration_without_gripper_events_is_one_phase():
    d = tasks.get("figure-eight").demonstrations(1, seed=0).demos[0]
    assert [p.name for p in toolkit.phases(d)] == ["motion"]
