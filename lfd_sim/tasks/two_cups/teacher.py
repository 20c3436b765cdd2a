"""Scripted kinesthetic teacher for two cups: empty cup a into the bin and set it down, then cup b.

Each cup is grasp-empty's (:mod:`lfd_sim.tasks.grasp_empty.teacher`): from above, the gripper horizontal, the
hand comes down around the cup, closes (the cup is then held by friction alone), lifts it, carries it
on an arc about the base axis to above the bin, rolls joint 5 to pour and rolls back
(:func:`~lfd_sim.tasks.grasp_empty.teacher.waypoints`, up to its return). Grasp-empty then carries the cup back
to the start; here the teacher carries it back over its own place, lowers it until its bottom is
pick-place's :data:`~lfd_sim.tasks.pick_place.teacher.PLACE_CLEARANCE` above the table, opens the fingers and
rises to the carry height, from where it goes to the next cup; after the second it returns to the
start, fingers open. The hand's way along the waypoints, its imperfections and the operators'
profiles are grasp-empty's (:func:`~lfd_sim.teach.operator.follow`,
:func:`~lfd_sim.teach.operator.operator_pace`, :func:`~lfd_sim.teach.operator.profiled`); an
operator draws one strategy (grasp and carry heights, pour roll, oblique approach) for the whole
demonstration, as one person keeps a habit from one cup to the next.
"""

from __future__ import annotations

from typing import Any, Callable

import mujoco
import numpy as np

from lfd_sim.data.demofile import Demonstration, DemonstrationSet
from lfd_sim.tasks.grasp_empty import teacher as grasp_empty
from lfd_sim.tasks.grasp_empty.teacher import (
    CARRY_CLEARANCE,
    CARRY_HEIGHT,
    GRASP_HEIGHT,
    POUR_ROLL,
)
from lfd_sim.tasks.pick_place.teacher import PLACE_CLEARANCE
from lfd_sim.tasks.two_cups.scene import (
    CUPS,
    REGIONS,
    SCENE,
    Placement,
    check_placement,
    sample_placement,
)
from lfd_sim.tasks.two_cups.score import CupsScore
from lfd_sim.tasks.two_cups.trial import run_trial
from lfd_sim.teach import operator
from lfd_sim.teach.common import CartesianPlan
from lfd_sim.teach.hand import Perturbation
from lfd_sim.teach.operator import (
    OPEN_GAP,
    TableTeacher,
    Waypoint,
    demonstration_set,
    follow,
    operator_pace,
)
from lfd_sim.teach.profiles import Profile, strategy

POUR_END = 9  # grasp-empty's waypoints up to the roll back over the bin (then it returns to the start)


def set_down(cup_xy: np.ndarray, grasp_height: float, carry_height: float) -> list[Waypoint]:
    """Carry the cup back over ``cup_xy`` (2,) [m], lower it until its bottom is :data:`PLACE_CLEARANCE`
    above the table, open, rise to ``carry_height`` (pick-place's set-down, its durations and hands)."""
    cup = np.append(cup_xy, 0.0)
    z = np.array([0.0, 0.0, 1.0])
    return operator.set_down(cup + carry_height * z, cup + (grasp_height + PLACE_CLEARANCE) * z, cup + carry_height * z)


def waypoints(start: np.ndarray, placement: Placement, grasp_height: float = GRASP_HEIGHT,
              carry_height: float = CARRY_HEIGHT, pour_roll: float = POUR_ROLL,
              approach_m: float = 0.0) -> list[Waypoint]:
    """The task's waypoints with the given strategy (default: the proficient teacher's): for each cup
    in :data:`~lfd_sim.tasks.two_cups.scene.CUPS` order grasp-empty's grasp, carry and pour, then
    :func:`set_down`; then back to ``start``. ``approach_m`` [m]: the point above each cup shifted
    across the radial direction (an oblique descent)."""
    out = [Waypoint(start, 0.0, OPEN_GAP, 0.0, 0.0)]
    for name in CUPS:
        one = placement.cup(name)
        across = np.array([-one.cup_xy[1], one.cup_xy[0], 0.0]) / np.linalg.norm(one.cup_xy)
        wps = grasp_empty.waypoints(out[-1].position, one, grasp_height, carry_height, pour_roll,
                                    approach_m * across if approach_m else None)
        out += wps[1:POUR_END] + set_down(one.cup_xy, grasp_height, carry_height)
    return out + [Waypoint(start, 0.0, OPEN_GAP, 2.0, 1.0)]


def plan(start: np.ndarray, placement: Placement, perturbation: Perturbation, rng: np.random.Generator,
         profile: Profile | None = None, bias: dict[str, float] | None = None) -> tuple[CartesianPlan, dict]:
    """The teacher's intended motion with timing and hand imperfections, and the realised values.
    ``profile``: an operator (None: the scripted teacher), whose strategy is drawn once (grasp-empty's)."""
    if profile is None:
        return follow(waypoints(start, placement), perturbation, rng)
    st = strategy(profile, bias or {}, rng)
    grasp = GRASP_HEIGHT + st["grasp_m"]
    carry = max(CARRY_HEIGHT + st["carry_m"], grasp + CARRY_CLEARANCE)  # a person sees the bin's walls
    roll = POUR_ROLL + st["roll_rad"]
    base = waypoints(start, placement, grasp, carry, roll, st["approach_m"])
    wps = operator_pace(base, profile, rng)
    st.update(grasp_height_m=grasp, carry_height_m=carry, pour_roll_rad=roll, pauses=len(wps) - len(base))
    return follow(wps, profile.perturbation, rng, st)


def _outcome(sc: CupsScore, profile: Profile | None) -> dict[str, Any]:
    # the failure as booleans (a demonstration's outcome holds numbers and booleans only)
    return {"success": sc.success, "balls_in_trash": sum(c.balls_in_trash for c in sc.cups.values()),
            "balls_total": sum(c.balls_total for c in sc.cups.values()),
            **{f"{name}_lifted": sc.cups[name].lifted for name in CUPS},
            "collision": sc.failure == "collision", "dropped": sc.failure == "dropped",
            "missed_grasp": sc.failure == "missed grasp"}


TEACHER = TableTeacher(
    scene=SCENE, sample_placement=sample_placement, check_placement=check_placement, plan=plan, run_trial=run_trial,
    outcome=_outcome,
    objects=lambda placement: {name: np.append(getattr(placement, f"{name}_xy"), 0.0) for name in REGIONS})


def demonstrate(seed: int, placement: Placement | None = None, perturbation: Perturbation = Perturbation(),
                model: mujoco.MjModel | None = None, profile: Profile | None = None,
                bias: dict[str, float] | None = None) -> Demonstration:
    """One demonstration at ``placement`` (drawn from the regions with the demo's seed if None);
    ``profile`` and ``bias``: the operator (None: the scripted teacher, whose ``perturbation`` applies)."""
    return operator.demonstrate(TEACHER, seed, placement, perturbation, model, profile, bias)


def demonstrations(n: int, seed: int = 0, perturbation: Perturbation = Perturbation(),
                   placements: list[Placement] | None = None, progress: Callable[[int, int], None] | None = None,
                   workers: int | None = None, profile: str = "proficient") -> DemonstrationSet:
    """``n`` demonstrations, each at its own placement drawn from the regions (or given); ``profile``: the
    teacher (:mod:`lfd_sim.teach.profiles`; any but ``proficient`` keeps its failures out of the set and
    lists them in ``task_params["teacher"]``, as grasp-empty's). Recorded in ``workers`` processes."""
    params = {**{f"{name}_region": {"radius_m": list(r.radius), "azimuth_rad": list(r.azimuth)}
                 for name, r in REGIONS.items()},
              "grasp_height_m": GRASP_HEIGHT, "carry_height_m": CARRY_HEIGHT, "pour_roll_rad": POUR_ROLL,
              "place_clearance_m": PLACE_CLEARANCE}
    return demonstration_set("two-cups", SCENE, demonstrate, params, n, seed, perturbation, placements, progress,
                             workers, profile)
