"""Scripted kinesthetic teacher for the figure eight (thesis section 4.2)."""

from __future__ import annotations

from functools import partial
from typing import Callable

import mujoco
import numpy as np

from lfd_sim.core.errors import InputError
from lfd_sim.core.parallel import call, parallel_map
from lfd_sim.data.demofile import Demonstration, DemonstrationSet
from lfd_sim.sim.ik import side_grasp_rotation, solve_ik
from lfd_sim.sim.kinematics import Kinematics
from lfd_sim.sim.model import ARM_JOINTS, GRIPPER_JOINTS, home_qpos, load_model
from lfd_sim.sim.playback import RATE_HZ, at_rest, play
from lfd_sim.tasks.figure_eight.score import FigureEight
from lfd_sim.teach.common import (
    CartesianPlan,
    demo_seeds,
    plan_to_joints,
    record,
    retime_to_speed_limit,
)
from lfd_sim.teach.hand import Perturbation, min_jerk, smooth_noise, time_warp
from lfd_sim.teach.profiles import operator_bias, operators

GRIPPER_GAP = 0.03  # [m] per finger, held open while drawing
END_HOLD = 0.5  # [s] at rest after the eight


def start_posture(kin: Kinematics, task: FigureEight) -> np.ndarray:
    """Joint angles (5,) [rad] with the TCP at the curve's start, gripper horizontal."""
    p0 = task.point(0.0)
    az = float(np.arctan2(p0[1], p0[0]))
    res = solve_ik(kin, p0, home_qpos(kin.model), side_grasp_rotation(az))
    if not res.converged:
        raise InputError(f"figure eight start {p0.round(3).tolist()} m is out of the arm's reach "
                         f"(residual {res.position_error * 1e3:.1f} mm)")
    return res.q


def plan(task: FigureEight, perturbation: Perturbation, rng: np.random.Generator,
         bias: dict[str, float] | None = None) -> tuple[CartesianPlan, dict]:
    """The teacher's intended TCP path with its timing and hand imperfections, and the realised values;
    ``bias``: an operator's (:func:`lfd_sim.teach.profiles.operator_bias`; None: today's teacher)."""
    delay = float(rng.uniform(0.0, perturbation.max_delay))
    duration = task.duration * float(rng.uniform(1 - perturbation.duration_jitter, 1 + perturbation.duration_jitter))
    if bias is not None:
        duration *= bias["pace"]
    warp = time_warp(rng, perturbation.warp_amplitude)
    total = delay + duration + END_HOLD
    t = np.arange(0.0, total + 0.5 / RATE_HZ, 1.0 / RATE_HZ)
    u = np.clip((t - delay) / duration, 0.0, 1.0)
    pos = task.point(warp(u))
    if bias is not None:  # the operator's own eight: one lobe wider, the crossing shifted, a pace of their own
        off = pos - np.asarray(task.centre)
        lobe = np.where(off[:, 1] > 0, 1.0 + bias["lobe"], 1.0)  # the +y lobe (drawn first) wider or narrower
        pos = np.asarray(task.centre) + off * lobe[:, None]
        pos[:, 1] += bias["crossing_m"] * (1.0 - (off[:, 1] / task.half_length) ** 2)  # tips stay, crossing moves
    # the hand's deviation fades in over the first second of motion and out over the last
    envelope = min_jerk((t - delay) / 1.0) * min_jerk((delay + duration - t) / 1.0)
    hand = smooth_noise(rng, t, 3, perturbation.hand_rms, perturbation.hand_max_freq) * np.array([1.0, 1.0, 0.4])
    pos = pos + envelope[:, None] * hand
    rot = side_grasp_rotation(np.arctan2(pos[:, 1], pos[:, 0]))  # (n, 3, 3)
    realised = {"delay_s": delay, "duration_s": duration, "hand_rms_m": float(np.sqrt(np.mean(np.sum(
        (envelope[:, None] * hand) ** 2, axis=1)))), "max_warp_shift": float(np.abs(warp(u) - u).max())}
    return CartesianPlan(t, pos, rot, np.full(t.size, GRIPPER_GAP)), realised


def demonstrate(seed: int, task: FigureEight = FigureEight(), perturbation: Perturbation = Perturbation(),
                model: mujoco.MjModel | None = None, bias: dict[str, float] | None = None) -> Demonstration:
    """One demonstration: plan, IK, drive the simulated arm, record the encoders at 100 Hz."""
    rng = np.random.default_rng(seed)
    model = model if model is not None else load_model("katana")
    kin = Kinematics(model)
    q0 = start_posture(kin, task)
    cart, realised = plan(task, perturbation, rng, bias)
    traj = retime_to_speed_limit(plan_to_joints(kin, cart, q0))
    log = play(model, at_rest(model, q0, GRIPPER_GAP), traj, rate_hz=RATE_HZ)
    if log.diverged:
        raise AssertionError(f"teacher rollout diverged: {log.diverged}")  # a teacher bug, not user input
    return record(log, kin, rng, perturbation.encoder_noise, {}, {}, seed, realised)


def demonstrations(n: int, seed: int = 0, task: FigureEight = FigureEight(),
                   perturbation: Perturbation = Perturbation(),
                   progress: Callable[[int, int], None] | None = None, workers: int | None = None,
                   profile: str = "proficient") -> DemonstrationSet:
    """``n`` demonstrations; demo i's seed is spawned from ``seed`` (reproducible alone).

    ``profile``: the teacher (:mod:`lfd_sim.teach.profiles`); demonstration i by operator i mod k, with
    the operator's perturbation and bias (``task_params["teacher"]``); proficient: today's, unchanged.

    Recorded in ``workers`` processes (default: up to 2); the result does not depend on it.
    """
    if n < 1:
        raise InputError(f"number of demonstrations: expected >= 1, got {n}")
    seeds = demo_seeds(seed, n)
    params = {"task": task.to_dict(), "perturbation": perturbation.to_dict(), "model": "katana"}
    if profile == "proficient":
        demos = parallel_map(partial(demonstrate, task=task, perturbation=perturbation), seeds, workers, progress)
    else:
        ops = operators(profile)
        biases = [operator_bias(op, seed, k) for k, op in enumerate(ops)]
        jobs = [(demonstrate, (s,), {"task": task, "perturbation": ops[i % len(ops)].perturbation,
                                     "bias": biases[i % len(ops)]}) for i, s in enumerate(seeds)]
        demos = parallel_map(call, jobs, workers, progress)
        params["teacher"] = {"profile": profile, "operators": [op.to_dict() for op in ops], "operator_bias": biases,
                             "operator_of_demo": [ops[i % len(ops)].name for i in range(n)], "discarded": [],
                             "attempts": n, "teacher_success_rate": 1.0}
    return DemonstrationSet(task="figure-eight", seed=seed, rate_hz=RATE_HZ, joint_names=ARM_JOINTS,
                            gripper_name=GRIPPER_JOINTS[0], task_params=params, demos=tuple(demos))
