"""The registered tasks as standard environments: dm_control (:func:`load`) and Gymnasium.

    env = lfd_sim.envs.load("grasp-empty", condition="random", seed=0)   # dm_control.rl.control.Environment
    env = gymnasium.make("lfd_sim/GraspEmpty-v0")                        # after ``import lfd_sim.envs``

One environment serves every registered task (:func:`lfd_sim.tasks.names`): importing this package
registers one Gymnasium id per task (:func:`~lfd_sim.envs.gym.gym_id`) when gymnasium is installed
(the optional extra ``[gym]``); without it the dm_control environments work alone.
"""

from __future__ import annotations

from lfd_sim.envs.control import CONTROL_TIMESTEP, EpisodeTask, actions_for, load
from lfd_sim.tasks import names as _task_names

__all__ = ["CONTROL_TIMESTEP", "EpisodeTask", "actions_for", "load", "gym_ids"]


def gym_ids() -> dict[str, str]:
    """Registered task name -> its Gymnasium id."""
    from lfd_sim.envs.gym import gym_id

    return {name: gym_id(name) for name in _task_names()}


def _register() -> None:
    try:
        import gymnasium
    except ImportError:  # the optional extra [gym] is not installed
        return
    for name, env_id in gym_ids().items():
        if env_id not in gymnasium.registry:
            gymnasium.register(env_id, entry_point="lfd_sim.envs.gym:LfdSimEnv", kwargs={"task": name})


_register()
