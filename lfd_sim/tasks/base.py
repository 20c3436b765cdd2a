"""What every task is: the interface the harness, the experiments and the teacher CLI rely on.

A task gathers its scene, its teacher, how the conditions of new trials are drawn, how one plan is
played and scored, and the fields of its trial records. Nothing outside ``lfd_sim.tasks`` branches on
a task's name; a new task is one module with a :class:`Task` subclass and one line in
:data:`lfd_sim.tasks.REGISTRY`.

A trial's *condition* is a small JSON-ready dict (the objects' placement, or the seed of the
demonstrations a trial records for itself): it travels in a picklable trial spec to any worker,
and the same condition gives the same record, bit for bit, anywhere.
"""

from __future__ import annotations

import abc
from typing import Any, Callable, NamedTuple, Protocol

import mujoco
import numpy as np

from lfd_sim.core.errors import InputError
from lfd_sim.data.demofile import DemonstrationSet
from lfd_sim.sim.kinematics import Kinematics
from lfd_sim.sim.model import GRIPPER_OPEN_MAX, home_qpos, load_model
from lfd_sim.sim.plan import Plan, plan_fields, servo_trajectory
from lfd_sim.sim.playback import RATE_HZ, PlaybackLog, at_rest, play
from lfd_sim.tasks.conditions import ROBOT_KEYS, ROBOT_KNOBS, draw_robot, robot_model
from lfd_sim.tasks.entries import describe_condition
from lfd_sim.tasks.pushes import Perturber, draw_push, push_events, with_perturber

Condition = dict[str, Any]
StepHook = Callable[[mujoco.MjData], None]


class TrialResult(NamedTuple):
    """One played trial: its JSON-ready record (``success``, ``failure``, ``detail`` and the task's
    :attr:`Task.record_fields`, from the scorer; the plan's ``info`` and ``method_note``,
    :func:`lfd_sim.sim.plan.plan_fields`) and the playback log (None if the plan never reached the physics)."""

    record: dict[str, Any]
    log: PlaybackLog | None


class EpisodeScorer(Protocol):
    """A task's scorer, fed as a rollout goes (:meth:`Task.scorer`): the trials' own criteria, step by step.

    ``observe(data)`` at every recorded sample (the first at t = 0 included); ``result(model, data, diverged)``
    at any moment: ``{"success": bool, "failure": str | None, "detail": str | None}`` as the task's trial
    record would say if the rollout ended now. A scorer that weighs every physics step (grasp-empty's
    contacts with the bin and the table) also has ``step(model, data)``, called before every ``mj_step``
    as the trials' playback calls it; an environment calls it where it exists.
    """

    def observe(self, data: mujoco.MjData) -> None: ...

    def result(self, model: mujoco.MjModel, data: mujoco.MjData, diverged: str | None = None) -> dict[str, Any]: ...


class Task(abc.ABC):
    """A task of the testbed. Subclasses set the class attributes and implement the methods.

    name: the registry name; scene: the model the trials are played in (:func:`lfd_sim.sim.model.load_model`);
    suite_demos: how many demonstrations a set has when the suite evaluates the task;
    objects: the names of the objects a policy is told about (``()``: none); default_methods: what the
    harness compares when no method is named; record_fields: the task's own keys in every trial record;
    trial_demonstrations: True if every trial records demonstrations of its own (its condition says
    which), False if all trials share one set; regions: where each object may be placed;
    object_extent_m: how far an object reaches horizontally from its frame's origin [m] (a wall's half
    length; absent: a point), which a demonstration must come near to show it
    (:func:`lfd_sim.methods.gp_policy.check_reaches_objects`); knobs: the
    :class:`~lfd_sim.tasks.conditions.Level` knobs that act on the task (the others leave its trials as
    they are; :func:`lfd_sim.tasks.acting_on`).
    """

    name: str
    scene: str
    objects: tuple[str, ...] = ()
    default_methods: tuple[str, ...] = ("full",)
    record_fields: tuple[str, ...] = ()
    trial_demonstrations: bool = False
    regions: dict[str, Any] = {}  # object name -> where it may be placed (a Region with sample(rng))
    suite_demos: int = 4  # demonstrations per set in the suite (experiments/suite.py)
    object_extent_m: dict[str, float] = {}  # object name -> its horizontal reach from its frame [m]
    knobs: frozenset[str] = ROBOT_KNOBS  # the simulated arm's calibration and dynamics, the push on it

    def __init__(self) -> None:
        self._models: dict[str, mujoco.MjModel] = {}

    def __repr__(self) -> str:
        return f"<lfd_sim task {self.name!r}>"

    # --- the scene -----------------------------------------------------------------------------
    def model(self, purpose: str = "play") -> mujoco.MjModel:
        """The scene's model, loaded once per process and purpose ("play" for the physics, "plan" for a
        method's kinematics: separate instances, so that placing objects never touches a planner's)."""
        if purpose not in self._models:
            self._models[purpose] = load_model(self.scene)
        return self._models[purpose]

    def kinematics(self) -> Any:
        """The arm's :class:`~lfd_sim.sim.kinematics.Kinematics` in this task's scene, for planning."""
        if "kinematics" not in self._models:
            self._models["kinematics"] = Kinematics(self.model("plan"))
        return self._models["kinematics"]

    # --- the teacher ---------------------------------------------------------------------------
    @abc.abstractmethod
    def demonstrations(self, n: int, seed: int = 0, progress: Callable[[int, int], None] | None = None,
                       **teacher: Any) -> DemonstrationSet:
        """``n`` scripted kinesthetic demonstrations, all randomness from ``seed``."""

    def teacher_options(self, level: Any) -> dict[str, Any]:
        """The keyword arguments of :meth:`demonstrations` that a level's teacher asks for ({} for
        today's proficient teacher, or for a task whose teacher has no profiles)."""
        return {}

    def teacher_summary(self, demos: DemonstrationSet) -> str:
        """A few words on how the teacher did (the teacher CLI prints them); "" if nothing to say."""
        return ""

    # --- trials --------------------------------------------------------------------------------
    @abc.abstractmethod
    def conditions(self, n: int, seed: int, demos: DemonstrationSet | None, level: Any = None) -> list[Condition]:
        """The conditions of ``n`` new trials, condition i from its own child of ``seed`` (reproducible alone);
        ``level``: a :class:`~lfd_sim.tasks.conditions.Level` whose realised values each carries (None: nominal)."""

    def vary(self, condition: Condition, level: Any, rng: np.random.Generator) -> Condition:
        """``condition`` with the realised values of ``level`` drawn from ``rng`` added (the arm's
        calibration error and gravity compensation here; a task adds its own). Nominal: unchanged."""

        return {**condition, **draw_robot(level, rng)} if level is not None else dict(condition)

    def varied(self, conditions: list[Condition], seed: int, level: Any) -> list[Condition]:
        """:meth:`vary`, then :meth:`perturb`, applied to each condition, trial i with its own child of
        SeedSequence([seed, 13]) (a stream apart from the placements', so a level never moves a placement)."""
        if level is None:
            return conditions
        children = np.random.SeedSequence([seed, 13]).spawn(len(conditions))
        out = []
        for c, ch in zip(conditions, children):
            rng = np.random.default_rng(ch)
            out.append(self.perturb(self.vary(c, level, rng), level, rng))
        return out

    # --- perturbations during a trial (lfd_sim.tasks.pushes) ------------------------------------
    push_window_s: tuple[float, float] = (0.5, 5.0)  # [s] of the trial's clock in which a push may start

    def perturb(self, condition: Condition, level: Any, rng: np.random.Generator) -> Condition:
        """``condition`` with the level's perturbations drawn from ``rng`` after every other draw of the
        level (:meth:`vary`'s), so a level without perturbations draws nothing more and a perturbed
        trial is the unperturbed one plus its perturbations. Here the push on the wrist
        (:func:`~lfd_sim.tasks.pushes.draw_push`, its start in :attr:`push_window_s`)."""

        return {**condition, **draw_push(level, self.push_window_s, rng)} if level is not None else condition

    def perturber(self, model: mujoco.MjModel, condition: Condition) -> Any:
        """A fresh :class:`~lfd_sim.tasks.pushes.Perturber` of ``condition``'s perturbations in
        ``model`` (the trial's played model), or None when the condition has none: called before every
        physics step of a trial's playback and of an environment episode alike."""

        events = push_events(model, condition)
        return Perturber(events) if events else None

    def play_model(self, condition: Condition) -> mujoco.MjModel:
        """The model a trial is played in: the task's own at nominal, else a copy with the condition's
        realised values written in (the task's model and the planner's are never changed)."""

        if any(k in condition for k in ROBOT_KEYS):
            return robot_model(self.model(), condition)
        return self.model()

    def demonstrated_conditions(self, demos: DemonstrationSet) -> list[Condition]:
        """One condition per demonstration, as it was demonstrated (for the replay ceiling)."""

        raise InputError(f"task {self.name!r} has no demonstrated conditions to replay")

    def condition_at(self, objects_xy: dict[str, Any]) -> Condition:
        """The condition that puts each object at ``objects_xy[name]`` (2,) [m] on the table."""

        raise InputError(f"task {self.name!r} has no objects to place")

    def fixed_condition(self) -> Condition:
        """The one condition of an experiment run without random placements."""

        raise InputError(f"task {self.name!r} has no fixed condition")

    def check_condition(self, condition: Condition, allow_outside: bool = False) -> None:
        """Refuse a condition outside the task's documented ranges (unless ``allow_outside``)."""

    def describe_condition(self, condition: Condition) -> str:
        """A trial's condition as a short readable list, for people
        (:func:`~lfd_sim.tasks.entries.describe_condition`)."""
        return describe_condition(condition)

    def describe(self, record: dict[str, Any]) -> str:
        """A few words on a trial's record for a progress line (say, " (12/12 balls)")."""
        return ""

    def trial_demos(self, condition: Condition) -> DemonstrationSet:
        """The demonstrations a trial records for itself (tasks with ``trial_demonstrations``)."""
        raise NotImplementedError

    @abc.abstractmethod
    def objects_for(self, condition: Condition) -> dict[str, np.ndarray]:
        """What a policy is told: object name -> (3,) initial position [m]."""

    @abc.abstractmethod
    def play(self, plan: Plan, condition: Condition, demos: DemonstrationSet, on_sample: StepHook | None = None,
             on_step: StepHook | None = None) -> TrialResult:
        """Play a checked ``plan`` under ``condition`` in the physics and score it."""

    def episode_record(self, scored: dict[str, Any], log: PlaybackLog, condition: Condition,
                       demos: DemonstrationSet | None) -> dict[str, Any]:
        """The trial record of a closed-loop episode (a controller's, :mod:`lfd_sim.envs.controller`):
        the same keys as :meth:`play` makes of a plan (less the plan's own fields), from the scorer's
        verdict at the end (``scored``) and the rollout's ``log``. Default: the verdict itself."""
        return dict(scored)

    def play_from_rest(self, plan: Plan, on_sample: StepHook | None = None, on_step: StepHook | None = None,
                       model: mujoco.MjModel | None = None) -> PlaybackLog:
        """Play ``plan``'s servo trajectory in the scene from rest at its first step (for a task with nothing
        to place), sampled at the demonstrations' 100 Hz; in ``model`` (default the task's own: say, a
        trial's :meth:`play_model`)."""

        model = self.model() if model is None else model
        traj = servo_trajectory(plan)
        return play(model, at_rest(model, plan.joints[0], float(traj.gripper[0])), traj, rate_hz=RATE_HZ,
                    on_sample=on_sample, on_step=on_step)

    def play_scored_from_rest(self, plan: Plan, condition: Condition, demos: DemonstrationSet,
                              on_sample: StepHook | None = None, on_step: StepHook | None = None) -> TrialResult:
        """:meth:`play` for a task with nothing to place: ``plan`` from rest (:meth:`play_from_rest`) in the
        condition's :meth:`play_model` with its perturbations, recorded by :meth:`episode_record`, with the
        plan's own fields and what the perturbations did."""

        model = self.play_model(condition)
        perturber = self.perturber(model, condition)
        log = self.play_from_rest(plan, on_sample, with_perturber(on_step, model, perturber), model=model)
        report = perturber.report() if perturber is not None else {}
        return TrialResult({**self.episode_record({}, log, condition, demos), **plan_fields(plan), **report}, log)

    # --- episodes (lfd_sim.envs): a new task gets an environment from these defaults ----------------
    episode_seconds: float = 20.0  # [s] an environment episode's time limit

    def nominal_condition(self) -> Condition:
        """The condition an environment uses when told "nominal": the fixed one, or {} if the task has none."""

        try:
            return self.fixed_condition()
        except InputError:
            return {}

    def draw_condition(self, rng: np.random.Generator) -> Condition:
        """A condition drawn with ``rng``: each object in its region (:attr:`regions`); nominal without objects."""
        if not self.regions:
            return self.nominal_condition()
        return self.condition_at({name: self.regions[name].sample(rng) for name in self.objects})

    def start(self, condition: Condition) -> tuple[np.ndarray, float]:
        """Where an episode starts: joint angles (5,) [rad] and finger opening [m] (default: home, open)."""

        return home_qpos(self.model()), GRIPPER_OPEN_MAX

    def prepare(self, model: mujoco.MjModel, data: mujoco.MjData, condition: Condition) -> None:
        """Set up the scene in ``data`` (the arm already at rest) for ``condition``, as :meth:`play` does
        before its first sample; ``data.time`` is then the episode's t = 0. Default: nothing to place."""

    def scorer(self, model: mujoco.MjModel, condition: Condition,
               demos: DemonstrationSet | None = None) -> EpisodeScorer:
        """The scorer :meth:`play` uses, for a rollout in ``model`` under ``condition``."""
        raise NotImplementedError(f"task {self.name!r} has no episode scorer")

    def perception_offsets(self, condition: Condition) -> dict[str, np.ndarray]:
        """Object name -> (3,) [m] the perceived minus the true position of each object whose position
        the condition perceives with an error (what :meth:`objects_for` tells a plan method, less the
        truth); an environment adds it to every observation of the object. Default: from the
        condition's ``perceived_<name>_xy`` against its ``<name>_xy`` (horizontal: z 0), for every object
        that has both; a task whose perception is of another kind overrides it."""
        out = {}
        for name in self.objects:
            if f"perceived_{name}_xy" in condition and f"{name}_xy" in condition:
                off = np.asarray(condition[f"perceived_{name}_xy"], dtype=float) - np.asarray(condition[f"{name}_xy"], dtype=float)
                out[name] = np.append(off, 0.0)
        return out

    def extra_observations(self, data: mujoco.MjData) -> dict[str, np.ndarray]:
        """Observations of the task's own beyond the arm's and the objects' (float64 arrays); default none."""
        return {}

    @abc.abstractmethod
    def failed(self, condition: Condition, failure: str, detail: str) -> dict[str, Any]:
        """The record of a trial that never reached the physics (say, the policy raised)."""


class PathTask(Task):
    """A task with nothing to place, scored on the path the arm draws (the figure eight, LASA writing):
    a method is told no object, and a plan is played from rest at its first step
    (:meth:`Task.play_scored_from_rest`) and recorded by the task's :meth:`Task.episode_record`."""

    objects: tuple[str, ...] = ()

    def objects_for(self, condition: Condition) -> dict[str, np.ndarray]:
        return {}

    def play(self, plan: Plan, condition: Condition, demos: DemonstrationSet, on_sample: StepHook | None = None,
             on_step: StepHook | None = None) -> TrialResult:
        """Played from rest at the plan's first step; scored on the executed path."""
        return self.play_scored_from_rest(plan, condition, demos, on_sample, on_step)
