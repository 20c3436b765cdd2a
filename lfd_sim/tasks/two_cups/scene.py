"""The two-cups scene: grasp-empty's with a second cup of balls, the bin between the two cups.

The placement regions and why they are where they are, a trial's placement and how it is set in the
model, and the new placements a trial is played at (never near a demonstrated one). The score is in
:mod:`lfd_sim.tasks.two_cups.score`, the task in :mod:`lfd_sim.tasks.two_cups.task`. Each cup, its balls, its
side grasp and the bin are grasp-empty's (:mod:`lfd_sim.tasks.grasp_empty.scene`). The MJCF is
``two_cups.xml`` in this package (:data:`SCENE`).
"""

from __future__ import annotations

from typing import Any, NamedTuple

import mujoco
import numpy as np

from lfd_sim.core.errors import InputError
from lfd_sim.sim.model import body_id
from lfd_sim.tasks.grasp_empty.scene import (
    NOVELTY,
    Region,
    SceneIds,
    novel_draw,
    novelty_reference,
    place_cup,
)
from lfd_sim.tasks.grasp_empty.scene import Placement as CupPlacement
from lfd_sim.tasks.tabletop.scene import prepare_with

SCENE = "two_cups"
CUPS = ("cup_a", "cup_b")  # body names, in the order the teacher empties them
BALLS = {"cup_a": "ball_a", "cup_b": "ball_b"}  # the prefix of each cup's 12 balls
SETTLE = 0.5  # [s] the balls settle in the cups before a trial's clock starts (grasp-empty's)

# Regions. Grasp-empty's side grasp reaches 0.44-0.59 m from the base axis at the grasp height, so each
# cup lies 0.48-0.58 m out (grasp-empty's cup band, 1 cm margins), and the cups are told apart by azimuth.
# The bin stands between them: cup a on its left, cup b on its right, so that neither cup's carry to
# the bin (an arc about the base axis at a constant radius) nor its return passes over the other cup,
# and the arm's way from one cup to the other crosses only the bin, high above its walls. Each cup's
# region is 22 deg of azimuth from the bin's, as grasp-empty's cup and bin regions are: at least
# 18.5 cm centre to centre, so the open fingers (their outer faces 6 cm from the tcp) stay clear of
# the bin's walls (9.5 cm from its centre) at the grasp. The cups are at least 56 deg apart (45 cm): the
# one in the hand never comes near the other, and neither is in the other's grasp path.
TRASH_REGION = Region(radius=(0.49, 0.59), azimuth=(np.deg2rad(-6.0), np.deg2rad(6.0)))
CUP_A_REGION = Region(radius=(0.48, 0.58), azimuth=(np.deg2rad(28.0), np.deg2rad(48.0)))
CUP_B_REGION = Region(radius=(0.48, 0.58), azimuth=(np.deg2rad(-48.0), np.deg2rad(-28.0)))
REGIONS = {"cup_a": CUP_A_REGION, "cup_b": CUP_B_REGION, "trash": TRASH_REGION}
# Outside the regions (allow_outside) the cups must still stand this far apart centre to centre: a cup
# (3.3 cm radius) and the open fingers around the other (their outer faces 6 cm from its axis), with
# 1.7 cm to spare; nearer, one cup is in the other's grasp path.
MIN_CUP_DISTANCE = 0.11  # [m]


class Placement(NamedTuple):
    cup_a_xy: np.ndarray  # (2,) [m]
    cup_b_xy: np.ndarray  # (2,) [m]
    trash_xy: np.ndarray  # (2,) [m]

    def cup(self, name: str) -> CupPlacement:
        """Grasp-empty's placement of the one cup ``name`` and the bin."""
        return CupPlacement(np.asarray(getattr(self, f"{name}_xy"), dtype=float), np.asarray(self.trash_xy, dtype=float))


FIXED_PLACEMENT = Placement(*(r * np.array([np.cos(np.deg2rad(a)), np.sin(np.deg2rad(a))])
                              for r, a in ((0.53, 38.0), (0.53, -38.0), (0.54, 0.0))))


def sample_placement(rng: np.random.Generator) -> Placement:
    return Placement(CUP_A_REGION.sample(rng), CUP_B_REGION.sample(rng), TRASH_REGION.sample(rng))


def check_placement(placement: Placement, allow_outside: bool = False) -> None:
    """Refuse a placement outside the regions (unless ``allow_outside``), and two cups nearer than
    :data:`MIN_CUP_DISTANCE` (always)."""
    gap = float(np.linalg.norm(np.asarray(placement.cup_a_xy) - np.asarray(placement.cup_b_xy)))
    if gap < MIN_CUP_DISTANCE:
        raise InputError(f"cups {np.round(placement.cup_a_xy, 3).tolist()} and {np.round(placement.cup_b_xy, 3).tolist()} m "
                         f"are {100 * gap:.1f} cm apart: expected at least {100 * MIN_CUP_DISTANCE:.0f} cm "
                         "(one cup would stand in the other's grasp)")
    if allow_outside:
        return
    for name, region in REGIONS.items():
        xy = np.asarray(getattr(placement, f"{name}_xy"))
        if not region.contains(xy):
            raise InputError(f"{name} position {np.round(xy, 3).tolist()} m is outside its region "
                             f"({region.describe()}); pass allow_outside / --allow-outside to try it anyway")


def placement_condition(p: Placement) -> dict[str, list[float]]:
    return {f"{name}_xy": [float(v) for v in getattr(p, f"{name}_xy")] for name in REGIONS}


def condition_placement(condition: dict[str, Any]) -> Placement:
    return Placement(*(np.array(condition[f"{name}_xy"], dtype=float) for name in REGIONS))


def placement_of(demo: Any) -> Placement:
    """Where the cups and the bin stood (xy [m]) in a two-cups demonstration."""
    return Placement(*(np.asarray(demo.objects[name][:2], dtype=float) for name in REGIONS))


def trial_placements(n: int, seed: int, demos: Any) -> list[Placement]:
    """New placements drawn from the regions, trial i from its own child of SeedSequence([seed, 1]);
    a draw with any object within :data:`~lfd_sim.tasks.grasp_empty.scene.NOVELTY` of where it stood in a
    demonstration is redrawn (grasp-empty's novelty rule, :data:`~lfd_sim.tasks.grasp_empty.scene.NOVELTY_DEMOS`)."""
    used = [placement_of(d) for d in novelty_reference(demos)]
    out = []
    for child in np.random.SeedSequence([seed, 1]).spawn(n):
        rng = np.random.default_rng(child)
        out.append(novel_draw(lambda: sample_placement(rng),
                              lambda p: all(min(np.linalg.norm(a - b) for a, b in zip(p, u)) >= NOVELTY for u in used),
                              len(used)))
    return out


def place_objects(model: mujoco.MjModel, data: mujoco.MjData, placement: Placement) -> None:
    """Put each cup with its balls (turned so a stave faces each finger pad:
    :func:`~lfd_sim.tasks.grasp_empty.scene.place_cup`, as grasp-empty's) and the bin at ``placement``."""
    for name in CUPS:
        place_cup(model, data, SceneIds.of(model, name, BALLS[name]), getattr(placement, f"{name}_xy"))
    model.body_pos[body_id(model, "trash")] = [placement.trash_xy[0], placement.trash_xy[1], 0.0]
    data.qvel[:] = 0
    mujoco.mj_forward(model, data)


prepare_scene = prepare_with(place_objects, SETTLE)  # the objects placed, then SETTLE s of settling
