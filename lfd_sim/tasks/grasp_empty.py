"""Experiment II (thesis section 4.3): grasp the cup, empty its balls into the trash bin.

Scene set-up (placing the cup, its balls and the bin), the documented placement regions, and
scoring from the simulated physical state only. :data:`TASK` is the registered task
(``lfd_sim.tasks.get("grasp-empty")``).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any, Callable, NamedTuple

import mujoco
import numpy as np

from lfd_sim.core.errors import InputError
from lfd_sim.sim.model import arm_index, body_id, geom_id
from lfd_sim.tasks.base import Task

BALL_COUNT = 12
CUP_BOTTOM_HALF = 0.002  # [m] half thickness of the cup's bottom plate
TRASH_INNER_HALF = 0.09  # [m] half width of the bin's inside
TRASH_WALL_HEIGHT = 0.07  # [m]
LIFT_HEIGHT = 0.05  # [m] the cup's bottom must rise this far above the table while held
SUCCESS_FRACTION = 0.8  # of the balls in the bin
POUR_ROLL_START = np.deg2rad(3.0)  # [rad] joint 5 rolled this far from its start: the pour has begun
# The stricter success (issue 13). A drop: the cup's grasp point (the tcp's place on the cup at the
# lift) is this far from the tcp before the pour is over; a cup turning in the grip moves it little.
DROP_DRIFT_M = 0.02  # [m]
# A collision: the arm or the cup pushes the bin hard enough to slide it, or the arm strikes the table.
# The bin, fixed in the model, is taken to be a 0.21 kg polypropylene box (0.19 m x 0.19 m x 7 cm,
# 2.5 mm walls) with static friction 0.4 on the table: it starts to slide at mu m g = 0.82 N. It is
# integrated as a sliding block under the horizontal contact force; a slide over 5 mm is a collision.
BIN_MASS_KG = 0.21
BIN_TABLE_FRICTION = 0.4
BIN_SLIDE_LIMIT_M = 0.005
TABLE_FORCE_N = 20.0  # [N] normal force of an arm link on the table (assumed: a strike, not a touch)


@dataclass(frozen=True)
class Region:
    """An annular sector of the table around the base axis: radius [m] and azimuth [rad] ranges."""

    radius: tuple[float, float]
    azimuth: tuple[float, float]

    def contains(self, xy: np.ndarray, tol: float = 1e-9) -> bool:
        r = float(np.hypot(xy[0], xy[1]))
        a = float(np.arctan2(xy[1], xy[0]))
        return (self.radius[0] - tol <= r <= self.radius[1] + tol) and (self.azimuth[0] - tol <= a <= self.azimuth[1] + tol)

    def sample(self, rng: np.random.Generator) -> np.ndarray:
        """A point (2,) [m] drawn uniformly by area."""
        r2 = rng.uniform(self.radius[0] ** 2, self.radius[1] ** 2)
        a = rng.uniform(*self.azimuth)
        return np.sqrt(r2) * np.array([np.cos(a), np.sin(a)])

    def describe(self) -> str:
        return (f"radius {self.radius[0]:.2f}-{self.radius[1]:.2f} m, azimuth "
                f"{np.rad2deg(self.azimuth[0]):.0f} to {np.rad2deg(self.azimuth[1]):.0f} deg")


# Documented regions. A horizontal side grasp reaches 0.44-0.59 m from the base axis at 5 cm above
# the table (the grasp), 0.445-0.63 m at 12 cm (above the cup) and 0.465-0.635 m at 16 cm (carrying
# and pouring); see assets/README.md. The cup region lies inside all three with 1 cm margins; its
# arc is 21.8 cm long at its inner radius and it is 10 cm deep. The bin's region is 10 cm deep and at
# least 22 cm long; the two are at least 17 cm apart centre to centre, so the arm must carry the cup.
CUP_REGION = Region(radius=(0.48, 0.58), azimuth=(np.deg2rad(10.0), np.deg2rad(36.0)))
TRASH_REGION = Region(radius=(0.49, 0.59), azimuth=(np.deg2rad(-38.0), np.deg2rad(-12.0)))


class Placement(NamedTuple):
    cup_xy: np.ndarray  # (2,) [m]
    trash_xy: np.ndarray  # (2,) [m]

    def to_dict(self) -> dict[str, list[float]]:
        return {"cup_xy": [float(v) for v in self.cup_xy], "trash_xy": [float(v) for v in self.trash_xy]}


def sample_placement(rng: np.random.Generator) -> Placement:
    return Placement(CUP_REGION.sample(rng), TRASH_REGION.sample(rng))


def check_placement(placement: Placement, allow_outside: bool = False) -> None:
    """Refuse a placement outside the documented regions (unless ``allow_outside``)."""
    if allow_outside:
        return
    for name, xy, region in (("cup", placement.cup_xy, CUP_REGION), ("trash", placement.trash_xy, TRASH_REGION)):
        if not region.contains(np.asarray(xy)):
            raise InputError(f"{name} position {np.round(xy, 3).tolist()} m is outside its region "
                             f"({region.describe()}); pass allow_outside / --allow-outside to try it anyway")


@dataclass(frozen=True)
class SceneIds:
    cup: int
    cup_qpos: int
    cup_bottom: int
    trash: int
    balls: np.ndarray  # (12,) body ids
    ball_qpos: np.ndarray  # (12,) qpos addresses of the balls' free joints
    pads: np.ndarray  # (2,) geom ids
    cup_geoms: np.ndarray  # geom ids of the cup

    @staticmethod
    def of(model: mujoco.MjModel) -> "SceneIds":
        cup = body_id(model, "cup")
        balls = np.array([body_id(model, f"ball{i:02d}") for i in range(BALL_COUNT)])
        jnt = lambda b: model.body_jntadr[b]  # noqa: E731
        return SceneIds(cup=cup, cup_qpos=int(model.jnt_qposadr[jnt(cup)]),
                        cup_bottom=geom_id(model, "cup_bottom"),
                        trash=body_id(model, "trash"), balls=balls,
                        ball_qpos=np.array([model.jnt_qposadr[jnt(b)] for b in balls]),
                        pads=np.array([geom_id(model, n) for n in ("pad_left", "pad_right")]),
                        cup_geoms=np.flatnonzero(model.geom_bodyid == cup))


def place_objects(model: mujoco.MjModel, data: mujoco.MjData, placement: Placement) -> None:
    """Put the cup (with its balls, in their arrangement of the MJCF) and the bin at ``placement``.

    Done before a trial starts: the bin is fixed to the table, so its position is set in the model;
    the cup and balls are free bodies, set through their free joints' qpos. The cup is turned to
    face the base axis (a stave faces each finger pad).
    """
    ids = SceneIds.of(model)
    cup0 = model.qpos0[ids.cup_qpos:ids.cup_qpos + 3].copy()
    cup_xy = np.asarray(placement.cup_xy, dtype=float)
    yaw = float(np.arctan2(cup_xy[1], cup_xy[0]))
    quat = np.array([np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)])
    data.qpos[ids.cup_qpos:ids.cup_qpos + 3] = [cup_xy[0], cup_xy[1], cup0[2]]
    data.qpos[ids.cup_qpos + 3:ids.cup_qpos + 7] = quat
    rot = np.array([[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]])
    for adr in ids.ball_qpos:
        rel = model.qpos0[adr:adr + 3] - cup0
        data.qpos[adr:adr + 2] = cup_xy + rot @ rel[:2]
        data.qpos[adr + 2] = model.qpos0[adr + 2]
        data.qpos[adr + 3:adr + 7] = [1, 0, 0, 0]
    model.body_pos[ids.trash] = [placement.trash_xy[0], placement.trash_xy[1], 0.0]
    data.qvel[:] = 0
    mujoco.mj_forward(model, data)


class GraspMonitor:
    """Watches a rollout (call at every recorded sample): is the cup held by both pads, and how high."""

    def __init__(self, model: mujoco.MjModel) -> None:
        self.model = model
        self.ids = SceneIds.of(model)
        self._is_cup = np.zeros(model.ngeom, dtype=bool)  # geom id -> part of the cup
        self._is_cup[self.ids.cup_geoms] = True
        self.max_held_height = 0.0  # [m] highest bottom of the cup while held by both pads
        self.held_samples = 0
        self.released_after_lift = False
        self.max_tilt_before_pour = 0.0  # [rad] of the cup's axis from vertical, while held, before joint 5 rolls
        self._lifted = False
        self._roll0: float | None = None
        self._q5 = int(arm_index(model).qpos[4])  # joint 5, the roll that pours
        self._tcp = int(arm_index(model).tcp)
        # the stricter success: a drop before the pour is over, a collision with the bin or the table
        self.dropped: str | None = None
        self.collision: str | None = None
        self.max_bin_force_n = 0.0  # [N] largest horizontal push of the arm or cup on the bin
        self.max_table_force_n = 0.0  # [N] largest normal force of an arm link on the table
        self.bin_slide_m = 0.0  # [m] how far the bin would have slid
        self._bin_v = 0.0
        self._grasp_point: np.ndarray | None = None  # (3,) the tcp in the cup's frame at the lift
        self._poured = False
        self._pour_over = False
        from lfd_sim.tasks.conditions import ARM_BODIES

        arm = np.isin(model.geom_bodyid, [body_id(model, n) for n in ARM_BODIES])
        self._pushes_bin = arm | self._is_cup  # geom id -> arm or cup
        self._is_arm = arm
        self._is_bin = model.geom_bodyid == self.ids.trash
        self._table = geom_id(model, "table")

    def held(self, data: mujoco.MjData) -> bool:
        """Both finger pads touch the cup (any of its geoms) in this step's contacts."""
        if data.ncon == 0:
            return False
        g = data.contact.geom  # (ncon, 2) geom ids of the active contacts
        # a contact counts for a pad when its other geom is the cup's, whichever side the pad is on
        return all(bool(np.any(((g[:, 0] == pad) & self._is_cup[g[:, 1]]) | ((g[:, 1] == pad) & self._is_cup[g[:, 0]])))
                   for pad in self.ids.pads)

    def __call__(self, data: mujoco.MjData) -> None:
        bottom = float(data.geom_xpos[self.ids.cup_bottom][2]) - CUP_BOTTOM_HALF
        roll = float(data.qpos[self._q5])
        self._roll0 = roll if self._roll0 is None else self._roll0
        turned = abs(roll - self._roll0) >= POUR_ROLL_START
        self._poured = self._poured or turned
        self._pour_over = self._pour_over or (self._poured and not turned)
        if self._grasp_point is not None and not self._pour_over and self.dropped is None:
            point = data.xpos[self.ids.cup] + data.xmat[self.ids.cup].reshape(3, 3) @ self._grasp_point
            drift = float(np.linalg.norm(point - data.site_xpos[self._tcp]))
            if drift > DROP_DRIFT_M:
                self.dropped = (f"the cup left the grip at t = {data.time:.2f} s, before the pour was over "
                                f"(its grasp point {100 * drift:.1f} cm from the tcp)")
        if self.held(data):
            self.held_samples += 1
            self.max_held_height = max(self.max_held_height, bottom)
            if not self._lifted and bottom >= LIFT_HEIGHT:
                rel = data.site_xpos[self._tcp] - data.xpos[self.ids.cup]
                self._grasp_point = data.xmat[self.ids.cup].reshape(3, 3).T @ rel
            self._lifted = self._lifted or bottom >= LIFT_HEIGHT
            if abs(roll - self._roll0) < POUR_ROLL_START:
                tilt = float(np.arccos(np.clip(data.xmat[self.ids.cup][8], -1.0, 1.0)))
                self.max_tilt_before_pour = max(self.max_tilt_before_pour, tilt)
        elif self._lifted and bottom > 0.01:
            self.released_after_lift = True  # let go of (or dropped) the cup in the air

    def contacts(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Call before every physics step (the contacts of the step before): the arm's and the cup's
        push on the bin, integrated as the bin's slide (:data:`BIN_MASS_KG`, :data:`BIN_TABLE_FRICTION`),
        and the arm's force on the table."""
        dt = model.opt.timestep
        push = np.zeros(3)
        if data.ncon:
            g = data.contact.geom  # (ncon, 2)
            on_bin = (self._pushes_bin[g[:, 0]] & self._is_bin[g[:, 1]]) | (self._pushes_bin[g[:, 1]] & self._is_bin[g[:, 0]])
            on_table = (self._is_arm[g[:, 0]] & (g[:, 1] == self._table)) | (self._is_arm[g[:, 1]] & (g[:, 0] == self._table))
            f = np.zeros(6)
            for i in np.flatnonzero(on_bin | on_table):
                mujoco.mj_contactForce(model, data, int(i), f)
                if on_table[i]:
                    self.max_table_force_n = max(self.max_table_force_n, float(f[0]))
                    if f[0] > TABLE_FORCE_N and self.collision is None:
                        self.collision = f"an arm link struck the table with {f[0]:.0f} N at t = {data.time:.2f} s"
                elif self.dropped is None or not (self._is_cup[g[i, 0]] or self._is_cup[g[i, 1]]):
                    # a dropped cup that lands on the bin is the drop's consequence, not a collision;
                    # the contact frame's rows are the normal and the two tangents, in world coordinates
                    world = data.contact.frame[i].reshape(3, 3).T @ f[:3]
                    push += world if self._is_bin[g[i, 1]] else -world  # on geom 2 (the normal points 1 -> 2)
        horizontal = float(np.hypot(push[0], push[1]))
        self.max_bin_force_n = max(self.max_bin_force_n, horizontal)
        grip = BIN_TABLE_FRICTION * BIN_MASS_KG * 9.81
        self._bin_v = max(0.0, self._bin_v + (horizontal - grip) / BIN_MASS_KG * dt)
        self.bin_slide_m += self._bin_v * dt
        if self.bin_slide_m > BIN_SLIDE_LIMIT_M and self.collision is None:
            self.collision = (f"the arm or cup pushed the bin {1e3 * self.bin_slide_m:.0f} mm along the table "
                              f"(horizontal force up to {self.max_bin_force_n:.1f} N) by t = {data.time:.2f} s")


def balls_in_trash(model: mujoco.MjModel, data: mujoco.MjData, inner_half: float = TRASH_INNER_HALF) -> int:
    """Balls whose centres lie inside the bin (within its inner walls of half width ``inner_half`` [m],
    in the bin's own frame, below the rim)."""
    ids = SceneIds.of(model)
    rel = data.xpos[ids.balls] - model.body_pos[ids.trash]
    if np.any(model.body_quat[ids.trash] != [1.0, 0.0, 0.0, 0.0]):  # a turned bin: into its frame
        rel = rel @ data.xmat[ids.trash].reshape(3, 3)
    inside = (np.abs(rel[:, 0]) < inner_half) & (np.abs(rel[:, 1]) < inner_half) & \
             (rel[:, 2] > 0) & (rel[:, 2] < TRASH_WALL_HEIGHT)
    return int(inside.sum())


@dataclass(frozen=True)
class GraspScore:
    lifted: bool
    balls_in_trash: int
    balls_total: int
    success: bool
    failure: str | None  # missed grasp, collision, dropped, slip, spill outside, unreachable, joint limit, diverged
    cup_xy: tuple[float, float]
    trash_xy: tuple[float, float]
    max_lift_m: float
    detail: str | None = None  # the failure's circumstances, for people
    max_tilt_before_pour_deg: float = 0.0  # the cup's largest tilt while carried, before the pour
    max_bin_force_n: float = 0.0  # [N] largest horizontal push of the arm or cup on the bin
    max_table_force_n: float = 0.0  # [N] largest normal force of an arm link on the table

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def score(model: mujoco.MjModel, data: mujoco.MjData, monitor: GraspMonitor, placement: Placement,
          diverged: str | None = None, unreachable: str | None = None,
          inner_half: float = TRASH_INNER_HALF) -> GraspScore:
    """Score a finished (and settled) trial from the physical state.

    A success lifts the cup, holds it until the pour is over (else ``dropped``, whatever lands in the
    bin), pushes neither the bin nor the table (else ``collision``) and leaves at least
    :data:`SUCCESS_FRACTION` of the balls in the bin.
    """
    cup_xy = (float(placement.cup_xy[0]), float(placement.cup_xy[1]))
    trash_xy = (float(placement.trash_xy[0]), float(placement.trash_xy[1]))
    if unreachable is not None:
        return GraspScore(False, 0, BALL_COUNT, False, "unreachable", cup_xy, trash_xy, 0.0, unreachable)
    lifted = monitor.max_held_height >= LIFT_HEIGHT
    n_in = balls_in_trash(model, data, inner_half) if diverged is None else 0
    success = (diverged is None and lifted and n_in >= SUCCESS_FRACTION * BALL_COUNT and monitor.dropped is None
               and monitor.collision is None)
    failure, detail = None, diverged
    if diverged is not None:
        failure = "diverged"
    elif not success:
        if not lifted:
            failure = "missed grasp"
        elif monitor.dropped is not None:
            failure, detail = "dropped", monitor.dropped
        elif monitor.collision is not None:
            failure, detail = "collision", monitor.collision
        elif monitor.released_after_lift and n_in < SUCCESS_FRACTION * BALL_COUNT:
            failure = "slip"
        else:
            failure = "spill outside"
    return GraspScore(lifted, n_in, BALL_COUNT, success, failure, cup_xy, trash_xy, monitor.max_held_height, detail,
                      float(np.rad2deg(monitor.max_tilt_before_pour)), monitor.max_bin_force_n,
                      monitor.max_table_force_n)


# --- new placements --------------------------------------------------------------------------------

FIXED_PLACEMENT = Placement(np.array([0.53 * np.cos(np.deg2rad(24.0)), 0.53 * np.sin(np.deg2rad(24.0))]),
                            np.array([0.54 * np.cos(np.deg2rad(-24.0)), 0.54 * np.sin(np.deg2rad(-24.0))]))
NOVELTY = 0.03  # [m] a new placement's cup and bin each lie at least this far from every demonstrated one


def placement_of(demo: Any) -> Placement:
    """Where the cup and bin stood (xy [m]) in a grasp-empty demonstration."""
    return Placement(np.asarray(demo.objects["cup"][:2]), np.asarray(demo.objects["trash"][:2]))


def trial_placements(n: int, seed: int, randomize: bool, demos: Any) -> list[Placement]:
    """New placements: drawn from the regions (each trial from its own child of ``seed``) or one fixed.

    Never near one used by a demonstration: a draw whose cup or bin lies within :data:`NOVELTY` of a
    demonstrated cup or bin is redrawn.
    """
    used = [(d.objects["cup"][:2], d.objects["trash"][:2]) for d in demos.demos]
    if not randomize:
        return [FIXED_PLACEMENT] * n
    out = []
    for child in np.random.SeedSequence([seed, 1]).spawn(n):
        rng = np.random.default_rng(child)
        while True:
            p = sample_placement(rng)
            if all(np.linalg.norm(p.cup_xy - c) >= NOVELTY and np.linalg.norm(p.trash_xy - t) >= NOVELTY
                   for c, t in used):
                break
        out.append(p)
    return out


def placement_condition(p: Placement) -> dict[str, list[float]]:
    return {"cup_xy": [float(v) for v in p.cup_xy], "trash_xy": [float(v) for v in p.trash_xy]}


def condition_placement(condition: dict[str, Any]) -> Placement:
    return Placement(np.array(condition["cup_xy"], dtype=float), np.array(condition["trash_xy"], dtype=float))


def score_record(score: GraspScore) -> dict[str, Any]:
    """A trial record's task fields (JSON-ready) from its score."""
    return {"success": bool(score.success), "failure": score.failure, "detail": score.detail,
            "balls_in_trash": int(score.balls_in_trash), "balls_total": int(score.balls_total),
            "lifted": bool(score.lifted), "max_lift_m": float(score.max_lift_m),
            "max_tilt_before_pour_deg": float(score.max_tilt_before_pour_deg),
            "max_bin_force_n": float(score.max_bin_force_n), "max_table_force_n": float(score.max_table_force_n),
            "cup_xy": list(score.cup_xy), "trash_xy": list(score.trash_xy)}


class GraspScorer:
    """The trials' scoring as an episode goes (:class:`~lfd_sim.tasks.base.EpisodeScorer`): the
    :class:`GraspMonitor` at every sample, :func:`score` of the state at any moment."""

    def __init__(self, model: mujoco.MjModel, placement: Placement) -> None:
        self.monitor = GraspMonitor(model)
        self.placement = placement

    def observe(self, data: mujoco.MjData) -> None:
        self.monitor(data)

    def result(self, model: mujoco.MjModel, data: mujoco.MjData, diverged: str | None = None) -> dict[str, Any]:
        return score_record(score(model, data, self.monitor, self.placement, diverged=diverged))


# --- the registered task ---------------------------------------------------------------------------

class GraspEmptyTask(Task):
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
    episode_seconds = 25.0  # a demonstration lasts 13-18 s, then 1.5 s of settling

    def start(self, condition: dict[str, Any]) -> tuple[np.ndarray, float]:
        """The teacher's nominal start posture (0.53 m out, 0.25 m up), fingers open."""
        from lfd_sim.teach.grasp_empty import OPEN_GAP, start_posture

        return start_posture(self.kinematics(), None)[0], OPEN_GAP

    def prepare(self, model: mujoco.MjModel, data: mujoco.MjData, condition: dict[str, Any]) -> None:
        from lfd_sim.teach.grasp_empty import prepare_scene

        prepare_scene(model, data, condition_placement(condition))

    def scorer(self, model: mujoco.MjModel, condition: dict[str, Any], demos: Any = None) -> GraspScorer:
        return GraspScorer(model, condition_placement(condition))

    def demonstrations(self, n: int, seed: int = 0, progress: Callable[[int, int], None] | None = None,
                       conditions: list[dict[str, Any]] | None = None, **teacher: Any) -> Any:
        """``conditions``: where each demonstration places the objects (None: drawn from the regions)."""
        from lfd_sim.teach.grasp_empty import demonstrations

        placements = None if conditions is None else [condition_placement(c) for c in conditions]
        return demonstrations(n, seed=seed, progress=progress, placements=placements, **teacher)

    def teacher_options(self, level: Any) -> dict[str, Any]:
        teacher = getattr(level, "teacher", "proficient")
        return {} if teacher == "proficient" else {"profile": teacher}

    def fixed_condition(self) -> dict[str, Any]:
        return placement_condition(FIXED_PLACEMENT)

    def check_condition(self, condition: dict[str, Any], allow_outside: bool = False) -> None:
        check_placement(condition_placement(condition), allow_outside)

    def describe(self, record: dict[str, Any]) -> str:
        return f" ({record['balls_in_trash']}/{record['balls_total']} balls)"

    def condition_at(self, objects_xy: dict[str, Any]) -> dict[str, Any]:
        return placement_condition(Placement(np.asarray(objects_xy["cup"], dtype=float),
                                             np.asarray(objects_xy["trash"], dtype=float)))

    def teacher_summary(self, demos: Any) -> str:
        ok = sum(bool(d.outcome.get("success")) for d in demos.demos)
        t = demos.task_params.get("teacher")
        if t:  # a profiled teacher keeps its failures out of the set and counts them
            return (f"teacher {t['profile']}: {len(demos.demos)} kept of {t['attempts']} tries "
                    f"({len(t['discarded'])} discarded, success {100 * t['teacher_success_rate']:.0f}%)")
        return f"teacher success {ok}/{len(demos.demos)}"

    def conditions(self, n: int, seed: int, demos: Any, level: Any = None) -> list[dict[str, Any]]:
        return self.varied([placement_condition(p) for p in trial_placements(n, seed, True, demos)], seed, level)

    def vary(self, condition: dict[str, Any], level: Any, rng: np.random.Generator) -> dict[str, Any]:
        """The arm's calibration and dynamics (:meth:`Task.vary`), then the perception error and the
        objects' yaw, sizes, mass and friction (:func:`lfd_sim.tasks.grasp_conditions.draw_objects`)."""
        from lfd_sim.tasks.grasp_conditions import draw_objects

        out = super().vary(condition, level, rng)
        return {**out, **draw_objects(level, condition, rng)} if level is not None else out

    def play_model(self, condition: dict[str, Any]) -> mujoco.MjModel:
        from lfd_sim.tasks.grasp_conditions import OBJECT_KEYS, apply_objects

        model = super().play_model(condition)
        if any(k in condition for k in OBJECT_KEYS):
            if model is self.model():
                import copy

                model = copy.deepcopy(model)
            apply_objects(model, condition)
        return model

    def demonstrated_conditions(self, demos: Any) -> list[dict[str, Any]]:
        return [placement_condition(placement_of(d)) for d in demos.demos]

    def objects_for(self, condition: dict[str, Any]) -> dict[str, np.ndarray]:
        """Where the method is told the objects stand: the perceived positions where the condition has a
        perception error, else the true ones."""
        p = condition_placement(condition)
        cup = condition.get("perceived_cup_xy", p.cup_xy)
        trash = condition.get("perceived_trash_xy", p.trash_xy)
        return {"cup": np.append(np.asarray(cup, dtype=float), 0.0), "trash": np.append(np.asarray(trash, dtype=float), 0.0)}

    def play(self, plan: Any, condition: dict[str, Any], demos: Any, on_sample: Any = None,
             on_step: Any = None) -> Any:
        """Place the objects, play the plan through the servos, settle, score; a failed trial whose plan
        the method knows to miss a tight target (or to be clipped at a joint limit) is put down to that."""
        from dataclasses import replace

        from lfd_sim.sim.plan import servo_trajectory
        from lfd_sim.tasks.base import TrialResult
        from lfd_sim.teach.grasp_empty import run_trial

        from lfd_sim.tasks.grasp_conditions import bin_inner_half

        traj = servo_trajectory(plan)
        trial = run_trial(self.play_model(condition), condition_placement(condition), traj, plan.joints[0],
                          gripper_start=float(traj.gripper[0]), on_sample=on_sample, on_step=on_step,
                          inner_half=bin_inner_half(TRASH_INNER_HALF, condition))
        s = trial.score
        if not s.success and s.failure != "diverged":  # the physics decides; the method may know why
            if plan.unreachable is not None:
                s = replace(s, failure="unreachable", detail=plan.unreachable)
            elif plan.clipped:
                s = replace(s, failure="joint limit",
                            detail=f"{plan.clipped} reproduction steps clipped at a joint limit ({s.failure} followed)")
        realised = {k: v for k, v in condition.items() if k not in ("cup_xy", "trash_xy")}
        extra = {"realised": realised} if realised else {}  # nominal: today's record
        return TrialResult({**score_record(s), **dict(plan.info), **extra}, trial.log)

    def failed(self, condition: dict[str, Any], failure: str, detail: str) -> dict[str, Any]:
        p = condition_placement(condition)
        s = GraspScore(False, 0, BALL_COUNT, False, failure, (float(p.cup_xy[0]), float(p.cup_xy[1])),
                       (float(p.trash_xy[0]), float(p.trash_xy[1])), 0.0, detail)
        return score_record(s)


TASK = GraspEmptyTask()
