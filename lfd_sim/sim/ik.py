"""Damped least-squares inverse kinematics for the TCP (used by the scripted teachers)."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from lfd_sim.core.errors import InputError
from lfd_sim.sim.kinematics import Kinematics


class IKResult(NamedTuple):
    q: np.ndarray  # (5,) joint angles [rad], inside the joint limits
    position_error: float  # [m]
    rotation_error: float  # [rad], 0 when no rotation target was given
    iterations: int
    converged: bool


def rotation_error(current: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Small-angle rotation (3,) [rad] taking frame ``current`` to ``target`` (both (3, 3), axes as columns).

    The trick: 0.5 * sum_i r_i x r*_i equals sin(angle) * axis for a rotation between the two frames.
    """
    a, b = current, target
    # component k of sum_i a[:, i] x b[:, i], the three terms i summed in order (as a row-wise cross product would)
    return 0.5 * np.array([(a[1] * b[2] - a[2] * b[1]).sum(), (a[2] * b[0] - a[0] * b[2]).sum(),
                           (a[0] * b[1] - a[1] * b[0]).sum()])


def damped_pinv(jac: np.ndarray, damping: float) -> np.ndarray:
    """Damped right pseudo-inverse J^T (J J^T + lambda^2 I)^-1 of a (p, k) Jacobian, p <= k.

    Bounded near singularities (the arm stretched out), where the plain pseudo-inverse explodes.
    """
    p = jac.shape[0]
    return np.linalg.solve(jac @ jac.T + damping**2 * np.eye(p), jac).T


def solve_ik(
    kin: Kinematics,
    position: np.ndarray,
    q0: np.ndarray,
    rotation: np.ndarray | None = None,
    rotation_weight: float = 0.3,
    damping: float = 1e-2,
    max_iter: int = 200,
    tol: float = 1e-6,
    max_step: float = 0.2,
) -> IKResult:
    """Joint angles that put the TCP at ``position`` (3,) [m] (and ``rotation`` (3, 3) if given).

    Damped least squares from ``q0``, with steps clipped to ``max_step`` [rad] and the joint limits
    enforced after each step. Never loops forever: returns after ``max_iter`` with ``converged`` False
    and the residuals, for the caller to judge.
    """
    position = np.asarray(position, dtype=float)
    if position.shape != (3,) or not np.all(np.isfinite(position)):
        raise InputError(f"IK target position: expected 3 finite values, got {position}")
    lower, upper = kin.lower, kin.upper
    q0 = np.asarray(q0, dtype=float)
    if q0.shape != (5,) or not np.all(np.isfinite(q0)):
        raise InputError(f"IK start q0: expected 5 finite joint angles [rad], got {q0}")
    q = np.minimum(np.maximum(q0, lower), upper)  # np.clip, without its overhead
    use_rot = rotation is not None
    perr = rerr = np.inf
    for it in range(1, max_iter + 1):
        pose, jac = kin.fk_and_jacobian(q, orientation=use_rot, check=False)  # q is finite, (5,)
        err = position - pose.position
        perr = math.sqrt(err.dot(err))  # np.linalg.norm, without its overhead
        if use_rot:
            rot_err = rotation_error(pose.rotation, rotation)
            rerr = math.sqrt(rot_err.dot(rot_err))
            err = np.concatenate([err, rotation_weight * rot_err])
            jac[3:] *= rotation_weight  # a fresh array: ours to scale
        else:
            rerr = 0.0
        if perr < tol and rerr < tol * 10:
            return IKResult(q, perr, rerr, it, True)
        dq = damped_pinv(jac, damping) @ err
        norm = np.abs(dq).max()
        if norm > max_step:
            dq *= max_step / norm
        q = np.minimum(np.maximum(q + dq, lower), upper)
    pose = kin.pose(q)
    perr = float(np.linalg.norm(position - pose.position))
    rerr = float(np.linalg.norm(rotation_error(pose.rotation, rotation))) if use_rot else 0.0
    return IKResult(q, perr, rerr, max_iter, perr < 1e-4 and rerr < 1e-3)


def side_grasp_rotation(azimuth: float | np.ndarray) -> np.ndarray:
    """TCP frame for a horizontal side grasp at ``azimuth`` [rad] (measured about world z).

    Columns: x up (the cup's axis), y tangential (the fingers' closing direction), z radial outward
    (the approach direction, along the last link). An array of azimuths (...,) gives (..., 3, 3).
    """
    c, s = np.cos(azimuth), np.sin(azimuth)
    zero, one = np.zeros_like(c), np.ones_like(c)
    # columns x = (0, 0, 1), z = (c, s, 0) and y = z cross x = (s, -c, 0), term by term as np.cross has them
    y = (s * one - zero * zero, zero * zero - c * one, c * zero - s * zero)
    return np.stack([np.stack([zero, y[0], c], axis=-1),
                     np.stack([zero, y[1], s], axis=-1),
                     np.stack([one, y[2], zero], axis=-1)], axis=-2)
