"""Pick and place: grasp the cup, set it down upright on the coaster, let go and withdraw.

:data:`TASK` is the registered task (``lfd_sim.tasks.get("pick-place")``). The scene and its placements
are in :mod:`lfd_sim.tasks.pick_place.scene`, the score from the physical state in
:mod:`lfd_sim.tasks.pick_place.score`, the teacher in :mod:`lfd_sim.tasks.pick_place.teacher`. Its objects are
the cup and the coaster; a method that learns the end effector relative to each object (the thesis's
``full``) gets the coaster as the second frame, as grasp-empty's bin. :data:`WALL_TASK`
(``pick-place-wall``) is the same with a wall between the two, whose top centre is a third frame.
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

from lfd_sim.tasks.pick_place import scene as scene_module
from lfd_sim.tasks.pick_place import score as score_module
from lfd_sim.tasks.pick_place import teacher as teacher_module
from lfd_sim.tasks.pick_place import trial as trial_module
from lfd_sim.tasks.pick_place.scene import (
    FIXED_PLACEMENT,
    REGIONS,
    SCENE,
    WALL_HALF_LENGTH,
    WALL_HEIGHT,
    WALL_REGIONS,
    WALL_SCENE,
    Placement,
    placement_condition,
    trial_placements,
)
from lfd_sim.tasks.pick_place.score import PlaceScore, PlaceScorer, score_record
from lfd_sim.tasks.tabletop.objects import draw_objects
from lfd_sim.tasks.tabletop.task import TabletopTask, TaskModules


class PickPlaceTask(TabletopTask):
    """Grasp the cup from its placement, put it down upright on the coaster at another, release, retreat.

    The trials share one set of demonstrations and are played at new placements drawn from the regions;
    scored from the physical state (:func:`lfd_sim.tasks.pick_place.score.score`).
    """

    name = "pick-place"
    scene = SCENE
    objects = ("cup", "coaster")
    default_methods = ("full", "joint-only", "task-only", "nearest-demo", "gmr")
    record_fields = ("lifted", "max_lift_m", "released", "tilt_deg", "offset_m", "max_table_force_n",
                     "cup_xy", "coaster_xy")
    regions = REGIONS
    knobs = TabletopTask.knobs | {"cup_size_rel"}
    episode_seconds = 25.0  # a demonstration lasts 13-18 s, then 1.5 s of settling (as grasp-empty)
    obstacles: tuple[str, ...] = ()  # bodies neither the arm nor the cup may touch
    wall = False  # a wall between the cup and the coaster
    push_window_s = (0.5, 13.0)  # [s] grasp-empty's: the approach, grasp, carry and set-down of the shortest demonstration
    modules = TaskModules(scene_module, score_module, trial_module, teacher_module)

    # --- the scene and trials --------------------------------------------------------------------
    def scorer(self, model: mujoco.MjModel, condition: dict[str, Any], demos: Any = None) -> PlaceScorer:
        p = self.placement(condition)
        return PlaceScorer(model, p.cup_xy, p.coaster_xy, self.obstacles)

    def teacher_kwargs(self) -> dict[str, Any]:
        return {"wall": self.wall}

    def condition_at(self, objects_xy: dict[str, Any]) -> dict[str, Any]:
        """``objects_xy``: each object's (2,) place [m]; the wall's may be its top centre (3,) (a (2,) gets
        the middle of its heights)."""
        wall = None
        if self.wall:
            w = np.asarray(objects_xy["wall"], dtype=float)
            wall = w if w.size == 3 else np.append(w, 0.5 * sum(WALL_HEIGHT))
        return placement_condition(Placement(np.asarray(objects_xy["cup"], dtype=float),
                                             np.asarray(objects_xy["coaster"], dtype=float), wall))

    def describe(self, record: dict[str, Any]) -> str:
        if record.get("offset_m") is None:
            return ""
        return f" ({100 * record['offset_m']:.1f} cm off, {record['tilt_deg']:.0f} deg)"

    def conditions(self, n: int, seed: int, demos: Any, level: Any = None) -> list[dict[str, Any]]:
        return self.varied([placement_condition(p) for p in trial_placements(n, seed, demos, self.wall)], seed, level)

    def vary(self, condition: dict[str, Any], level: Any, rng: np.random.Generator) -> dict[str, Any]:
        """The arm's calibration and dynamics (:meth:`Task.vary`), then the perception error of each object
        and the cup's size, mass and friction (:func:`lfd_sim.tasks.tabletop.objects.draw_objects`; there is
        no bin to turn or scale)."""

        out = super().vary(condition, level, rng)
        return {**out, **draw_objects(level, condition, rng, self.objects, bin_name=None)} if level is not None else out

    def objects_for(self, condition: dict[str, Any]) -> dict[str, np.ndarray]:
        """Where the method is told the objects stand: the perceived positions where the condition has a
        perception error, else the true ones; on the table (z = 0), the wall at its top (its height)."""
        return {name: np.append(np.asarray(condition.get(f"perceived_{name}_xy", condition[f"{name}_xy"]), dtype=float),
                                float(condition["wall_height_m"]) if name == "wall" else 0.0) for name in self.objects}

    def trial_options(self, condition: dict[str, Any]) -> dict[str, Any]:
        return {"obstacles": self.obstacles}

    def record(self, s: PlaceScore, condition: dict[str, Any]) -> dict[str, Any]:
        """A record's task fields: the score's, and the wall's place and height where there is one."""
        placed = placement_condition(self.placement(condition))
        return {**score_record(s), **{k: v for k, v in placed.items() if k.startswith("wall")}}

    def failed(self, condition: dict[str, Any], failure: str, detail: str) -> dict[str, Any]:
        p = self.placement(condition)
        s = PlaceScore(False, failure, detail, False, 0.0, None, None, None, 0.0,
                       (float(p.cup_xy[0]), float(p.cup_xy[1])), (float(p.coaster_xy[0]), float(p.coaster_xy[1])))
        return self.record(s, condition)


class PickPlaceWallTask(PickPlaceTask):
    """Pick and place over a wall whose place and height vary: touching it with the arm or the cup is a
    ``collision``. The wall's top centre is the third object a policy is told about."""

    name = "pick-place-wall"
    scene = WALL_SCENE
    objects = ("cup", "coaster", "wall")
    record_fields = PickPlaceTask.record_fields + ("wall_xy", "wall_height_m")
    regions = WALL_REGIONS
    obstacles = ("wall",)
    wall = True
    # its frame is its top centre, and it stands 16 cm long across the carry: a demonstration crosses it
    # wherever the path from the cup to the coaster does, up to a half length from that centre
    object_extent_m = {"wall": WALL_HALF_LENGTH}

    def fixed_condition(self) -> dict[str, Any]:
        return placement_condition(FIXED_PLACEMENT._replace(wall=np.array([0.53, 0.0, 0.5 * sum(WALL_HEIGHT)])))


TASK = PickPlaceTask()
WALL_TASK = PickPlaceWallTask()
