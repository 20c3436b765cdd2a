"""Scripted kinesthetic teacher for pick and place: grasp the cup, set it down upright on the coaster.

The grasp is grasp-empty's (:mod:`lfd_sim.tasks.grasp_empty.teacher`): from the same start posture the teacher
comes down around the cup with the gripper horizontal, closes the fingers (the cup is then held by
friction alone) and lifts it; it carries it on an arc about the base axis to above the coaster, lowers
it until its bottom is :data:`PLACE_CLEARANCE` above the coaster's top, opens the fingers, rises clear
of the rim and returns. Over a wall (``pick-place-wall``) it carries the cup with its bottom
:data:`WALL_CLEARANCE` over the wall's top, and comes to the cup and leaves the coaster at that height too,
so that the hand crosses the wall only high above it. The hand's way along the waypoints, its imperfections and the operators'
profiles are grasp-empty's too (:func:`~lfd_sim.tasks.grasp_empty.teacher.follow`,
:func:`~lfd_sim.tasks.grasp_empty.teacher.operator_pace`, :func:`~lfd_sim.tasks.grasp_empty.teacher.profiled`).
"""

from __future__ import annotations

from typing import Any, Callable, NamedTuple

import mujoco
import numpy as np

from lfd_sim.data.demofile import Demonstration, DemonstrationSet
from lfd_sim.sim.kinematics import Kinematics
from lfd_sim.sim.model import ARM_JOINTS, GRIPPER_JOINTS, load_model
from lfd_sim.sim.playback import JointTrajectory, PlaybackLog, at_rest, play
from lfd_sim.tasks.pick_place.scene import (COASTER_REGION, COASTER_TOP, CUP_REGION, SCENE, WALL_HEIGHT,
                                            WALL_REGION, WALL_SCENE, Placement, check_placement, prepare_scene,
                                            sample_placement)
from lfd_sim.tasks.pick_place.score import PlaceMonitor, PlaceScore, score
from lfd_sim.teach.common import RATE_HZ, CartesianPlan, plan_to_joints, record, retime_to_speed_limit
from lfd_sim.tasks.grasp_empty.teacher import (ABOVE_HEIGHT, CARRY_CLEARANCE, CARRY_HEIGHT, CLOSED_GAP, GRASP_HEIGHT,
                                       OPEN_GAP, Waypoint, follow, motion_only, operator_pace, record_set,
                                       start_posture)
from lfd_sim.teach.hand import Perturbation
from lfd_sim.teach.profiles import Profile, strategy

PLACE_CLEARANCE = 0.002  # [m] the cup's bottom above the coaster's top when the fingers open
FINAL_SETTLE = 1.5  # [s] after the motion, before the cup is scored (grasp-empty's settling)
WALL_CLEARANCE = 0.04  # [m] the carried cup's bottom over the wall's top (as over the bin's walls in grasp-empty)


def carry_height(placement: Placement, grasp_height: float = GRASP_HEIGHT, carry: float = CARRY_HEIGHT) -> float:
    """The tcp's height [m] while carrying: ``carry``, at least :data:`~lfd_sim.tasks.grasp_empty.teacher.CARRY_CLEARANCE`
    over the grasp and, over a wall, high enough that the cup's bottom passes :data:`WALL_CLEARANCE` over it."""
    height = max(carry, grasp_height + CARRY_CLEARANCE)
    if placement.wall is not None:
        height = max(height, float(placement.wall[2]) + grasp_height + WALL_CLEARANCE)
    return height


def waypoints(start: np.ndarray, placement: Placement, grasp_height: float = GRASP_HEIGHT,
              carry: float | None = None, approach_offset: np.ndarray | None = None) -> list[Waypoint]:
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
    return [
        Waypoint(start, 0.0, OPEN_GAP, 0.0, 0.0),
        Waypoint(above, 0.0, OPEN_GAP, 2.2, 1.0),
        Waypoint(cup + grasp_height * z, 0.0, OPEN_GAP, 1.4, 0.1),
        Waypoint(cup + grasp_height * z, 0.0, CLOSED_GAP, 0.8, 0.0),
        Waypoint(cup + high_z * z, 0.0, CLOSED_GAP, 1.3, 0.15),
        Waypoint(coaster + high_z * z, 0.0, CLOSED_GAP, 2.4, 1.0),
        Waypoint(place, 0.0, CLOSED_GAP, 1.6, 0.1),
        Waypoint(place, 0.0, OPEN_GAP, 0.8, 0.0),
        Waypoint(leave, 0.0, OPEN_GAP, 1.0, 0.15),
        Waypoint(start, 0.0, OPEN_GAP, 2.0, 1.0),
    ]


def plan(start: np.ndarray, placement: Placement, perturbation: Perturbation, rng: np.random.Generator,
         profile: Profile | None = None, bias: dict[str, float] | None = None) -> tuple[CartesianPlan, dict]:
    """The teacher's intended motion with timing and hand imperfections, and the realised values.
    ``profile``: an operator (None: the scripted teacher); its strategy draws grasp-empty's offsets of
    the grasp and carry heights and the oblique approach (the pour roll's offset is drawn and unused)."""
    if profile is None:
        return follow(waypoints(start, placement), perturbation, rng)
    st = strategy(profile, bias or {}, rng)
    grasp = GRASP_HEIGHT + st["grasp_m"]
    carry = carry_height(placement, grasp, CARRY_HEIGHT + st["carry_m"])
    across = np.array([-placement.cup_xy[1], placement.cup_xy[0], 0.0]) / np.linalg.norm(placement.cup_xy)
    base = waypoints(start, placement, grasp, carry, st["approach_m"] * across)
    wps = operator_pace(base, profile, rng)
    st.update(grasp_height_m=grasp, carry_height_m=carry, pauses=len(wps) - len(base))
    st.pop("roll_rad")
    return follow(wps, profile.perturbation, rng, st)


class Trial(NamedTuple):
    """A rollout of pick and place with its score and the recorded log."""

    log: PlaybackLog
    score: PlaceScore


def run_trial(model: mujoco.MjModel, placement: Placement, traj: JointTrajectory, q_start: np.ndarray,
              gripper_start: float = OPEN_GAP, on_sample: Callable[[mujoco.MjData], None] | None = None,
              on_step: Callable[[mujoco.MjData], None] | None = None, obstacles: tuple[str, ...] = ()) -> Trial:
    """Place the objects, play ``traj`` through the servos, settle :data:`FINAL_SETTLE`, score: the same
    for the teacher and for reproduction. ``obstacles``: bodies neither the arm nor the cup may touch."""
    data = at_rest(model, q_start, gripper_start)
    prepare_scene(model, data, placement)
    monitor = PlaceMonitor(model, obstacles=obstacles)

    def sample(d: mujoco.MjData) -> None:
        monitor(d)
        if on_sample is not None:
            on_sample(d)

    log = play(model, data, traj, rate_hz=RATE_HZ, settle=FINAL_SETTLE, track_bodies=("cup",),
               on_sample=sample, on_step=on_step)
    return Trial(log, score(model, data, monitor, placement.cup_xy, placement.coaster_xy, diverged=log.diverged))


def demonstrate(seed: int, placement: Placement | None = None, perturbation: Perturbation = Perturbation(),
                model: mujoco.MjModel | None = None, profile: Profile | None = None,
                bias: dict[str, float] | None = None, wall: bool = False) -> Demonstration:
    """One demonstration at ``placement`` (drawn from the regions with the demo's seed if None);
    ``profile`` and ``bias``: the operator (None: the scripted teacher, whose ``perturbation`` applies);
    ``wall``: over a wall (its place and height drawn with the others when ``placement`` is None)."""
    rng = np.random.default_rng(seed)
    model = model if model is not None else load_model(WALL_SCENE if wall else SCENE)
    if placement is None:
        placement = sample_placement(rng, wall)
    check_placement(placement)
    kin = Kinematics(model)
    q0, p0 = start_posture(kin, rng)
    if profile is not None:
        perturbation = profile.perturbation
    cart, realised = plan(p0, placement, perturbation, rng, profile, bias)
    traj = retime_to_speed_limit(plan_to_joints(kin, cart, q0))
    trial = run_trial(model, placement, traj, q0, obstacles=("wall",) if placement.wall is not None else ())
    log = motion_only(trial.log, traj)  # the demonstration ends with the motion, not the settling
    objects = {"cup": np.append(placement.cup_xy, 0.0), "coaster": np.append(placement.coaster_xy, 0.0)}
    if placement.wall is not None:
        objects["wall"] = np.asarray(placement.wall, dtype=float)  # its top centre
    sc = trial.score
    # the failure as booleans (a demonstration's outcome holds numbers and booleans only)
    outcome = {"lifted": sc.lifted, "success": sc.success, "dropped": sc.failure == "dropped",
               "collision": sc.failure == "collision", "tipped_over": sc.failure == "tipped over",
               "off_target": sc.failure == "off target"}
    return record(log, kin, rng, perturbation.encoder_noise, objects, outcome, seed, realised)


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
    one = demonstrate_over_wall if wall else demonstrate
    demos, teacher, perturbation = record_set(n, seed, perturbation, placements, progress, workers, profile,
                                              demonstrate_one=one)
    params: dict[str, Any] = {
        "perturbation": perturbation.to_dict(), "model": WALL_SCENE if wall else SCENE,
        "cup_region": {"radius_m": list(CUP_REGION.radius), "azimuth_rad": list(CUP_REGION.azimuth)},
        "coaster_region": {"radius_m": list(COASTER_REGION.radius), "azimuth_rad": list(COASTER_REGION.azimuth)},
        "grasp_height_m": GRASP_HEIGHT, "carry_height_m": CARRY_HEIGHT, "place_clearance_m": PLACE_CLEARANCE}
    if wall:
        params.update(wall_region={"radius_m": list(WALL_REGION.radius), "azimuth_rad": list(WALL_REGION.azimuth),
                                   "height_m": list(WALL_HEIGHT)}, wall_clearance_m=WALL_CLEARANCE)
    if teacher:
        params["teacher"] = teacher
    return DemonstrationSet(task="pick-place-wall" if wall else "pick-place", seed=seed, rate_hz=RATE_HZ, joint_names=ARM_JOINTS,
                            gripper_name=GRIPPER_JOINTS[0], task_params=params, demos=tuple(demos))
