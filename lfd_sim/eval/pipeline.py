"""Learned policy -> Algorithm 3.2 -> actuated playback in MuJoCo -> score, for both tasks.

The same physics and scoring serve the teachers, the reproductions and the baselines.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Callable

import mujoco
import numpy as np

from lfd_sim.core.errors import KinematicsError
from lfd_sim.methods.gp_policy import Policy
from lfd_sim.methods.reproduce import Reproduction, reproduce
from lfd_sim.sim.kinematics import Kinematics
from lfd_sim.sim.playback import JointTrajectory, PlaybackLog, at_rest, play
from lfd_sim.tasks.figure_eight import FigureEight, PathScore, score_path
from lfd_sim.tasks.grasp_empty import GraspScore, Placement, score
from lfd_sim.teach.common import RATE_HZ, retime_to_speed_limit
from lfd_sim.teach.grasp_empty import run_trial

GRIP_GAIN = 4.0
UNREACHABLE_RESIDUAL = 0.01  # [m] a frame's target missed by more than this along a tight axis
TIGHT_STD = 0.005  # [m] an axis along which the demonstrations agree this well is a constraint


def gripper_command(gap: np.ndarray, open_gap: float, grip_gain: float = GRIP_GAIN,
                    gap_max: float = 0.06) -> np.ndarray:
    """Servo command (n,) [m] for a learned finger-gap trajectory (n,) [m].

    The demonstrations record the fingers' position; around a cup that is the cup's radius, and a
    position servo commanded there squeezes nothing. Closing is therefore amplified about the open
    gap: command = open - grip_gain * (open - gap), clipped to [0, gap_max]. Unchanged while the
    gripper stays open; a learned closing of 12 mm commands the fingers fully shut, and the
    actuator's force cap sets the grip (the teacher did the same).
    """
    return np.clip(open_gap - grip_gain * (open_gap - np.asarray(gap, dtype=float)), 0.0, gap_max)


def to_trajectory(rep: Reproduction, open_gap: float | None = None) -> JointTrajectory:
    """The reproduced steps as a servo trajectory over the policy's duration, within 90 deg/s."""
    gap = rep.gripper
    open_gap = float(gap.max()) if open_gap is None else open_gap
    return retime_to_speed_limit(JointTrajectory(rep.time, rep.joints, gripper_command(gap, open_gap)))


def reproduce_with(policy: Policy, kin: Kinematics, objects: dict[str, np.ndarray], mode: str,
                   alpha: float = 0.5) -> Reproduction:
    return reproduce(policy, objects, kin.fk, kin.jacobian, kin.lower, kin.upper, mode=mode, alpha=alpha)


@dataclass(frozen=True)
class FigureEightResult:
    reproduction: Reproduction
    log: PlaybackLog
    score: PathScore


def figure_eight_trial(policy: Policy, model: mujoco.MjModel, task: FigureEight = FigureEight(),
                       on_sample: Callable[[mujoco.MjData], None] | None = None) -> FigureEightResult:
    """Joint-space reproduction (as in the thesis), played from rest at the first step, scored."""
    kin = Kinematics(model)
    rep = reproduce_with(policy, kin, {}, "joint")
    traj = to_trajectory(rep)
    log = play(model, at_rest(model, rep.joints[0], float(traj.gripper[0])), traj, rate_hz=RATE_HZ, on_sample=on_sample)
    if log.diverged:
        return FigureEightResult(rep, log, PathScore(float("inf"), float("inf"), float("inf")))
    return FigureEightResult(rep, log, score_path(log.tcp_pos, task))


@dataclass(frozen=True)
class GraspResult:
    reproduction: Reproduction | None
    log: PlaybackLog | None
    score: GraspScore


def unreachable_reason(rep: Reproduction, policy: Policy) -> str | None:
    """Name a frame whose target the reproduction misses along an axis where the frame is tight.

    Tight: the policy's standard deviation along that axis is below TIGHT_STD; missed: the residual
    there exceeds UNREACHABLE_RESIDUAL. Where the demonstrations disagree (loose axes) a miss is
    the fusion working as intended, not a failure.
    """
    for m, frame in enumerate(policy.frames):
        tight = np.sqrt(policy.rel_var[m]) < TIGHT_STD  # (T, 3)
        miss = np.abs(rep.residual[:, m]) * tight  # (T, 3)
        if miss.max() > UNREACHABLE_RESIDUAL:
            t, axis = np.unravel_index(int(miss.argmax()), miss.shape)
            return (f"{frame} target missed by {miss.max() * 1e3:.0f} mm along {'xyz'[axis]} at step {t}, "
                    f"where the demonstrations agree within {np.sqrt(policy.rel_var[m, t, axis]) * 1e3:.1f} mm")
    return None


def grasp_trial(policy: Policy, model: mujoco.MjModel, placement: Placement, mode: str = "joint+task",
                alpha: float = 0.5, on_sample: Callable[[mujoco.MjData], None] | None = None,
                on_step: Callable[[mujoco.MjData], None] | None = None) -> GraspResult:
    """Reproduce for a new placement with Algorithm 3.2, play back with physics, score."""
    kin = Kinematics(model)
    objects = {"cup": np.append(placement.cup_xy, 0.0), "trash": np.append(placement.trash_xy, 0.0)}
    try:
        rep = reproduce_with(policy, kin, objects if mode != "joint" else {}, mode, alpha)
    except KinematicsError as exc:
        return GraspResult(None, None, score(model, mujoco.MjData(model), None, placement, unreachable=str(exc)))
    traj = to_trajectory(rep)
    trial = run_trial(model, placement, traj, rep.joints[0], gripper_start=float(traj.gripper[0]),
                      on_sample=on_sample, on_step=on_step)
    # the physics decides; a failed trial whose plan missed a tight target is put down to reach
    if not trial.score.success and trial.score.failure != "diverged" and mode != "joint":
        reason = unreachable_reason(rep, policy)
        if reason is not None:
            return GraspResult(rep, trial.log, replace(trial.score, failure="unreachable", detail=reason))
        if rep.clipped:
            return GraspResult(rep, trial.log, replace(
                trial.score, failure="joint limit",
                detail=f"{rep.clipped} reproduction steps clipped at a joint limit ({trial.score.failure} followed)"))
    return GraspResult(rep, trial.log, trial.score)
