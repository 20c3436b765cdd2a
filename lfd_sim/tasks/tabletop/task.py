"""What the table-top tasks taught by grasp-empty's operators share.

Grasp-and-empty, pick-and-place (with or without the wall), peg-in-hole and two-cups start from the same
posture with the fingers open, are demonstrated by the same operators (:mod:`lfd_sim.teach.profiles`)
and count their teachers alike, and keep a trial's placement of their objects in the condition. A task
of this kind says where its placement functions and its teacher are (the class attributes of
:class:`TabletopTask`) and :class:`TabletopTask` does the rest of the scene and teacher part of
:class:`~lfd_sim.tasks.base.Task`.
"""

from __future__ import annotations

import copy
from types import ModuleType
from typing import Any, Callable, NamedTuple

import mujoco
import numpy as np

from lfd_sim.sim.plan import plan_fields, servo_trajectory
from lfd_sim.tasks.base import Task, TrialResult
from lfd_sim.tasks.conditions import OBJECT_KNOBS, ROBOT_KNOBS
from lfd_sim.tasks.pushes import with_perturber
from lfd_sim.tasks.tabletop.objects import apply_objects, object_keys
from lfd_sim.teach.operator import OPEN_GAP, start_posture


class TaskModules(NamedTuple):
    """A table-top task's own modules, by the names :class:`TabletopTask` reads from them."""

    scene: ModuleType  # condition_placement, placement_condition, check_placement, prepare_scene, FIXED_PLACEMENT
    score: ModuleType  # score_record
    trial: ModuleType  # run_trial
    teacher: ModuleType  # demonstrations(n, seed=, progress=, placements=, **teacher)


class TabletopTask(Task):
    """A :class:`~lfd_sim.tasks.base.Task` on the table, taught by grasp-empty's operators.

    Subclasses set, besides :class:`~lfd_sim.tasks.base.Task`'s attributes, ``modules``: the task's
    :class:`TaskModules`, from which come the placement of a condition and back, its check, the scene's
    preparation before a trial, the fixed placement, the trial and its record, and the teacher.
    """

    modules: TaskModules
    knobs = ROBOT_KNOBS | OBJECT_KNOBS | {"teacher"}  # and each task's own: the held object's size, the bin's
    object_options: dict[str, Any] = {}  # the task's keyword arguments of apply_objects (held=, cups=)

    def to_placement(self, condition: dict[str, Any]) -> Any:
        """A condition's placement of the objects (the scene's ``condition_placement``)."""
        return self.modules.scene.condition_placement(condition)

    def to_condition(self, placement: Any) -> dict[str, Any]:
        """A placement as a condition (the scene's ``placement_condition``)."""
        return self.modules.scene.placement_condition(placement)

    def check_placement(self, placement: Any, allow_outside: bool = False) -> None:
        self.modules.scene.check_placement(placement, allow_outside)

    def prepare_scene(self, model: mujoco.MjModel, data: mujoco.MjData, placement: Any) -> None:
        self.modules.scene.prepare_scene(model, data, placement)

    @property
    def fixed_placement(self) -> Any:
        return self.modules.scene.FIXED_PLACEMENT

    def run_trial(self, *args: Any, **kwargs: Any) -> Any:
        return self.modules.trial.run_trial(*args, **kwargs)

    def score_record(self, score: Any) -> dict[str, Any]:
        return self.modules.score.score_record(score)

    def placement(self, condition: dict[str, Any]) -> Any:
        """The objects' true places in ``condition``."""
        return self.to_placement(condition)

    def start(self, condition: dict[str, Any]) -> tuple[np.ndarray, float]:
        """The teacher's nominal start posture (0.53 m out, 0.25 m up), fingers open."""

        return start_posture(self.kinematics(), None)[0], OPEN_GAP

    def prepare(self, model: mujoco.MjModel, data: mujoco.MjData, condition: dict[str, Any]) -> None:
        self.prepare_scene(model, data, self.placement(condition))

    def teacher_kwargs(self) -> dict[str, Any]:
        """Keyword arguments the task adds to its teacher's ``demonstrations`` ({} by default)."""
        return {}

    def demonstrations(self, n: int, seed: int = 0, progress: Callable[[int, int], None] | None = None,
                       conditions: list[dict[str, Any]] | None = None, **teacher: Any) -> Any:
        """``conditions``: where each demonstration places the objects (None: drawn from the regions)."""
        record = self.modules.teacher.demonstrations
        placements = None if conditions is None else [self.placement(c) for c in conditions]
        return record(n, seed=seed, progress=progress, placements=placements, **self.teacher_kwargs(), **teacher)

    def teacher_options(self, level: Any) -> dict[str, Any]:
        teacher = getattr(level, "teacher", "proficient")
        return {} if teacher == "proficient" else {"profile": teacher}

    def teacher_summary(self, demos: Any) -> str:
        ok = sum(bool(d.outcome.get("success")) for d in demos.demos)
        t = demos.teacher
        if t:  # a profiled teacher keeps its failures out of the set and counts them
            return (f"teacher {t['profile']}: {len(demos.demos)} kept of {t['attempts']} tries "
                    f"({len(t['discarded'])} discarded, success {100 * t['teacher_success_rate']:.0f}%)")
        return f"teacher success {ok}/{len(demos.demos)}"

    def fixed_condition(self) -> dict[str, Any]:
        return self.to_condition(self.fixed_placement)

    def play_model(self, condition: dict[str, Any]) -> mujoco.MjModel:
        """The robot's model of :meth:`Task.play_model`, with the condition's objects written in (their
        size, mass, friction: :func:`~lfd_sim.tasks.tabletop.objects.apply_objects`) on a copy."""
        model = super().play_model(condition)
        if any(k in condition for k in object_keys(self.object_options.get("held", "cup"))):
            model = copy.deepcopy(model) if model is self.model() else model
            apply_objects(model, condition, **self.object_options)
        return model

    def demonstrated_conditions(self, demos: Any) -> list[dict[str, Any]]:
        return [self.to_condition(self.modules.scene.placement_of(d)) for d in demos.demos]

    def objects_for(self, condition: dict[str, Any]) -> dict[str, np.ndarray]:
        """Where the method is told the objects stand: the perceived positions where the condition has a
        perception error, else the true ones; on the table (z = 0)."""
        return {name: np.append(np.asarray(condition.get(f"perceived_{name}_xy", condition[f"{name}_xy"]), dtype=float), 0.0)
                for name in self.objects}

    def trial_options(self, condition: dict[str, Any]) -> dict[str, Any]:
        """Keyword arguments :meth:`play` adds to the task's ``run_trial`` ({} by default)."""
        return {}

    def record(self, score: Any, condition: dict[str, Any]) -> dict[str, Any]:
        """A trial's record of its score (the task's ``score_record``)."""
        return self.score_record(score)

    def realised(self, condition: dict[str, Any]) -> dict[str, Any]:
        """A record's ``realised``: the condition's values beyond the placement ({} at nominal)."""
        placed = self.to_condition(self.placement(condition))
        realised = {k: v for k, v in condition.items() if k not in placed}
        return {"realised": realised} if realised else {}

    def play(self, plan: Any, condition: dict[str, Any], demos: Any, on_sample: Any = None,
             on_step: Any = None) -> TrialResult:
        """Place the objects, play the plan through the servos with the condition's perturbations (the
        push on the wrist, :meth:`Task.perturber`, as the environment applies it to a controller, and the
        task's own), settle, score: the physics' verdict, with the method's account of its plan beside it
        (:func:`lfd_sim.sim.plan.plan_fields`)."""
        traj = servo_trajectory(plan)
        model = self.play_model(condition)
        perturber = self.perturber(model, condition)
        trial = self.run_trial(model, self.placement(condition), traj, plan.joints[0],
                               gripper_start=float(traj.gripper[0]), on_sample=on_sample,
                               on_step=with_perturber(on_step, model, perturber), **self.trial_options(condition))
        report = perturber.report() if perturber is not None else {}
        return TrialResult({**self.record(trial.score, condition), **plan_fields(plan), **self.realised(condition),
                            **report}, trial.log)

    def check_condition(self, condition: dict[str, Any], allow_outside: bool = False) -> None:
        self.check_placement(self.placement(condition), allow_outside)
