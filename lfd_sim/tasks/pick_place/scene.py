"""The pick-and-place scene: the cup (no balls) and the coaster it is set down on, where they may stand.

The placement regions, a trial's placement and how it is set in the model, and the new placements a
trial is played at (never near a demonstrated one). The score is in :mod:`lfd_sim.tasks.pick_place.score`,
the task in :mod:`lfd_sim.tasks.pick_place.task`. The cup, its regions and its side grasp are grasp-empty's
(:mod:`lfd_sim.tasks.grasp_empty.scene`). The MJCF is ``cup_coaster.xml`` in this package (:data:`SCENE`), and
``cup_coaster_wall.xml`` beside it (:data:`WALL_SCENE`).
"""

from __future__ import annotations

from typing import Any, NamedTuple

import mujoco
import numpy as np

from lfd_sim.core.errors import InputError
from lfd_sim.sim.model import body_id, geom_id, resized
from lfd_sim.tasks.grasp_empty.scene import (
    CUP_REGION,
    NOVELTY,
    RangedRegion,
    Region,
    novel_draw,
    novelty_reference,
)
from lfd_sim.tasks.tabletop.scene import prepare_with, stand_free

SCENE = "cup_coaster"
WALL_SCENE = "cup_coaster_wall"  # the same scene with a wall between the cup and the coaster
COASTER_RADIUS = 0.045  # [m] a 90 mm cork coaster (cup_coaster.xml)
COASTER_TOP = 0.004  # [m] its top above the table
SETTLE = 0.2  # [s] the cup settles on the table before a trial's clock starts

# The coaster's region mirrors the cup's about the x axis: the cup is set down with the same horizontal
# side grasp it was picked with, at 5-6 cm above the table, which reaches 0.44-0.59 m from the base axis
# (assets/README.md); 0.48-0.58 m keeps 1 cm margins, the carry at 16 cm reaches 0.465-0.635 m. The two
# regions are at least 20 cm apart centre to centre (at 10 deg each side of the x axis, 0.48 m out).
COASTER_REGION = Region(radius=(0.48, 0.58), azimuth=(np.deg2rad(-36.0), np.deg2rad(-10.0)))
REGIONS = {"cup": CUP_REGION, "coaster": COASTER_REGION}

# The wall (cup_coaster_wall.xml): a 16 cm long, 1 cm thick board standing radially between the two
# regions, its top centre (the wall's frame, what a policy is told) drawn in WALL_REGION and its height
# in WALL_HEIGHT. Its azimuth within 1 deg of the x axis keeps its side 14 mm from the open finger of a
# gripper around a cup at the regions' nearest edge (10 deg, 0.48 m); its inner end, at least 0.42 m out,
# stays clear of the forearm by the cup. 5-10 cm: from a low barrier to one over the cup's own height.
WALL_HALF_LENGTH = 0.08  # [m]
WALL_HALF_THICKNESS = 0.005  # [m]
WALL_HEIGHT = (0.05, 0.10)  # [m] the range of its height
WALL_REGION = Region(radius=(0.50, 0.56), azimuth=(np.deg2rad(-1.0), np.deg2rad(1.0)))


WALL_REGIONS = {**REGIONS, "wall": RangedRegion(WALL_REGION, WALL_HEIGHT, "height", "cm", 100.0)}  # its top centre (3,) [m]


class Placement(NamedTuple):
    cup_xy: np.ndarray  # (2,) [m]
    coaster_xy: np.ndarray  # (2,) [m]
    wall: np.ndarray | None = None  # (3,) [m] the wall's top centre; None: no wall


FIXED_PLACEMENT = Placement(np.array([0.53 * np.cos(np.deg2rad(24.0)), 0.53 * np.sin(np.deg2rad(24.0))]),
                            np.array([0.53 * np.cos(np.deg2rad(-24.0)), 0.53 * np.sin(np.deg2rad(-24.0))]))


def sample_placement(rng: np.random.Generator, wall: bool = False) -> Placement:
    cup, coaster = CUP_REGION.sample(rng), COASTER_REGION.sample(rng)
    return Placement(cup, coaster, WALL_REGIONS["wall"].sample(rng) if wall else None)


def check_placement(placement: Placement, allow_outside: bool = False) -> None:
    """Refuse a placement outside the regions (unless ``allow_outside``)."""
    if allow_outside:
        return
    objects = {"cup": placement.cup_xy, "coaster": placement.coaster_xy}
    if placement.wall is not None:
        objects["wall"] = placement.wall
    for name, where in objects.items():
        region = WALL_REGIONS[name]
        if not region.contains(np.asarray(where)):
            raise InputError(f"{name} position {np.round(where, 3).tolist()} m is outside its region "
                             f"({region.describe()}); pass allow_outside / --allow-outside to try it anyway")


def placement_condition(p: Placement) -> dict[str, Any]:
    out: dict[str, Any] = {"cup_xy": [float(v) for v in p.cup_xy], "coaster_xy": [float(v) for v in p.coaster_xy]}
    if p.wall is not None:
        out.update(wall_xy=[float(v) for v in p.wall[:2]], wall_height_m=float(p.wall[2]))
    return out


def condition_placement(condition: dict[str, Any]) -> Placement:
    wall = None
    if "wall_xy" in condition:
        wall = np.append(np.array(condition["wall_xy"], dtype=float), float(condition["wall_height_m"]))
    return Placement(np.array(condition["cup_xy"], dtype=float), np.array(condition["coaster_xy"], dtype=float), wall)


def placement_of(demo: Any) -> Placement:
    """Where the cup and the coaster stood (xy [m]) in a demonstration, and the wall's top centre (3,) if any."""
    wall = np.asarray(demo.objects["wall"], dtype=float) if "wall" in demo.objects else None
    return Placement(np.asarray(demo.objects["cup"][:2]), np.asarray(demo.objects["coaster"][:2]), wall)


def trial_placements(n: int, seed: int, demos: Any, wall: bool = False) -> list[Placement]:
    """New placements drawn from the regions, trial i from its own child of SeedSequence([seed, 1]);
    a draw whose cup or coaster lies within :data:`~lfd_sim.tasks.grasp_empty.scene.NOVELTY` of a demonstrated
    one is redrawn (grasp-empty's novelty rule, :data:`~lfd_sim.tasks.grasp_empty.scene.NOVELTY_DEMOS`)."""
    used = [placement_of(d) for d in novelty_reference(demos)]
    out = []
    for child in np.random.SeedSequence([seed, 1]).spawn(n):
        rng = np.random.default_rng(child)
        out.append(novel_draw(lambda: sample_placement(rng, wall),
                              lambda p: all(np.linalg.norm(p.cup_xy - u.cup_xy) >= NOVELTY
                                            and np.linalg.norm(p.coaster_xy - u.coaster_xy) >= NOVELTY for u in used),
                              len(used)))
    return out


def place_objects(model: mujoco.MjModel, data: mujoco.MjData, placement: Placement) -> None:
    """Put the cup (a free body, through its free joint, turned so a stave faces each finger pad as in
    grasp-empty) and the coaster (fixed to the table: its ``body_pos``) at ``placement``, and the wall if it
    has one (:func:`place_wall`)."""
    xy = np.asarray(placement.cup_xy, dtype=float)
    stand_free(model, data, "cup", xy, float(np.arctan2(xy[1], xy[0])))
    model.body_pos[body_id(model, "coaster")] = [placement.coaster_xy[0], placement.coaster_xy[1], 0.0]
    if placement.wall is not None:
        place_wall(model, np.asarray(placement.wall, dtype=float))
    data.qvel[:] = 0
    mujoco.mj_forward(model, data)


prepare_scene = prepare_with(place_objects, SETTLE)  # the objects placed, then SETTLE s of settling


def place_wall(model: mujoco.MjModel, top: np.ndarray) -> None:
    """Stand the wall with its top centre at ``top`` (3,) [m], along the radial direction: the body's
    origin is the top centre, its box hangs down to the table (size, position and the bounding volumes
    the collision detection uses set in the model)."""
    b, g = body_id(model, "wall"), geom_id(model, "wall")
    yaw = float(np.arctan2(top[1], top[0]))
    half = 0.5 * float(top[2])
    model.body_pos[b] = top
    model.body_quat[b] = [np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)]
    model.geom_size[g] = [WALL_HALF_LENGTH, WALL_HALF_THICKNESS, half]
    model.geom_pos[g] = [0.0, 0.0, -half]
    resized(model, g)  # else a wall taller than the compiled 7.5 cm goes unseen below its top 7.5 cm
