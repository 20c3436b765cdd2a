"""Two cups: empty cup a into the bin and set it down, then the same with cup b.

:data:`TASK` is the registered task (``lfd_sim.tasks.get("two-cups")``): a sequence of sub-goals over
one long demonstration, with three object frames (``cup_a``, ``cup_b``, ``trash``) whose relevance
switches twice: cup a, then the bin, then cup a again to set it down, then cup b, the bin and cup b.
The scene and its placements are in :mod:`lfd_sim.tasks.two_cups.scene`, the score from the physical
state in :mod:`lfd_sim.tasks.two_cups.score`, the teacher in :mod:`lfd_sim.tasks.two_cups.teacher`. Each cup, the
bin, the levels' object knobs and the teacher's profiles are grasp-empty's.
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

from lfd_sim.tasks.grasp_empty.scene import BALL_COUNT, TRASH_INNER_HALF
from lfd_sim.tasks.grasp_empty.score import GraspScore
from lfd_sim.tasks.grasp_empty.task import PourTask
from lfd_sim.tasks.tabletop.objects import bin_inner_half, draw_objects
from lfd_sim.tasks.tabletop.task import TaskModules
from lfd_sim.tasks.two_cups import scene as scene_module
from lfd_sim.tasks.two_cups import score as score_module
from lfd_sim.tasks.two_cups import teacher as teacher_module
from lfd_sim.tasks.two_cups import trial as trial_module
from lfd_sim.tasks.two_cups.scene import (
    CUPS,
    REGIONS,
    SCENE,
    Placement,
    condition_placement,
    placement_condition,
    trial_placements,
)
from lfd_sim.tasks.two_cups.score import (
    RECORD_FIELDS,
    CupsScore,
    CupsScorer,
    score_record,
)


class TwoCupsTask(PourTask):
    """Empty both cups into the bin, each set back down upright; played at new placements drawn from
    the regions, scored from the physical state (:func:`lfd_sim.tasks.two_cups.score.score`)."""

    name = "two-cups"
    scene = SCENE
    objects = ("cup_a", "cup_b", "trash")
    default_methods = ("full", "task-only", "gmr", "joint-only")
    record_fields = RECORD_FIELDS
    regions = REGIONS
    episode_seconds = 50.0  # a demonstration lasts 38-46 s, then 1.5 s of settling
    push_window_s = (0.5, 36.0)  # [s] the shortest demonstration's motion, both cups
    object_options = {"cups": CUPS}
    modules = TaskModules(scene_module, score_module, trial_module, teacher_module)

    # --- the scene and trials --------------------------------------------------------------------
    def scorer(self, model: mujoco.MjModel, condition: dict[str, Any], demos: Any = None) -> CupsScorer:
        return CupsScorer(model, condition_placement(condition), bin_inner_half(TRASH_INNER_HALF, condition))

    def condition_at(self, objects_xy: dict[str, Any]) -> dict[str, Any]:
        return placement_condition(Placement(*(np.asarray(objects_xy[name], dtype=float) for name in REGIONS)))

    def describe(self, record: dict[str, Any]) -> str:
        return "".join(f" {name[-1]} {record[f'{name}_balls_in_trash']}/{BALL_COUNT}" for name in CUPS)

    def conditions(self, n: int, seed: int, demos: Any, level: Any = None) -> list[dict[str, Any]]:
        return self.varied([placement_condition(p) for p in trial_placements(n, seed, demos)], seed, level)

    def vary(self, condition: dict[str, Any], level: Any, rng: np.random.Generator) -> dict[str, Any]:
        """The arm's calibration and dynamics (:meth:`Task.vary`), then grasp-empty's object knobs
        (:func:`lfd_sim.tasks.tabletop.objects.draw_objects`): the perception error of each cup and of the
        bin, the bin's yaw (clear of both cups) and size, and one size, mass and friction for both cups
        (a set of the same cups). The levels' moves of a cup and of the bin during a trial are
        grasp-empty's alone; here a level pushes the wrist only (:meth:`Task.perturb`)."""

        out = super().vary(condition, level, rng)
        return {**out, **draw_objects(level, condition, rng, self.objects, cups=CUPS)} if level is not None else out

    def failed(self, condition: dict[str, Any], failure: str, detail: str) -> dict[str, Any]:
        p = condition_placement(condition)
        trash = (float(p.trash_xy[0]), float(p.trash_xy[1]))
        cups = {name: GraspScore(False, 0, BALL_COUNT, False, failure, tuple(float(v) for v in p.cup(name).cup_xy),
                                 trash, 0.0, detail) for name in CUPS}
        return score_record(CupsScore(False, failure, detail, None, cups, {n: None for n in CUPS}, trash))



TASK = TwoCupsTask()
