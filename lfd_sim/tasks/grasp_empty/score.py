"""Experiment II's score, from the simulated physical state only.

:class:`GraspMonitor` watches a rollout (held by both pads, how high, a drop before the pour is over,
the arm's or cup's push on the bin and the table); :func:`score` reads the settled state. The
stricter success of issue 13 and its thresholds are documented with the constants below.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import mujoco
import numpy as np

from lfd_sim.sim.model import TCP_SITE, arm_index, body_id, geom_id
from lfd_sim.sim.native import NativePlayback, Probe, contact, frame, rotation
from lfd_sim.tasks.conditions import ARM_BODIES
from lfd_sim.tasks.grasp_empty.scene import (
    BALL_COUNT,
    CUP_BOTTOM_HALF,
    TRASH_INNER_HALF,
    TRASH_WALL_HEIGHT,
    Placement,
    SceneIds,
)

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


def pads_touch(data: mujoco.MjData, pads: np.ndarray, is_object: np.ndarray) -> int:
    """How many of the finger ``pads`` (geom ids) touch the object (``is_object``: (ngeom,) bool, its
    geoms) in this step's contacts: 2 is a hold, 0 a release."""
    if data.ncon == 0:
        return 0
    g = data.contact.geom  # (ncon, 2) geom ids of the active contacts
    # a contact counts for a pad when its other geom is the object's, whichever side the pad is on
    return sum(bool(np.any(((g[:, 0] == pad) & is_object[g[:, 1]]) | ((g[:, 1] == pad) & is_object[g[:, 0]])))
               for pad in pads)


class GraspMonitor:
    """Watches a rollout (call at every recorded sample): is the cup held by both pads, and how high.

    ``ids``: the cup it watches (default the scene's one cup, ``SceneIds.of(model)``). ``pour_while_held``:
    joint 5's roll is this cup's pour only while the cup is held and lifted (a scene with several cups,
    where the arm pours one cup while the other stands on the table; default False: any roll, as
    grasp-empty has always counted it). ``pushers``: geoms other than the arm's and this cup's whose push
    on the bin :meth:`contacts` weighs too ((ngeom,) bool; default none).
    """

    def __init__(self, model: mujoco.MjModel, ids: SceneIds | None = None, pour_while_held: bool = False,
                 pushers: np.ndarray | None = None) -> None:
        self.model = model
        self.ids = SceneIds.of(model) if ids is None else ids
        self.pour_while_held = pour_while_held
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
        self._pusher: tuple[str, float] | None = None  # the body with the largest push on the bin, and it [N]
        self._grasp_point: np.ndarray | None = None  # (3,) the tcp in the cup's frame at the lift
        # a missed grasp's account: the tcp's closest approach to the cup's axis before it was first
        # held [m], when [s] and how high above the cup's base [m]; which pads ever touched the cup
        self.nearest_axis_m = float("inf")
        self.nearest_time = 0.0
        self.nearest_height_m = 0.0
        self.pads_touched = [False, False]  # left, right
        self.first_held_time: float | None = None
        self._poured = False
        self._pour_over = False
        arm = np.isin(model.geom_bodyid, [body_id(model, n) for n in ARM_BODIES])
        self._is_bin = model.geom_bodyid == self.ids.trash
        # geom pair -> 1: arm or cup on the bin, 2: arm on the table (either order), 0: neither; one
        # lookup per step instead of eight masks (the same contacts, in the same order)
        table = np.zeros(model.ngeom, dtype=bool)
        self._table = geom_id(model, "table")
        table[self._table] = True
        on_bin = np.outer(arm | self._is_cup | (False if pushers is None else pushers), self._is_bin)
        on_table = np.outer(arm, table)
        self._pair = (on_bin | on_bin.T).astype(np.int8) + 2 * (on_table | on_table.T).astype(np.int8)

    def touching(self, data: mujoco.MjData) -> tuple[bool, bool]:
        """Whether the left and the right finger pad touch the cup (any of its geoms) in this step's contacts."""
        left, right = (pads_touch(data, [pad], self._is_cup) == 1 for pad in self.ids.pads)
        return left, right

    def held(self, data: mujoco.MjData) -> bool:
        """Both finger pads touch the cup (any of its geoms) in this step's contacts."""
        return pads_touch(data, self.ids.pads, self._is_cup) == len(self.ids.pads)

    def __call__(self, data: mujoco.MjData) -> None:
        left, right = self.touching(data)
        self.observe(data.time, float(data.geom_xpos[self.ids.cup_bottom][2]), float(data.qpos[self._q5]),
                     data.xpos[self.ids.cup], data.xmat[self.ids.cup], data.site_xpos[self._tcp], left and right,
                     (left, right))

    def observe(self, time: float, bottom_z: float, roll: float, cup_pos: np.ndarray, cup_mat: np.ndarray,
                tcp_pos: np.ndarray, held: bool, pads: tuple[bool, bool] | None = None) -> None:
        """One sample: the time [s], the cup bottom geom's centre height [m] and joint 5's angle [rad]
        after the step; the cup's position (3,) [m] and rotation (9,) (row-major, as ``MjData.xmat``), the
        tcp's position (3,) [m] and :meth:`held` as ``MjData`` holds them after ``mj_step``; ``pads``: the
        left and the right pad on the cup (:meth:`touching`; ``held`` twice where not given)."""
        bottom = bottom_z - CUP_BOTTOM_HALF
        pads = (held, held) if pads is None else pads
        self.pads_touched = [self.pads_touched[0] or pads[0], self.pads_touched[1] or pads[1]]
        if self.first_held_time is None:
            if held:
                self.first_held_time = time
            else:
                axis = float(np.hypot(tcp_pos[0] - cup_pos[0], tcp_pos[1] - cup_pos[1]))
                if axis < self.nearest_axis_m:
                    self.nearest_axis_m, self.nearest_time = axis, time
                    self.nearest_height_m = float(tcp_pos[2] - cup_pos[2])
        self._roll0 = roll if self._roll0 is None else self._roll0
        turned = abs(roll - self._roll0) >= POUR_ROLL_START
        self._poured = self._poured or (turned and (not self.pour_while_held or (held and self._lifted)))
        self._pour_over = self._pour_over or (self._poured and not turned)
        if self._grasp_point is not None and not self._pour_over and self.dropped is None:
            point = cup_pos + cup_mat.reshape(3, 3) @ self._grasp_point
            gap = point - tcp_pos
            drift = float(np.sqrt(gap.dot(gap)))  # np.linalg.norm's own arithmetic, without its checks
            if drift > DROP_DRIFT_M:
                self.dropped = (f"the cup left the grip at t = {time:.2f} s, before the pour was over "
                                f"(its grasp point {100 * drift:.1f} cm from the tcp)")
        if held:
            self.held_samples += 1
            self.max_held_height = max(self.max_held_height, bottom)
            if not self._lifted and bottom >= LIFT_HEIGHT:
                rel = tcp_pos - cup_pos
                self._grasp_point = cup_mat.reshape(3, 3).T @ rel
            self._lifted = self._lifted or bottom >= LIFT_HEIGHT
            if abs(roll - self._roll0) < POUR_ROLL_START:
                tilt = float(np.arccos(min(max(cup_mat[8], -1.0), 1.0)))  # clipped as np.clip does, faster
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
            kind = self._pair[g[:, 0], g[:, 1]]  # (ncon,)
            f = np.zeros(6)
            for i in np.flatnonzero(kind):
                mujoco.mj_contactForce(model, data, int(i), f)
                if kind[i] == 2:
                    self.max_table_force_n = max(self.max_table_force_n, float(f[0]))
                    if f[0] > TABLE_FORCE_N and self.collision is None:
                        link = self._body_name(g[i, 0] if g[i, 1] == self._table else g[i, 1])
                        self.collision = f"{link} struck the table with {f[0]:.0f} N at t = {data.time:.2f} s"
                elif self.dropped is None or not (self._is_cup[g[i, 0]] or self._is_cup[g[i, 1]]):
                    # a dropped cup that lands on the bin is the drop's consequence, not a collision;
                    # the contact frame's rows are the normal and the two tangents, in world coordinates
                    world = data.contact.frame[i].reshape(3, 3).T @ f[:3]
                    push += world if self._is_bin[g[i, 1]] else -world  # on geom 2 (the normal points 1 -> 2)
                    pusher = int(g[i, 0] if self._is_bin[g[i, 1]] else g[i, 1])
                    if self._pusher is None or np.hypot(world[0], world[1]) > self._pusher[1]:
                        self._pusher = (self._body_name(pusher), float(np.hypot(world[0], world[1])))
        self._slide(float(np.hypot(push[0], push[1])), data.time, dt)

    def _slide(self, horizontal: float, time: float, dt: float) -> None:
        """One step [s] of the bin's slide under a horizontal push [N] at ``time`` [s]."""
        self.max_bin_force_n = max(self.max_bin_force_n, horizontal)
        grip = BIN_TABLE_FRICTION * BIN_MASS_KG * 9.81
        self._bin_v = max(0.0, self._bin_v + (horizontal - grip) / BIN_MASS_KG * dt)
        self.bin_slide_m += self._bin_v * dt
        if self.bin_slide_m > BIN_SLIDE_LIMIT_M and self.collision is None:
            who = self._pusher[0] if self._pusher is not None else "the arm or cup"
            self.collision = (f"{who} pushed the bin {1e3 * self.bin_slide_m:.0f} mm along the table "
                              f"(horizontal force up to {self.max_bin_force_n:.1f} N) by t = {time:.2f} s")

    def _body_name(self, geom: int) -> str:
        """The body of ``geom``, as a record names it (``link3``, ``finger_left``, ``cup``)."""
        return mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_BODY, int(self.model.geom_bodyid[geom])) or f"geom {geom}"

    def missed(self) -> str:
        """Why the cup was never lifted, in the monitor's words: how close the tcp came to the cup's axis
        before the cup was first held (when, and how high above its base), which pads touched it and
        the highest the cup rose while held by both."""
        pads = {(True, True): "both pads touched the cup", (True, False): "only the left pad touched the cup",
                (False, True): "only the right pad touched the cup", (False, False): "no pad touched the cup"}
        text = pads[tuple(self.pads_touched)]
        if self.first_held_time is not None:
            text += (f", held by both from t = {self.first_held_time:.2f} s but raised only "
                     f"{100 * self.max_held_height:.1f} cm of {100 * LIFT_HEIGHT:.0f}")
        if np.isfinite(self.nearest_axis_m):
            text += (f"; before that the tcp came within {1e3 * self.nearest_axis_m:.0f} mm of the cup's axis "
                     f"(t = {self.nearest_time:.2f} s, {100 * self.nearest_height_m:.1f} cm above its base)")
        return text

    def replay(self, run: NativePlayback) -> None:
        """Watch a native rollout (:func:`~lfd_sim.sim.native.play_native` with :data:`PROBES`): the same
        as calling this monitor at every sample and :meth:`contacts` before every step of
        :func:`~lfd_sim.sim.playback.play`, bit for bit. The samples read the probes; a step whose
        contacts touch the bin or the table (the probes count them) is recomputed exactly
        (:meth:`~lfd_sim.sim.native.NativePlayback.data_after`); the others push nothing, and only a
        sliding bin goes on slowing down."""
        model, dt, every, n = run.model, run.model.opt.timestep, run.every, run.n_steps
        twin, time = run.twin, run.time
        samples = np.arange(0, n + 1, every)
        rows = run.sensordata[samples]  # (n_samples, nsensordata)
        at = lambda p: rows[:, twin.columns(p)]  # noqa: E731  (n_samples, dim) of a probe
        sample_time = time[samples].tolist()
        bottom_z = at(Probe("pos", "geom", "cup_bottom"))[:, 2].tolist()
        roll = run.qpos[samples, self._q5].tolist()
        cup_pos, tcp_pos = at(Probe("pos", "body", "cup")), at(Probe("pos", "site", TCP_SITE))
        cup_mat = rotation(rows, twin, "body", "cup")  # (n_samples, 9)
        left, right = (at(_PROBE_HELD[0])[:, 0] > 0).tolist(), (at(_PROBE_HELD[1])[:, 0] > 0).tolist()
        touch = np.zeros(n + 1, dtype=bool)  # contacts() has a contact to weigh after this step
        for p in _PROBE_TOUCH:
            touch |= run.probe(p)[:, 0] > 0
        touch[n] = False  # no step follows the last
        done = -1  # the last step after which contacts() has been accounted for
        for j in sorted({*samples.tolist(), *np.flatnonzero(touch).tolist()}):
            for s in range(done + 1, j):  # nothing on the bin or the table between the events
                if self._bin_v <= 0.0:
                    break
                self._slide(0.0, float(time[s]), dt)
            if j % every == 0:
                i = j // every
                self.observe(sample_time[i], bottom_z[i], roll[i], cup_pos[i], cup_mat[i], tcp_pos[i],
                             left[i] and right[i], (left[i], right[i]))
            if touch[j]:
                self.contacts(model, run.data_after(j))
            elif j < n and self._bin_v > 0.0:
                self._slide(0.0, float(time[j]), dt)
            done = j
        for s in range(done + 1, n):
            if self._bin_v <= 0.0:
                break
            self._slide(0.0, float(time[s]), dt)


# what GraspMonitor.replay reads at every step of a native rollout (lfd_sim.sim.native)
_PROBE_HELD = (contact("geom", "pad_left", "body", "cup"), contact("geom", "pad_right", "body", "cup"))
_PROBE_TOUCH = (contact("subtree", ARM_BODIES[0], "body", "trash"), contact("body", "cup", "body", "trash"),
                contact("subtree", ARM_BODIES[0], "geom", "table"))  # the arm: the subtree of its first link
PROBES = (*_PROBE_HELD, *_PROBE_TOUCH, Probe("pos", "geom", "cup_bottom"), *frame("body", "cup"),
          Probe("pos", "site", TCP_SITE))


def native_ready(model: mujoco.MjModel) -> bool:
    """Whether :data:`PROBES` see what :meth:`GraspMonitor.contacts` weighs: the arm's bodies are the
    subtree of its first link (then :meth:`GraspMonitor.replay` watches a native rollout exactly)."""
    first = body_id(model, ARM_BODIES[0])
    sub = {first}
    for b in range(first + 1, model.nbody):  # MuJoCo numbers a body after its parent
        if int(model.body_parentid[b]) in sub:
            sub.add(b)
    return sub == {body_id(model, name) for name in ARM_BODIES}


def balls_in_trash(model: mujoco.MjModel, data: mujoco.MjData, inner_half: float = TRASH_INNER_HALF,
                   ids: SceneIds | None = None) -> int:
    """Balls whose centres lie inside the bin (within its inner walls of half width ``inner_half`` [m],
    in the bin's own frame, below the rim); ``ids``: whose balls (default the scene's one cup's)."""
    ids = SceneIds.of(model) if ids is None else ids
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
    failure: str | None  # missed grasp, collision, dropped, slip, spill outside, diverged; unreachable: never played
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
    n_in = balls_in_trash(model, data, inner_half, monitor.ids) if diverged is None else 0
    success = (diverged is None and lifted and n_in >= SUCCESS_FRACTION * BALL_COUNT and monitor.dropped is None
               and monitor.collision is None)
    failure, detail = None, diverged
    if diverged is not None:
        failure = "diverged"
    elif not success:
        if not lifted:
            failure, detail = "missed grasp", monitor.missed()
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
    :class:`GraspMonitor` at every sample and its contacts before every physics step (:meth:`step`),
    :func:`score` of the state at any moment; ``inner_half`` [m]: the bin's inner half width. A task
    built on grasp-empty's (two-cups) gives its own ``monitor_type`` and :meth:`result`."""

    monitor_type: type = GraspMonitor

    def __init__(self, model: mujoco.MjModel, placement: Any, inner_half: float = TRASH_INNER_HALF) -> None:
        self.monitor = self.monitor_type(model)
        self.placement = placement
        self.inner_half = inner_half

    def observe(self, data: mujoco.MjData) -> None:
        self.monitor(data)

    def step(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Before every physics step: the push on the bin and the table (:meth:`GraspMonitor.contacts`)."""
        self.monitor.contacts(model, data)

    def result(self, model: mujoco.MjModel, data: mujoco.MjData, diverged: str | None = None) -> dict[str, Any]:
        return score_record(score(model, data, self.monitor, self.placement, diverged=diverged,
                                  inner_half=self.inner_half))

