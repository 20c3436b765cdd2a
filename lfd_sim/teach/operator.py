"""The table-top operator: what every teacher of a table-top task shares (grasp-and-empty, pick-and-place,
peg-in-hole, two-cups).

A task's teacher gives its waypoints and its trial (:class:`TableTeacher`); from here come the start posture,
the hand's way along the waypoints (:func:`follow`, with the imperfections of :mod:`lfd_sim.teach.hand`), an
operator's pace (:func:`operator_pace`), one demonstration (:func:`demonstrate`: plan -> IK -> the task's
trial -> recording) and a set of them by the scripted teacher or by a profile's operators (:func:`record_set`).
"""

from __future__ import annotations

from typing import Any, Callable, NamedTuple

import mujoco
import numpy as np

from lfd_sim.core.errors import InputError, KinematicsError
from lfd_sim.core.parallel import call, parallel_map
from lfd_sim.data.demofile import Demonstration, DemonstrationSet
from lfd_sim.sim.ik import side_grasp_rotation, solve_ik
from lfd_sim.sim.kinematics import Kinematics
from lfd_sim.sim.model import ARM_JOINTS, GRIPPER_JOINTS, home_qpos, load_model
from lfd_sim.sim.playback import RATE_HZ, JointTrajectory, PlaybackLog
from lfd_sim.teach.common import (
    CartesianPlan,
    demo_seeds,
    plan_to_joints,
    record,
    retime_to_speed_limit,
)
from lfd_sim.teach.hand import Perturbation, min_jerk, smooth_noise, time_warp
from lfd_sim.teach.profiles import Profile, operator_bias, operators, strategy

OPEN_GAP = 0.045  # [m] per finger: 9 cm between the pads around a 6.6 cm cup
CLOSED_GAP = 0.0  # [m] commanded when gripping: the force cap sets the grip
START_RADIUS, START_HEIGHT = 0.53, 0.25  # [m] nominal start of the tcp
MAX_ROUNDS = 4  # tries per demonstration slot of a profiled teacher


class Waypoint(NamedTuple):
    position: np.ndarray  # (3,) [m]
    roll: float  # [rad] about the approach axis
    gripper: float  # [m]
    duration: float  # [s] to get here from the previous waypoint
    hand: float  # scale of the hand deviation while getting here (0: careful, 1: free motion)


def pick_up(start: np.ndarray, grasped: np.ndarray, above: np.ndarray, grasp_height: float,
            carry_height: float) -> list[Waypoint]:
    """Every table-top teacher's first waypoints: from ``start`` to ``above`` the object, down around
    the object at ``grasped`` (3,) [m] to ``grasp_height``, the fingers closed, lifted to ``carry_height``."""
    z = np.array([0.0, 0.0, 1.0])
    return [
        Waypoint(start, 0.0, OPEN_GAP, 0.0, 0.0),
        Waypoint(above, 0.0, OPEN_GAP, 2.2, 1.0),
        Waypoint(grasped + grasp_height * z, 0.0, OPEN_GAP, 1.4, 0.1),
        Waypoint(grasped + grasp_height * z, 0.0, CLOSED_GAP, 0.8, 0.0),
        Waypoint(grasped + carry_height * z, 0.0, CLOSED_GAP, 1.3, 0.15),
    ]


def set_down(over: np.ndarray, lowered: np.ndarray, leave: np.ndarray, lower_s: float = 1.6, leave_s: float = 1.0,
             leave_hand: float = 0.15) -> list[Waypoint]:
    """A carried object set down: carried ``over`` its place, lowered to ``lowered`` in ``lower_s``, let
    go, the hand away to ``leave`` in ``leave_s`` (pick-and-place's and two-cups' set-down)."""
    return [
        Waypoint(over, 0.0, CLOSED_GAP, 2.4, 1.0),
        Waypoint(lowered, 0.0, CLOSED_GAP, lower_s, 0.1),
        Waypoint(lowered, 0.0, OPEN_GAP, 0.8, 0.0),
        Waypoint(leave, 0.0, OPEN_GAP, leave_s, leave_hand),
    ]


def carried_plan(start: np.ndarray, placement: Any, grasped_xy: np.ndarray, perturbation: Perturbation,
                 rng: np.random.Generator, profile: Profile | None, bias: dict[str, float] | None,
                 waypoints: Callable[..., list[Waypoint]], carry_of: Callable[[float, float], float],
                 grasp_height: float, carry_height: float) -> tuple[CartesianPlan, dict]:
    """The plan of a teacher who picks an object up at ``grasped_xy`` and sets it down elsewhere (pick and
    place, peg in hole): the script's ``waypoints(start, placement)``, or an operator's (``profile``): its
    strategy offsets the grasp and carry heights (``carry_of(grasp, carry)`` keeps the carry clear of
    what it passes) and the approach (across the radius); the pour roll's offset is drawn and unused."""
    if profile is None:
        return follow(waypoints(start, placement), perturbation, rng)
    st = strategy(profile, bias or {}, rng)
    grasp = grasp_height + st["grasp_m"]
    carry = carry_of(grasp, carry_height + st["carry_m"])
    across = np.array([-grasped_xy[1], grasped_xy[0], 0.0]) / np.linalg.norm(grasped_xy)
    base = waypoints(start, placement, grasp, carry, st["approach_m"] * across)
    wps = operator_pace(base, profile, rng)
    st.update(grasp_height_m=grasp, carry_height_m=carry, pauses=len(wps) - len(base))
    st.pop("roll_rad")
    return follow(wps, profile.perturbation, rng, st)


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
             demonstrate_one: Callable[..., Demonstration]) -> tuple[list[Demonstration], dict]:
    """``n`` successful demonstrations by the operators of ``profile``, in rounds: slot i is tried with
    seed i, i + n, i + 2n, ... (at most :data:`MAX_ROUNDS`) until it succeeds; a failed demonstration is
    kept out of the set, as a lab would, and listed. Slot i's operator is operator i mod k.
    ``demonstrate_one(seed, placement, profile=, bias=)``: the task's one demonstration (a module-level
    function, which the worker processes import)."""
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
               demonstrate_one: Callable[..., Demonstration]) -> tuple[list[Demonstration], dict, Perturbation]:
    """A task's ``n`` demonstrations: by the scripted teacher (``profile`` proficient: demonstration i from
    seed i of :func:`~lfd_sim.teach.common.demo_seeds`, with ``perturbation``) or by the profile's
    operators (:func:`profiled`); ``demonstrate_one(seed, placement, perturbation)``: the task's one
    demonstration (a module-level function). Returns the demonstrations, the teacher's metadata ({} for
    the scripted one) and the perturbation to record."""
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


class TableTeacher(NamedTuple):
    """What one table-top task's teacher is made of; :func:`demonstrate` does the rest of a demonstration."""

    scene: str  # the MJCF scene the teacher records in (:func:`~lfd_sim.sim.model.load_model`)
    sample_placement: Callable[[np.random.Generator], Any]  # the objects' placement, drawn from the regions
    check_placement: Callable[[Any], None]  # raises InputError for a placement outside the regions
    plan: Callable[..., tuple[CartesianPlan, dict]]  # (start tcp, placement, perturbation, rng, profile, bias)
    run_trial: Callable[..., Any]  # (model, placement, trajectory, start posture) -> a Trial (log, score)
    objects: Callable[[Any], dict[str, np.ndarray]]  # the placement as the demonstration's object frames
    outcome: Callable[[Any, Profile | None], dict[str, Any]]  # the trial's score as the demonstration's outcome


def demonstrate(teacher: TableTeacher, seed: int, placement: Any = None, perturbation: Perturbation = Perturbation(),
                model: mujoco.MjModel | None = None, profile: Profile | None = None,
                bias: dict[str, float] | None = None) -> Demonstration:
    """One demonstration of ``teacher``'s task at ``placement`` (drawn from the regions with the demo's seed
    if None); ``profile`` and ``bias``: the operator (None: the scripted teacher, whose ``perturbation``
    applies). The start posture, the plan, the trial and the encoders' noise are drawn from the one
    generator of ``seed``, in that order."""
    rng = np.random.default_rng(seed)
    model = model if model is not None else load_model(teacher.scene)
    if placement is None:
        placement = teacher.sample_placement(rng)
    teacher.check_placement(placement)
    kin = Kinematics(model)
    q0, p0 = start_posture(kin, rng)
    if profile is not None:
        perturbation = profile.perturbation
    cart, realised = teacher.plan(p0, placement, perturbation, rng, profile, bias)
    traj = retime_to_speed_limit(plan_to_joints(kin, cart, q0))
    trial = teacher.run_trial(model, placement, traj, q0)
    log = motion_only(trial.log, traj)  # the demonstration ends with the motion, not the settling
    return record(log, kin, rng, perturbation.encoder_noise, teacher.objects(placement),
                  teacher.outcome(trial.score, profile), seed, realised)


def demonstration_set(task: str, scene: str, demonstrate_one: Callable[..., Demonstration], params: dict[str, Any],
                      n: int, seed: int, perturbation: Perturbation, placements: list[Any] | None,
                      progress: Callable[[int, int], None] | None, workers: int | None,
                      profile: str) -> DemonstrationSet:
    """A table-top task's demonstrations file: :func:`record_set`'s ``n`` demonstrations, with the
    perturbation recorded, the scene, the task's ``params`` (its regions and heights) and, for a
    profile's operators, what they kept and discarded (``task_params["teacher"]``)."""
    demos, teacher, perturbation = record_set(n, seed, perturbation, placements, progress, workers, profile,
                                              demonstrate_one=demonstrate_one)
    task_params: dict[str, Any] = {"perturbation": perturbation.to_dict(), "model": scene, **params}
    if teacher:
        task_params["teacher"] = teacher
    return DemonstrationSet(task=task, seed=seed, rate_hz=RATE_HZ, joint_names=ARM_JOINTS,
                            gripper_name=GRIPPER_JOINTS[0], task_params=task_params, demos=tuple(demos))
