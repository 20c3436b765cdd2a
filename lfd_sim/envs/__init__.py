"""The registered tasks as standard environments: dm_control (:func:`load`) and Gymnasium.

    env = lfd_sim.envs.load("grasp-empty", condition="random", seed=0)   # dm_control.rl.control.Environment
    env = gymnasium.make("lfd_sim/GraspEmpty-v0")                        # after ``import lfd_sim.envs``

One environment serves every registered task (:func:`lfd_sim.tasks.names`): importing this package
registers one Gymnasium id per task (:func:`~lfd_sim.envs.gym.gym_id`) when gymnasium is installed
(the optional extra ``[gym]``); without it the dm_control environments work alone.

A robomimic file's ``env_args`` rebuild its environment (:func:`from_env_args`): its ``env_kwargs`` are
the keyword arguments of both :func:`load` and ``gymnasium.make(env_name, ...)``.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any

from lfd_sim.core import gl

gl.configure()  # before dm_control loads MuJoCo: EGL without a display, not GLFW's "DISPLAY missing" warning

from lfd_sim.core.errors import InputError  # noqa: E402
from lfd_sim.envs.control import CONTROL_TIMESTEP, EpisodeTask, actions_for, load
from lfd_sim.tasks import names as _task_names  # noqa: E402

__all__ = ["CONTROL_TIMESTEP", "EpisodeTask", "actions_for", "load", "gym_ids", "from_env_args"]


def gym_ids() -> dict[str, str]:
    """Registered task name -> its Gymnasium id."""
    from lfd_sim.envs.gym import gym_id  # Gymnasium (and its registration) only when asked for

    return {name: gym_id(name) for name in _task_names()}


def from_env_args(env_args: str | Mapping[str, Any]) -> Any:
    """The Gymnasium environment of a robomimic file's ``env_args`` (the JSON text of ``data.attrs["env_args"]``
    or robomimic's ``FileUtils.get_env_metadata_from_dataset``): ``gymnasium.make(env_name, **env_kwargs)``.

    robomimic's own ``EnvUtils.create_env_from_metadata`` cannot build it: robomimic 0.3.0's gym wrapper
    imports the retired ``gym`` package (not gymnasium), uses its pre-0.26 ``reset``/``step``, flattens
    the observations into one ``"flat"`` vector and resets to a state through mujoco-py's ``sim``. Its
    ``reset_to(state)`` is here ``env.reset(options={"condition": ..., "state": states[t]})``, with the
    condition a demo group's ``condition`` attribute.
    """
    if isinstance(env_args, str):
        try:
            env_args = json.loads(env_args)
        except ValueError as exc:
            raise InputError(f"env_args: not JSON ({exc})") from None
    if not isinstance(env_args, Mapping) or not isinstance(env_args.get("env_kwargs", {}), Mapping):
        raise InputError(f"env_args {env_args!r}: expected a mapping with 'env_name' and 'env_kwargs' (a mapping)")
    by_id = {env_id: name for name, env_id in gym_ids().items()}
    env_name, kwargs = env_args.get("env_name"), dict(env_args.get("env_kwargs", {}))
    if env_name not in by_id:
        raise InputError(f"env_args: env_name {env_name!r}; expected one of {sorted(by_id)}")
    if kwargs.get("task", by_id[env_name]) != by_id[env_name]:
        raise InputError(f"env_args: env_kwargs task {kwargs['task']!r} is not the task of {env_name!r} "
                         f"({by_id[env_name]!r})")
    try:
        import gymnasium
    except ImportError:
        raise InputError("from_env_args needs gymnasium: pip install 'lfd_sim[gym]'") from None
    return gymnasium.make(env_name, **kwargs)


def _register() -> None:
    try:
        import gymnasium
    except ImportError:  # the optional extra [gym] is not installed
        return
    for name, env_id in gym_ids().items():
        if env_id not in gymnasium.registry:
            gymnasium.register(env_id, entry_point="lfd_sim.envs.gym:LfdSimEnv", kwargs={"task": name})


_register()
