"""Perturbations during a trial: the world disturbed while a method's plan or controller runs.

A level's perturbation knobs (:class:`~lfd_sim.tasks.conditions.Level`: ``push_force_n``,
``push_duration_s``, ``cup_shift_m``, ``bin_shift_m``) are realised per trial into its JSON condition
by :meth:`lfd_sim.tasks.base.Task.perturb`, from the trial's own generator and after every other draw
of the level, so a level without them draws exactly what it drew before they existed. While the trial
runs a :class:`Perturber` is called before every physics step, by the plan's playback
(:func:`lfd_sim.sim.playback.play`'s ``on_step``) and by an environment episode
(:class:`lfd_sim.envs.control.StepHookPhysics`) alike, so a plan and a controller meet the same
perturbation at the same physics step. It reports what it did (:meth:`Perturber.report`), which goes
into the trial's record beside the drawn values.

The push is the arm's and every task's: a horizontal force on the wrist body (:data:`WRIST_BODY`)
through MuJoCo's ``xfrc_applied`` (applied at the body's centre of mass), the servos resisting it as
physics. The objects' perturbations are grasp-and-empty's (:mod:`lfd_sim.tasks.tabletop.objects`).
"""

from __future__ import annotations

from typing import Any, Callable, Protocol

import mujoco
import numpy as np

from lfd_sim.sim.model import body_id

WRIST_BODY = "link5"  # the wrist-roll link, which carries the fingers (katana.xml)
PUSH_KEYS = ("push_at_s", "push_force_n", "push_duration_s")


class Event(Protocol):
    """One perturbation: called before every physics step; ``report()`` says what it did (JSON-ready)."""

    name: str

    def __call__(self, model: mujoco.MjModel, data: mujoco.MjData) -> None: ...

    def report(self) -> dict[str, Any]: ...


def draw_push(level: Any, window: tuple[float, float], rng: np.random.Generator) -> dict[str, Any]:
    """A push's realised values (JSON-ready; {} when the level pushes nothing): its start drawn
    uniformly from ``window`` [s], its horizontal direction uniformly; its size and duration the level's."""
    if level.push_force_n <= 0:
        return {}
    at = float(rng.uniform(*window))
    azimuth = float(rng.uniform(-np.pi, np.pi))
    force = level.push_force_n * np.array([np.cos(azimuth), np.sin(azimuth), 0.0])
    return {"push_at_s": at, "push_force_n": [float(v) for v in force], "push_duration_s": float(level.push_duration_s)}


class Push:
    """The condition's push: ``xfrc_applied`` of the wrist body holds the force (3,) [N] during every
    physics step that starts in [at, at + duration) of the trial's clock, and is zero otherwise."""

    name = "push"

    def __init__(self, model: mujoco.MjModel, condition: dict[str, Any]) -> None:
        self.body = body_id(model, WRIST_BODY)
        self.at = float(condition["push_at_s"])
        self.until = self.at + float(condition["push_duration_s"])
        self.force = np.asarray(condition["push_force_n"], dtype=float)
        self.first: float | None = None  # [s] start of the first and of the last pushed step
        self.last: float | None = None
        self.steps = 0

    def __call__(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        if self.at <= data.time < self.until:
            data.xfrc_applied[self.body, :3] = self.force
            data.xfrc_applied[self.body, 3:] = 0.0
            self.first = float(data.time) if self.first is None else self.first
            self.last = float(data.time)
            self.steps += 1
        elif self.steps:
            data.xfrc_applied[self.body] = 0.0

    def report(self) -> dict[str, Any]:
        if not self.steps:
            return {"applied": False, "why": "the trial ended before the push"}
        return {"applied": True, "from_s": self.first, "steps": self.steps, "force_n": [float(v) for v in self.force]}


class Perturber:
    """The events of one trial, called in order before every physics step (:meth:`step`)."""

    def __init__(self, events: list[Event]) -> None:
        self.events = list(events)

    def step(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        for event in self.events:
            event(model, data)

    def report(self) -> dict[str, Any]:
        """``{"perturbations": {event name: what it did}}`` (what a trial record carries)."""
        return {"perturbations": {e.name: e.report() for e in self.events}}


def push_events(model: mujoco.MjModel, condition: dict[str, Any]) -> list[Event]:
    """The condition's push as an event list ([] without one)."""
    return [Push(model, condition)] if "push_at_s" in condition else []


def with_perturber(first: Callable[[mujoco.MjData], None] | None,
                   model: mujoco.MjModel, perturber: Perturber | None) -> Callable[[mujoco.MjData], None] | None:
    """A playback ``on_step`` hook: the perturber's step, then ``first`` (a caller's hook sees this step's
    perturbation, say the applied force); ``first`` itself when there is no perturber."""
    if perturber is None:
        return first

    def step(data: mujoco.MjData) -> None:
        perturber.step(model, data)
        if first is not None:
            first(data)

    return step
