"""Scripted kinesthetic teacher for two cups: empty cup a into the bin and set it down, then cup b.

Each cup is grasp-empty's (:mod:`lfd_sim.tasks.grasp_empty.teacher`): from above, the gripper horizontal, the
hand comes down around the cup, closes (the cup is then held by friction alone), lifts it, carries it
on an arc about the base axis to above the bin, rolls joint 5 to pour and rolls back
(:func:`~lfd_sim.tasks.grasp_empty.teacher.waypoints`, up to its return). Grasp-empty then carries the cup back
to the start; here the teacher carries it back over its own place, lowers it until its bottom is
pick-place's :data:`~lfd_sim.tasks.pick_place.teacher.PLACE_CLEARANCE` above the table, opens the fingers and
rises to the carry height, from where it goes to the next cup; after the second it returns to the
start, fingers open. The hand's way along the waypoints, its imperfections and the operators'
profiles are grasp-empty's (:func:`~lfd_sim.tasks.grasp_empty.teacher.follow`,
:func:`~lfd_sim.tasks.grasp_empty.teacher.operator_pace`, :func:`~lfd_sim.tasks.grasp_empty.teacher.profiled`); an
operator draws one strategy (grasp and carry heights, pour roll, oblique approach) for the whole
demonstration, as one person keeps a habit from one cup to the next.
"""

from __future__ import annotations

from typing import Any, Callable, NamedTuple

import mujoco
import numpy as np

from lfd_sim.data.demofile import Demonstration, DemonstrationSet
from lfd_sim.sim.kinematics import Kinematics
from lfd_sim.sim.model import ARM_JOINTS, GRIPPER_JOINTS, load_model
from lfd_sim.sim.playback import JointTrajectory, PlaybackLog, at_rest, play
from lfd_sim.tasks.grasp_empty.scene import TRASH_INNER_HALF
from lfd_sim.tasks.two_cups.scene import (CUPS, REGIONS, SCENE, Placement, check_placement, prepare_scene,
                                          sample_placement)
from lfd_sim.tasks.two_cups.score import CupsMonitor, CupsScore, score
from lfd_sim.teach.common import RATE_HZ, CartesianPlan, plan_to_joints, record, retime_to_speed_limit
from lfd_sim.tasks.grasp_empty import teacher as grasp_empty
from lfd_sim.tasks.grasp_empty.teacher import (CARRY_CLEARANCE, CARRY_HEIGHT, CLOSED_GAP, GRASP_HEIGHT, OPEN_GAP, POUR_ROLL,
                                       Waypoint, follow, motion_only, operator_pace, record_set, start_posture)
from lfd_sim.teach.hand import Perturbation
from lfd_sim.tasks.pick_place.teacher import PLACE_CLEARANCE
from lfd_sim.teach.profiles import Profile, strategy

FINAL_SETTLE = 1.5  # [s] after the motion, before the balls and the cups are scored (grasp-empty's)
POUR_END = 9  # grasp-empty's waypoints up to the roll back over the bin (then it returns to the start)


def set_down(cup_xy: np.ndarray, grasp_height: float, carry_height: float) -> list[Waypoint]:
    """Carry the cup back over ``cup_xy`` (2,) [m], lower it until its bottom is :data:`PLACE_CLEARANCE`
    above the table, open, rise to ``carry_height`` (pick-place's set-down, its durations and hands)."""
    cup = np.append(cup_xy, 0.0)
    z = np.array([0.0, 0.0, 1.0])
    place = cup + (grasp_height + PLACE_CLEARANCE) * z
    return [
        Waypoint(cup + carry_height * z, 0.0, CLOSED_GAP, 2.4, 1.0),
        Waypoint(place, 0.0, CLOSED_GAP, 1.6, 0.1),
        Waypoint(place, 0.0, OPEN_GAP, 0.8, 0.0),
        Waypoint(cup + carry_height * z, 0.0, OPEN_GAP, 1.0, 0.15),
    ]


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


class Trial(NamedTuple):
    """A rollout of two cups with its score and the recorded log."""

    log: PlaybackLog
    score: CupsScore


def run_trial(model: mujoco.MjModel, placement: Placement, traj: JointTrajectory, q_start: np.ndarray,
              gripper_start: float = OPEN_GAP, on_sample: Callable[[mujoco.MjData], None] | None = None,
              on_step: Callable[[mujoco.MjData], None] | None = None,
              inner_half: float = TRASH_INNER_HALF) -> Trial:
    """Place the objects, let the balls settle, play ``traj`` through the servos, settle
    :data:`FINAL_SETTLE`, score: the same for the teacher and for reproduction (played in Python:
    grasp-empty's native rollout watches one cup)."""
    data = at_rest(model, q_start, gripper_start)
    prepare_scene(model, data, placement)
    monitor = CupsMonitor(model)

    def sample(d: mujoco.MjData) -> None:
        monitor.observe(d)
        if on_sample is not None:
            on_sample(d)

    def step(d: mujoco.MjData) -> None:
        monitor.contacts(model, d)
        if on_step is not None:
            on_step(d)

    log = play(model, data, traj, rate_hz=RATE_HZ, settle=FINAL_SETTLE, track_bodies=CUPS,
               on_sample=sample, on_step=step)
    return Trial(log, score(model, data, monitor, placement, diverged=log.diverged, inner_half=inner_half))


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
    objects = {name: np.append(getattr(placement, f"{name}_xy"), 0.0) for name in REGIONS}
    sc = trial.score
    # the failure as booleans (a demonstration's outcome holds numbers and booleans only)
    outcome = {"success": sc.success, "balls_in_trash": sum(c.balls_in_trash for c in sc.cups.values()),
               "balls_total": sum(c.balls_total for c in sc.cups.values()),
               **{f"{name}_lifted": sc.cups[name].lifted for name in CUPS},
               "collision": sc.failure == "collision", "dropped": sc.failure == "dropped",
               "missed_grasp": sc.failure == "missed grasp"}
    return record(log, kin, rng, perturbation.encoder_noise, objects, outcome, seed, realised)


def demonstrations(n: int, seed: int = 0, perturbation: Perturbation = Perturbation(),
                   placements: list[Placement] | None = None, progress: Callable[[int, int], None] | None = None,
                   workers: int | None = None, profile: str = "proficient") -> DemonstrationSet:
    """``n`` demonstrations, each at its own placement drawn from the regions (or given); ``profile``: the
    teacher (:mod:`lfd_sim.teach.profiles`; any but ``proficient`` keeps its failures out of the set and
    lists them in ``task_params["teacher"]``, as grasp-empty's). Recorded in ``workers`` processes."""
    demos, teacher, perturbation = record_set(n, seed, perturbation, placements, progress, workers, profile,
                                              demonstrate_one=demonstrate)
    params: dict[str, Any] = {
        "perturbation": perturbation.to_dict(), "model": SCENE,
        **{f"{name}_region": {"radius_m": list(r.radius), "azimuth_rad": list(r.azimuth)} for name, r in REGIONS.items()},
        "grasp_height_m": GRASP_HEIGHT, "carry_height_m": CARRY_HEIGHT, "pour_roll_rad": POUR_ROLL,
        "place_clearance_m": PLACE_CLEARANCE}
    if teacher:
        params["teacher"] = teacher
    return DemonstrationSet(task="two-cups", seed=seed, rate_hz=RATE_HZ, joint_names=ARM_JOINTS,
                            gripper_name=GRIPPER_JOINTS[0], task_params=params, demos=tuple(demos))
