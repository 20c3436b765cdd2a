"""Scripted kinesthetic teacher for grasp-and-empty (thesis section 4.3).

From a start posture the teacher approaches the cup from above with the gripper horizontal,
descends around it, closes the fingers (the cup is then held by friction alone), lifts it,
carries it over the bin, rolls joint 5 to pour the balls out, rolls back and returns.
The plan is Cartesian (min-jerk segments between waypoints computed from the object positions)
and turned into joint angles by Jacobian IK; the simulated arm executes it through its servos.
"""

from __future__ import annotations

from typing import Any, Callable

import mujoco
import numpy as np

from lfd_sim.data.demofile import Demonstration, DemonstrationSet
from lfd_sim.tasks.grasp_empty.scene import (
    CUP_REGION,
    TRASH_REGION,
    Placement,
    check_placement,
    sample_placement,
)
from lfd_sim.tasks.grasp_empty.score import GraspScore
from lfd_sim.tasks.grasp_empty.trial import run_trial
from lfd_sim.teach import operator
from lfd_sim.teach.common import CartesianPlan
from lfd_sim.teach.hand import Perturbation
from lfd_sim.teach.operator import (
    CLOSED_GAP,
    TableTeacher,
    Waypoint,
    demonstration_set,
    follow,
    operator_pace,
    pick_up,
)
from lfd_sim.teach.profiles import Profile, strategy

GRASP_HEIGHT = 0.05  # [m] tcp above the table when closing on the cup (cup is 9 cm tall)
ABOVE_HEIGHT = 0.12  # [m] tcp above the cup before descending (finger edges 1.8 cm above the rim)
CARRY_HEIGHT = 0.16  # [m] tcp while carrying and pouring (cup bottom 11 cm up, bin walls 7 cm)
POUR_ROLL = -2.3  # [rad] roll of joint 5 to pour (about 132 degrees)
CARRY_CLEARANCE = 0.11  # [m] an operator carries the tcp at least this far above the grasp (cup bottom 4 cm over the walls, as the script)


def waypoints(start: np.ndarray, placement: Placement, grasp_height: float = GRASP_HEIGHT,
              carry_height: float = CARRY_HEIGHT, pour_roll: float = POUR_ROLL,
              approach_offset: np.ndarray | None = None) -> list[Waypoint]:
    """The task's waypoints with the given strategy (default: the proficient teacher's); ``approach_offset``
    (3,) [m] shifts the point above the cup (an oblique descent)."""
    cup = np.append(placement.cup_xy, 0.0)
    trash = np.append(placement.trash_xy, 0.0)
    z = np.array([0.0, 0.0, 1.0])
    above = cup + ABOVE_HEIGHT * z
    if approach_offset is not None:
        above = above + approach_offset
    return pick_up(start, cup, above, grasp_height, carry_height) + [
        Waypoint(trash + carry_height * z, 0.0, CLOSED_GAP, 2.4, 1.0),
        Waypoint(trash + carry_height * z, pour_roll, CLOSED_GAP, 1.3, 0.1),
        Waypoint(trash + carry_height * z, pour_roll, CLOSED_GAP, 0.8, 0.0),
        Waypoint(trash + carry_height * z, 0.0, CLOSED_GAP, 1.0, 0.1),
        Waypoint(start, 0.0, CLOSED_GAP, 2.0, 1.0),
    ]


def profiled_waypoints(start: np.ndarray, placement: Placement, profile: Profile, bias: dict[str, float],
                       rng: np.random.Generator) -> tuple[list[Waypoint], dict[str, float]]:
    """An operator's waypoints (:mod:`lfd_sim.teach.profiles`): the demonstration's own strategy, a hand
    deviation never below ``profile.careful_hand`` in the careful phases, and pauses; the strategy drawn."""
    st = strategy(profile, bias, rng)
    grasp = GRASP_HEIGHT + st["grasp_m"]
    carry = max(CARRY_HEIGHT + st["carry_m"], grasp + CARRY_CLEARANCE)  # a person sees the bin's walls
    across = np.array([-placement.cup_xy[1], placement.cup_xy[0], 0.0]) / np.linalg.norm(placement.cup_xy)
    roll = POUR_ROLL + st["roll_rad"]
    base = waypoints(start, placement, grasp, carry, roll, st["approach_m"] * across)
    wps = operator_pace(base, profile, rng)
    st.update(grasp_height_m=grasp, carry_height_m=carry, pour_roll_rad=roll, pauses=len(wps) - len(base))
    return wps, st


def plan(start: np.ndarray, placement: Placement, perturbation: Perturbation,
         rng: np.random.Generator, profile: Profile | None = None,
         bias: dict[str, float] | None = None) -> tuple[CartesianPlan, dict]:
    """The teacher's intended motion with timing and hand imperfections, and the realised values.

    ``profile``: an operator's skill (None: today's scripted teacher, drawn exactly as before)."""
    strategy_drawn: dict[str, float] = {}
    if profile is None:
        wps = waypoints(start, placement)
    else:
        wps, strategy_drawn = profiled_waypoints(start, placement, profile, bias or {}, rng)
    return follow(wps, perturbation, rng, strategy_drawn)


def _outcome(sc: GraspScore, profile: Profile | None) -> dict[str, Any]:
    outcome = {"lifted": sc.lifted, "balls_in_trash": sc.balls_in_trash, "balls_total": sc.balls_total,
               "success": sc.success}
    if profile is not None:  # why an operator's demonstration failed (today's outcome keeps its four keys)
        outcome.update(collision=sc.failure == "collision", dropped=sc.failure == "dropped",
                       max_bin_force_n=sc.max_bin_force_n, max_table_force_n=sc.max_table_force_n)
    return outcome


TEACHER = TableTeacher(
    scene="cup_trash", sample_placement=sample_placement, check_placement=check_placement, plan=plan,
    run_trial=run_trial, outcome=_outcome,
    objects=lambda placement: {"cup": np.append(placement.cup_xy, 0.0), "trash": np.append(placement.trash_xy, 0.0)})


def demonstrate(seed: int, placement: Placement | None = None, perturbation: Perturbation = Perturbation(),
                model: mujoco.MjModel | None = None, profile: Profile | None = None,
                bias: dict[str, float] | None = None) -> Demonstration:
    """One demonstration at ``placement`` (drawn from the regions with the demo's seed if None);
    ``profile`` and ``bias``: the operator (None: today's teacher, whose ``perturbation`` applies)."""
    return operator.demonstrate(TEACHER, seed, placement, perturbation, model, profile, bias)


def demonstrations(n: int, seed: int = 0, perturbation: Perturbation = Perturbation(),
                   placements: list[Placement] | None = None,
                   progress: Callable[[int, int], None] | None = None, workers: int | None = None,
                   profile: str = "proficient") -> DemonstrationSet:
    """``n`` demonstrations, each at its own placement drawn from the regions (or given).

    ``profile``: the teacher (:mod:`lfd_sim.teach.profiles`); ``proficient`` is today's, whose file is
    byte for byte what it was; the others keep failed demonstrations out and record them in the
    metadata (``task_params["teacher"]``). Recorded in ``workers`` processes (default: up to 2); the
    result does not depend on it.
    """
    params = {"cup_region": {"radius_m": list(CUP_REGION.radius), "azimuth_rad": list(CUP_REGION.azimuth)},
              "trash_region": {"radius_m": list(TRASH_REGION.radius), "azimuth_rad": list(TRASH_REGION.azimuth)},
              "grasp_height_m": GRASP_HEIGHT, "carry_height_m": CARRY_HEIGHT, "pour_roll_rad": POUR_ROLL}
    return demonstration_set("grasp-empty", "cup_trash", demonstrate, params, n, seed, perturbation, placements,
                             progress, workers, profile)
