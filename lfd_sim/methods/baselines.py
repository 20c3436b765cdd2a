"""Methods beyond the thesis's, in the same playback and scoring: replay and Gaussian mixture regression.

- :func:`nearest_demo_trial`: replay the recorded joint trajectory of the demonstration whose cup and
  bin lie closest to the new placement (the replay baseline).
- :func:`replay_trial` and :func:`replay_is_deterministic`: each raw demonstration replayed at its own
  placement, the ceiling of open-loop playback, and a check that it is bit-for-bit repeatable.
- :func:`learn_gmr`: Calinon's time-based GMR per frame, fused like Algorithm 3.2 (task-parameterised),
  built on the optional ``gmr`` package (``pip install lfd_sim[gmr]``).
"""

from __future__ import annotations

import numpy as np

import mujoco

from lfd_sim.core.errors import InputError
from lfd_sim.learn.align import align
from lfd_sim.learn.resample import resample
from lfd_sim.eval.pipeline import gripper_command
from lfd_sim.methods.gp_policy import JOINT_DIMS, Policy, demo_matrix
from lfd_sim.tasks.grasp_empty import GraspScore, Placement
from lfd_sim.teach.common import retime_to_speed_limit
from lfd_sim.data.demofile import Demonstration, DemonstrationSet
from lfd_sim.teach.grasp_empty import Trial, run_trial
from lfd_sim.sim.playback import JointTrajectory

# Gaussians per frame over (t, x). The task has 9 segments with sharp turns (descend, close, lift, roll);
# measured on 8 placements with time scaled like the outputs: 8 components 1/8, 16: 3/6, 24: 0/8 (the
# pour smeared), 32: 8/8. Fewer components than that average the grasp's height with its neighbours.
GMR_COMPONENTS = 32
GMR_REG = 1e-6  # R_diff of gmr's EM: stop when the responsibilities change less than this
GMR_VARIANCE_FLOOR = 1e-8  # [m^2, rad^2] added to the conditional variances: a GMM can be arbitrarily sure


def placement_of(demo: Demonstration) -> Placement:
    """Where the cup and bin stood (xy [m]) in a grasp-empty demonstration."""
    return Placement(np.asarray(demo.objects["cup"][:2]), np.asarray(demo.objects["trash"][:2]))


def placement_distance(a: Placement, b: Placement) -> float:
    """Distance [m] between two placements: the norm of the stacked cup and bin offsets (4,)."""
    return float(np.linalg.norm(np.concatenate([a.cup_xy - b.cup_xy, a.trash_xy - b.trash_xy])))


def nearest_demo(demos: DemonstrationSet, placement: Placement) -> int:
    """Index of the demonstration whose placement is closest (:func:`placement_distance`); ties to the first."""
    return int(np.argmin([placement_distance(placement_of(d), placement) for d in demos.demos]))


def demo_trajectory(demo: Demonstration) -> JointTrajectory:
    """The recorded encoder readings as a servo trajectory (gripper through :func:`gripper_command`)."""
    cmd = gripper_command(demo.gripper, float(np.max(demo.gripper)))
    return retime_to_speed_limit(JointTrajectory(np.asarray(demo.time), np.asarray(demo.joints), cmd))


def replay_demo(model: mujoco.MjModel, demo: Demonstration, placement: Placement) -> Trial:
    """Play ``demo``'s recorded trajectory, open loop, with the objects at ``placement``; score it."""
    traj = demo_trajectory(demo)
    return run_trial(model, placement, traj, traj.joints[0], gripper_start=float(traj.gripper[0]))


def nearest_demo_trial(model: mujoco.MjModel, demos: DemonstrationSet, placement: Placement) -> tuple[GraspScore, int]:
    """The replay baseline at a new placement: its score and the index of the demonstration replayed."""
    i = nearest_demo(demos, placement)
    return replay_demo(model, demos.demos[i], placement).score, i


def replay_trial(model: mujoco.MjModel, demos: DemonstrationSet, index: int) -> GraspScore:
    """The replay ceiling: demonstration ``index`` replayed at its own placement."""
    if not 0 <= index < len(demos.demos):
        raise InputError(f"demonstration index {index}: expected 0 <= index < {len(demos.demos)}")
    demo = demos.demos[index]
    return replay_demo(model, demo, placement_of(demo)).score


def replay_is_deterministic(model: mujoco.MjModel, demo: Demonstration, repeats: int = 2) -> bool:
    """True if replaying ``demo`` at its own placement ``repeats`` times gives bit-identical logs and scores.

    Compares every recorded array (joints, gripper, TCP pose, the cup's path) exactly, not within a
    tolerance: MuJoCo on one machine and thread is deterministic, and a difference means state leaks
    between trials (e.g. through the shared model).
    """
    runs = [replay_demo(model, demo, placement_of(demo)) for _ in range(repeats)]
    first = runs[0]
    fields = ("time", "joints", "gripper", "tcp_pos", "tcp_quat")
    for other in runs[1:]:
        if other.score != first.score or other.log.diverged != first.log.diverged:
            return False
        if not all(np.array_equal(getattr(first.log, f), getattr(other.log, f)) for f in fields):
            return False
        if not all(np.array_equal(first.log.bodies[k], other.log.bodies[k]) for k in first.log.bodies):
            return False
    return True


def _gmr_frame(t: np.ndarray, x: np.ndarray, T: int, n_components: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Time-based GMR (Calinon): fit a GMM on (t, x) and condition on each step t of T.

    t: (N,) time steps; x: (N, D). Returns the conditional mean (T, D) and the diagonal of the
    conditional covariance (T, D) (moment-matched mixture: gmr's ``condition(...).to_mvn()``).
    """
    from gmr import GMM  # optional extra: imported only when asked for

    scale = float(np.std(t)) or 1.0  # time on the scale of the standardised outputs, for EM and k-means++
    gmm = GMM(n_components=n_components, random_state=seed)
    gmm.from_samples(np.column_stack([t / scale, x]), R_diff=GMR_REG, init_params="kmeans++")
    mean = np.empty((T, x.shape[1]))
    var = np.empty((T, x.shape[1]))
    for step in range(T):
        mvn = gmm.condition([0], np.array([step / scale])).to_mvn()
        mean[step], var[step] = mvn.mean, np.diag(mvn.covariance) + GMR_VARIANCE_FLOOR
    return mean, var


def learn_gmr(demos: DemonstrationSet, T: int = 100, n_components: int = GMR_COMPONENTS, use_dtw: bool = True,
              seed: int = 0) -> Policy:
    """Task-parameterised GMR as a :class:`Policy`: one GMM over (t, x) per frame, fused by Algorithm 3.2.

    Frames: joint space (theta1..5 and the gripper), the TCP relative to the cup and relative to the
    bin, as in :func:`lfd_sim.methods.gp_policy.learn` (same resampling and DTW). Each frame's GMM is fitted on
    (time step, coordinates) and conditioned on every step; the policy keeps the diagonal of the
    conditional covariance, so the fusion of :func:`lfd_sim.methods.reproduce.reproduce` weights the frames by
    GMR's variances where the thesis uses the GP's. Differs from Calinon's TP-GMM in that the
    off-diagonal covariance terms are dropped (``Policy`` stores per-axis variances).
    """
    n = len(demos.demos)
    if n < 2:
        raise InputError(f"{n} demonstration(s): GMR needs at least 2")
    frames = tuple(sorted(demos.demos[0].objects))
    mats = demo_matrix(demos, frames)
    times = [d.time for d in demos.demos]
    if use_dtw:
        aligned = align(mats, T=T, by=list(range(5)), times=times).aligned  # (n, T, D)
    else:
        aligned = np.stack([resample(m, T, time=tt).values for m, tt in zip(mats, times)])  # (n, T, D)
    t = np.tile(np.arange(T, dtype=float), n)  # (n T,)
    Y = aligned.reshape(n * T, -1)  # (n T, 6 + 3M)
    mu, sd = Y.mean(axis=0), Y.std(axis=0)
    sd = np.where(sd > 1e-12, sd, 1.0)
    Z = (Y - mu) / sd  # standardised, so that EM sees comparable scales in every frame
    blocks = [slice(0, JOINT_DIMS)] + [slice(JOINT_DIMS + 3 * m, JOINT_DIMS + 3 * m + 3) for m in range(len(frames))]
    means, variances = [], []
    for k, block in enumerate(blocks):
        m, v = _gmr_frame(t, Z[:, block], T, n_components, seed + k)
        means.append(m * sd[block] + mu[block])
        variances.append(v * sd[block] ** 2)
    M = len(frames)
    rel_mean = np.stack(means[1:]) if M else np.zeros((0, T, 3))  # (M, T, 3)
    rel_var = np.stack(variances[1:]) if M else np.zeros((0, T, 3))
    info = {"T": T, "dtw": use_dtw, "method": "gmr", "n_components": n_components, "n_demos": n, "seed": seed,
            "demo_seed": demos.seed}
    return Policy(demos.task, float(np.mean([d.duration for d in demos.demos])), means[0], variances[0],
                  frames, rel_mean, rel_var, info)
