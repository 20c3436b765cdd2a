"""A method that is not the thesis's, written against lfd_sim's public contract only: frame switching.

No Gaussian processes and no product of Gaussians. The demonstrations are aligned in time by DTW
(``lfd_sim.align``, on the joint angles) and averaged; at every step the hand follows the one object
whose frame the demonstrations agree in best there (the smallest spread of the TCP relative to that
object: a hard switch where the thesis fuses all frames by their variances), and a damped
least-squares IK on the task's kinematics turns that target into joint angles, pulled in its null
space towards the mean joint angles (which also carry the wrist's roll and the gripper). Without
objects (the figure eight) the plan is the aligned mean of the joint angles.

Evaluated by the harness like any built-in method::

    python experiments/evaluate.py --task grasp-empty --methods full examples.frame_switching:learn
    python experiments/evaluate.py --task figure-eight --methods full examples.frame_switching:learn
"""

from __future__ import annotations

import numpy as np

import lfd_sim

T = 100  # steps of the plan
DAMPING = 1e-3  # [m] of the damped least squares (a bounded step near singular postures)
ITERATIONS = 30  # IK iterations per step (warm-started from the previous step)
NULL_GAIN = 0.5  # pull towards the mean joint angles in the null space of the position task


def _aligned(demos: lfd_sim.DemonstrationSet, objects: tuple[str, ...]) -> tuple[np.ndarray, float]:
    """(n, T, 6 + 3M): joints, gripper and the TCP relative to each object, DTW-aligned; the mean duration [s]."""
    mats = [np.hstack([d.joints, d.gripper[:, None]] + [d.tcp_pos - d.objects[k] for k in objects])
            for d in demos.demos]
    res = lfd_sim.align(mats, T=T, by=list(range(5)), times=[d.time for d in demos.demos])
    return res.aligned, float(np.mean([d.time[-1] - d.time[0] for d in demos.demos]))


def learn(demos: lfd_sim.DemonstrationSet):
    """The policy: objects (name -> (3,) [m]) -> lfd_sim.Plan."""
    objects = tuple(sorted(demos.demos[0].objects))
    aligned, duration = _aligned(demos, objects)  # (n, T, D)
    mean = aligned.mean(axis=0)  # (T, D)
    joints, gripper = mean[:, :5], mean[:, 5]
    rel = mean[:, 6:].reshape(T, len(objects), 3)  # (T, M, 3) mean TCP relative to each object
    spread = aligned[:, :, 6:].reshape(len(demos.demos), T, len(objects), 3).std(axis=0).sum(axis=2)  # (T, M)
    ruling = spread.argmin(axis=1) if objects else np.zeros(T, dtype=int)  # (T,) the frame to follow
    time = np.linspace(0.0, duration, T)
    kin = lfd_sim.tasks.get(demos.task).kinematics()

    def policy(where: dict[str, np.ndarray]) -> lfd_sim.Plan:
        if not objects:
            return lfd_sim.Plan(time, joints, gripper)
        origin = np.stack([np.asarray(where[k], dtype=float) for k in objects])  # (M, 3)
        q = joints[0].copy()
        out = np.empty((T, 5))
        for t in range(T):
            target = origin[ruling[t]] + rel[t, ruling[t]]  # (3,)
            for _ in range(ITERATIONS):
                J = kin.jacobian(q)  # (3, 5)
                JJt = J @ J.T + DAMPING**2 * np.eye(3)
                J_pinv = J.T @ np.linalg.solve(JJt, np.eye(3))  # (5, 3) damped pseudo-inverse
                step = J_pinv @ (target - kin.fk(q)) + (np.eye(5) - J_pinv @ J) @ (NULL_GAIN * (joints[t] - q))
                q = np.clip(q + step, kin.lower, kin.upper)
            out[t] = q
        return lfd_sim.Plan(time, out, gripper)

    return policy
