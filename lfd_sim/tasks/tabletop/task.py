"""What the table-top tasks taught by grasp-empty's operators share.

Grasp-and-empty, pick-and-place (with or without the wall), peg-in-hole and two-cups start from the same
posture with the fingers open, are demonstrated by the same operators (:mod:`lfd_sim.teach.profiles`)
and count their teachers alike, and keep a trial's placement of their objects in the condition. A task
of this kind says where its placement functions and its teacher are (the class attributes of
:class:`TabletopTask`) and :class:`TabletopTask` does the rest of the scene and teacher part of
:class:`~lfd_sim.tasks.base.Task`.
"""

from __future__ import annotations

import importlib
from typing import Any, Callable

import mujoco
import numpy as np

from lfd_sim.tasks.base import Task


class TabletopTask(Task):
    """A :class:`~lfd_sim.tasks.base.Task` on the table, taught by grasp-empty's operators.

    Subclasses set, besides :class:`~lfd_sim.tasks.base.Task`'s attributes:

    * ``teacher_module``: the module whose ``demonstrations(n, seed=, progress=, placements=, **teacher)``
      records the task's demonstrations;
    * ``to_placement`` / ``to_condition``: a condition's placement of the objects and back
      (``staticmethod`` of the scene module's functions);
    * ``check_placement(placement, allow_outside)`` and ``prepare_scene(model, data, placement)``: the
      scene module's;
    * ``fixed_placement``: the placement of :meth:`fixed_condition`.
    """

    teacher_module: str
    to_placement: Callable[[dict[str, Any]], Any]
    to_condition: Callable[[Any], dict[str, Any]]
    check_placement: Callable[..., None]
    prepare_scene: Callable[[mujoco.MjModel, mujoco.MjData, Any], None]
    fixed_placement: Any

    def placement(self, condition: dict[str, Any]) -> Any:
        """The objects' true places in ``condition``."""
        return self.to_placement(condition)

    def start(self, condition: dict[str, Any]) -> tuple[np.ndarray, float]:
        """The teacher's nominal start posture (0.53 m out, 0.25 m up), fingers open."""
        from lfd_sim.tasks.grasp_empty.teacher import OPEN_GAP, start_posture

        return start_posture(self.kinematics(), None)[0], OPEN_GAP

    def prepare(self, model: mujoco.MjModel, data: mujoco.MjData, condition: dict[str, Any]) -> None:
        self.prepare_scene(model, data, self.placement(condition))

    def teacher_kwargs(self) -> dict[str, Any]:
        """Keyword arguments the task adds to its teacher's ``demonstrations`` ({} by default)."""
        return {}

    def demonstrations(self, n: int, seed: int = 0, progress: Callable[[int, int], None] | None = None,
                       conditions: list[dict[str, Any]] | None = None, **teacher: Any) -> Any:
        """``conditions``: where each demonstration places the objects (None: drawn from the regions)."""
        record = importlib.import_module(self.teacher_module).demonstrations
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

    def check_condition(self, condition: dict[str, Any], allow_outside: bool = False) -> None:
        self.check_placement(self.placement(condition), allow_outside)
