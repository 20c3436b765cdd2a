"""Named condition levels of a trial: perception, objects, calibration, arm dynamics and perturbations, as data.

A :class:`Level` is a frozen set of documented physical parameters (``docs/topics/conditions.md`` argues each
range). A task draws one trial's *realised* values from the level with the trial's own generator
(:meth:`lfd_sim.tasks.base.Task.vary`) and puts them into the trial's JSON condition, so a worker
reproduces the trial from its spec alone. At ``nominal`` nothing is drawn and nothing is added: the
conditions, and every record, are today's. The perturbation knobs (a push on the arm, the cup and bin
moved while the trial runs: :mod:`lfd_sim.tasks.pushes`) are drawn after all the others and
only where they are not 0, so ``realistic`` and ``hard`` draw what they drew before them.

The played model is a copy of the task's compiled model with the realised values written into it
(:func:`robot_model`); the planner's model (``task.kinematics()``) stays nominal, so a calibration
error is an error between what a method plans with and the robot it drives.
"""

from __future__ import annotations

import copy
from dataclasses import asdict, dataclass, fields, replace
from typing import TYPE_CHECKING, Any, Callable

import numpy as np

from lfd_sim.core.errors import InputError
from lfd_sim.sim.model import arm_index, body_id

if TYPE_CHECKING:  # MuJoCo loads only when a model is changed (the commands choose OpenGL before)
    import mujoco

CALIBRATED_LINKS = ("link2", "link3", "link4", "link5")  # bodies whose offset along the parent link is a length
ARM_BODIES = ("link1", "link2", "link3", "link4", "link5", "finger_left", "finger_right")


@dataclass(frozen=True)
class Level:
    """The conditions of a trial at reproduction time (all zero / 1.0: the nominal, ideal testbed).

    The last four attributes are perturbations during a trial (`lfd_sim.tasks.pushes`;
    0: none, and nothing drawn). A knob acts on the tasks that have what it changes: the object knobs on
    the tabletop tasks (grasp-and-empty, pick-and-place with and without the wall, peg-in-hole, two
    cups), the robot's knobs on every task; the figure eight and LASA writing have no objects.

    Attributes:
        name: the level's name ("nominal", "realistic", "hard", "perturbed", or a base level with the
            knobs changed from it, as ``hard+perception_sigma_m=0.004``).
        perception_sigma_m: standard deviation [m] per horizontal axis of the error on each object
            position a method is told (every tabletop task; the true positions are unchanged).
        bin_yaw_max_deg: the bin is turned about its vertical axis by an angle drawn uniformly from
            [-max, max], in degrees.
        cup_size_rel: the cup's diameter is scaled by 1 + U(-r, r).
        bin_size_rel: the bin's inner width is scaled by 1 + U(-r, r).
        cup_mass_rel: the cup's mass (and inertia) is scaled by 1 + U(-r, r).
        friction_rel: the friction of the finger pads on the grasped object is scaled by 1 + U(-r, r).
        link_length_sigma_m: each link length (shoulder height, L1, L2, wrist) of the simulated arm
            differs from the planning model's by N(0, sigma^2) [m].
        joint_zero_sigma_deg: each joint's zero of the simulated arm differs from the planning model's by
            N(0, sigma^2) [deg] (an encoder calibration error).
        gravcomp: fraction of the moving links' weight that is compensated (1: weightless, today's
            model; 0: the servos carry the arm's whole weight).
        teacher: the profile of the person who demonstrates (`lfd_sim.teach.profiles`:
            proficient, okay, worse, mixed).
        push_force_n: a horizontal force of this size [N], in a direction drawn uniformly, on the wrist
            (a person bumping the arm), starting at a moment drawn uniformly from the task's
            ``push_window_s``.
        push_duration_s: how long [s] the push lasts.
        cup_shift_m: the cup, at rest on the table, is moved this far [m] in a drawn direction at a
            drawn moment before the demonstrated grasp (grasp-empty: someone nudging it or bumping the
            table).
        bin_shift_m: the bin is moved this far [m] in a drawn direction during the carry (grasp-empty).
    """

    name: str = "nominal"
    perception_sigma_m: float = 0.0
    bin_yaw_max_deg: float = 0.0
    cup_size_rel: float = 0.0
    bin_size_rel: float = 0.0
    cup_mass_rel: float = 0.0
    friction_rel: float = 0.0
    link_length_sigma_m: float = 0.0
    joint_zero_sigma_deg: float = 0.0
    gravcomp: float = 1.0
    teacher: str = "proficient"
    push_force_n: float = 0.0
    push_duration_s: float = 0.0
    cup_shift_m: float = 0.0
    bin_shift_m: float = 0.0

    def __post_init__(self) -> None:
        if self.teacher not in TEACHERS:
            raise InputError(f"condition knob teacher: expected one of {list(TEACHERS)}, got {self.teacher!r}")
        for f in fields(self):
            if f.name in ("name", "teacher"):
                continue
            lo, hi = ALL_KNOBS[f.name]
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not lo <= value <= hi:
                raise InputError(f"condition knob {f.name}: expected a number in [{lo}, {hi}], got {value!r}")
        if (self.push_force_n > 0) != (self.push_duration_s > 0):
            raise InputError(f"condition knobs push_force_n and push_duration_s: a push needs both a size [N] and a "
                             f"duration [s] above 0 (or both 0: no push), got push_force_n={self.push_force_n:g}, "
                             f"push_duration_s={self.push_duration_s:g}")

    def to_dict(self) -> dict[str, Any]:
        """Every knob, less the perturbation knobs that are 0 (so a level without perturbations writes
        into run.json and summary.json exactly what it wrote before they existed)."""
        return {k: v for k, v in asdict(self).items() if not (k in PERTURBATION_KNOBS and v == 0)}

    @property
    def perturbs(self) -> bool:
        """Whether a trial at this level is perturbed while it runs (a push, a moved cup or bin)."""
        return any(getattr(self, k) > 0 for k in PERTURBATION_KNOBS)

    @property
    def varies_robot(self) -> bool:
        return self.link_length_sigma_m > 0 or self.joint_zero_sigma_deg > 0 or self.gravcomp != 1.0


@dataclass(frozen=True)
class Knob:
    """One knob of a :class:`Level`, as the ``--set`` help, the conditions page's table and the checks
    of a level read it (:data:`KNOB_TABLE`).

    name: the Level's field and the ``--set`` key; unit: the value's unit ("m", "deg", "N", "s";
    "relative": a spread r, the quantity scaled by 1 + U(-r, r); "fraction": of the links' weight;
    "profile": one of :data:`TEACHERS`); low, high: the values accepted (None for a profile), which keep
    the scene physically sensible; changes: what it changes, in a line; perturbation: it acts while a
    trial runs (:mod:`lfd_sim.tasks.pushes`: drawn after every other knob, and only where it is not 0).
    The tasks a knob acts on are the registered tasks whose :attr:`~lfd_sim.tasks.base.Task.knobs`
    name it (:func:`lfd_sim.tasks.acting_on`; tests/tasks/test_knobs.py checks each task's claim
    against what its trials draw)."""

    name: str
    unit: str
    low: float | None
    high: float | None
    changes: str
    perturbation: bool = False

    def accepted(self) -> str:
        """The values accepted, as the errors and the help say them ("[0.0, 0.05]", or the profiles)."""
        return "|".join(TEACHERS) if self.low is None else f"[{self.low}, {self.high}]"


TEACHERS = ("proficient", "okay", "worse", "mixed")  # lfd_sim.teach.profiles.NAMES (tasks do not import teach)
# Each knob's range is argued on docs/topics/conditions.md; the perturbations' ranges keep the physics
# sane: 100 N on the 0.25 kg wrist is a blow, 2 s a lean; 5 cm is more than half the cup's width.
KNOB_TABLE: tuple[Knob, ...] = (
    Knob("perception_sigma_m", "m", 0.0, 0.05, "error (s.d. per horizontal axis) on each object position a method is told"),
    Knob("bin_yaw_max_deg", "deg", 0.0, 90.0, "the bin turned about its vertical axis by U(-max, max)"),
    Knob("cup_size_rel", "relative", 0.0, 0.2, "the held cup's diameter"),
    Knob("bin_size_rel", "relative", 0.0, 0.2, "the bin's inner width"),
    Knob("cup_mass_rel", "relative", 0.0, 0.9, "the held object's mass and inertia"),
    Knob("friction_rel", "relative", 0.0, 0.8, "the friction of the finger pads on the held object"),
    Knob("link_length_sigma_m", "m", 0.0, 0.01, "error (s.d.) of each link length of the simulated arm against the planner's"),
    Knob("joint_zero_sigma_deg", "deg", 0.0, 3.0, "error (s.d.) of each joint's zero (an encoder calibration error)"),
    Knob("gravcomp", "fraction", 0.0, 1.0, "fraction of the moving links' weight compensated (1: weightless)"),
    Knob("teacher", "profile", None, None, "the profile of the person who demonstrates (lfd_sim.teach.profiles)"),
    Knob("push_force_n", "N", 0.0, 100.0, "a horizontal push on the wrist at a drawn moment, in a drawn direction",
         perturbation=True),
    Knob("push_duration_s", "s", 0.0, 2.0, "how long the push lasts (both push knobs 0, or both above 0)",
         perturbation=True),
    Knob("cup_shift_m", "m", 0.0, 0.05, "the cup moved on the table at a drawn moment before the grasp", perturbation=True),
    Knob("bin_shift_m", "m", 0.0, 0.05, "the bin moved during the carry", perturbation=True),
)
KNOB: dict[str, Knob] = {k.name: k for k in KNOB_TABLE}
# knob -> (lowest, highest) accepted value, numeric knobs only: those drawn before the perturbations ...
KNOBS: dict[str, tuple[float, float]] = {k.name: (k.low, k.high) for k in KNOB_TABLE
                                         if k.low is not None and not k.perturbation}
# ... and the perturbations during a trial
PERTURBATION_KNOBS: dict[str, tuple[float, float]] = {k.name: (k.low, k.high) for k in KNOB_TABLE
                                                      if k.low is not None and k.perturbation}
ALL_KNOBS: dict[str, tuple[float, float]] = {**KNOBS, **PERTURBATION_KNOBS}
# the knobs every task honours (its simulated arm and the push on it) and those of a task with a teacher
# of profiles and of a table with objects (lfd_sim.tasks.base.Task.knobs)
ROBOT_KNOBS = frozenset({"link_length_sigma_m", "joint_zero_sigma_deg", "gravcomp", "push_force_n", "push_duration_s"})
OBJECT_KNOBS = frozenset({"perception_sigma_m", "cup_mass_rel", "friction_rel"})
NOMINAL = Level()
# cup_size_rel: the 66 mm cup stands for the cups and beakers of a lab shelf. Cups of one kind from
# different makers differ by a few mm (realistic: 63-69 mm, stated assumption); the shelf spans the 150 ml
# to 250 ml low-form beakers (ISO 3819: about 60 and 70 mm across; hard: 59-73 mm). The open gripper has
# 90 mm between its pads, so the widest cup leaves 8.7 mm a side for the descent instead of 12 mm.
REALISTIC = Level("realistic", perception_sigma_m=0.002, bin_yaw_max_deg=15.0, cup_size_rel=0.05,
                  bin_size_rel=0.05, cup_mass_rel=0.3, friction_rel=0.2, link_length_sigma_m=0.001,
                  joint_zero_sigma_deg=0.2, gravcomp=0.5, teacher="okay")
HARD = Level("hard", perception_sigma_m=0.005, bin_yaw_max_deg=45.0, cup_size_rel=0.1, bin_size_rel=0.1,
             cup_mass_rel=0.5, friction_rel=0.4, link_length_sigma_m=0.002, joint_zero_sigma_deg=0.5,
             gravcomp=0.0, teacher="worse")
# realistic, and the trial is disturbed once of each kind: the arm bumped (10 N for 0.2 s), the cup nudged
# 2 cm before the grasp, the bin 2 cm during the carry (docs/topics/conditions.md). Its draws come after
# realistic's, so trial i at perturbed is trial i at realistic (same demonstrations, placement, objects,
# arm) with the perturbations added: a paired comparison.
PERTURBED = replace(REALISTIC, name="perturbed", push_force_n=10.0, push_duration_s=0.2, cup_shift_m=0.02,
                    bin_shift_m=0.02)
LEVELS: dict[str, Level] = {lv.name: lv for lv in (NOMINAL, REALISTIC, HARD, PERTURBED)}


def _value(knob: Knob, value: Any) -> str:
    return f"`{value}`" if knob.unit == "profile" else f"{value:g}"


def acts_on_words(knob: str, acting_on: Callable[[str], tuple[str, ...]]) -> str:
    """The tasks ``knob`` acts on as a reader reads them: "every task" where it acts on every task some
    knob acts on (all of them), else their names."""
    every = {name for k in KNOB_TABLE for name in acting_on(k.name)}
    names = acting_on(knob)
    return "every task" if set(names) == every else ", ".join(names)


def knob_markdown(acting_on: Callable[[str], tuple[str, ...]]) -> str:
    """The knob table of docs/topics/conditions.md (markdown, one row a knob: its unit, the values
    accepted, each named level's value, the tasks it acts on and what it changes), from
    :data:`KNOB_TABLE` and ``acting_on`` (:func:`lfd_sim.tasks.acting_on`: knob -> task names)."""
    rows = ["| knob | unit | accepted | " + " | ".join(LEVELS) + " | acts on | changes |",
            "|---|---|---|" + "---|" * len(LEVELS) + "---|---|"]
    for k in KNOB_TABLE:
        on = acts_on_words(k.name, acting_on)
        accepted = ", ".join(TEACHERS) if k.low is None else f"{k.low:g} to {k.high:g}"
        values = " | ".join(_value(k, getattr(lv, k.name)) for lv in LEVELS.values())
        rows.append(f"| `{k.name}` | {k.unit} | {accepted} | {values} | {on} | {k.changes} |")
    return "\n".join(rows) + "\n"


def set_help() -> str:
    """The ``--set`` option's help: every knob with its unit and the values it accepts."""
    knobs = ", ".join(f"{k.name} [{k.unit}] {k.accepted()}" for k in KNOB_TABLE)
    return f"change one knob of the level (repeatable): {knobs} (docs/topics/conditions.md; lfd-sim conditions)"


def level(name: str | Level = "nominal", settings: list[str] | tuple[str, ...] = ()) -> Level:
    """The level ``name`` with ``settings`` (``"knob=value"`` each) applied; a changed level is named
    ``"<name>+knob=value..."`` so that a record never passes it off as the named one."""
    if isinstance(name, Level):
        base = name
    elif name in LEVELS:
        base = LEVELS[name]
    else:
        raise InputError(f"condition {name!r}: expected one of {list(LEVELS)}")
    changes: dict[str, Any] = {}
    for item in settings:
        key, sep, text = item.partition("=")
        key = key.strip()
        if not sep:
            raise InputError(f"--set {item!r}: expected knob=value, knobs {[*ALL_KNOBS, 'teacher']}")
        if key == "teacher":
            if text not in TEACHERS:
                raise InputError(f"--set {item!r}: expected teacher one of {list(TEACHERS)}")
            changes[key] = text
            continue
        if key not in ALL_KNOBS:
            raise InputError(f"--set {item!r}: unknown knob {key!r}; expected one of {[*ALL_KNOBS, 'teacher']}")
        try:
            value = float(text)
        except ValueError:
            lo, hi = ALL_KNOBS[key]
            raise InputError(f"--set {item!r}: expected a number in [{lo}, {hi}] for {key}") from None
        changes[key] = value
    if not changes:
        return base
    label = base.name + "".join(f"+{k}={v:g}" if isinstance(v, float) else f"+{k}={v}" for k, v in changes.items())
    return replace(base, name=label, **changes)


def command_args(lv: Level) -> list[str]:
    """The ``--condition`` and ``--set`` arguments that give ``lv`` (its named base level, then every
    knob that differs from it), so a record's level can be typed back in."""
    base_name = lv.name.split("+", 1)[0]
    base = LEVELS.get(base_name, NOMINAL)
    args = [] if base is NOMINAL else ["--condition", base.name]
    for f in fields(Level):
        if f.name == "name":
            continue
        value = getattr(lv, f.name)
        if value != getattr(base, f.name):
            args += ["--set", f"{f.name}={value:g}" if isinstance(value, float) else f"{f.name}={value}"]
    return args


def from_dict(d: dict[str, Any]) -> Level:
    """A level from its :meth:`Level.to_dict` (what run.json and summary.json hold)."""
    names = {f.name for f in fields(Level)}
    bad = sorted(set(d) - names)
    if bad:
        raise InputError(f"condition: unknown fields {bad}; expected {sorted(names)}")
    return Level(**d)


# --- drawing and applying the robot's part (every task) --------------------------------------------

def draw_robot(lv: Level, rng: np.random.Generator) -> dict[str, Any]:
    """The realised calibration and dynamics of one trial (JSON-ready; {} when the level varies neither)."""
    if not lv.varies_robot:
        return {}
    return {"link_length_error_m": [float(v) for v in rng.normal(0.0, lv.link_length_sigma_m, len(CALIBRATED_LINKS))],
            "joint_zero_error_rad": [float(v) for v in rng.normal(0.0, np.deg2rad(lv.joint_zero_sigma_deg), 5)],
            "gravcomp": float(lv.gravcomp)}


ROBOT_KEYS = ("link_length_error_m", "joint_zero_error_rad", "gravcomp")


def robot_model(model: mujoco.MjModel, condition: dict[str, Any]) -> mujoco.MjModel:
    """A copy of ``model`` with the condition's calibration error and gravity compensation written in
    (``model`` itself is never changed). Link lengths: the body's offset along its parent link (its
    local z); joint zeros: ``qpos0`` of the arm's hinges (MuJoCo turns a hinge by qpos - qpos0)."""

    m = copy.deepcopy(model)
    if "link_length_error_m" in condition:
        for name, dl in zip(CALIBRATED_LINKS, condition["link_length_error_m"]):
            m.body_pos[body_id(m, name), 2] += float(dl)
    if "joint_zero_error_rad" in condition:
        qadr = arm_index(m).qpos
        m.qpos0[qadr] += np.asarray(condition["joint_zero_error_rad"], dtype=float)
    if "gravcomp" in condition:
        ids = [body_id(m, name) for name in ARM_BODIES]
        m.body_gravcomp[ids] = model.body_gravcomp[ids] * float(condition["gravcomp"])  # today's 1 scaled
    return m
