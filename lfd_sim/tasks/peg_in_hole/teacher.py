"""Scripted kinesthetic teacher for peg in hole: grasp the peg, carry it to the block, insert it, let go.

The grasp is grasp-empty's (:mod:`lfd_sim.tasks.grasp_empty.teacher`): from the same start posture the teacher
comes down around the peg with the gripper horizontal and radial, closes the fingers (the peg is then
held by friction alone) and lifts it; it carries it on an arc about the base axis to above the hole,
lowers it until its bottom is :data:`MOUTH_CLEARANCE` above the block's top, then slowly pushes it in
until its bottom is :data:`BOTTOM_CLEARANCE` above the table or the fingers come :data:`FINGER_CLEARANCE`
over the block's top (whichever is higher), opens the fingers, rises clear of the peg's top and returns.
The teacher does not turn the hand with the block: the hole is round. The hand's way along the
waypoints, its imperfections and the operators' profiles are grasp-empty's
(:func:`~lfd_sim.tasks.grasp_empty.teacher.follow`, :func:`~lfd_sim.tasks.grasp_empty.teacher.operator_pace`,
:func:`~lfd_sim.tasks.grasp_empty.teacher.profiled`).
"""

from __future__ import annotations

from typing import Any, Callable, NamedTuple

import mujoco
import numpy as np

from lfd_sim.data.demofile import Demonstration, DemonstrationSet
from lfd_sim.sim.kinematics import Kinematics
from lfd_sim.sim.model import ARM_JOINTS, GRIPPER_JOINTS, load_model
from lfd_sim.sim.playback import JointTrajectory, PlaybackLog, at_rest, play
from lfd_sim.tasks.grasp_empty.scene import Region
from lfd_sim.tasks.peg_in_hole.scene import (BLOCK_REGION, BLOCK_TOP, PEG_LENGTH, PEG_REGION, SCENE, Placement,
                                     check_placement, prepare_scene, sample_placement)
from lfd_sim.tasks.peg_in_hole.score import PegMonitor, PegScore, score
from lfd_sim.teach.common import RATE_HZ, CartesianPlan, plan_to_joints, record, retime_to_speed_limit
from lfd_sim.tasks.grasp_empty.teacher import (CARRY_HEIGHT, CLOSED_GAP, OPEN_GAP, Waypoint, follow, motion_only, operator_pace,
                                       record_set, start_posture)
from lfd_sim.teach.hand import Perturbation
from lfd_sim.teach.profiles import Profile, strategy

GRASP_HEIGHT = 0.07  # [m] tcp above the table when closing on the peg: 7 cm up its 10 cm, the pads 5.8-8.2 cm
FINGERS_BELOW_TCP = 0.012  # [m] the fingers' lower edges below the tcp (the pads' half height, katana.xml)
ABOVE_HEIGHT = PEG_LENGTH + FINGERS_BELOW_TCP + 0.02  # [m] tcp above the table over the peg: finger edges 2 cm over its top
MOUTH_CLEARANCE = 0.01  # [m] the peg's bottom above the block's top before the slow push in
BOTTOM_CLEARANCE = 0.002  # [m] the peg's bottom above the table (the hole's floor) when the fingers open
FINGER_CLEARANCE = 0.008  # [m] the fingers' lower edges above the block's top, at the deepest
PEG_CARRY_CLEARANCE = 0.02  # [m] the carried peg's bottom over the block's top, at least
FINAL_SETTLE = 1.5  # [s] after the motion, before the peg is scored (grasp-empty's settling)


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
    return [
        Waypoint(start, 0.0, OPEN_GAP, 0.0, 0.0),
        Waypoint(above, 0.0, OPEN_GAP, 2.2, 1.0),
        Waypoint(peg + grasp_height * z, 0.0, OPEN_GAP, 1.4, 0.1),
        Waypoint(peg + grasp_height * z, 0.0, CLOSED_GAP, 0.8, 0.0),
        Waypoint(peg + high_z * z, 0.0, CLOSED_GAP, 1.3, 0.15),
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
    if profile is None:
        cart, realised = follow(waypoints(start, placement), perturbation, rng)
    else:
        st = strategy(profile, bias or {}, rng)
        grasp = GRASP_HEIGHT + st["grasp_m"]
        carry = carry_height(grasp, CARRY_HEIGHT + st["carry_m"])
        across = np.array([-placement.peg_xy[1], placement.peg_xy[0], 0.0]) / np.linalg.norm(placement.peg_xy)
        base = waypoints(start, placement, grasp, carry, st["approach_m"] * across)
        wps = operator_pace(base, profile, rng)
        st.update(grasp_height_m=grasp, carry_height_m=carry, pauses=len(wps) - len(base))
        st.pop("roll_rad")
        cart, realised = follow(wps, profile.perturbation, rng, st)
    return cart, {**realised, "block_yaw_rad": float(placement.block_yaw)}


class Trial(NamedTuple):
    """A rollout of peg in hole with its score and the recorded log."""

    log: PlaybackLog
    score: PegScore


def run_trial(model: mujoco.MjModel, placement: Placement, traj: JointTrajectory, q_start: np.ndarray,
              gripper_start: float = OPEN_GAP, on_sample: Callable[[mujoco.MjData], None] | None = None,
              on_step: Callable[[mujoco.MjData], None] | None = None) -> Trial:
    """Place the objects, play ``traj`` through the servos, settle :data:`FINAL_SETTLE`, score: the same
    for the teacher and for reproduction."""
    data = at_rest(model, q_start, gripper_start)
    prepare_scene(model, data, placement)
    monitor = PegMonitor(model)

    def sample(d: mujoco.MjData) -> None:
        monitor(d)
        if on_sample is not None:
            on_sample(d)

    log = play(model, data, traj, rate_hz=RATE_HZ, settle=FINAL_SETTLE, track_bodies=("peg",),
               on_sample=sample, on_step=on_step)
    return Trial(log, score(model, data, monitor, placement.peg_xy, placement.block_xy, placement.block_yaw,
                            diverged=log.diverged))


def demonstrate(seed: int, placement: Placement | None = None, perturbation: Perturbation = Perturbation(),
                model: mujoco.MjModel | None = None, profile: Profile | None = None,
                bias: dict[str, float] | None = None) -> Demonstration:
    """One demonstration at ``placement`` (drawn from the regions with the demo's seed if None);
    ``profile`` and ``bias``: the operator (None: the scripted teacher, whose ``perturbation`` applies)."""
    rng = np.random.default_rng(seed)
    model = model if model is not None else load_model(SCENE)
    if placement is None:
        placement = sample_placement(rng)
    check_placement(placement)
    kin = Kinematics(model)
    q0, p0 = start_posture(kin, rng)
    if profile is not None:
        perturbation = profile.perturbation
    cart, realised = plan(p0, placement, perturbation, rng, profile, bias)
    traj = retime_to_speed_limit(plan_to_joints(kin, cart, q0))
    trial = run_trial(model, placement, traj, q0)
    log = motion_only(trial.log, traj)  # the demonstration ends with the motion, not the settling
    objects = {"peg": np.append(placement.peg_xy, 0.0), "block": np.append(placement.block_xy, 0.0)}
    sc = trial.score
    # the failure as booleans (a demonstration's outcome holds numbers and booleans only)
    outcome = {"lifted": sc.lifted, "success": sc.success, "dropped": sc.failure == "dropped",
               "collision": sc.failure == "collision", "jammed": sc.failure == "jammed",
               "missed_hole": sc.failure == "missed hole", "not_inserted": sc.failure == "not inserted"}
    return record(log, kin, rng, perturbation.encoder_noise, objects, outcome, seed, realised)


def _region(r: Region) -> dict[str, list[float]]:
    return {"radius_m": list(r.radius), "azimuth_rad": list(r.azimuth)}


def demonstrations(n: int, seed: int = 0, perturbation: Perturbation = Perturbation(),
                   placements: list[Placement] | None = None, progress: Callable[[int, int], None] | None = None,
                   workers: int | None = None, profile: str = "proficient") -> DemonstrationSet:
    """``n`` demonstrations, each at its own placement drawn from the regions (or given); ``profile``: the
    teacher (:mod:`lfd_sim.teach.profiles`; any but ``proficient`` keeps its failures out of the set and
    lists them in ``task_params["teacher"]``, as grasp-empty's). Recorded in ``workers`` processes."""
    demos, teacher, perturbation = record_set(n, seed, perturbation, placements, progress, workers, profile,
                                              demonstrate_one=demonstrate)
    params: dict[str, Any] = {
        "perturbation": perturbation.to_dict(), "model": SCENE, "peg_region": _region(PEG_REGION),
        "block_region": {**_region(BLOCK_REGION.footprint), "yaw_rad": list(BLOCK_REGION.yaw)},
        "grasp_height_m": GRASP_HEIGHT, "carry_height_m": CARRY_HEIGHT, "mouth_clearance_m": MOUTH_CLEARANCE,
        "bottom_clearance_m": BOTTOM_CLEARANCE}
    if teacher:
        params["teacher"] = teacher
    return DemonstrationSet(task="peg-in-hole", seed=seed, rate_hz=RATE_HZ, joint_names=ARM_JOINTS,
                            gripper_name=GRIPPER_JOINTS[0], task_params=params, demos=tuple(demos))
