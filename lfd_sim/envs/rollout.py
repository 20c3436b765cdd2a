"""A recorded demonstration replayed through its task's environment: the actions, MuJoCo states and
rewards a dataset format stores beside the recorded readings (:mod:`lfd_sim.data.robomimic`,
:mod:`lfd_sim.data.lerobot`).

The actions of sample t (t < T - 1) are the servo references that lead from sample t to t + 1: the
demonstration's joints and its finger command (:func:`lfd_sim.sim.plan.gripper_command`), with the
servo lead of :func:`lfd_sim.sim.playback.play`, at the end of the control step (:func:`actions_for`);
the last sample repeats the one before. ``states[t]`` is the full integration state (``mj_getState``
with ``mjSTATE_INTEGRATION``: time, qpos, qvel, act, the solver's warm start, ctrl, ...) when sample t
is taken, so that setting ``states[t]`` and applying ``actions[t]`` for one control step gives
``states[t + 1]`` bit for bit (``mjSTATE_PHYSICS`` alone lacks the warm start: contacts then differ
in the last bits).
"""

from __future__ import annotations

from typing import Any, NamedTuple

import mujoco

import numpy as np

from lfd_sim.data.demofile import Demonstration, DemonstrationSet
from lfd_sim.envs.control import CONTROL_TIMESTEP, actions_for, load
from lfd_sim.sim.plan import gripper_command
from lfd_sim.sim.playback import JointTrajectory
from lfd_sim.sim.states import STATE_SPEC, get_state  # mjSTATE_INTEGRATION: time, qpos, qvel, act, warm start, ctrl
from lfd_sim.tasks import get as get_task

__all__ = ["STATE_SPEC", "Rollout", "demonstration_actions", "get_state", "replay"]


class Rollout(NamedTuple):
    """One demonstration through its environment: actions (T, 6), states (T, D), rewards (T,) and
    dones (T,) of its T samples, and the scorer's verdict at the end (``success``, ``failure``, ...)."""

    actions: np.ndarray
    states: np.ndarray
    rewards: np.ndarray
    dones: np.ndarray
    result: dict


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


def replay(demos: DemonstrationSet, i: int) -> Rollout:
    """Demonstration ``i`` of ``demos`` through its task's environment, at its own placement."""
    demo = demos[i]
    env = _environment(demos, i)
    model, data = env.physics.model.ptr, env.physics.data.ptr
    actions = demonstration_actions(demo, model)
    env.task.options = {"joints": demo.joints[0], "gripper": float(actions[0, 5])}
    ts = env.reset()
    states, rewards = [], []
    for a in actions:
        states.append(get_state(model, data))
        ts = env.step(a)
        rewards.append(ts.reward)
    dones = np.zeros(len(actions))
    dones[-1] = 1.0
    return Rollout(actions, np.array(states), np.array(rewards, dtype=np.float64), dones, dict(env.task.result))
