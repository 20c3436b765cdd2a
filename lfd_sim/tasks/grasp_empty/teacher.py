"""Scripted kinesthetic teacher for grasp-and-empty (thesis section 4.3).

From a start posture the teacher approaches the cup from above with the gripper horizontal,
descends around it, closes the fingers (the cup is then held by friction alone), lifts it,
carries it over the bin, rolls joint 5 to pour the balls out, rolls back and returns.
The plan is Cartesian (min-jerk segments between waypoints computed from the object positions)
and turned into joint angles by Jacobian IK; the simulated arm executes it through its servos.
"""

from __future__ import annotations

from typing import Any, Callable, NamedTuple

import mujoco
import numpy as np

from lfd_sim.core.errors import InputError, KinematicsError
from lfd_sim.sim.ik import side_grasp_rotation, solve_ik
from lfd_sim.sim.kinematics import Kinematics
from lfd_sim.sim.model import ARM_JOINTS, GRIPPER_JOINTS, home_qpos, load_model, model_path
from lfd_sim.sim.native import play_native
from lfd_sim.sim.playback import JointTrajectory, PlaybackLog, at_rest, play
from lfd_sim.tasks.grasp_empty.scene import (CUP_REGION, TRASH_INNER_HALF, TRASH_REGION, Placement, check_placement,
                                       place_objects, sample_placement)
from lfd_sim.tasks.grasp_empty.score import PROBES, GraspMonitor, GraspScore, native_ready, score
from lfd_sim.teach.common import RATE_HZ, CartesianPlan, demo_seeds, plan_to_joints, record, retime_to_speed_limit
from lfd_sim.core.parallel import call, parallel_map
from lfd_sim.data.demofile import Demonstration, DemonstrationSet
from lfd_sim.teach.hand import Perturbation, min_jerk, smooth_noise, time_warp
from lfd_sim.teach.profiles import Profile, operator_bias, operators, strategy

GRASP_HEIGHT = 0.05  # [m] tcp above the table when closing on the cup (cup is 9 cm tall)
ABOVE_HEIGHT = 0.12  # [m] tcp above the cup before descending (finger edges 1.8 cm above the rim)
CARRY_HEIGHT = 0.16  # [m] tcp while carrying and pouring (cup bottom 11 cm up, bin walls 7 cm)
OPEN_GAP = 0.045  # [m] per finger: 9 cm between the pads around a 6.6 cm cup
CLOSED_GAP = 0.0  # [m] commanded when gripping: the force cap sets the grip
POUR_ROLL = -2.3  # [rad] roll of joint 5 to pour (about 132 degrees)
SETTLE = 0.5  # [s] the balls settle in the cup before the demonstration starts
FINAL_SETTLE = 1.5  # [s] after the motion, before the balls are counted
START_RADIUS, START_HEIGHT = 0.53, 0.25  # [m] nominal start of the tcp
CARRY_CLEARANCE = 0.11  # [m] an operator carries the tcp at least this far above the grasp (cup bottom 4 cm over the walls, as the script)
MAX_ROUNDS = 4  # tries per demonstration slot of a profiled teacher


class Waypoint(NamedTuple):
    position: np.ndarray  # (3,) [m]
    roll: float  # [rad] about the approach axis
    gripper: float  # [m]
    duration: float  # [s] to get here from the previous waypoint
    hand: float  # scale of the hand deviation while getting here (0: careful, 1: free motion)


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
    return [
        Waypoint(start, 0.0, OPEN_GAP, 0.0, 0.0),
        Waypoint(above, 0.0, OPEN_GAP, 2.2, 1.0),
        Waypoint(cup + grasp_height * z, 0.0, OPEN_GAP, 1.4, 0.1),
        Waypoint(cup + grasp_height * z, 0.0, CLOSED_GAP, 0.8, 0.0),
        Waypoint(cup + carry_height * z, 0.0, CLOSED_GAP, 1.3, 0.15),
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


def operator_pace(base: list[Waypoint], profile: Profile, rng: np.random.Generator) -> list[Waypoint]:
    """An operator's way through the script's waypoints ``base``: each segment's speed varied, a hand
    deviation never below ``profile.careful_hand``, and pauses (any task's teacher with profiles)."""
    wps = [base[0]]
    for w in base[1:]:
        speed = 1.0 + float(rng.uniform(-profile.segment_speed, profile.segment_speed))
        wps.append(w._replace(duration=w.duration * speed, hand=max(w.hand, profile.careful_hand)))
        if w is not base[-1] and rng.uniform() < profile.pause_prob:  # the hand stops, then goes on
            wps.append(w._replace(duration=max(0.05, float(rng.uniform(0.0, profile.pause_s))),
                                  hand=max(profile.careful_hand, 0.05)))
    return wps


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


def follow(wps: list[Waypoint], perturbation: Perturbation, rng: np.random.Generator,
           strategy_drawn: dict[str, float] | None = None) -> tuple[CartesianPlan, dict]:
    """The hand's way along the waypoints ``wps``: min-jerk segments in cylindrical coordinates about the
    base axis, with the timing and hand imperfections of ``perturbation`` drawn from ``rng``; the gripper
    horizontal and radial, rolled by each waypoint's roll. Returns the plan and the realised values
    (``strategy_drawn`` added)."""
    delay = float(rng.uniform(0.0, perturbation.max_delay))
    scale = float(rng.uniform(1 - perturbation.duration_jitter, 1 + perturbation.duration_jitter))
    seg = np.array([w.duration for w in wps[1:]]) * scale * rng.uniform(0.9, 1.1, size=len(wps) - 1)
    bounds = np.concatenate([[0.0], np.cumsum(seg)])  # (n_wp,) nominal arrival times
    duration = float(bounds[-1])
    warp = time_warp(rng, perturbation.warp_amplitude)
    t = np.arange(0.0, delay + duration + 0.5 / RATE_HZ, 1.0 / RATE_HZ)
    s = warp(np.clip((t - delay) / duration, 0.0, 1.0)) * duration  # warped schedule time
    k = np.clip(np.searchsorted(bounds, s, side="right") - 1, 0, len(seg) - 1)  # segment of each sample
    blend = min_jerk((s - bounds[k]) / seg[k])[:, None]
    pos_a = np.array([w.position for w in wps])
    roll_a = np.array([w.roll for w in wps])
    grip_a = np.array([w.gripper for w in wps])
    hand_a = np.array([w.hand for w in wps])
    # interpolate in cylindrical coordinates about the base axis: a straight chord from the cup to the
    # bin would pass inside the arm's reach, an arc keeps the radius
    cyl = np.column_stack([np.hypot(pos_a[:, 0], pos_a[:, 1]), np.arctan2(pos_a[:, 1], pos_a[:, 0]), pos_a[:, 2]])
    c = cyl[k] + blend * (cyl[k + 1] - cyl[k])
    pos = np.column_stack([c[:, 0] * np.cos(c[:, 1]), c[:, 0] * np.sin(c[:, 1]), c[:, 2]])
    roll = roll_a[k] + blend[:, 0] * (roll_a[k + 1] - roll_a[k])
    grip = grip_a[k] + blend[:, 0] * (grip_a[k + 1] - grip_a[k])
    # hand deviation, scaled per segment; the scale is smoothed so that it never jumps
    env = hand_a[k + 1].astype(float)
    kernel = np.hanning(61)
    env = np.convolve(np.pad(env, 30, mode="edge"), kernel / kernel.sum(), mode="valid")
    env *= min_jerk((t - delay) / 0.5)
    hand = env[:, None] * smooth_noise(rng, t, 3, perturbation.hand_rms, perturbation.hand_max_freq)
    pos = pos + hand
    rot = np.empty((t.size, 3, 3))
    for i, (p, r) in enumerate(zip(pos, roll)):
        c, sn = np.cos(r), np.sin(r)
        rot[i] = side_grasp_rotation(float(np.arctan2(p[1], p[0]))) @ np.array([[c, -sn, 0], [sn, c, 0], [0, 0, 1]])
    realised = {"delay_s": delay, "duration_s": duration,
                "hand_rms_m": float(np.sqrt(np.mean(np.sum(hand**2, axis=1)))),
                "max_warp_shift": float(np.abs(warp(np.linspace(0, 1, 201)) - np.linspace(0, 1, 201)).max())}
    realised.update({k: float(v) for k, v in (strategy_drawn or {}).items()})
    return CartesianPlan(t, pos, rot, grip), realised


def start_posture(kin: Kinematics, rng: np.random.Generator | None) -> tuple[np.ndarray, np.ndarray]:
    """A start posture (5,) and its tcp (3,): near the ready pose, varied when ``rng`` is given."""
    r, a, h = START_RADIUS, 0.0, START_HEIGHT
    if rng is not None:
        r += rng.uniform(-0.025, 0.025)
        a += rng.uniform(-np.deg2rad(8), np.deg2rad(8))
        h += rng.uniform(-0.03, 0.03)
    p = np.array([r * np.cos(a), r * np.sin(a), h])
    res = solve_ik(kin, p, home_qpos(kin.model), side_grasp_rotation(a))
    if not res.converged:
        raise KinematicsError(f"start posture {p.round(3).tolist()} unreachable")  # a teacher bug
    return res.q, p


class Trial(NamedTuple):
    """A rollout of the grasp task with its score and the recorded log."""

    log: PlaybackLog
    score: GraspScore


def prepare_scene(model: mujoco.MjModel, data: mujoco.MjData, placement: Placement) -> None:
    """Place the objects at ``placement``, let the balls settle for :data:`SETTLE` s, restart the clock at 0.

    The arm is where ``data`` holds it (:func:`~lfd_sim.sim.playback.at_rest`). Every trial, demonstration
    and environment episode of grasp-empty starts from here.
    """
    place_objects(model, data, placement)
    for _ in range(int(round(SETTLE / model.opt.timestep))):
        mujoco.mj_step(model, data)
    data.time = 0.0


def run_trial(model: mujoco.MjModel, placement: Placement, traj: JointTrajectory, q_start: np.ndarray,
              gripper_start: float = OPEN_GAP, on_sample: Callable[[mujoco.MjData], None] | None = None,
              on_step: Callable[[mujoco.MjData], None] | None = None, inner_half: float = TRASH_INNER_HALF,
              native: bool = True) -> Trial:
    """Place the objects, let the balls settle, play ``traj`` through the servos, settle, score.

    Used alike by the teacher and by reproduction: the same physics and the same scoring. Without hooks
    the rollout is native (:func:`~lfd_sim.sim.native.play_native`, watched by
    :meth:`GraspMonitor.replay`): the same trial bit for bit, with no Python at every step. With hooks,
    with ``native=False`` or where MuJoCo warned (a divergence), it is played in Python.
    """
    data = at_rest(model, q_start, gripper_start)
    prepare_scene(model, data, placement)
    if native and on_sample is None and on_step is None and native_ready(model):
        run = play_native(model, data, traj, model_path("cup_trash"), PROBES, rate_hz=RATE_HZ,
                          settle=FINAL_SETTLE, track_bodies=("cup",))
        if run is not None:
            monitor = GraspMonitor(model)
            monitor.replay(run)
            return Trial(run.log, score(model, data, monitor, placement, inner_half=inner_half))
        data = at_rest(model, q_start, gripper_start)  # play() names what went wrong
        prepare_scene(model, data, placement)
    monitor = GraspMonitor(model)

    def sample(d: mujoco.MjData) -> None:
        monitor(d)
        if on_sample is not None:
            on_sample(d)

    def step(d: mujoco.MjData) -> None:
        monitor.contacts(model, d)
        if on_step is not None:
            on_step(d)

    log = play(model, data, traj, rate_hz=RATE_HZ, settle=FINAL_SETTLE, track_bodies=("cup",),
               on_sample=sample, on_step=step)
    return Trial(log, score(model, data, monitor, placement, diverged=log.diverged, inner_half=inner_half))


def demonstrate(seed: int, placement: Placement | None = None, perturbation: Perturbation = Perturbation(),
                model: mujoco.MjModel | None = None, profile: Profile | None = None,
                bias: dict[str, float] | None = None) -> Demonstration:
    """One demonstration at ``placement`` (drawn from the regions with the demo's seed if None);
    ``profile`` and ``bias``: the operator (None: today's teacher, whose ``perturbation`` applies)."""
    rng = np.random.default_rng(seed)
    model = model if model is not None else load_model("cup_trash")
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
    objects = {"cup": np.append(placement.cup_xy, 0.0), "trash": np.append(placement.trash_xy, 0.0)}
    sc = trial.score
    outcome = {"lifted": sc.lifted, "balls_in_trash": sc.balls_in_trash, "balls_total": sc.balls_total,
               "success": sc.success}
    if profile is not None:  # why an operator's demonstration failed (today's outcome keeps its four keys)
        outcome.update(collision=sc.failure == "collision", dropped=sc.failure == "dropped",
                       max_bin_force_n=sc.max_bin_force_n, max_table_force_n=sc.max_table_force_n)
    return record(log, kin, rng, perturbation.encoder_noise, objects, outcome, seed, realised)


def _try_demonstrate(demonstrate: Callable[..., Demonstration], seed: int, placement: Any,
                     **operator: Any) -> Demonstration | dict:
    """``demonstrate(seed, placement, **operator)``, or what stopped it: an operator's motion the arm cannot
    follow (unreachable)."""
    try:
        return demonstrate(seed, placement, **operator)
    except KinematicsError as exc:
        return {"seed": int(seed), "unreachable": str(exc)}


def profiled(n: int, seed: int, profile: str, placements: list[Any] | None,
             progress: Callable[[int, int], None] | None, workers: int | None,
             demonstrate_one: Callable[..., Demonstration] | None = None) -> tuple[list[Demonstration], dict]:
    """``n`` successful demonstrations by the operators of ``profile``, in rounds: slot i is tried with
    seed i, i + n, i + 2n, ... (at most :data:`MAX_ROUNDS`) until it succeeds; a failed demonstration is
    kept out of the set, as a lab would, and listed. Slot i's operator is operator i mod k.
    ``demonstrate_one(seed, placement, profile=, bias=)``: a task's one demonstration (default this task's,
    :func:`demonstrate`; a module-level function, which the worker processes import)."""
    demonstrate_one = demonstrate if demonstrate_one is None else demonstrate_one
    ops = operators(profile)
    biases = [operator_bias(op, seed, k) for k, op in enumerate(ops)]
    seeds = demo_seeds(seed, n * MAX_ROUNDS)
    kept: dict[int, Demonstration] = {}
    discarded: list[dict] = []
    for r in range(MAX_ROUNDS):
        todo = [i for i in range(n) if i not in kept]
        if not todo:
            break
        jobs = [(_try_demonstrate, (demonstrate_one, seeds[i + r * n], placements[i] if placements else None),
                 {"profile": ops[i % len(ops)], "bias": biases[i % len(ops)]}) for i in todo]
        for i, demo in zip(todo, parallel_map(call, jobs, workers, progress if r == 0 else None)):
            if isinstance(demo, dict):
                discarded.append({"slot": i, "operator": ops[i % len(ops)].name, **demo})
            elif demo.outcome.get("success"):
                kept[i] = demo
            else:
                discarded.append({"slot": i, "seed": int(demo.seed), "operator": ops[i % len(ops)].name,
                                  "outcome": dict(demo.outcome)})
    if len(kept) < n:
        raise InputError(f"teacher profile {profile!r}: only {len(kept)} of {n} demonstrations succeeded in "
                         f"{MAX_ROUNDS} tries each (seed {seed})")
    attempts = n + len(discarded)
    meta = {"profile": profile, "operators": [op.to_dict() for op in ops], "operator_bias": biases,
            "operator_of_demo": [ops[i % len(ops)].name for i in range(n)],
            "discarded": discarded, "attempts": attempts, "teacher_success_rate": n / attempts}
    return [kept[i] for i in range(n)], meta


def record_set(n: int, seed: int, perturbation: Perturbation, placements: list[Any] | None,
               progress: Callable[[int, int], None] | None, workers: int | None, profile: str,
               demonstrate_one: Callable[..., Demonstration] | None = None
               ) -> tuple[list[Demonstration], dict, Perturbation]:
    """A task's ``n`` demonstrations: by the scripted teacher (``profile`` proficient: demonstration i from
    seed i of :func:`~lfd_sim.teach.common.demo_seeds`, with ``perturbation``) or by the profile's
    operators (:func:`profiled`); ``demonstrate_one(seed, placement, perturbation)``: the task's one
    demonstration (default this task's, :func:`demonstrate`). Returns the demonstrations, the teacher's
    metadata ({} for the scripted one) and the perturbation to record."""
    demonstrate_one = demonstrate if demonstrate_one is None else demonstrate_one
    if n < 1:
        raise InputError(f"number of demonstrations: expected >= 1, got {n}")
    if placements is not None and len(placements) != n:
        raise InputError(f"placements: expected {n}, got {len(placements)}")
    if profile == "proficient":
        jobs = [(demonstrate_one, (s, placements[i] if placements else None, perturbation), {})
                for i, s in enumerate(demo_seeds(seed, n))]
        return parallel_map(call, jobs, workers, progress), {}, perturbation
    demos, teacher = profiled(n, seed, profile, placements, progress, workers, demonstrate_one=demonstrate_one)
    return demos, teacher, operators(profile)[-1].perturbation


def motion_only(log: PlaybackLog, traj: JointTrajectory) -> PlaybackLog:
    """``log`` cut where ``traj``'s motion ends: a demonstration ends with the motion, not the settling."""
    n = int(round(traj.duration * RATE_HZ)) + 1
    return PlaybackLog(log.time[:n], log.joints[:n], log.gripper[:n], log.tcp_pos[:n], log.tcp_quat[:n],
                       {k: v[:n] for k, v in log.bodies.items()}, log.diverged)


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
    demos, teacher, perturbation = record_set(n, seed, perturbation, placements, progress, workers, profile)
    params = {"perturbation": perturbation.to_dict(), "model": "cup_trash",
              "cup_region": {"radius_m": list(CUP_REGION.radius), "azimuth_rad": list(CUP_REGION.azimuth)},
              "trash_region": {"radius_m": list(TRASH_REGION.radius), "azimuth_rad": list(TRASH_REGION.azimuth)},
              "grasp_height_m": GRASP_HEIGHT, "carry_height_m": CARRY_HEIGHT, "pour_roll_rad": POUR_ROLL}
    if teacher:
        params["teacher"] = teacher
    return DemonstrationSet(task="grasp-empty", seed=seed, rate_hz=RATE_HZ, joint_names=ARM_JOINTS,
                            gripper_name=GRIPPER_JOINTS[0], task_params=params, demos=tuple(demos))
