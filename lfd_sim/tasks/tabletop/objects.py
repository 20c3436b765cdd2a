"""Grasp-and-empty at a condition level: what the method is told, and the objects as they are.

:func:`draw_objects` realises a :class:`~lfd_sim.tasks.conditions.Level`'s object knobs for one trial
(JSON-ready, only the knobs that are not nominal); :func:`apply_objects` writes them into a copy of
the played model. The bin's inner half width the score uses comes from :func:`bin_inner_half`.
:func:`draw_shifts` realises the perturbations of the objects during a trial (the cup moved before
the grasp, the bin during the carry), which :class:`CupShift` and :class:`BinShift` apply
(:mod:`lfd_sim.tasks.pushes`).
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

from lfd_sim.sim.model import arm_index, body_id, geom_id, resized
from lfd_sim.tasks.conditions import ARM_BODIES
from lfd_sim.tasks.grasp_empty.scene import CUP_BOTTOM_HALF, SceneIds
from lfd_sim.tasks.grasp_empty.score import LIFT_HEIGHT

OBJECT_KEYS = ("perceived_cup_xy", "perceived_trash_xy", "trash_yaw_rad", "cup_size_scale", "bin_size_scale",
               "cup_mass_scale", "friction_scale")
_THIN = 0.01  # [m] a box's smaller horizontal half size up to this is a wall's thickness, which a size scale leaves alone
BIN_OUTER_HALF = 0.095  # [m] half the bin's outer width (cup_trash.xml)
CUP_RADIUS = 0.033  # [m]
CLEARANCE = 0.01  # [m] a turned or larger bin keeps this far from the cup, or the scene starts in contact


def draw_objects(level: Any, condition: dict[str, Any], rng: np.random.Generator,
                 objects: tuple[str, ...] = ("cup", "trash"), bin_name: str | None = "trash",
                 held: str = "cup", scale_size: bool = True, cups: tuple[str, ...] | None = None) -> dict[str, Any]:
    """The realised object conditions of one trial (JSON-ready; {} at nominal): the perception error of
    each of ``objects`` (in that order, each from ``condition["<name>_xy"]``), the yaw and size of the bin
    ``bin_name`` (None: a scene without a bin, whose level knobs of the bin are not drawn), the size
    (unless not ``scale_size``: an object made to a fit) and mass of the held object (keys
    ``<held>_size_scale``, ``<held>_mass_scale``; one draw for all the bodies ``cups``, default
    ``(held,)``: a set of the same cups) and the pads' friction; the bin's yaw keeps clear of every one
    of ``cups``."""
    cups = (held,) if cups is None else tuple(cups)
    out: dict[str, Any] = {}
    if level.perception_sigma_m > 0:
        for name in objects:
            told = np.asarray(condition[f"{name}_xy"], dtype=float) + rng.normal(0.0, level.perception_sigma_m, 2)
            out[f"perceived_{name}_xy"] = [float(v) for v in told]
    if bin_name is not None and level.bin_yaw_max_deg > 0:  # redrawn (at most 20 times, then square) while the largest bin the level
        half = BIN_OUTER_HALF * (1.0 + level.bin_size_rel)  # allows would come within CLEARANCE of the cup
        reach = CUP_RADIUS * (1.0 + level.cup_size_rel) + CLEARANCE
        yaw = 0.0
        for _ in range(20):
            draw = float(np.deg2rad(rng.uniform(-level.bin_yaw_max_deg, level.bin_yaw_max_deg)))
            if min(square_distance(condition[f"{cup}_xy"], condition[f"{bin_name}_xy"], half, draw)
                   for cup in cups) >= reach:
                yaw = draw
                break
        out["trash_yaw_rad"] = yaw
    for knob, key in (("cup_size_rel", f"{held}_size_scale"), ("bin_size_rel", "bin_size_scale"),
                      ("cup_mass_rel", f"{held}_mass_scale"), ("friction_rel", "friction_scale")):
        r = getattr(level, knob)
        if r > 0 and (bin_name is not None or knob != "bin_size_rel") and (scale_size or knob != "cup_size_rel"):
            out[key] = float(1.0 + rng.uniform(-r, r))
    return out


def square_distance(point: np.ndarray, centre: np.ndarray, half: float, yaw: float) -> float:
    """Distance [m] from ``point`` (2,) to a square of half width ``half`` at ``centre`` turned by ``yaw``."""
    c, s = np.cos(yaw), np.sin(yaw)
    rel = np.array([[c, s], [-s, c]]) @ (np.asarray(point) - np.asarray(centre))  # into the square's frame
    return float(np.linalg.norm(np.maximum(np.abs(rel) - half, 0.0)))


def _scale_geoms(model: mujoco.MjModel, geoms: np.ndarray, s: float) -> None:
    """Scale the horizontal extent of ``geoms`` by ``s`` about their body's axis: positions in x, y;
    box half sizes in x, y except a wall's thickness (the smaller of the two when it is at most
    :data:`_THIN`); cylinder radii. The bounding sphere and box the collision detection uses are recomputed,
    each geom's and its body's tree of boxes (:func:`~lfd_sim.sim.model.resized`: left as compiled, a
    grown cup was met by the pads only 1 mm inside its wall).

    A cup's stave (2 mm thick, 6.6 mm half wide) keeps its thickness and widens with the circumference,
    so the scaled cup stays closed (with its width kept, a 9% wider cup had grooves 1 mm wide between
    its staves)."""
    for g in geoms:
        model.geom_pos[g, :2] *= s
        size = model.geom_size[g]
        if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX:
            thin = int(np.argmin(size[:2]))
            keep = np.zeros(2, dtype=bool)
            keep[thin] = size[thin] <= _THIN
            size[:2] = np.where(keep, size[:2], size[:2] * s)
        elif model.geom_type[g] == mujoco.mjtGeom.mjGEOM_CYLINDER:
            size[0] *= s
    resized(model, geoms)


def object_keys(held: str = "cup") -> tuple[str, ...]:
    """The condition keys :func:`apply_objects` writes into a model, for the held object ``held``."""
    return tuple(k.replace("cup_", f"{held}_", 1) if k.startswith("cup_") else k for k in OBJECT_KEYS)


def apply_objects(model: mujoco.MjModel, condition: dict[str, Any], held: str = "cup",
                  cups: tuple[str, ...] | None = None) -> None:
    """Write the condition's object values into ``model`` (a copy that belongs to one trial): the held
    object's size, mass and friction (the ``<held>_...`` keys) into each of the bodies ``cups`` (default
    ``(held,)``)."""
    ids = [body_id(model, name) for name in ((held,) if cups is None else cups)]
    if "trash_yaw_rad" in condition:
        y = float(condition["trash_yaw_rad"])
        model.body_quat[body_id(model, "trash")] = [np.cos(y / 2), 0.0, 0.0, np.sin(y / 2)]
    if f"{held}_size_scale" in condition:
        for cup in ids:
            _scale_geoms(model, np.flatnonzero(model.geom_bodyid == cup), float(condition[f"{held}_size_scale"]))
    if "bin_size_scale" in condition:
        _scale_geoms(model, np.flatnonzero(model.geom_bodyid == body_id(model, "trash")), float(condition["bin_size_scale"]))
    if f"{held}_mass_scale" in condition:
        k = float(condition[f"{held}_mass_scale"])
        for cup in ids:
            model.body_mass[cup] *= k
            model.body_inertia[cup] *= k
    if "friction_scale" in condition:
        pads = [geom_id(model, n) for n in ("pad_left", "pad_right")]
        model.geom_friction[pads, 0] *= float(condition["friction_scale"])
        for cup in ids:
            model.geom_friction[model.geom_bodyid == cup, 0] *= float(condition["friction_scale"])


def bin_inner_half(base: float, condition: dict[str, Any]) -> float:
    """The bin's inner half width [m] in this condition (``base`` scaled by the bin's size)."""
    return base * float(condition.get("bin_size_scale", 1.0))


# --- perturbations during a trial (lfd_sim.tasks.pushes) --------------------------------------

CUP_SHIFT_WINDOW = (0.5, 1.5)  # [s] on the approach: at realistic the earliest demonstrated descent starts at 1.37 s
BIN_SHIFT_AFTER_LIFT = (0.0, 1.0)  # [s] after the cup is lifted: the lift ends and the carry (2.4 s nominal) begins
GRASP_REACH = (0.44, 0.59)  # [m] a side grasp's reach from the base axis at the grasp height (assets/README.md)
CUP_HEIGHT = 0.09  # [m]
FINGERS_BELOW_TCP = 0.012  # [m] the fingers' lower edges below the tcp (1.8 cm above the rim with the tcp at 12 cm)
SHIFT_KEYS = ("cup_shift_at_s", "cup_shift_m", "bin_shift_after_lift_s", "bin_shift_m")


def draw_shifts(level: Any, condition: dict[str, Any], rng: np.random.Generator) -> dict[str, Any]:
    """The realised cup and bin moves of one trial (JSON-ready; {} when the level moves neither).

    The cup: a moment from :data:`CUP_SHIFT_WINDOW` and a direction drawn uniformly, redrawn (at most 20
    times, then the best of them) while the moved cup would come within :data:`CLEARANCE` of the bin as
    this trial realised it or leave the grasp's reach (:data:`GRASP_REACH`): a nudged cup that cannot be
    grasped at all would measure the nudge, not a method. The bin: a delay after the lift from
    :data:`BIN_SHIFT_AFTER_LIFT` and a direction drawn uniformly."""
    out: dict[str, Any] = {}
    if level.cup_shift_m > 0:
        at = float(rng.uniform(*CUP_SHIFT_WINDOW))
        cup_xy = np.asarray(condition["cup_xy"], dtype=float)
        trash_xy = np.asarray(condition["trash_xy"], dtype=float)
        half = BIN_OUTER_HALF * float(condition.get("bin_size_scale", 1.0))
        reach = CUP_RADIUS * float(condition.get("cup_size_scale", 1.0)) + CLEARANCE
        yaw = float(condition.get("trash_yaw_rad", 0.0))
        best, best_margin = np.zeros(2), -np.inf
        for _ in range(20):
            azimuth = float(rng.uniform(-np.pi, np.pi))
            shift = level.cup_shift_m * np.array([np.cos(azimuth), np.sin(azimuth)])
            moved = cup_xy + shift
            r = float(np.hypot(*moved))
            margin = min(square_distance(moved, trash_xy, half, yaw) - reach, r - GRASP_REACH[0], GRASP_REACH[1] - r)
            if margin > best_margin:
                best, best_margin = shift, margin
            if margin >= 0:
                break
        out.update(cup_shift_at_s=at, cup_shift_m=[float(v) for v in best])
    if level.bin_shift_m > 0:
        after = float(rng.uniform(*BIN_SHIFT_AFTER_LIFT))
        azimuth = float(rng.uniform(-np.pi, np.pi))
        out.update(bin_shift_after_lift_s=after,
                   bin_shift_m=[float(v) for v in level.bin_shift_m * np.array([np.cos(azimuth), np.sin(azimuth)])])
    return out


class CupShift:
    """The cup (and the balls in it) moved on the table by ``cup_shift_m`` (2,) [m] at the first physics
    step that starts at or after ``cup_shift_at_s``, by setting their free joints' positions (their
    orientation, height and velocity kept). Not done, and reported so, if the cup then touches the arm
    or the fingers are down at the rim (the tcp below :data:`CUP_HEIGHT` + :data:`FINGERS_BELOW_TCP` +
    1 cm): the cup is moved as a thing at rest on the table, never out of or into the gripper."""

    name = "cup_shift"

    def __init__(self, model: mujoco.MjModel, condition: dict[str, Any]) -> None:
        self.ids = SceneIds.of(model)
        self.tcp = int(arm_index(model).tcp)
        self.at = float(condition["cup_shift_at_s"])
        self.shift = np.asarray(condition["cup_shift_m"], dtype=float)
        self._is_cup = np.zeros(model.ngeom, dtype=bool)
        self._is_cup[self.ids.cup_geoms] = True
        self._is_arm = np.isin(model.geom_bodyid, [body_id(model, n) for n in ARM_BODIES])
        self.done: dict[str, Any] | None = None

    def touches_arm(self, data: mujoco.MjData) -> bool:
        """Whether a contact of the last step joins a cup geom and an arm geom."""
        if data.ncon == 0:
            return False
        g = data.contact.geom  # (ncon, 2)
        cup, arm = self._is_cup, self._is_arm
        return bool(np.any((cup[g[:, 0]] & arm[g[:, 1]]) | (cup[g[:, 1]] & arm[g[:, 0]])))

    def __call__(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        if self.done is not None or data.time < self.at:
            return
        t, tcp_z = float(data.time), float(data.site_xpos[self.tcp][2])
        if self.touches_arm(data):
            self.done = {"applied": False, "at_s": t, "why": "the cup touched the arm"}
            return
        if tcp_z < CUP_HEIGHT + FINGERS_BELOW_TCP + 0.01:
            why = f"the fingers were down at the cup (tcp {100 * tcp_z:.1f} cm up)"
            self.done = {"applied": False, "at_s": t, "why": why}
            return
        before = data.qpos[self.ids.cup_qpos:self.ids.cup_qpos + 2].copy()
        dof = int(model.jnt_dofadr[model.body_jntadr[self.ids.cup]])
        speed = float(np.linalg.norm(data.qvel[dof:dof + 3]))
        for adr in (self.ids.cup_qpos, *self.ids.ball_qpos):
            data.qpos[adr:adr + 2] += self.shift
        self.done = {"applied": True, "at_s": t, "from_xy": [float(v) for v in before],
                     "to_xy": [float(v) for v in data.qpos[self.ids.cup_qpos:self.ids.cup_qpos + 2]],
                     "cup_speed_before_m_s": speed}

    def report(self) -> dict[str, Any]:
        return self.done or {"applied": False, "why": "the trial ended before the moment"}


class BinShift:
    """The bin, fixed to the table, moved by ``bin_shift_m`` (2,) [m] (its body position in the trial's
    model) ``bin_shift_after_lift_s`` after the cup was first lifted (its bottom :data:`LIFT_HEIGHT`
    above the table, the score's lift): during the carry, with nothing in or on the bin."""

    name = "bin_shift"

    def __init__(self, model: mujoco.MjModel, condition: dict[str, Any]) -> None:
        self.ids = SceneIds.of(model)
        self.after = float(condition["bin_shift_after_lift_s"])
        self.shift = np.asarray(condition["bin_shift_m"], dtype=float)
        self.lifted_at: float | None = None
        self.done: dict[str, Any] | None = None

    def __call__(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        if self.done is not None:
            return
        if self.lifted_at is None:
            if data.geom_xpos[self.ids.cup_bottom][2] - CUP_BOTTOM_HALF >= LIFT_HEIGHT:
                self.lifted_at = float(data.time)
            return
        if data.time >= self.lifted_at + self.after:
            before = model.body_pos[self.ids.trash, :2].copy()
            model.body_pos[self.ids.trash, :2] += self.shift
            self.done = {"applied": True, "at_s": float(data.time), "lifted_at_s": self.lifted_at,
                         "from_xy": [float(v) for v in before],
                         "to_xy": [float(v) for v in model.body_pos[self.ids.trash, :2]]}

    def report(self) -> dict[str, Any]:
        if self.done is not None:
            return self.done
        return {"applied": False, "why": "the cup was never lifted" if self.lifted_at is None
                else "the trial ended before the moment"}


def shift_events(model: mujoco.MjModel, condition: dict[str, Any]) -> list[Any]:
    """The condition's cup and bin moves as events (:class:`~lfd_sim.tasks.pushes.Perturber`)."""
    out: list[Any] = []
    if "cup_shift_at_s" in condition:
        out.append(CupShift(model, condition))
    if "bin_shift_after_lift_s" in condition:
        out.append(BinShift(model, condition))
    return out
