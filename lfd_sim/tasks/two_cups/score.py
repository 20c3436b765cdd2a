"""Two cups' score, from the simulated physical state only.

Each cup is watched by grasp-empty's :class:`~lfd_sim.tasks.grasp_empty.score.GraspMonitor` (held by both
pads, how high, a drop before its own pour is over) and scored by grasp-empty's
:func:`~lfd_sim.tasks.grasp_empty.score.score` (its balls in the bin); :class:`CupsMonitor` adds what two cups
bring: the cups touching each other, the arm striking a cup it is not at, and each cup's end state.
The success rule, argued from the task and written here before any method was measured:

* each cup, in either order, is grasp-empty's success: lifted (held by both pads, its bottom
  :data:`~lfd_sim.tasks.grasp_empty.score.LIFT_HEIGHT` above the table), held until its own pour is over
  (else ``dropped``), and at least :data:`~lfd_sim.tasks.grasp_empty.score.SUCCESS_FRACTION` of its own 12
  balls in the bin at the end (else ``slip`` or ``spill outside``). Either order: the goal is two empty
  cups; a person asked to empty both would not be faulted for starting with the other;
* no ``collision``: the arm never struck the table nor pushed the bin along it (grasp-empty's rule, the
  push of the arm and of both cups on the bin integrated as one bin's slide), the two cups never touched,
  and no part of the arm touched a cup while the tcp was more than :data:`AT_CUP_M` from that cup's axis
  (the open fingers' outer faces lie within 6 cm of the tcp and a cup's rim within 3.3 cm of its axis,
  so such a touch is not the hand at the cup but the arm knocking it);
* each cup is set back down: at the end no pad touches it (else ``not released``), it stands upright
  (its axis within pick-place's :data:`~lfd_sim.tasks.pick_place.score.UPRIGHT_DEG`, else ``tipped over``)
  and rests on the table (its lowest point within :data:`~lfd_sim.tasks.pick_place.score.REST_GAP` of
  it, slower than :data:`~lfd_sim.tasks.pick_place.score.REST_SPEED`, else ``not resting``: a cup left
  in the bin or on the other cup is not set down). Where on the table is not asked: the task is to empty
  the cups, and a cup set down upright is as good a few cm from where it stood.

The failure is the first of, in this order: ``diverged``; cup a's then cup b's ``missed grasp`` or
``dropped``; ``collision``; cup a's then cup b's ``slip`` or ``spill outside``; cup a's then cup b's
``not released``, ``tipped over`` or ``not resting``: grasp-empty's words in grasp-empty's order, then
pick-place's. ``failed_cup`` names the cup a failure is about (None for a collision or a divergence) and
``detail`` begins with it, so the tables read as grasp-empty's and still say which sub-goal failed.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import mujoco
import numpy as np

from lfd_sim.sim.model import arm_index, body_id
from lfd_sim.tasks.conditions import ARM_BODIES
from lfd_sim.tasks.grasp_empty.scene import (
    BALL_COUNT,
    CUP_BOTTOM_HALF,
    TRASH_INNER_HALF,
    SceneIds,
)
from lfd_sim.tasks.grasp_empty.score import (
    GraspMonitor,
    GraspScore,
    GraspScorer,
    pads_touch,
)
from lfd_sim.tasks.grasp_empty.score import score as cup_score
from lfd_sim.tasks.pick_place.score import REST_GAP, REST_SPEED, UPRIGHT_DEG
from lfd_sim.tasks.two_cups.scene import BALLS, CUPS, Placement

AT_CUP_M = 0.10  # [m] an arm touch on a cup with the tcp farther than this from the cup's axis is a knock
_FIRST = ("missed grasp", "dropped")  # a cup's failures before the collision's place in the order


def cup_label(name: str) -> str:
    """``cup_a`` -> ``cup a`` (how a record's detail names it)."""
    return name.replace("_", " ")


class CupsMonitor:
    """Watches a rollout: :meth:`observe` at every recorded sample, :meth:`contacts` before every physics
    step. ``cups[name]``: grasp-empty's monitor of each cup; the bin's slide and the arm on the table are
    weighed once, by cup a's monitor, with both cups' pushes on the bin."""

    def __init__(self, model: mujoco.MjModel) -> None:
        self.model = model
        self.ids = {name: SceneIds.of(model, name, BALLS[name]) for name in CUPS}
        is_cup = {name: model.geom_bodyid == ids.cup for name, ids in self.ids.items()}  # (ngeom,) each
        others = np.logical_or.reduce([is_cup[n] for n in CUPS[1:]])
        self.cups = {name: GraspMonitor(model, self.ids[name], pour_while_held=True,
                                        pushers=others if name == CUPS[0] else None) for name in CUPS}
        arm = np.isin(model.geom_bodyid, [body_id(model, n) for n in ARM_BODIES])
        # geom pair -> 0: neither, 1: the cups touch, 2 + k: the arm touches cup k (either order)
        a, b = (is_cup[n] for n in CUPS)
        both = np.outer(a, b)
        pair = (both | both.T).astype(np.int8)
        for k, name in enumerate(CUPS):
            on = np.outer(arm, is_cup[name])
            pair[on | on.T] = 2 + k
        self._pair = pair
        self._tcp = int(arm_index(model).tcp)
        self.collision: str | None = None

    def observe(self, data: mujoco.MjData) -> None:
        for m in self.cups.values():
            m(data)
        if data.ncon == 0 or self.collision is not None:
            return
        g = data.contact.geom  # (ncon, 2)
        kind = self._pair[g[:, 0], g[:, 1]]  # (ncon,)
        for i in np.flatnonzero(kind):
            if kind[i] == 1:
                self.collision = f"the cups touched each other at t = {data.time:.2f} s"
                return
            name = CUPS[int(kind[i]) - 2]
            cup = self.ids[name].cup
            tcp = data.site_xpos[self._tcp]
            away = float(np.hypot(*(tcp[:2] - data.xpos[cup][:2])))
            if away > AT_CUP_M:
                link = g[i, 0] if self.model.geom_bodyid[g[i, 0]] != cup else g[i, 1]
                body = mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_BODY, int(self.model.geom_bodyid[link]))
                self.collision = (f"{body} knocked {cup_label(name)} at t = {data.time:.2f} s "
                                  f"(the tcp {100 * away:.0f} cm from its axis)")
                return

    def __call__(self, data: mujoco.MjData) -> None:
        self.observe(data)

    def contacts(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Before every physics step: the push on the bin and the table (grasp-empty's, of cup a's monitor)."""
        self.cups[CUPS[0]].contacts(model, data)


@dataclass(frozen=True)
class CupEnd:
    """A cup at the end of a rollout: ``released`` (no pad touches it), its tilt [deg], its lowest
    point above the table [m] and its speed [m/s]."""

    released: bool
    tilt_deg: float
    gap_m: float
    speed_m_s: float


def cup_end(model: mujoco.MjModel, data: mujoco.MjData, ids: SceneIds) -> CupEnd:
    """What the end of a rollout says of the cup of ``ids`` (as pick-place's final state reads its cup)."""
    is_cup = model.geom_bodyid == ids.cup
    rot = data.xmat[ids.cup].reshape(3, 3)
    nz = float(np.clip(rot[2, 2], -1.0, 1.0))
    bottom = float(data.geom_xpos[ids.cup_bottom][2] - CUP_BOTTOM_HALF * nz)  # the bottom face's centre
    radius = float(model.geom_size[ids.cup_bottom][0])
    lowest = bottom - radius * np.sqrt(max(0.0, 1.0 - nz * nz))
    dof = int(model.jnt_dofadr[model.body_jntadr[ids.cup]])
    return CupEnd(pads_touch(data, ids.pads, is_cup) == 0, float(np.rad2deg(np.arccos(nz))), float(abs(lowest)),
                  float(np.linalg.norm(data.qvel[dof:dof + 3])))


def set_down(end: CupEnd) -> tuple[str, str] | None:
    """The failure and its detail of a cup that is not set back down (None: it is)."""
    if not end.released:
        return "not released", "a pad still touches it at the end"
    if end.tilt_deg > UPRIGHT_DEG:
        return "tipped over", f"its axis {end.tilt_deg:.0f} deg from vertical"
    if end.gap_m > REST_GAP or end.speed_m_s > REST_SPEED:
        return "not resting", f"{1e3 * end.gap_m:.0f} mm above the table, moving at {100 * end.speed_m_s:.1f} cm/s"
    return None


@dataclass(frozen=True)
class CupsScore:
    success: bool
    failure: str | None  # grasp-empty's and pick-place's words (the module's docstring); unreachable: never played
    detail: str | None
    failed_cup: str | None  # the cup the failure is about ("cup_a", "cup_b"), None for a collision or a divergence
    cups: dict[str, GraspScore]  # each cup's grasp-empty score (its collision: the whole rollout's, on cup a)
    ends: dict[str, CupEnd | None]  # each cup at the end (None: not known)
    trash_xy: tuple[float, float]

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def score(model: mujoco.MjModel, data: mujoco.MjData, monitor: CupsMonitor, placement: Placement,
          diverged: str | None = None, inner_half: float = TRASH_INNER_HALF) -> CupsScore:
    """Score a finished (and settled) trial from the physical state (the rule: the module's docstring)."""
    per = {name: cup_score(model, data, monitor.cups[name], placement.cup(name), diverged=diverged,
                           inner_half=inner_half) for name in CUPS}
    trash = (float(placement.trash_xy[0]), float(placement.trash_xy[1]))
    if diverged is not None:
        return CupsScore(False, "diverged", diverged, None, per, {n: None for n in CUPS}, trash)
    ends = {name: cup_end(model, data, monitor.ids[name]) for name in CUPS}
    collision = monitor.cups[CUPS[0]].collision or monitor.collision  # the bin or the table first, then the cups
    failure: tuple[str, str | None, str | None] | None = None
    for name in CUPS:
        if failure is None and per[name].failure in _FIRST:
            failure = (per[name].failure, per[name].detail, name)
    if failure is None and collision is not None:
        failure = ("collision", collision, None)
    for name in CUPS:
        if failure is None and per[name].failure is not None and per[name].failure != "collision":
            failure = (per[name].failure, per[name].detail, name)
    for name in CUPS:
        down = set_down(ends[name])
        if failure is None and down is not None:
            failure = (*down, name)
    if failure is None:
        return CupsScore(True, None, None, None, per, ends, trash)
    what, detail, cup = failure
    if cup is not None:
        n_in = per[cup].balls_in_trash
        detail = f"{cup_label(cup)}: " + (detail or f"{n_in}/{BALL_COUNT} of its balls in the bin")
    return CupsScore(False, what, detail, cup, per, ends, trash)


def score_record(s: CupsScore) -> dict[str, Any]:
    """A trial record's task fields (JSON-ready) from its score: the verdict, then each cup's
    (``cup_a_balls_in_trash``, ``cup_a_lifted``, ...)."""
    out: dict[str, Any] = {"success": bool(s.success), "failure": s.failure, "detail": s.detail,
                           "failed_cup": s.failed_cup}
    for name in CUPS:
        c, end = s.cups[name], s.ends[name]
        out.update({f"{name}_balls_in_trash": int(c.balls_in_trash), f"{name}_lifted": bool(c.lifted),
                    f"{name}_max_lift_m": float(c.max_lift_m), f"{name}_xy": list(c.cup_xy),
                    # to 0.01 deg: a cup at rest wavers by 1e-6 deg from sample to sample, and an environment
                    # episode may end one 100 Hz sample after the playback of the same actions
                    f"{name}_tilt_deg": None if end is None else round(float(end.tilt_deg), 2)})
    first = s.cups[CUPS[0]]
    out.update(balls_total=int(sum(c.balls_total for c in s.cups.values())),
               max_bin_force_n=float(first.max_bin_force_n), max_table_force_n=float(first.max_table_force_n),
               trash_xy=list(s.trash_xy))
    return out


RECORD_FIELDS = ("failed_cup", *(f"{n}_{k}" for n in CUPS for k in ("balls_in_trash", "lifted", "max_lift_m", "xy",
                                                                        "tilt_deg")),
                 "balls_total", "max_bin_force_n", "max_table_force_n", "trash_xy")


class CupsScorer(GraspScorer):
    """The trials' scoring as an episode goes (:class:`~lfd_sim.tasks.base.EpisodeScorer`): grasp-empty's
    (:class:`~lfd_sim.tasks.grasp_empty.score.GraspScorer`) with the :class:`CupsMonitor` and this task's
    :func:`score` of the state at any moment."""

    monitor_type = CupsMonitor

    def result(self, model: mujoco.MjModel, data: mujoco.MjData, diverged: str | None = None) -> dict[str, Any]:
        return score_record(score(model, data, self.monitor, self.placement, diverged=diverged,
                                  inner_half=self.inner_half))
