"""What both scripted teachers share: Cartesian plan -> IK -> actuated rollout -> recorded demonstration."""

from __future__ import annotations

from typing import NamedTuple

import mujoco
import numpy as np

from lfd_sim.core.errors import KinematicsError
from lfd_sim.sim.ik import solve_ik
from lfd_sim.sim.kinematics import Kinematics
from lfd_sim.sim.plan import retime_to_speed_limit  # noqa: F401  (the teachers' servo timing, as every plan's)
from lfd_sim.sim.playback import JointTrajectory, PlaybackLog
from lfd_sim.data.demofile import Demonstration



class CartesianPlan(NamedTuple):
    """A teacher's intended motion: time (n,) [s], tcp positions (n, 3) [m], tcp frames (n, 3, 3), gripper (n,) [m]."""

    time: np.ndarray
    position: np.ndarray
    rotation: np.ndarray
    gripper: np.ndarray


def demo_seeds(seed: int, n: int) -> list[int]:
    """The seed of each of ``n`` demonstrations, spawned from ``seed``: demo i is reproducible alone."""
    return [int(s.generate_state(1)[0]) for s in np.random.SeedSequence(seed).spawn(n)]


def plan_to_joints(kin: Kinematics, plan: CartesianPlan, q_start: np.ndarray,
                   position_tol: float = 1e-3, rotation_tol: float = 2e-2) -> JointTrajectory:
    """Solve IK along the plan, warm-started from the previous sample (a continuous joint path).

    Raises KinematicsError naming the first unreachable sample and its residual.
    """
    q = np.asarray(q_start, dtype=float)
    out = np.empty((len(plan.time), 5))
    for i, (p, r) in enumerate(zip(plan.position, plan.rotation)):
        res = solve_ik(kin, p, q, r, max_iter=100)
        if res.position_error > position_tol or res.rotation_error > rotation_tol:
            raise KinematicsError(
                f"plan sample {i} (t = {plan.time[i]:.2f} s, tcp {np.round(p, 3).tolist()} m) is unreachable: "
                f"residual {res.position_error * 1e3:.1f} mm, {np.rad2deg(res.rotation_error):.1f} deg")
        q = out[i] = res.q
    return JointTrajectory(plan.time, out, plan.gripper)


def record(log: PlaybackLog, kin: Kinematics, rng: np.random.Generator, encoder_noise: float,
           objects: dict[str, np.ndarray], outcome: dict, seed: int, perturbation: dict) -> Demonstration:
    """Turn what the simulated encoders read into a Demonstration.

    Encoder noise is added to the joint readings; the TCP pose is then computed from the noisy
    readings by forward kinematics, as the Katana's software does (thesis section 4.2).
    """
    joints = log.joints + rng.normal(0.0, encoder_noise, size=log.joints.shape)
    pos = np.empty((len(joints), 3))
    quat = np.empty((len(joints), 4))
    for i, q in enumerate(joints):
        pose = kin.pose(q)
        pos[i] = pose.position
        mujoco.mju_mat2Quat(quat[i], pose.rotation.ravel())
    return Demonstration(time=log.time, joints=joints, gripper=log.gripper, tcp_pos=pos, tcp_quat=quat,
                         objects=objects, outcome=outcome, seed=seed, perturbation=perturbation)
