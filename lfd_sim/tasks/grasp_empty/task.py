"""Experiment II (thesis section 4.3): grasp the cup, empty its balls into the trash bin.

:data:`TASK` is the registered task (``lfd_sim.tasks.get("grasp-empty")``): the teacher hook, the
trials' conditions and their playback. The scene and its placements are in
:mod:`lfd_sim.tasks.grasp_empty.scene`, the score from the physical state in :mod:`lfd_sim.tasks.grasp_empty.score`;
their public names are imported here too, so ``lfd_sim.tasks.grasp_empty.task`` stays the one place to look.
"""

from __future__ import annotations

import copy
from typing import Any

import mujoco
import numpy as np

from lfd_sim.tasks.grasp_empty import scene as scene_module
from lfd_sim.tasks.grasp_empty import score as score_module
from lfd_sim.tasks.grasp_empty import teacher as teacher_module
from lfd_sim.tasks.grasp_empty import trial as trial_module
from lfd_sim.tasks.grasp_empty.scene import (  # noqa: F401
    BALL_COUNT,
    CUP_BOTTOM_HALF,
    CUP_REGION,
    FIXED_PLACEMENT,
    NOVELTY,
    TRASH_INNER_HALF,
    TRASH_REGION,
    TRASH_WALL_HEIGHT,
    Placement,
    Region,
    SceneIds,
    check_placement,
    condition_placement,
    place_objects,
    placement_condition,
    placement_of,
    sample_placement,
    trial_placements,
)
from lfd_sim.tasks.grasp_empty.score import (  # noqa: F401
    BIN_MASS_KG,
    BIN_SLIDE_LIMIT_M,
    BIN_TABLE_FRICTION,
    DROP_DRIFT_M,
    LIFT_HEIGHT,
    POUR_ROLL_START,
    SUCCESS_FRACTION,
    TABLE_FORCE_N,
    GraspMonitor,
    GraspScore,
    GraspScorer,
    balls_in_trash,
    score,
    score_record,
)
from lfd_sim.tasks.pushes import Perturber, push_events
from lfd_sim.tasks.tabletop.objects import (
    bin_inner_half,
    draw_objects,
    draw_shifts,
    shift_events,
)
from lfd_sim.tasks.tabletop.task import TabletopTask, TaskModules

# --- the registered task ---------------------------------------------------------------------------


class PourTask(TabletopTask):
    """A table-top task that pours into grasp-empty's bin (grasp-empty, two-cups): the trial scores the bin
    as the condition scaled it, and an environment episode's record carries the realised condition."""

    knobs = TabletopTask.knobs | {"cup_size_rel", "bin_yaw_max_deg", "bin_size_rel"}  # the held cup's size, the bin's

    def trial_options(self, condition: dict[str, Any]) -> dict[str, Any]:
        return {"inner_half": bin_inner_half(TRASH_INNER_HALF, condition)}  # the bin as the condition scaled it

    def episode_record(self, scored: dict[str, Any], log: Any, condition: dict[str, Any], demos: Any) -> dict[str, Any]:
        """The scorer's verdict (:func:`score` of the state at the end) and the realised condition, as :meth:`play`."""
        return {**scored, **self.realised(condition)}


class GraspEmptyTask(PourTask):
    """Grasp the cup, carry it over the bin, pour the balls, return (Experiment II).

    The trials share one set of demonstrations at four placements and are played at new placements
    drawn from the documented regions; scored from the physical state (:func:`score`).
    """

    name = "grasp-empty"
    scene = "cup_trash"
    objects = ("cup", "trash")
    default_methods = ("full", "joint-only", "task-only", "homoscedastic", "no-dtw", "nearest-demo")
    record_fields = ("balls_in_trash", "balls_total", "lifted", "max_lift_m", "max_tilt_before_pour_deg",
                     "max_bin_force_n", "max_table_force_n", "cup_xy", "trash_xy")
    regions = {"cup": CUP_REGION, "trash": TRASH_REGION}
    knobs = PourTask.knobs | {"cup_shift_m", "bin_shift_m"}
    episode_seconds = 25.0  # a demonstration lasts 13-18 s, then 1.5 s of settling
    modules = TaskModules(scene_module, score_module, trial_module, teacher_module)

    def scorer(self, model: mujoco.MjModel, condition: dict[str, Any], demos: Any = None) -> GraspScorer:
        return GraspScorer(model, condition_placement(condition), bin_inner_half(TRASH_INNER_HALF, condition))

    def describe(self, record: dict[str, Any]) -> str:
        return f" ({record['balls_in_trash']}/{record['balls_total']} balls)"

    def condition_at(self, objects_xy: dict[str, Any]) -> dict[str, Any]:
        return placement_condition(Placement(np.asarray(objects_xy["cup"], dtype=float),
                                             np.asarray(objects_xy["trash"], dtype=float)))

    def conditions(self, n: int, seed: int, demos: Any, level: Any = None) -> list[dict[str, Any]]:
        return self.varied([placement_condition(p) for p in trial_placements(n, seed, True, demos)], seed, level)

    def vary(self, condition: dict[str, Any], level: Any, rng: np.random.Generator) -> dict[str, Any]:
        """The arm's calibration and dynamics (:meth:`Task.vary`), then the perception error and the
        objects' yaw, sizes, mass and friction (:func:`lfd_sim.tasks.tabletop.objects.draw_objects`)."""

        out = super().vary(condition, level, rng)
        return {**out, **draw_objects(level, condition, rng)} if level is not None else out

    push_window_s = (0.5, 13.0)  # [s] approach, grasp, carry, pour or return: the shortest demonstration's motion

    def perturb(self, condition: dict[str, Any], level: Any, rng: np.random.Generator) -> dict[str, Any]:
        """The push on the wrist (:meth:`Task.perturb`), then the cup moved before the grasp and the bin
        during the carry (:func:`lfd_sim.tasks.tabletop.objects.draw_shifts`)."""

        out = super().perturb(condition, level, rng)
        return {**out, **draw_shifts(level, out, rng)} if level is not None else out

    def perturber(self, model: mujoco.MjModel, condition: dict[str, Any]) -> Any:
        """The push (:meth:`Task.perturber`), the cup's and the bin's moves
        (:class:`~lfd_sim.tasks.tabletop.objects.CupShift`, :class:`~lfd_sim.tasks.tabletop.objects.BinShift`)."""

        events = [*push_events(model, condition), *shift_events(model, condition)]
        return Perturber(events) if events else None

    def play_model(self, condition: dict[str, Any]) -> mujoco.MjModel:
        model = super().play_model(condition)
        if "bin_shift_m" in condition and model is self.model():  # the trial moves the bin in its own model
            model = copy.deepcopy(model)
        return model

    def failed(self, condition: dict[str, Any], failure: str, detail: str) -> dict[str, Any]:
        p = condition_placement(condition)
        s = GraspScore(False, 0, BALL_COUNT, False, failure, (float(p.cup_xy[0]), float(p.cup_xy[1])),
                       (float(p.trash_xy[0]), float(p.trash_xy[1])), 0.0, detail)
        return score_record(s)



TASK = GraspEmptyTask()
