"""Scripted kinesthetic teacher for pick and place: grasp the cup, set it down upright on the coaster.

The grasp is grasp-empty's (:mod:`lfd_sim.tasks.grasp_empty.teacher`): from the same start posture the teacher
comes down around the cup with the gripper horizontal, closes the fingers (the cup is then held by
friction alone) and lifts it; it carries it on an arc about the base axis to above the coaster, lowers
it until its bottom is :data:`PLACE_CLEARANCE` above the coaster's top, opens the fingers, rises clear
of the rim and returns. Over a wall (``pick-place-wall``) it carries the cup with its bottom
:data:`WALL_CLEARANCE` over the wall's top, and comes to the cup and leaves the coaster at that height too,
so that the hand crosses the wall only high above it. The hand's way along the waypoints, its imperfections and the operators'
profiles are grasp-empty's too (:func:`~lfd_sim.teach.operator.follow`,
:func:`~lfd_sim.teach.operator.operator_pace`, :func:`~lfd_sim.teach.operator.profiled`).
"""

from __future__ import annotations

from functools import partial
from typing import Any, Callable

import mujoco
import numpy as np

from lfd_sim.data.demofile import Demonstration, DemonstrationSet
from lfd_sim.sim.playback import JointTrajectory
from lfd_sim.tasks.grasp_empty.teacher import (
    ABOVE_HEIGHT,
    CARRY_CLEARANCE,
    CARRY_HEIGHT,
    GRASP_HEIGHT,
)
from lfd_sim.tasks.pick_place.scene import (
    COASTER_REGION,
    COASTER_TOP,
    CUP_REGION,
    SCENE,
    WALL_HEIGHT,
    WALL_REGION,
    WALL_SCENE,
    Placement,
    check_placement,
    sample_placement,
)
from lfd_sim.tasks.pick_place.score import PlaceScore
from lfd_sim.tasks.pick_place.trial import run_trial
from lfd_sim.tasks.tabletop.trial import Trial
from lfd_sim.teach import operator
from lfd_sim.teach.common import CartesianPlan
from lfd_sim.teach.hand import Perturbation
from lfd_sim.teach.profiles import Profile

PLACE_CLEARANCE = 0.002  # [m] the cup's bottom above the coaster's top when the fingers open
WALL_CLEARANCE = 0.04  # [m] the carried cup's bottom over the wall's top (as over the bin's walls in grasp-empty)


def carry_height(placement: Placement, grasp_height: float = GRASP_HEIGHT, carry: float = CARRY_HEIGHT) -> float:
    """The tcp's height [m] while carrying: ``carry``, at least :data:`~lfd_sim.tasks.grasp_empty.teacher.CARRY_CLEARANCE`
    over the grasp and, over a wall, high enough that the cup's bottom passes :data:`WALL_CLEARANCE` over it."""
    height = max(carry, grasp_height + CARRY_CLEARANCE)
    if placement.wall is not None:
        height = max(height, float(placement.wall[2]) + grasp_height + WALL_CLEARANCE)
    return height


def waypoints(start: np.ndarray, placement: Placement, grasp_height: float = GRASP_HEIGHT,
              carry: float | None = None, approach_offset: np.ndarray | None = None) -> list[operator.Waypoint]:
    """The task's waypoints with the given strategy (default: the proficient teacher's); ``approach_offset``
    (3,) [m] shifts the point above the cup (an oblique descent). The cup is set down as high above the
    coaster's top as it was grasped above the table, plus :data:`PLACE_CLEARANCE`. ``carry``: the tcp's
    height while carrying (None: :func:`carry_height`)."""
    high_z = carry if carry is not None else carry_height(placement, grasp_height)
    cup = np.append(placement.cup_xy, 0.0)
    coaster = np.append(placement.coaster_xy, 0.0)
    z = np.array([0.0, 0.0, 1.0])
    high = placement.wall is not None  # over a wall the hand comes and goes at the carry height
    above = cup + (high_z if high else ABOVE_HEIGHT) * z + (approach_offset if approach_offset is not None else 0.0)
    leave = coaster + (high_z if high else ABOVE_HEIGHT + COASTER_TOP) * z
    place = coaster + (grasp_height + COASTER_TOP + PLACE_CLEARANCE) * z
    return [*operator.pick_up(start, cup, above, grasp_height, high_z),
            *operator.set_down(coaster + high_z * z, place, leave),
            operator.Waypoint(start, 0.0, operator.OPEN_GAP, 2.0, 1.0)]


def plan(start: np.ndarray, placement: Placement, perturbation: Perturbation, rng: np.random.Generator,
         profile: Profile | None = None, bias: dict[str, float] | None = None) -> tuple[CartesianPlan, dict]:
    """The teacher's intended motion with timing and hand imperfections, and the realised values.
    ``profile``: an operator (None: the scripted teacher); its strategy draws grasp-empty's offsets of
    the grasp and carry heights and the oblique approach (the pour roll's offset is drawn and unused)."""
    return operator.carried_plan(start, placement, placement.cup_xy, perturbation, rng, profile, bias, waypoints,
                        partial(carry_height, placement), GRASP_HEIGHT, CARRY_HEIGHT)


def _outcome(sc: PlaceScore, profile: Profile | None) -> dict[str, Any]:
    # the failure as booleans (a demonstration's outcome holds numbers and booleans only)
    return {"lifted": sc.lifted, "success": sc.success, "dropped": sc.failure == "dropped",
            "collision": sc.failure == "collision", "tipped_over": sc.failure == "tipped over",
            "off_target": sc.failure == "off target"}


def _objects(placement: Placement) -> dict[str, np.ndarray]:
    objects = {"cup": np.append(placement.cup_xy, 0.0), "coaster": np.append(placement.coaster_xy, 0.0)}
    if placement.wall is not None:
        objects["wall"] = np.asarray(placement.wall, dtype=float)  # its top centre
    return objects


def _trial(model: mujoco.MjModel, placement: Placement, traj: JointTrajectory, q_start: np.ndarray) -> Trial:
    return run_trial(model, placement, traj, q_start, obstacles=("wall",) if placement.wall is not None else ())


TEACHER = operator.TableTeacher(scene=SCENE, sample_placement=sample_placement, check_placement=check_placement,
                                plan=plan, run_trial=_trial, objects=_objects, outcome=_outcome)
WALL_TEACHER = TEACHER._replace(scene=WALL_SCENE, sample_placement=partial(sample_placement, wall=True))


def demonstrate(seed: int, placement: Placement | None = None, perturbation: Perturbation = Perturbation(),
                model: mujoco.MjModel | None = None, profile: Profile | None = None,
                bias: dict[str, float] | None = None, wall: bool = False) -> Demonstration:
    """One demonstration at ``placement`` (drawn from the regions with the demo's seed if None);
    ``profile`` and ``bias``: the operator (None: the scripted teacher, whose ``perturbation`` applies);
    ``wall``: over a wall (its place and height drawn with the others when ``placement`` is None)."""
    return operator.demonstrate(WALL_TEACHER if wall else TEACHER, seed, placement, perturbation, model, profile, bias)


def demonstrate_over_wall(seed: int, placement: Placement | None = None, perturbation: Perturbation = Perturbation(),
                          **kwargs: Any) -> Demonstration:
    """:func:`demonstrate` over a wall (a module-level function, for the worker processes)."""
    return demonstrate(seed, placement, perturbation, wall=True, **kwargs)


def demonstrations(n: int, seed: int = 0, perturbation: Perturbation = Perturbation(),
                   placements: list[Placement] | None = None, progress: Callable[[int, int], None] | None = None,
                   workers: int | None = None, profile: str = "proficient", wall: bool = False) -> DemonstrationSet:
    """``n`` demonstrations, each at its own placement drawn from the regions (or given); ``profile``: the
    teacher (:mod:`lfd_sim.teach.profiles`; any but ``proficient`` keeps its failures out of the set and
    lists them in ``task_params["teacher"]``, as grasp-empty's); ``wall``: over a wall. Recorded in
    ``workers`` processes."""
    params: dict[str, Any] = {
        "cup_region": {"radius_m": list(CUP_REGION.radius), "azimuth_rad": list(CUP_REGION.azimuth)},
        "coaster_region": {"radius_m": list(COASTER_REGION.radius), "azimuth_rad": list(COASTER_REGION.azimuth)},
        "grasp_height_m": GRASP_HEIGHT, "carry_height_m": CARRY_HEIGHT, "place_clearance_m": PLACE_CLEARANCE}
    if wall:
        params.update(wall_region={"radius_m": list(WALL_REGION.radius), "azimuth_rad": list(WALL_REGION.azimuth),
                                   "height_m": list(WALL_HEIGHT)}, wall_clearance_m=WALL_CLEARANCE)
    return operator.demonstration_set("pick-place-wall" if wall else "pick-place", WALL_SCENE if wall else SCENE,
                             demonstrate_over_wall if wall else demonstrate, params, n, seed, perturbation, placements,
                             progress, workers, profile)
