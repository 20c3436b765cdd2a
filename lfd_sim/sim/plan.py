"""The method contract's output: a :class:`Plan`, and how every plan becomes a servo trajectory.

A method (built in or not) turns demonstrations into a policy; the policy turns the objects'
positions into a Plan: the joint angles and finger opening it wants over time. The harness checks
the plan (:func:`check_plan`), turns it into the servos' trajectory (:func:`servo_trajectory`) and
plays it in MuJoCo; the task scores what the physics did. Every method goes through these two
functions, so every method is played and scored alike. A policy may instead return a controller made
for the placement it was told (``reset``/``act``, :mod:`lfd_sim.envs.controller`), and the harness then plays
it closed loop; its action's finger entry is the servo command itself
(:func:`lfd_sim.toolkit.gripper_action` applies :func:`gripper_command` for it).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from lfd_sim.core.errors import PlanError
from lfd_sim.sim.model import GRIPPER_OPEN_MAX, SPEED_LIMIT
from lfd_sim.sim.playback import JointTrajectory

GRIP_GAIN = 4.0
LIMIT_TOLERANCE = 1e-3  # [rad] a plan may touch a joint limit within this (encoder noise on a recorded path)


@dataclass(frozen=True, eq=False)
class Plan:
    """What a policy asks the arm to do.

    time: (T,) [s] strictly increasing; joints: (T, 5) [rad] theta1..theta5; gripper: (T,) [m] the
    opening of each finger (as the demonstrations record it; the harness commands the servos from it,
    clipped to the fingers' travel, see :func:`gripper_command`).

    Optional, for a method that knows more about its own plan:
    unreachable: why the plan misses a target the method was given; clipped: how many steps the method
    clipped at a joint limit, and clipped_at which limits (``{"theta3 upper": 12}``: steps per joint and
    limit). Both are the method's own account, kept in the trial's record as
    ``method_note`` (:func:`method_note`) beside the scorer's ``failure`` and ``detail``, which say what
    the physics did and are never replaced by it. info: JSON-ready values copied into the trial's
    record (say, which demonstration was replayed).
    """

    time: np.ndarray
    joints: np.ndarray
    gripper: np.ndarray
    unreachable: str | None = None
    clipped: int = 0
    info: Mapping[str, Any] = field(default_factory=dict)
    clipped_at: Mapping[str, int] = field(default_factory=dict)


def _array(value: Any, name: str, shape: tuple[int, ...]) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise PlanError(f"plan {name}: not an array of numbers ({exc}); expected shape {shape}") from None
    if arr.shape != shape:
        raise PlanError(f"plan {name}: shape {arr.shape}; expected {shape}")
    bad = np.argwhere(~np.isfinite(arr))
    if bad.size:
        raise PlanError(f"plan {name}: non-finite value {arr[tuple(bad[0])]} at index {tuple(int(i) for i in bad[0])}")
    return arr


def check_plan(plan: Any, lower: np.ndarray, upper: np.ndarray) -> Plan:
    """``plan`` if it is a well-formed :class:`Plan` within the joint limits [lower, upper] (5,) [rad].

    Raises :class:`~lfd_sim.core.errors.PlanError` naming the field, the index and what was expected
    (for what is not a Plan at all, the two things a policy may return: a Plan or a controller).
    """
    if not isinstance(plan, Plan):
        raise PlanError(f"the policy returned a {type(plan).__name__}; expected an lfd_sim.Plan or a controller "
                        "(an object with reset(observation) and act(observation) -> action (6,), "
                        "lfd_sim.envs.controller.Controller)")
    time = np.asarray(plan.time)
    if time.ndim != 1 or time.size < 2:
        raise PlanError(f"plan time: shape {time.shape}; expected (T,) with T >= 2")
    T = time.size
    time = _array(time, "time", (T,))
    if np.any(np.diff(time) <= 0):
        i = int(np.argmax(np.diff(time) <= 0))
        raise PlanError(f"plan time: not strictly increasing at index {i + 1} ({time[i]} then {time[i + 1]} s)")
    joints = _array(plan.joints, "joints", (T, 5))
    _array(plan.gripper, "gripper", (T,))  # finite and of the right shape (the servo command clips its range)
    below, above = joints < lower - LIMIT_TOLERANCE, joints > upper + LIMIT_TOLERANCE
    if below.any() or above.any():
        t, j = np.argwhere(below | above)[0]
        raise PlanError(f"plan joints: theta{j + 1} = {joints[t, j]:.4f} rad at step {t} is outside its limits "
                        f"[{lower[j]:.4f}, {upper[j]:.4f}] rad")
    if not isinstance(plan.info, Mapping):
        raise PlanError(f"plan info: a {type(plan.info).__name__}; expected a mapping of JSON-ready values")
    return plan


def method_note(plan: Plan) -> str | None:
    """The method's account of its own plan, for the trial's record: ``"unreachable: <why>"`` and
    ``"<n> reproduction steps clipped at a joint limit (theta3 upper 12)"`` (joined by ``"; "`` when both), or None.

    It sits beside the scorer's verdict, success or not: the physics says what happened (a missed
    grasp, a collision), the method what it knew of its plan; a reader can then tell whether the two agree.
    """
    parts = []
    if plan.unreachable is not None:
        parts.append(f"unreachable: {plan.unreachable}")
    if plan.clipped:
        n = int(plan.clipped)
        where = ", ".join(f"{k} {v}" for k, v in plan.clipped_at.items())
        parts.append(f"{n} reproduction step{'s' if n != 1 else ''} clipped at a joint limit"
                     + (f" ({where})" if where else ""))
    return "; ".join(parts) or None


def plan_fields(plan: Plan) -> dict[str, Any]:
    """What a played plan adds to its trial's record: its ``info`` and, when the method said anything of
    its plan, ``method_note`` (:func:`method_note`). Every task's ``play`` records these alike."""
    note = method_note(plan)
    return {**dict(plan.info), **({"method_note": note} if note is not None else {})}


def gripper_command(gap: np.ndarray, open_gap: float, grip_gain: float = GRIP_GAIN,
                    gap_max: float = GRIPPER_OPEN_MAX) -> np.ndarray:
    """Servo command (n,) [m] for a learned finger-gap trajectory (n,) [m].

    The demonstrations record the fingers' position; around a cup that is the cup's radius, and a
    position servo commanded there squeezes nothing. Closing is therefore amplified about the open
    gap: command = open - grip_gain * (open - gap), clipped to [0, gap_max]. Unchanged while the
    gripper stays open; a learned closing of 12 mm commands the fingers fully shut, and the
    actuator's force cap sets the grip (the teacher did the same).
    """
    return np.clip(open_gap - grip_gain * (open_gap - np.asarray(gap, dtype=float)), 0.0, gap_max)


def retime_to_speed_limit(traj: JointTrajectory, limit: float = SPEED_LIMIT, margin: float = 0.9) -> JointTrajectory:
    """Slow the trajectory down where, and only where, a joint would exceed ``margin * limit`` [rad/s].

    New time runs at rate max(1, speed / (margin * limit)) of the old, smoothed over 0.3 s, so the
    path is unchanged and the peak speed drops below the limit (checked; a second pass if needed).
    """
    for _ in range(3):
        speed = np.abs(traj.spline()(traj.time, 1)[:, :5]).max(axis=1)  # (n,)
        ratio = np.maximum(1.0, speed / (margin * limit))
        if ratio.max() <= 1.0:
            return traj
        width = max(3, int(round(0.3 / np.median(np.diff(traj.time)))))
        kernel = np.ones(width) / width
        ratio = np.maximum(ratio, np.convolve(np.pad(ratio, width, mode="edge"), kernel, mode="same")[width:-width])
        dt = np.diff(traj.time) * 0.5 * (ratio[1:] + ratio[:-1])
        traj = JointTrajectory(traj.time[0] + np.concatenate([[0.0], np.cumsum(dt)]), traj.joints, traj.gripper)
    return traj


def servo_trajectory(plan: Plan) -> JointTrajectory:
    """The servos' trajectory for ``plan``: the finger command from the opening (open = its widest),
    slowed where a joint would pass 90% of the 90 deg/s speed limit."""
    gap = np.asarray(plan.gripper, dtype=float)
    return retime_to_speed_limit(JointTrajectory(plan.time, plan.joints, gripper_command(gap, float(gap.max()))))
