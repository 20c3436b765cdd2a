"""The peg-in-hole scene: the peg, the block with its hole, where they may stand and how the block turns.

The placement regions, a trial's placement and how it is set in the model, and the new placements a
trial is played at (never near a demonstrated one). The score is in :mod:`lfd_sim.tasks.peg_in_hole.score`, the
task in :mod:`lfd_sim.tasks.peg_in_hole.task`. The peg stands in grasp-empty's cup region and is picked with
its side grasp; the block stands in pick-and-place's coaster region (:mod:`lfd_sim.tasks.pick_place.scene`).
The MJCF is ``peg_hole.xml`` in this package (:data:`SCENE`).
"""

from __future__ import annotations

from typing import Any, NamedTuple

import mujoco
import numpy as np

from lfd_sim.core.errors import InputError
from lfd_sim.sim.model import body_id
from lfd_sim.tasks.grasp_empty.scene import (
    CUP_REGION,
    NOVELTY,
    RangedRegion,
    novel_draw,
    novelty_reference,
)
from lfd_sim.tasks.pick_place.scene import COASTER_REGION
from lfd_sim.tasks.tabletop.scene import prepare_with, stand_free

SCENE = "peg_hole"
PEG_RADIUS = 0.015  # [m] a peg 30 mm across (peg_hole.xml)
PEG_LENGTH = 0.10  # [m]
BLOCK_HALF = 0.04  # [m] half the block's 80 mm square outline
BLOCK_TOP = 0.04  # [m] the block's top face above the table
HOLE_RADIUS = 0.017  # [m] the hole below the chamfer: 2 mm clearance a side around the peg
MOUTH_RADIUS = 0.020  # [m] the chamfer's edge at the top face (45 deg, 3 mm wide and deep)
SETTLE = 0.2  # [s] the peg settles on the table before a trial's clock starts

PEG_REGION = CUP_REGION  # the side grasp's reach with 1 cm margins, as for the cup
# The block's centre in the coaster's region: the peg is lowered with the side grasp it was picked with,
# its tcp 6-9 cm above the table, inside the grasp's reach there (assets/README.md). The block's corners
# (5.7 cm from its centre) stay 9 cm from a peg at the regions' nearest edges.
BLOCK_XY_REGION = COASTER_REGION
# The block's turn about its vertical axis: its square outline repeats every 90 deg, so +-45 deg is
# every outline it can have; the round hole is the same at every turn.
BLOCK_YAW = (np.deg2rad(-45.0), np.deg2rad(45.0))


BLOCK_REGION = RangedRegion(BLOCK_XY_REGION, BLOCK_YAW, "yaw", "deg", 180.0 / np.pi)  # (x, y, yaw) [m, m, rad]
REGIONS = {"peg": PEG_REGION, "block": BLOCK_REGION}


class Placement(NamedTuple):
    peg_xy: np.ndarray  # (2,) [m] the peg's axis on the table
    block_xy: np.ndarray  # (2,) [m] the block's centre (the hole's axis)
    block_yaw: float = 0.0  # [rad] the block's turn about its vertical axis


FIXED_PLACEMENT = Placement(np.array([0.53 * np.cos(np.deg2rad(24.0)), 0.53 * np.sin(np.deg2rad(24.0))]),
                            np.array([0.53 * np.cos(np.deg2rad(-24.0)), 0.53 * np.sin(np.deg2rad(-24.0))]), 0.0)


def sample_placement(rng: np.random.Generator) -> Placement:
    peg, block = PEG_REGION.sample(rng), BLOCK_REGION.sample(rng)
    return Placement(peg, block[:2], float(block[2]))


def check_placement(placement: Placement, allow_outside: bool = False) -> None:
    """Refuse a placement outside the regions (unless ``allow_outside``), naming the value and the region."""
    if allow_outside:
        return
    values = [float(v) for v in (*placement.peg_xy, *placement.block_xy, placement.block_yaw)]
    if not all(np.isfinite(values)):
        raise InputError(f"placement {values}: expected finite numbers (peg x, y, block x, y [m], yaw [rad])")
    if not PEG_REGION.contains(np.asarray(placement.peg_xy)):
        raise InputError(f"peg position {np.round(placement.peg_xy, 3).tolist()} m is outside its region "
                         f"({PEG_REGION.describe()}); pass allow_outside / --allow-outside to try it anyway")
    if not BLOCK_XY_REGION.contains(np.asarray(placement.block_xy)):
        raise InputError(f"block position {np.round(placement.block_xy, 3).tolist()} m is outside its region "
                         f"({BLOCK_REGION.describe()}); pass allow_outside / --allow-outside to try it anyway")
    if not BLOCK_YAW[0] - 1e-9 <= placement.block_yaw <= BLOCK_YAW[1] + 1e-9:
        raise InputError(f"block yaw {np.rad2deg(placement.block_yaw):.1f} deg is outside its range "
                         f"({BLOCK_REGION.describe()}); pass allow_outside / --allow-outside to try it anyway")


def placement_condition(p: Placement) -> dict[str, Any]:
    return {"peg_xy": [float(v) for v in p.peg_xy], "block_xy": [float(v) for v in p.block_xy],
            "block_yaw_rad": float(p.block_yaw)}


def condition_placement(condition: dict[str, Any]) -> Placement:
    return Placement(np.array(condition["peg_xy"], dtype=float), np.array(condition["block_xy"], dtype=float),
                     float(condition.get("block_yaw_rad", 0.0)))


def placement_of(demo: Any) -> Placement:
    """Where the peg and the block stood (xy [m]) in a demonstration, and the block's yaw [rad] (a
    demonstration's objects are positions: the teacher records the yaw with its realised values)."""
    return Placement(np.asarray(demo.objects["peg"][:2]), np.asarray(demo.objects["block"][:2]),
                     float(demo.perturbation.get("block_yaw_rad", 0.0)))


def trial_placements(n: int, seed: int, demos: Any) -> list[Placement]:
    """New placements drawn from the regions, trial i from its own child of SeedSequence([seed, 1]);
    a draw whose peg or block lies within :data:`~lfd_sim.tasks.grasp_empty.scene.NOVELTY` of a demonstrated
    one is redrawn (grasp-empty's novelty rule, :data:`~lfd_sim.tasks.grasp_empty.scene.NOVELTY_DEMOS`; the yaw
    is drawn anew with every draw)."""
    used = [placement_of(d) for d in novelty_reference(demos)]
    out = []
    for child in np.random.SeedSequence([seed, 1]).spawn(n):
        rng = np.random.default_rng(child)
        out.append(novel_draw(lambda: sample_placement(rng),
                              lambda p: all(np.linalg.norm(p.peg_xy - u.peg_xy) >= NOVELTY
                                            and np.linalg.norm(p.block_xy - u.block_xy) >= NOVELTY for u in used),
                              len(used)))
    return out


def place_objects(model: mujoco.MjModel, data: mujoco.MjData, placement: Placement) -> None:
    """Stand the peg upright at ``placement.peg_xy`` (a free body, through its free joint) and set the
    block (fixed to the table: its ``body_pos`` and ``body_quat``) at its place and turn."""
    stand_free(model, data, "peg", placement.peg_xy)
    b = body_id(model, "block")
    yaw = float(placement.block_yaw)
    model.body_pos[b] = [placement.block_xy[0], placement.block_xy[1], 0.0]
    model.body_quat[b] = [np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)]
    data.qvel[:] = 0
    mujoco.mj_forward(model, data)


prepare_scene = prepare_with(place_objects, SETTLE)  # the objects placed, then SETTLE s of settling
