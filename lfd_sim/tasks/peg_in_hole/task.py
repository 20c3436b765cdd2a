"""Peg in hole: grasp the peg, carry it to the block, push it into the hole, let go and withdraw.

:data:`TASK` is the registered task (``lfd_sim.tasks.get("peg-in-hole")``). The scene and its placements
are in :mod:`lfd_sim.tasks.peg_in_hole.scene`, the score from the physical state in :mod:`lfd_sim.tasks.peg_in_hole.score`,
the teacher in :mod:`lfd_sim.tasks.peg_in_hole.teacher`. Its objects are the peg and the block; a method that
learns the end effector relative to each object (the thesis's ``full``) gets the block's centre, the
hole's axis, as the second frame, as pick-and-place's coaster. The hole is round: the block's yaw
changes only its outline, which the fingers stay above, so a method is told positions only.
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

from lfd_sim.tasks.peg_in_hole import scene as scene_module
from lfd_sim.tasks.peg_in_hole import score as score_module
from lfd_sim.tasks.peg_in_hole import teacher as teacher_module
from lfd_sim.tasks.peg_in_hole import trial as trial_module
from lfd_sim.tasks.peg_in_hole.scene import (
    REGIONS,
    SCENE,
    Placement,
    placement_condition,
    trial_placements,
)
from lfd_sim.tasks.peg_in_hole.score import PegScore, PegScorer, score_record
from lfd_sim.tasks.tabletop.objects import draw_objects
from lfd_sim.tasks.tabletop.task import TabletopTask, TaskModules

HELD = "peg"  # the body the gripper holds: the level's size, mass and friction knobs act on it


class PegInHoleTask(TabletopTask):
    """Grasp the peg from its placement, insert it into the hole of the block at another (placed and
    turned), release, retreat. The trials share one set of demonstrations and are played at new
    placements drawn from the regions; scored from the physical state (:func:`lfd_sim.tasks.peg_in_hole.score.score`)."""

    name = "peg-in-hole"
    scene = SCENE
    objects = ("peg", "block")
    default_methods = ("full", "joint-only", "task-only", "nearest-demo", "gmr")
    record_fields = ("lifted", "max_lift_m", "released", "depth_m", "offset_m", "tilt_deg", "max_table_force_n",
                     "peg_xy", "block_xy", "block_yaw_rad")
    regions = REGIONS
    episode_seconds = 25.0  # a demonstration lasts 14-18 s, then 1.5 s of settling (as pick-place)
    object_options = {"held": HELD}
    modules = TaskModules(scene_module, score_module, trial_module, teacher_module)

    # --- the scene and trials --------------------------------------------------------------------
    def scorer(self, model: mujoco.MjModel, condition: dict[str, Any], demos: Any = None) -> PegScorer:
        p = self.placement(condition)
        return PegScorer(model, p.peg_xy, p.block_xy, p.block_yaw)

    def condition_at(self, objects_xy: dict[str, Any]) -> dict[str, Any]:
        """``objects_xy``: each object's (2,) place [m]; the block's may be (x, y, yaw) (3,) [m, m, rad]
        (a (2,) gets yaw 0, the middle of its range)."""
        b = np.asarray(objects_xy["block"], dtype=float)
        return placement_condition(Placement(np.asarray(objects_xy["peg"], dtype=float), b[:2],
                                             float(b[2]) if b.size == 3 else 0.0))

    def describe(self, record: dict[str, Any]) -> str:
        if record.get("depth_m") is None:
            return ""
        return f" ({100 * record['depth_m']:.1f} cm deep, {1e3 * record['offset_m']:.0f} mm off the axis)"

    def conditions(self, n: int, seed: int, demos: Any, level: Any = None) -> list[dict[str, Any]]:
        return self.varied([placement_condition(p) for p in trial_placements(n, seed, demos)], seed, level)

    def vary(self, condition: dict[str, Any], level: Any, rng: np.random.Generator) -> dict[str, Any]:
        """The arm's calibration and dynamics (:meth:`Task.vary`), then the perception error of each object,
        the peg's mass and the pads' friction (:func:`lfd_sim.tasks.tabletop.objects.draw_objects`). The
        peg's diameter is not scaled: a peg is made to its hole's fit, and the level's 5-10% of a cup's
        size would be 1.5-3 mm of a 2 mm clearance. There is no bin to turn or scale; the block's yaw
        is drawn with its place at every level."""

        out = super().vary(condition, level, rng)
        if level is None:
            return out
        return {**out, **draw_objects(level, condition, rng, self.objects, bin_name=None, held=HELD, scale_size=False)}

    def failed(self, condition: dict[str, Any], failure: str, detail: str) -> dict[str, Any]:
        p = self.placement(condition)
        s = PegScore(False, failure, detail, False, 0.0, None, None, None, None, 0.0,
                     (float(p.peg_xy[0]), float(p.peg_xy[1])), (float(p.block_xy[0]), float(p.block_xy[1])),
                     float(p.block_yaw))
        return score_record(s)


TASK = PegInHoleTask()
