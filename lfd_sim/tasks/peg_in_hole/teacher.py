"""Scripted kinesthetic teacher for peg in hole: grasp the peg, carry it to the block, insert it, let go.

The grasp is grasp-empty's (:mod:`lfd_sim.tasks.grasp_empty.teacher`): from the same start posture the teacher
comes down around the peg with the gripper horizontal and radial, closes the fingers (the peg is then
held by friction alone) and lifts it; it carries it on an arc about the base axis to above the hole,
lowers it until its bottom is :data:`MOUTH_CLEARANCE` above the block's top, then slowly pushes it in
until its bottom is :data:`BOTTOM_CLEARANCE` above the table or the fingers come :data:`FINGER_CLEARANCE`
over the block's top (whichever is higher), opens the fingers, rises clear of the peg's top and returns.
The teacher does not turn the hand with the block: the hole is round. The hand's way along the
waypoints, its imperfections and the operators' profiles are grasp-empty's
(:func:`~lfd_sim.teach.operator.follow`, :func:`~lfd_sim.teach.operator.operator_pace`,
:func:`~lfd_sim.teach.operator.profiled`).
"""

from __future__ import annotations

from typing import Any, Callable

import mujoco
import numpy as np

from lfd_sim.data.demofile import Demonstration, DemonstrationSet
from lfd_sim.tasks.grasp_empty.scene import Region
from lfd_sim.tasks.grasp_empty.teacher import CARRY_HEIGHT
from lfd_sim.tasks.peg_in_hole.scene import (
    BLOCK_REGION,
    BLOCK_TOP,
    PEG_LENGTH,
    PEG_REGION,
    SCENE,
    Placement,
    check_placement,
    sample_placement,
)
from lfd_sim.tasks.peg_in_hole.score import PegScore
from lfd_sim.tasks.peg_in_hole.trial import run_trial
from lfd_sim.teach import operator
from lfd_sim.teach.common import CartesianPlan
from lfd_sim.teach.hand import Perturbation
from lfd_sim.teach.operator import (
    CLOSED_GAP,
    OPEN_GAP,
    TableTeacher,
    Waypoint,
    carried_plan,
    demonstration_set,
    pick_up,
)
from lfd_sim.teach.profiles import Profile

GRASP_HEIGHT = 0.07  # [m] tcp above the table when closing on the peg: 7 cm up its 10 cm, the pads 5.8-8.2 cm
FINGERS_BELOW_TCP = 0.012  # [m] the fingers' lower edges below the tcp (the pads' half height, katana.xml)
ABOVE_HEIGHT = PEG_LENGTH + FINGERS_BELOW_TCP + 0.02  # [m] tcp above the table over the peg: finger edges 2 cm over its top
MOUTH_CLEARANCE = 0.01  # [m] the peg's bottom above the block's top before the slow push in
BOTTOM_CLEARANCE = 0.002  # [m] the peg's bottom above the table (the hole's floor) when the fingers open
FINGER_CLEARANCE = 0.008  # [m] the fingers' lower edges above the block's top, at the deepest
PEG_CARRY_CLEARANCE = 0.02  # [m] the carried peg's bottom over the block's top, at least


def carry_height(grasp_height: float = GRASP_HEIGHT, carry: float = CARRY_HEIGHT) -> float:
    """The tcp's height [m] while carrying: ``carry``, raised until the peg's bottom (``grasp_height`` below
    the tcp) passes :data:`PEG_CARRY_CLEARANCE` over the block's top."""
    return max(carry, BLOCK_TOP + PEG_CARRY_CLEARANCE + grasp_height)


def insert_height(grasp_height: float = GRASP_HEIGHT) -> float:
    """The tcp's height [m] when the fingers open: the peg's bottom :data:`BOTTOM_CLEARANCE` above the
    table, or higher where the fingers would come within :data:`FINGER_CLEARANCE` of the block's top."""
    return max(BOTTOM_CLEARANCE + grasp_height, BLOCK_TOP + FINGER_CLEARANCE + FINGERS_BELOW_TCP)


def waypoints(start: np.ndarray, placement: Placement, grasp_height: float = GRASP_HEIGHT,
              carry: float | None = None, approach_offset: np.ndarray | None = None) -> list[Waypoint]:
    """The task's waypoints with the given strategy (default: the proficient teacher's); ``approach_offset``
    (3,) [m] shifts the point above the peg (an oblique descent); ``carry``: the tcp's height while
    carrying (None: :func:`carry_height`)."""
    high_z = carry if carry is not None else carry_height(grasp_height)
    peg = np.append(placement.peg_xy, 0.0)
    hole = np.append(placement.block_xy, 0.0)
    z = np.array([0.0, 0.0, 1.0])
    above = peg + ABOVE_HEIGHT * z + (approach_offset if approach_offset is not None else 0.0)
    mouth = hole + (BLOCK_TOP + MOUTH_CLEARANCE + grasp_height) * z
    inserted = hole + insert_height(grasp_height) * z
    leave = hole + ABOVE_HEIGHT * z
    return pick_up(start, peg, above, grasp_height, high_z) + [
        Waypoint(hole + high_z * z, 0.0, CLOSED_GAP, 2.4, 1.0),
        Waypoint(mouth, 0.0, CLOSED_GAP, 1.4, 0.1),
        Waypoint(inserted, 0.0, CLOSED_GAP, 1.4, 0.0),
        Waypoint(inserted, 0.0, OPEN_GAP, 0.8, 0.0),
        Waypoint(leave, 0.0, OPEN_GAP, 1.2, 0.1),
        Waypoint(start, 0.0, OPEN_GAP, 2.0, 1.0),
    ]


def plan(start: np.ndarray, placement: Placement, perturbation: Perturbation, rng: np.random.Generator,
         profile: Profile | None = None, bias: dict[str, float] | None = None) -> tuple[CartesianPlan, dict]:
    """The teacher's intended motion with timing and hand imperfections, and the realised values (the
    block's yaw among them). ``profile``: an operator (None: the scripted teacher); its strategy draws
    grasp-empty's offsets of the grasp and carry heights and the oblique approach (the pour roll's
    offset is drawn and unused)."""
    cart, realised = carried_plan(start, placement, placement.peg_xy, perturbation, rng, profile, bias, waypoints,
                                  carry_height, GRASP_HEIGHT, CARRY_HEIGHT)
    return cart, {**realised, "block_yaw_rad": float(placement.block_yaw)}


def _outcome(sc: PegScore, profile: Profile | None) -> dict[str, Any]:
    # the failure as booleans (a demonstration's outcome holds numbers and booleans only)
    return {"lifted": sc.lifted, "success": sc.success, "dropped": sc.failure == "dropped",
            "collision": sc.failure == "collision", "jammed": sc.failure == "jammed",
            "missed_hole": sc.failure == "missed hole", "not_inserted": sc.failure == "not inserted"}


TEACHER = TableTeacher(
    scene=SCENE, sample_placement=sample_placement, check_placement=check_placement, plan=plan, run_trial=run_trial,
    outcome=_outcome,
    objects=lambda placement: {"peg": np.append(placement.peg_xy, 0.0), "block": np.append(placement.block_xy, 0.0)})


def demonstrate(seed: int, placement: Placement | None = None, perturbation: Perturbation = Perturbation(),
                model: mujoco.MjModel | None = None, profile: Profile | None = None,
                bias: dict[str, float] | None = None) -> Demonstration:
    """One demonstration at ``placement`` (drawn from the regions with the demo's seed if None);
    ``profile`` and ``bias``: the operator (None: the scripted teacher, whose ``perturbation`` applies)."""
    return operator.demonstrate(TEACHER, seed, placement, perturbation, model, profile, bias)


def _region(r: Region) -> dict[str, list[float]]:
    return {"radius_m": list(r.radius), "azimuth_rad": list(r.azimuth)}


def demonstrations(n: int, seed: int = 0, perturbation: Perturbation = Perturbation(),
                   placements: list[Placement] | None = None, progress: Callable[[int, int], None] | None = None,
                   workers: int | None = None, profile: str = "proficient") -> DemonstrationSet:
    """``n`` demonstrations, each at its own placement drawn from the regions (or given); ``profile``: the
    teacher (:mod:`lfd_sim.teach.profiles`; any but ``proficient`` keeps its failures out of the set and
    lists them in ``task_params["teacher"]``, as grasp-empty's). Recorded in ``workers`` processes."""
    params = {"peg_region": _region(PEG_REGION),
              "block_region": {**_region(BLOCK_REGION.footprint), "yaw_rad": list(BLOCK_REGION.span)},
              "grasp_height_m": GRASP_HEIGHT, "carry_height_m": CARRY_HEIGHT, "mouth_clearance_m": MOUTH_CLEARANCE,
              "bottom_clearance_m": BOTTOM_CLEARANCE}
    return demonstration_set("peg-in-hole", SCENE, demonstrate, params, n, seed, perturbation, placements, progress,
                             workers, profile)
