"""Pick and place's score, from the simulated physical state only.

:class:`PlaceMonitor` (:class:`~lfd_sim.tasks.tabletop.carry.CarryMonitor`) watches a rollout at every recorded sample (the cup held by both pads, how high,
a drop in the air, the arm on the table or on an object it must not touch); :func:`score` reads the
settled state. The success rule, argued from the task before any method was measured:

* the cup was picked up (held by both pads, its bottom :data:`LIFT_HEIGHT` above the table) and never
  left the grip in the air (``dropped``: its grasp point :data:`~lfd_sim.tasks.grasp_empty.score.DROP_DRIFT_M`
  from the tcp while its bottom is more than :data:`DROP_FLOOR` above the table and it touches neither
  the table nor the coaster: a cup pushed in the grip as it is set down on the coaster's edge has not
  fallen, and what it does next is scored from where it ends);
* the arm never struck the table (:data:`~lfd_sim.tasks.grasp_empty.score.TABLE_FORCE_N`) nor touched an
  object that is not to be held (the coaster; the wall, which the cup must not touch either):
  ``collision``;
* at the end the cup is released (no pad touches it), upright (its axis within :data:`UPRIGHT_DEG`
  of vertical), its base centre within :data:`TARGET_RADIUS` of the coaster's centre, and resting
  (its lowest point within :data:`REST_GAP` of the coaster's top or the table, slower than
  :data:`REST_SPEED`).

A cup put down 1.5 cm off centre still stands wholly on the 90 mm coaster with its 66 mm base less
than 5 mm over the edge; 10 deg is a cup that leans on something, not one set down on a flat surface.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import mujoco
import numpy as np

from lfd_sim.sim.model import geom_id
from lfd_sim.tasks.grasp_empty.scene import CUP_BOTTOM_HALF
from lfd_sim.tasks.grasp_empty.score import LIFT_HEIGHT, pads_touch
from lfd_sim.tasks.pick_place.scene import COASTER_TOP
from lfd_sim.tasks.tabletop.carry import CarryMonitor, carry_failure

UPRIGHT_DEG = 10.0  # [deg] largest tilt of a cup set down upright
TARGET_RADIUS = 0.015  # [m] the cup's base centre from the coaster's centre
REST_GAP = 0.003  # [m] the cup's lowest point above the coaster's top or the table: resting on it
REST_SPEED = 0.02  # [m/s] the cup's speed at the end: at rest
DROP_FLOOR = COASTER_TOP + 0.01  # [m] a cup that leaves the grip with its bottom above this fell


class PlaceMonitor(CarryMonitor):
    """Watches a rollout (call at every recorded sample) of the cup: :class:`CarryMonitor` with the cup's
    bottom face. ``untouchable``: bodies the arm must not touch; ``obstacles``: bodies neither the arm nor
    the cup may touch."""

    def __init__(self, model: mujoco.MjModel, untouchable: tuple[str, ...] = ("coaster",),
                 obstacles: tuple[str, ...] = ()) -> None:
        super().__init__(model, "cup", untouchable, obstacles, DROP_FLOOR)
        self.bottom = geom_id(model, "cup_bottom")

    def bottom_height(self, data: mujoco.MjData) -> float:
        """The cup's bottom face's centre above the table [m]."""
        axis = data.xmat[self.body].reshape(3, 3)[:, 2]
        return float(data.geom_xpos[self.bottom][2] - CUP_BOTTOM_HALF * axis[2])


@dataclass(frozen=True)
class PlaceScore:
    success: bool
    failure: str | None  # missed grasp, dropped, collision, not released, tipped over, off target, not resting, diverged
    detail: str | None
    lifted: bool
    max_lift_m: float  # [m] highest bottom of the cup while held
    released: bool | None  # no pad touches the cup at the end (None: not known)
    tilt_deg: float | None  # [deg] the cup's axis from vertical at the end
    offset_m: float | None  # [m] the cup's base centre from the coaster's centre at the end
    max_table_force_n: float
    cup_xy: tuple[float, float]
    coaster_xy: tuple[float, float]

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def final_state(model: mujoco.MjModel, data: mujoco.MjData, monitor: PlaceMonitor,
                coaster_xy: np.ndarray) -> dict[str, float | bool]:
    """What the end of a rollout says: released, tilt [deg], offset [m], the lowest point's gap [m] to
    the coaster's top or the table (whichever is nearer) and the cup's speed [m/s]."""
    rot = data.xmat[monitor.body].reshape(3, 3)
    nz = float(np.clip(rot[2, 2], -1.0, 1.0))
    radius = float(model.geom_size[monitor.bottom][0])
    lowest = monitor.bottom_height(data) - radius * np.sqrt(max(0.0, 1.0 - nz * nz))
    dof = int(model.jnt_dofadr[model.body_jntadr[monitor.body]])
    return {"released": pads_touch(data, monitor.pads, monitor.is_object) == 0,
            "tilt_deg": float(np.rad2deg(np.arccos(nz))),
            "offset_m": float(np.linalg.norm(data.xpos[monitor.body][:2] - np.asarray(coaster_xy, dtype=float))),
            "gap_m": float(min(abs(lowest - COASTER_TOP), abs(lowest))),
            "speed_m_s": float(np.linalg.norm(data.qvel[dof:dof + 3]))}


def score(model: mujoco.MjModel, data: mujoco.MjData, monitor: PlaceMonitor, cup_xy: np.ndarray,
          coaster_xy: np.ndarray, diverged: str | None = None) -> PlaceScore:
    """Score a finished (and settled) trial from the physical state (the rule: the module's docstring)."""
    xy = lambda v: (float(v[0]), float(v[1]))  # noqa: E731
    lifted = monitor.max_held_height >= LIFT_HEIGHT
    common = dict(lifted=lifted, max_lift_m=monitor.max_held_height, max_table_force_n=monitor.max_table_force_n,
                  cup_xy=xy(cup_xy), coaster_xy=xy(coaster_xy))
    if diverged is not None:
        return PlaceScore(False, "diverged", diverged, released=None, tilt_deg=None, offset_m=None, **common)
    end = final_state(model, data, monitor, coaster_xy)
    failure, detail = carry_failure(monitor, end["released"], "cup") or (None, None)
    if failure is None:
        if end["tilt_deg"] > UPRIGHT_DEG:
            failure, detail = "tipped over", f"the cup's axis {end['tilt_deg']:.0f} deg from vertical"
        elif end["offset_m"] > TARGET_RADIUS:
            failure, detail = "off target", f"the cup's base centre {100 * end['offset_m']:.1f} cm from the coaster's"
        elif end["gap_m"] > REST_GAP or end["speed_m_s"] > REST_SPEED:
            failure, detail = "not resting", (f"the cup {1e3 * end['gap_m']:.0f} mm above its support, "
                                              f"moving at {100 * end['speed_m_s']:.1f} cm/s")
    return PlaceScore(failure is None, failure, detail, released=bool(end["released"]), tilt_deg=end["tilt_deg"],
                      offset_m=end["offset_m"], **common)


def score_record(s: PlaceScore) -> dict[str, Any]:
    """A trial record's task fields (JSON-ready) from its score."""
    out = s.to_dict()
    out["cup_xy"], out["coaster_xy"] = list(s.cup_xy), list(s.coaster_xy)
    return out


class PlaceScorer:
    """The trials' scoring as an episode goes (:class:`~lfd_sim.tasks.base.EpisodeScorer`)."""

    def __init__(self, model: mujoco.MjModel, cup_xy: np.ndarray, coaster_xy: np.ndarray,
                 obstacles: tuple[str, ...] = ()) -> None:
        self.monitor = PlaceMonitor(model, obstacles=obstacles)
        self.cup_xy, self.coaster_xy = cup_xy, coaster_xy

    def observe(self, data: mujoco.MjData) -> None:
        self.monitor(data)

    def result(self, model: mujoco.MjModel, data: mujoco.MjData, diverged: str | None = None) -> dict[str, Any]:
        return score_record(score(model, data, self.monitor, self.cup_xy, self.coaster_xy, diverged=diverged))
