"""Two cups: empty cup a into the bin and set it down, then the same with cup b.

:data:`TASK` is the registered task (``lfd_sim.tasks.get("two-cups")``): a sequence of sub-goals over
one long demonstration, with three object frames (``cup_a``, ``cup_b``, ``trash``) whose relevance
switches twice: cup a, then the bin, then cup a again to set it down, then cup b, the bin and cup b.
The scene and its placements are in :mod:`lfd_sim.tasks.two_cups.scene`, the score from the physical
state in :mod:`lfd_sim.tasks.two_cups.score`, the teacher in :mod:`lfd_sim.tasks.two_cups.teacher`. Each cup, the
bin, the levels' object knobs and the teacher's profiles are grasp-empty's.
"""

from __future__ import annotations

import copy
from typing import Any

import mujoco
import numpy as np

from lfd_sim.tasks.base import TrialResult
from lfd_sim.tasks.grasp_empty.scene import BALL_COUNT, TRASH_INNER_HALF
from lfd_sim.tasks.two_cups.scene import (CUPS, FIXED_PLACEMENT, REGIONS, SCENE, Placement, check_placement,
                                          condition_placement, placement_condition, placement_of, prepare_scene,
                                          trial_placements)
from lfd_sim.tasks.tabletop.task import TabletopTask
from lfd_sim.tasks.two_cups.score import RECORD_FIELDS, CupsScore, CupsScorer, score_record


class TwoCupsTask(TabletopTask):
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
    teacher_module = "lfd_sim.tasks.two_cups.teacher"
    to_placement = staticmethod(condition_placement)
    to_condition = staticmethod(placement_condition)
    check_placement = staticmethod(check_placement)
    prepare_scene = staticmethod(prepare_scene)
    fixed_placement = FIXED_PLACEMENT

    # --- the scene and trials --------------------------------------------------------------------
    def scorer(self, model: mujoco.MjModel, condition: dict[str, Any], demos: Any = None) -> CupsScorer:
        from lfd_sim.tasks.tabletop.objects import bin_inner_half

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
        from lfd_sim.tasks.tabletop.objects import draw_objects

        out = super().vary(condition, level, rng)
        return {**out, **draw_objects(level, condition, rng, self.objects, cups=CUPS)} if level is not None else out

    def play_model(self, condition: dict[str, Any]) -> mujoco.MjModel:
        from lfd_sim.tasks.tabletop.objects import OBJECT_KEYS, apply_objects

        model = super().play_model(condition)
        if any(k in condition for k in OBJECT_KEYS):
            model = copy.deepcopy(model) if model is self.model() else model
            apply_objects(model, condition, cups=CUPS)
        return model

    def demonstrated_conditions(self, demos: Any) -> list[dict[str, Any]]:
        return [placement_condition(placement_of(d)) for d in demos.demos]

    def objects_for(self, condition: dict[str, Any]) -> dict[str, np.ndarray]:
        """Where the method is told the objects stand: the perceived positions where the condition has a
        perception error, else the true ones; on the table (z = 0)."""
        return {name: np.append(np.asarray(condition.get(f"perceived_{name}_xy", condition[f"{name}_xy"]), dtype=float), 0.0)
                for name in self.objects}

    def perception_offsets(self, condition: dict[str, Any]) -> dict[str, np.ndarray]:
        """Each object's perceived minus true position (3,) [m], where the condition perceives it."""
        told = self.objects_for(condition)
        return {name: told[name] - np.append(np.asarray(condition[f"{name}_xy"], dtype=float), 0.0)
                for name in self.objects if f"perceived_{name}_xy" in condition}

    def play(self, plan: Any, condition: dict[str, Any], demos: Any, on_sample: Any = None,
             on_step: Any = None) -> TrialResult:
        """Place the objects, play the plan through the servos, settle, score (the physics' verdict; the
        method's account of its plan beside it, :func:`lfd_sim.sim.plan.plan_fields`)."""
        from lfd_sim.sim.plan import plan_fields, servo_trajectory
        from lfd_sim.tasks.tabletop.objects import bin_inner_half
        from lfd_sim.tasks.pushes import with_perturber
        from lfd_sim.tasks.two_cups.teacher import run_trial

        traj = servo_trajectory(plan)
        model = self.play_model(condition)
        perturber = self.perturber(model, condition)
        trial = run_trial(model, condition_placement(condition), traj, plan.joints[0],
                          gripper_start=float(traj.gripper[0]), on_sample=on_sample,
                          on_step=with_perturber(on_step, model, perturber),
                          inner_half=bin_inner_half(TRASH_INNER_HALF, condition))
        report = perturber.report() if perturber is not None else {}
        return TrialResult({**score_record(trial.score), **plan_fields(plan), **_realised(condition), **report},
                           trial.log)

    def episode_record(self, scored: dict[str, Any], log: Any, condition: dict[str, Any], demos: Any) -> dict[str, Any]:
        """The scorer's verdict at the end and the realised condition, as :meth:`play`."""
        return {**scored, **_realised(condition)}

    def failed(self, condition: dict[str, Any], failure: str, detail: str) -> dict[str, Any]:
        from lfd_sim.tasks.grasp_empty.score import GraspScore

        p = condition_placement(condition)
        trash = (float(p.trash_xy[0]), float(p.trash_xy[1]))
        cups = {name: GraspScore(False, 0, BALL_COUNT, False, failure, tuple(float(v) for v in p.cup(name).cup_xy),
                                 trash, 0.0, detail) for name in CUPS}
        return score_record(CupsScore(False, failure, detail, None, cups, {n: None for n in CUPS}, trash))


def _realised(condition: dict[str, Any]) -> dict[str, Any]:
    """A record's ``realised``: the condition's values beyond the placement ({} at nominal)."""
    realised = {k: v for k, v in condition.items() if k not in (f"{n}_xy" for n in REGIONS)}
    return {"realised": realised} if realised else {}


TASK = TwoCupsTask()
