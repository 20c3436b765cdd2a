"""The dm_control environments as Gymnasium environments (``lfd_sim/GraspEmpty-v0``, ...), written
directly against ``gymnasium.Env`` (no shimmy): dict observation spaces of float64 boxes (and uint8
image boxes where cameras are asked), the
:mod:`lfd_sim.envs.control` actions as a float64 box, ``reset(seed=..., options=...)``.

``options`` of reset: ``condition`` ("nominal", "random" or a condition dict), ``joints`` (5,) and
``gripper`` to start elsewhere than the task's start, ``state`` to start from a recorded MuJoCo state
(robomimic's ``reset_to``: ``mj_getState(mjSTATE_INTEGRATION)``, set in the scene of ``condition``).
``info`` after every reset and step: the task scorer's ``success``, ``failure`` and ``detail``, and the
episode's ``condition``. ``terminated`` is never set (the tasks have no terminal state short of the time
limit); ``truncated`` at the time limit.
"""

from __future__ import annotations

import copy
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces

from lfd_sim.envs.control import load

_BOUNDS = {"success": (0.0, 1.0)}  # other observations are unbounded


def gym_id(task_name: str) -> str:
    """The Gymnasium id of a registered task: "grasp-empty" -> "lfd_sim/GraspEmpty-v0"."""
    return "lfd_sim/" + "".join(part.capitalize() for part in task_name.split("-")) + "-v0"


class LfdSimEnv(gymnasium.Env):
    """A registered lfd_sim task through Gymnasium. task: its registry name; condition: as
    :func:`lfd_sim.envs.load` ("random" by default here: ``reset(seed=s)`` draws the placement from s);
    perception_noise_m: as :func:`lfd_sim.envs.load` (drawn from the generator ``reset(seed=s)`` seeds);
    cameras, image_size: as :func:`lfd_sim.envs.load` (``gymnasium.make(id, cameras=("agentview", "wrist"))``:
    uint8 image boxes beside the float64 ones)."""

    metadata = {"render_modes": [], "render_fps": 100}

    def __init__(self, task: str, condition: Any = "random", time_limit: float | None = None,
                 perception_noise_m: float = 0.0, cameras: tuple[str, ...] = (),
                 image_size: int | tuple[int, int] = 84) -> None:
        self.env = load(task, condition=condition, seed=0, time_limit=time_limit, perception_noise_m=perception_noise_m,
                        cameras=cameras, image_size=image_size)
        a = self.env.action_spec()
        self.action_space = spaces.Box(a.minimum.astype(np.float64), a.maximum.astype(np.float64), dtype=np.float64)
        self.observation_space = spaces.Dict({
            k: (spaces.Box(0, 255, shape=s.shape, dtype=np.uint8) if s.dtype == np.uint8 else
                spaces.Box(*_BOUNDS.get(k, (-np.inf, np.inf)), shape=s.shape, dtype=np.float64))
            for k, s in self.env.observation_spec().items()})

    def close(self) -> None:
        self.env.task.close()
        super().close()

    def _info(self) -> dict[str, Any]:
        r = self.env.task.result
        return {"success": bool(r.get("success")), "failure": r.get("failure"), "detail": r.get("detail"),
                "condition": copy.deepcopy(self.env.task.condition)}

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[dict, dict]:
        super().reset(seed=seed)
        self.env.task.rng = self.np_random  # the one generator: seeded by gymnasium's reset
        self.env.task.options = dict(options or {})
        ts = self.env.reset()
        return dict(ts.observation), self._info()

    def step(self, action: np.ndarray) -> tuple[dict, float, bool, bool, dict]:
        ts = self.env.step(np.asarray(action, dtype=np.float64))
        return dict(ts.observation), float(ts.reward), False, bool(ts.last()), self._info()
