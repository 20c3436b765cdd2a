"""A recorded demonstration replayed through its task's environment: the actions, MuJoCo states and
rewards a dataset format stores beside the recorded readings (:mod:`lfd_sim.exports.robomimic`,
:mod:`lfd_sim.exports.lerobot`).

The actions of sample t (t < T - 1) are the servo references that lead from sample t to t + 1: the
demonstration's joints and its finger command (:func:`lfd_sim.sim.plan.gripper_command`), with the
servo lead of :func:`lfd_sim.sim.playback.play`, at the end of the control step (:func:`actions_for`);
the last sample repeats the one before. ``states[t]`` is the full integration state (``mj_getState``
with ``mjSTATE_INTEGRATION``: time, qpos, qvel, act, the solver's warm start, ctrl, ...) when sample t
is taken, so that setting ``states[t]`` and applying ``actions[t]`` for one control step gives
``states[t + 1]`` bit for bit (``mjSTATE_PHYSICS`` alone lacks the warm start: contacts then differ
in the last bits).

Images, when cameras are asked (:func:`replay`'s ``cameras``, ``image_size``): ``images[camera][t]``
(H, W, 3) uint8 is that camera's picture of ``states[t]``, the scene before action t (sample 0: the
reset's), rendered by the environment's cameras (:meth:`lfd_sim.envs.control.EpisodeTask.images`, EGL)
from a copy of ``states[t]`` brought forward with ``mj_forward``: the picture of the stored state itself,
as robomimic's ``dataset_states_to_obs`` renders each state after ``reset_to``, and the same picture a
live environment's ``<camera>_image`` gives of that state. The copy leaves the replayed physics alone:
states, actions and rewards are the same bit for bit with cameras or without.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import mujoco

import numpy as np

from lfd_sim.data.demofile import Demonstration, DemonstrationSet
from lfd_sim.envs.control import CONTROL_TIMESTEP, EpisodeTask, actions_for, load
from lfd_sim.sim.plan import gripper_command
from lfd_sim.sim.playback import JointTrajectory
from lfd_sim.sim.states import STATE_SPEC, get_state  # mjSTATE_INTEGRATION: time, qpos, qvel, act, warm start, ctrl
from lfd_sim.tasks import get as get_task

__all__ = ["STATE_SPEC", "Rollout", "demonstration_actions", "get_state", "replay"]


class Rollout(NamedTuple):
    """One demonstration through its environment: actions (T, 6), states (T, D), rewards (T,) and
    dones (T,) of its T samples, the scorer's verdict at the end (``success``, ``failure``, ...) and
    ``images``: camera -> (T, H, W, 3) uint8, the picture of each sample's state (empty without cameras)."""

    actions: np.ndarray
    states: np.ndarray
    rewards: np.ndarray
    dones: np.ndarray
    result: dict
    images: dict[str, np.ndarray]


def demonstration_actions(demo: Demonstration, model: mujoco.MjModel) -> np.ndarray:
    """(T, 6) the commands that replay ``demo``'s T samples (see the module's docstring)."""
    gap = np.asarray(demo.gripper, dtype=float)
    traj = JointTrajectory(demo.time, demo.joints, gripper_command(gap, float(gap.max())))
    n = len(demo.time) - 1
    actions = actions_for(JointTrajectory(traj.time[0] + CONTROL_TIMESTEP * np.arange(n + 1),
                                          traj.joints, traj.gripper), model)[:n]  # (T - 1, 6)
    return np.vstack([actions, actions[-1:]])  # (T, 6)


def _environment(demos: DemonstrationSet, i: int) -> Any:
    """The task's environment for demonstration ``i`` of ``demos``, at its own placement."""
    task = get_task(demos.task)
    condition = task.demonstrated_conditions(demos)[i] if task.objects else task.nominal_condition()
    return load(task, condition=condition, time_limit=len(demos[i].time) * CONTROL_TIMESTEP + 1.0)


def replay_actions(demos: DemonstrationSet, i: int) -> np.ndarray:
    """(T, 6) the commands :func:`replay` plays for demonstration ``i``, without playing them."""
    return demonstration_actions(demos[i], _environment(demos, i).physics.model.ptr)


def replay(demos: DemonstrationSet, i: int, cameras: tuple[str, ...] = (),
           image_size: int | tuple[int, int] = 84) -> Rollout:
    """Demonstration ``i`` of ``demos`` through its task's environment, at its own placement.

    cameras: the cameras whose pictures of every sample's state join the rollout (``images``; say
    ``("agentview", "wrist")``, default none), at ``image_size`` pixels (an integer for square images, or
    (height, width)). A camera the scene lacks is the environment's
    :class:`~lfd_sim.core.errors.ModelError` listing the scene's cameras, raised at the first sample.
    Every renderer is closed before this returns.
    """
    demo = demos[i]
    env = _environment(demos, i)
    rig = EpisodeTask(env.task.task, cameras=cameras, image_size=image_size)  # the environment's cameras: checked
    try:
        model, data = env.physics.model.ptr, env.physics.data.ptr
        actions = demonstration_actions(demo, model)
        env.task.options = {"joints": demo.joints[0], "gripper": float(actions[0, 5])}
        ts = env.reset()
        frames: dict[str, list[np.ndarray]] = {c: [] for c in rig.cameras}
        states, rewards = [], []
        for a in actions:
            states.append(get_state(model, data))
            if frames:  # the picture of states[-1], drawn from a copy of it: the replayed data stays untouched
                for camera, image in zip(rig.cameras, rig.images(env.physics).values()):
                    frames[camera].append(image)
            ts = env.step(a)
            rewards.append(ts.reward)
    finally:
        env.task.close()
        rig.close()
    dones = np.zeros(len(actions))
    dones[-1] = 1.0
    images = {c: np.stack(f) for c, f in frames.items()}  # camera -> (T, H, W, 3) uint8
    return Rollout(actions, np.array(states), np.array(rewards, dtype=np.float64), dones, dict(env.task.result),
                   images)
