"""Methods beyond the thesis's, under the same contract, playback and scoring: replay and GMR.

- :func:`learn_nearest_demo`: replay the recorded joint trajectory of the demonstration whose objects
  lie closest to the new ones (the replay baseline; at the demonstrations' own placements, the
  ceiling of open-loop playback).
- :func:`learn_gmr` / :func:`learn_gmr_policy`: Calinon's time-based GMR per frame, fused like
  Algorithm 3.2 (task-parameterised), built on the optional ``gmr`` package (``pip install lfd_sim[gmr]``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from lfd_sim.core.errors import InputError
from lfd_sim.data.demofile import Demonstration, DemonstrationSet
from lfd_sim.learn.align import align
from lfd_sim.learn.resample import resample
from lfd_sim.methods.gp_policy import JOINT_DIMS, Policy, demo_matrix
from lfd_sim.sim.plan import Plan
from lfd_sim.methods.thesis import GPPlanner


def object_distance(a: dict[str, np.ndarray], b: dict[str, np.ndarray]) -> float:
    """Distance [m] between two placements of the same objects: the norm of the stacked horizontal
    offsets of every object (in name order); 0 for no objects."""
    names = sorted(a)
    if sorted(b) != names:
        raise InputError(f"objects {names} and {sorted(b)}: expected the same object names")
    if not names:
        return 0.0
    return float(np.linalg.norm(np.concatenate([np.asarray(a[k])[:2] - np.asarray(b[k])[:2] for k in names])))


def nearest_demo(demos: DemonstrationSet, objects: dict[str, np.ndarray]) -> int:
    """Index of the demonstration whose objects lie closest (:func:`object_distance`); ties to the first."""
    return int(np.argmin([object_distance(objects, d.objects) for d in demos.demos]))


class NearestDemo:
    """The replay baseline's policy: the closest demonstration's recorded encoder readings, as they were."""

    def __init__(self, demos: DemonstrationSet) -> None:
        self.demos = demos

    def __call__(self, objects: dict[str, np.ndarray]) -> Plan:
        i = nearest_demo(self.demos, objects)
        d: Demonstration = self.demos.demos[i]
        return Plan(np.asarray(d.time), np.asarray(d.joints), np.asarray(d.gripper), info={"replayed_demo": i})


def learn_nearest_demo(demos: DemonstrationSet) -> NearestDemo:
    """Nothing to learn: remember the demonstrations."""
    if not demos.demos:
        raise InputError("no demonstrations to replay")
    return NearestDemo(demos)


# Gaussians per frame over (t, x). The task has 9 segments with sharp turns (descend, close, lift, roll);
# measured on 8 placements with time scaled like the outputs: 8 components 1/8, 16: 3/6, 24: 0/8 (the
# pour smeared), 32: 8/8. Fewer components than that average the grasp's height with its neighbours.
GMR_COMPONENTS = 32
GMR_REG = 1e-6  # R_diff of gmr's EM: stop when the responsibilities change less than this
GMR_VARIANCE_FLOOR = 1e-8  # [m^2, rad^2] added to the conditional variances: a GMM can be arbitrarily sure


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


def learn_gmr_policy(demos: DemonstrationSet, seed: int = 0) -> Any:
    """GMR under the contract: :func:`learn_gmr`'s policy, reproduced by Algorithm 3.2 like the thesis's GPs."""

    return GPPlanner(learn_gmr(demos, seed=seed), "joint+task")
