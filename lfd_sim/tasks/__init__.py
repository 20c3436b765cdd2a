"""The task registry, as dm_control's suite: ``names()``, ``get(name)``.

Each entry is ``"module:attribute"`` of a :class:`~lfd_sim.tasks.base.Task` instance, imported on
first use (so listing the tasks loads no physics). Adding a task is one module and one line here.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

from lfd_sim.core.errors import InputError

if TYPE_CHECKING:
    from lfd_sim.tasks.base import Task

REGISTRY: dict[str, str] = {
    "figure-eight": "lfd_sim.tasks.figure_eight.task:TASK",
    "grasp-empty": "lfd_sim.tasks.grasp_empty.task:TASK",
    "lasa-writing": "lfd_sim.tasks.lasa_writing.task:TASK",
    "peg-in-hole": "lfd_sim.tasks.peg_in_hole.task:TASK",
    "pick-place": "lfd_sim.tasks.pick_place.task:TASK",
    "pick-place-wall": "lfd_sim.tasks.pick_place.task:WALL_TASK",
    "two-cups": "lfd_sim.tasks.two_cups.task:TASK",
}

DEFAULT = "grasp-empty"  # what the harness evaluates when no task is named


def names() -> tuple[str, ...]:
    """The registered task names, sorted."""
    return tuple(sorted(REGISTRY))


def get(name: "str | Task") -> "Task":
    """The task registered as ``name`` (a task object is returned as it is)."""
    if not isinstance(name, str) and callable(getattr(name, "conditions", None)):
        return name  # a Task object (its class not imported here: the registry sits below every task)
    if name not in REGISTRY:
        raise InputError(f"task {name!r}: expected one of {list(names())}")
    module, attr = REGISTRY[name].split(":")
    return getattr(importlib.import_module(module), attr)


def acting_on(knob: str) -> tuple[str, ...]:
    """The registered tasks that the :class:`~lfd_sim.tasks.conditions.Level` knob ``knob`` acts on
    (those whose :attr:`~lfd_sim.tasks.base.Task.knobs` name it), sorted."""
    from lfd_sim.tasks.conditions import KNOB

    if knob not in KNOB:
        raise InputError(f"knob {knob!r}: expected one of {list(KNOB)}")
    return tuple(name for name in names() if knob in get(name).knobs)
