"""Peg in hole's score, from the simulated physical state only.

:class:`PegMonitor` (:class:`~lfd_sim.tasks.tabletop.carry.CarryMonitor`) watches a rollout at every recorded sample (the peg held by both pads, how high, a
drop in the air, the arm on the table or on the block); :func:`score` reads the settled state. The
success rule, argued from the task and written down before any method was measured:

* the peg was picked up (held by both pads, its bottom :data:`~lfd_sim.tasks.grasp_empty.score.LIFT_HEIGHT`
  above the table) and never left the grip in the air (``dropped``: its grasp point
  :data:`~lfd_sim.tasks.grasp_empty.score.DROP_DRIFT_M` from the tcp while its lowest point is more than
  :data:`DROP_FLOOR` above the table and it touches neither the table nor the block: let go above
  the block's top, a peg falls and is not inserted; a peg let go in the mouth drops into the hole,
  and one set down on the block's top that tips off it has not fallen from the grip: it is scored
  by where it ends);
* the arm never struck the table (:data:`~lfd_sim.tasks.grasp_empty.score.TABLE_FORCE_N`) nor touched the
  block (``collision``): the fingers must stay above it; the peg itself may touch it, that is the task;
* at the end the peg is released (no pad touches it): an assembly step leaves the part in place, and a
  peg that stays in the hole after the hand has withdrawn shows that the fit, not the grip, holds it;
* and it is inserted: its bottom face's centre lies within :data:`~lfd_sim.tasks.peg_in_hole.scene.HOLE_RADIUS`
  of the hole's axis and at least :data:`INSERT_DEPTH` below the block's top face. 2 cm is half the
  hole's 4 cm depth: a peg that deep in a hole 4 mm wider than it stands in it (it can lean at most
  11 deg) and cannot be there by resting on the chamfer, whose bottom edge is 3 mm down.

A failed insertion is named by where the peg ends (``jammed``, ``missed hole``, ``not inserted``:
:func:`score`). Release is required rather than inferred from the depth alone because a peg held in
the hole by a closed gripper measures the arm's reach, not the insertion.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import mujoco
import numpy as np

from lfd_sim.tasks.grasp_empty.score import LIFT_HEIGHT, pads_touch
from lfd_sim.tasks.peg_in_hole.scene import (
    BLOCK_HALF,
    BLOCK_TOP,
    HOLE_RADIUS,
    MOUTH_RADIUS,
    PEG_RADIUS,
)
from lfd_sim.tasks.tabletop.carry import CarryMonitor, carry_failure

INSERT_DEPTH = 0.02  # [m] the peg's bottom below the block's top face: inserted
DROP_FLOOR = BLOCK_TOP + 0.01  # [m] a peg that leaves the grip with its bottom above this fell
REST_GAP = 0.005  # [m] the peg's lowest point within this of the block's top face: resting on it


class PegMonitor(CarryMonitor):
    """Watches a rollout (call at every recorded sample) of the peg: :class:`CarryMonitor` with the peg's
    bottom face (its body origin), a drop told by its lowest point, the block off limits to the arm."""

    def __init__(self, model: mujoco.MjModel) -> None:
        super().__init__(model, "peg", untouchable=("block",), drop_floor=DROP_FLOOR)

    def bottom_centre(self, data: mujoco.MjData) -> np.ndarray:
        """The peg's bottom face's centre (3,) [m] (its body origin)."""
        return data.xpos[self.body].copy()

    def lowest(self, data: mujoco.MjData) -> float:
        """The height [m] of the peg's lowest point: its bottom face's rim where it leans (the centre
        rises by up to the radius as a peg tips over its edge)."""
        nz = float(np.clip(data.xmat[self.body].reshape(3, 3)[2, 2], -1.0, 1.0))
        return float(data.xpos[self.body][2]) - PEG_RADIUS * np.sqrt(max(0.0, 1.0 - nz * nz))

    def drop_height(self, data: mujoco.MjData) -> float:
        return self.lowest(data)


@dataclass(frozen=True)
class PegScore:
    success: bool
    failure: str | None  # missed grasp, dropped, collision, not released, jammed, missed hole, not inserted, diverged
    detail: str | None
    lifted: bool
    max_lift_m: float  # [m] highest bottom of the peg while held
    released: bool | None  # no pad touches the peg at the end (None: not known)
    depth_m: float | None  # [m] the peg's bottom below the block's top face at the end (negative: above it)
    offset_m: float | None  # [m] the peg's bottom centre from the hole's axis at the end
    tilt_deg: float | None  # [deg] the peg's axis from vertical at the end
    max_table_force_n: float
    peg_xy: tuple[float, float]
    block_xy: tuple[float, float]
    block_yaw_rad: float

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def final_state(data: mujoco.MjData, monitor: PegMonitor, block_xy: np.ndarray,
                block_yaw: float) -> dict[str, float | bool]:
    """What the end of a rollout says: released, depth [m], offset [m], tilt [deg], whether the peg rests
    on the block's top face (its lowest point within :data:`REST_GAP` of it, over the block's outline)."""
    bottom = monitor.bottom_centre(data)
    nz = float(np.clip(data.xmat[monitor.body].reshape(3, 3)[2, 2], -1.0, 1.0))
    lowest = monitor.lowest(data)
    rel = bottom[:2] - np.asarray(block_xy, dtype=float)
    c, s = np.cos(block_yaw), np.sin(block_yaw)
    local = np.array([[c, s], [-s, c]]) @ rel  # into the block's frame
    return {"released": pads_touch(data, monitor.pads, monitor.is_object) == 0,
            "depth_m": float(BLOCK_TOP - bottom[2]), "offset_m": float(np.linalg.norm(rel)),
            "tilt_deg": float(np.rad2deg(np.arccos(nz))),
            "on_block": bool(abs(lowest - BLOCK_TOP) <= REST_GAP and np.all(np.abs(local) <= BLOCK_HALF + PEG_RADIUS))}


def score(model: mujoco.MjModel, data: mujoco.MjData, monitor: PegMonitor, peg_xy: np.ndarray,
          block_xy: np.ndarray, block_yaw: float = 0.0, diverged: str | None = None) -> PegScore:
    """Score a finished (and settled) trial from the physical state (the rule: the module's docstring).

    The first reason that applies: ``diverged``, ``missed grasp``, ``dropped``, ``collision``, ``not
    released``; then, not inserted deep enough, by where the peg's bottom ends: ``jammed`` within the
    mouth's radius of the hole's axis (stuck on the chamfer or part way in), ``missed hole`` elsewhere on
    the block's top face, ``not inserted`` anywhere else (beside the block, lying on the table)."""
    xy = lambda v: (float(v[0]), float(v[1]))  # noqa: E731
    lifted = monitor.max_held_height >= LIFT_HEIGHT
    common = dict(lifted=lifted, max_lift_m=monitor.max_held_height, max_table_force_n=monitor.max_table_force_n,
                  peg_xy=xy(peg_xy), block_xy=xy(block_xy), block_yaw_rad=float(block_yaw))
    if diverged is not None:
        return PegScore(False, "diverged", diverged, released=None, depth_m=None, offset_m=None, tilt_deg=None, **common)
    end = final_state(data, monitor, block_xy, block_yaw)
    inserted = end["offset_m"] <= HOLE_RADIUS and end["depth_m"] >= INSERT_DEPTH
    depth = end["depth_m"]
    where = (f"its bottom {100 * abs(depth):.1f} cm {'below' if depth >= 0 else 'above'} the block's top, "
             f"{1e3 * end['offset_m']:.0f} mm from the hole's axis")
    failure, detail = carry_failure(monitor, end["released"], "peg") or (None, None)
    if failure is None and not inserted:
        if end["offset_m"] <= MOUTH_RADIUS and end["depth_m"] > -REST_GAP:
            failure, detail = "jammed", f"the peg stuck in the mouth: {where}, leaning {end['tilt_deg']:.0f} deg"
        elif end["on_block"]:
            failure, detail = "missed hole", f"the peg rests on the block's top: {where}"
        else:
            failure, detail = "not inserted", f"the peg is neither in the hole nor on the block: {where}"
    return PegScore(failure is None, failure, detail, released=bool(end["released"]), depth_m=end["depth_m"],
                    offset_m=end["offset_m"], tilt_deg=end["tilt_deg"], **common)


def score_record(s: PegScore) -> dict[str, Any]:
    """A trial record's task fields (JSON-ready) from its score."""
    out = s.to_dict()
    out["peg_xy"], out["block_xy"] = list(s.peg_xy), list(s.block_xy)
    return out


class PegScorer:
    """The trials' scoring as an episode goes (:class:`~lfd_sim.tasks.base.EpisodeScorer`)."""

    def __init__(self, model: mujoco.MjModel, peg_xy: np.ndarray, block_xy: np.ndarray, block_yaw: float) -> None:
        self.monitor = PegMonitor(model)
        self.peg_xy, self.block_xy, self.block_yaw = peg_xy, block_xy, block_yaw

    def observe(self, data: mujoco.MjData) -> None:
        self.monitor(data)

    def result(self, model: mujoco.MjModel, data: mujoco.MjData, diverged: str | None = None) -> dict[str, Any]:
        return score_record(score(model, data, self.monitor, self.peg_xy, self.block_xy, self.block_yaw,
                                  diverged=diverged))
