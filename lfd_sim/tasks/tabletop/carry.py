"""Watching a rollout in which the gripper picks up one object, carries it and sets it down.

Pick-and-place (the cup onto a coaster, over a wall or not) and peg-in-hole score alike what happens
while the object is in the hand: was it lifted, did it leave the grip in the air, did the arm strike the
table or touch what it must not. :class:`CarryMonitor` watches that at every recorded sample; each task
says what its object's bottom is (:meth:`CarryMonitor.bottom_height`), which height decides a drop
(:meth:`CarryMonitor.drop_height`) and which bodies are off limits, and scores the settled end itself.
"""

from __future__ import annotations

import mujoco
import numpy as np

from lfd_sim.sim.model import arm_index, body_id, geom_id
from lfd_sim.tasks.conditions import ARM_BODIES
from lfd_sim.tasks.grasp_empty.score import (
    DROP_DRIFT_M,
    LIFT_HEIGHT,
    TABLE_FORCE_N,
    pads_touch,
)


class CarryMonitor:
    """Watches a rollout (call at every recorded sample): the lift, a drop and collisions.

    Args:
        model: the task's model.
        body: the carried object's body.
        untouchable: bodies the arm must not touch (the object may: it is set down on or in them).
        obstacles: bodies neither the arm nor the object may touch.
        drop_floor: [m] an object that leaves the grip with :meth:`drop_height` above this, touching
            neither the table nor an untouchable body, fell.

    Attributes, as the rollout goes: ``max_held_height`` [m] (the highest :meth:`bottom_height` while both
    pads touch the object), ``max_table_force_n`` [N], ``dropped`` and ``collision`` (None, or what
    happened and when).
    """

    def __init__(self, model: mujoco.MjModel, body: str, untouchable: tuple[str, ...] = (),
                 obstacles: tuple[str, ...] = (), drop_floor: float = 0.0) -> None:
        self.model = model
        self.body = body_id(model, body)
        self.noun = body
        self.drop_floor = float(drop_floor)
        self.pads = np.array([geom_id(model, n) for n in ("pad_left", "pad_right")])
        self.is_object = model.geom_bodyid == self.body  # (ngeom,)
        self._tcp = int(arm_index(model).tcp)
        arm = np.isin(model.geom_bodyid, [body_id(model, n) for n in ARM_BODIES])
        table = np.zeros(model.ngeom, dtype=bool)
        table[geom_id(model, "table")] = True
        banned = np.isin(model.geom_bodyid, [body_id(model, n) for n in untouchable])
        support = np.outer(self.is_object, banned | table)
        self._support = support | support.T  # geom pair -> the object stands on (or in) the table or a banned body
        wall = np.isin(model.geom_bodyid, [body_id(model, n) for n in obstacles])
        touch = np.outer(arm, banned) | np.outer(arm | self.is_object, wall)
        strike = np.outer(arm, table)
        # geom pair -> 1: a touch that is a collision, 2: an arm link on the table (either order), 0: neither
        self._pair = (touch | touch.T).astype(np.int8) + 2 * (strike | strike.T).astype(np.int8)
        self._names = {b: model.body(b).name for b in range(model.nbody)}
        self.max_held_height = 0.0
        self.max_table_force_n = 0.0
        self.dropped: str | None = None
        self.collision: str | None = None
        self._grasp_point: np.ndarray | None = None  # (3,) the tcp in the object's frame at the lift

    def bottom_height(self, data: mujoco.MjData) -> float:
        """The height [m] of the object's bottom face's centre (by default its body origin's)."""
        return float(data.xpos[self.body][2])

    def drop_height(self, data: mujoco.MjData) -> float:
        """The height [m] compared with ``drop_floor`` to tell a drop (by default :meth:`bottom_height`)."""
        return self.bottom_height(data)

    def supported(self, data: mujoco.MjData) -> bool:
        """The object touches the table or an untouchable body in this step's contacts."""
        g = data.contact.geom  # (ncon, 2)
        return bool(data.ncon) and bool(self._support[g[:, 0], g[:, 1]].any())

    def __call__(self, data: mujoco.MjData) -> None:
        self.observe(data)

    def observe(self, data: mujoco.MjData) -> None:
        """One sample, as ``MjData`` holds it after ``mj_step``."""
        bottom = self.bottom_height(data)
        held = pads_touch(data, self.pads, self.is_object) == len(self.pads)
        tcp = data.site_xpos[self._tcp]
        rot = data.xmat[self.body].reshape(3, 3)
        if (self._grasp_point is not None and self.dropped is None and self.drop_height(data) > self.drop_floor
                and not self.supported(data)):
            drift = float(np.linalg.norm(data.xpos[self.body] + rot @ self._grasp_point - tcp))
            if drift > DROP_DRIFT_M:
                self.dropped = (f"the {self.noun} left the grip at t = {data.time:.2f} s with its bottom "
                                f"{100 * bottom:.1f} cm above the table (grasp point {100 * drift:.1f} cm from the tcp)")
        if held:
            self.max_held_height = max(self.max_held_height, bottom)
            if self._grasp_point is None and bottom >= LIFT_HEIGHT:
                self._grasp_point = rot.T @ (tcp - data.xpos[self.body])
        if data.ncon and self.collision is None:
            self._collisions(data)

    def _collisions(self, data: mujoco.MjData) -> None:
        g = data.contact.geom  # (ncon, 2)
        kind = self._pair[g[:, 0], g[:, 1]]  # (ncon,)
        f = np.zeros(6)
        for i in np.flatnonzero(kind):
            a, b = (self._names[int(self.model.geom_bodyid[k])] for k in g[i])
            if kind[i] == 1:
                self.collision = f"{a} touched {b} at t = {data.time:.2f} s"
                return
            mujoco.mj_contactForce(self.model, data, int(i), f)
            self.max_table_force_n = max(self.max_table_force_n, float(f[0]))
            if f[0] > TABLE_FORCE_N:
                self.collision = f"{a if b == 'world' else b} struck the table with {f[0]:.0f} N at t = {data.time:.2f} s"
                return


def carry_failure(monitor: CarryMonitor, released: bool, held: str) -> tuple[str, str] | None:
    """The first failure of carrying the object ``held`` (its name in the detail) that applies: ``missed
    grasp`` (its bottom never rose :data:`LIFT_HEIGHT` while held), ``dropped``, ``collision``, ``not
    released`` (a pad still touches it at the end); None when the carry went right."""
    if monitor.max_held_height < LIFT_HEIGHT:
        return "missed grasp", f"the {held}'s bottom rose {100 * monitor.max_held_height:.1f} cm while held"
    if monitor.dropped is not None:
        return "dropped", monitor.dropped
    if monitor.collision is not None:
        return "collision", monitor.collision
    if not released:
        return "not released", f"a pad still touches the {held} at the end"
    return None
