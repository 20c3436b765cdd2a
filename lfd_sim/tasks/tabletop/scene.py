"""What the table-top scenes share: a free body stood on the table, and the settling before a trial."""

from __future__ import annotations

from typing import Any, Callable

import mujoco
import numpy as np

from lfd_sim.sim.model import body_id


def stand_free(model: mujoco.MjModel, data: mujoco.MjData, body: str, xy: np.ndarray, yaw: float = 0.0) -> None:
    """Stand the free body ``body`` on the table at ``xy`` (2,) [m], turned by ``yaw`` [rad] about the
    vertical, at its MJCF height (through its free joint's qpos)."""
    adr = int(model.jnt_qposadr[model.body_jntadr[body_id(model, body)]])
    data.qpos[adr:adr + 3] = [xy[0], xy[1], model.qpos0[adr + 2]]
    data.qpos[adr + 3:adr + 7] = [np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)]


def settle(model: mujoco.MjModel, data: mujoco.MjData, seconds: float) -> None:
    """Step ``data`` for ``seconds`` (the placed objects come to rest), then restart its clock at 0."""
    for _ in range(int(round(seconds / model.opt.timestep))):
        mujoco.mj_step(model, data)
    data.time = 0.0


def prepare_with(place_objects: Callable[[mujoco.MjModel, mujoco.MjData, Any], None],
                 seconds: float) -> Callable[[mujoco.MjModel, mujoco.MjData, Any], None]:
    """A scene's ``prepare_scene(model, data, placement)``: ``place_objects``, then ``seconds`` of settling
    and the clock restarted at 0, the arm where ``data`` holds it. Every trial, demonstration and
    environment episode of a table-top task starts there."""

    def prepare_scene(model: mujoco.MjModel, data: mujoco.MjData, placement: Any) -> None:
        place_objects(model, data, placement)
        settle(model, data, seconds)

    prepare_scene.__doc__ = (f"Place the objects ({place_objects.__module__}.place_objects), let them settle "
                             f"{seconds} s, restart the clock at 0 (the arm where ``data`` holds it).")
    return prepare_scene
