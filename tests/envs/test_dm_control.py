"""dm_control as an independent reference: its Physics, PyMJCF composition and IK agree with ours."""

import numpy as np
import pytest

from lfd_sim.sim.ik import side_grasp_rotation, solve_ik
from lfd_sim.sim.kinematics import Kinematics
from lfd_sim.sim.model import ASSETS_DIR, home_qpos, load_model

mjcf = pytest.importorskip("dm_control.mjcf")
from dm_control import mujoco as dm_mujoco  # noqa: E402
from dm_control.utils import inverse_kinematics  # noqa: E402


def test_named_indexing_gives_the_same_tcp():
    physics = dm_mujoco.Physics.from_xml_path(str(ASSETS_DIR / "cup_trash.xml"))
    kin = Kinematics(load_model("cup_trash"))
    q = np.array([3.4, 0.3, 1.6, 1.7, 2.5])
    physics.named.data.qpos[["joint1", "joint2", "joint3", "joint4", "joint5"]] = q
    physics.forward()
    np.testing.assert_allclose(physics.named.data.site_xpos["tcp"], kin.fk(q), atol=1e-12)


def test_pymjcf_attaches_the_robot_to_an_arena():
    """Users compose their own scenes with PyMJCF: katana.xml attaches and compiles."""
    arena = mjcf.RootElement(model="arena")
    arena.worldbody.add("geom", type="plane", size=[1, 1, 0.1])
    robot = mjcf.from_path(str(ASSETS_DIR / "katana.xml"))
    site = arena.worldbody.add("site", name="mount", pos=[0.1, 0.2, 0.0])
    site.attach(robot)
    physics = mjcf.Physics.from_mjcf_model(arena)
    assert physics.model.nu == 6
    physics.step()


def test_our_ik_agrees_with_dm_control_inverse_kinematics():
    physics = dm_mujoco.Physics.from_xml_path(str(ASSETS_DIR / "katana.xml"))
    kin = Kinematics(load_model("katana"))
    target = np.array([0.5, 0.15, 0.1])
    az = float(np.arctan2(target[1], target[0]))
    rot = side_grasp_rotation(az)
    quat = np.empty(4)
    import mujoco

    mujoco.mju_mat2Quat(quat, rot.ravel())
    physics.named.data.qpos[["joint1", "joint2", "joint3", "joint4", "joint5"]] = home_qpos(kin.model)
    ref = inverse_kinematics.qpos_from_site_pose(
        physics, "tcp", target_pos=target, target_quat=quat,
        joint_names=["joint1", "joint2", "joint3", "joint4", "joint5"], tol=1e-10, max_steps=500)
    ours = solve_ik(kin, target, home_qpos(kin.model), rot)
    assert ref.success and ours.converged
    # both reach the pose; the arm has one elbow solution per side within the limits, so the joints agree
    np.testing.assert_allclose(kin.fk(ref.qpos[:5]), target, atol=1e-5)
    np.testing.assert_allclose(ours.q, ref.qpos[:5], atol=1e-3)
