"""Damped least-squares inverse kinematics for the TCP (used by the scripted teachers)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from lfd_sim.errors import InputError
from lfd_sim.sim.kinematics import Kinematics, cross_rows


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
    return 0.5 * cross_rows(current.T, target.T).sum(axis=0)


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
    q = np.clip(np.asarray(q0, dtype=float).copy(), kin.lower, kin.upper)
    use_rot = rotation is not None
    perr = rerr = np.inf
    for it in range(1, max_iter + 1):
        pose, jac = kin.fk_and_jacobian(q, orientation=use_rot)
        err = position - pose.position
        perr = float(np.linalg.norm(err))
        if use_rot:
            rot_err = rotation_error(pose.rotation, rotation)
            rerr = float(np.linalg.norm(rot_err))
            err = np.concatenate([err, rotation_weight * rot_err])
            jac = jac.copy()
            jac[3:] *= rotation_weight
        else:
            rerr = 0.0
        if perr < tol and rerr < tol * 10:
            return IKResult(q, perr, rerr, it, True)
        dq = damped_pinv(jac, damping) @ err
        norm = np.abs(dq).max()
        if norm > max_step:
            dq *= max_step / norm
        q = np.clip(q + dq, kin.lower, kin.upper)
    pose = kin.pose(q)
    perr = float(np.linalg.norm(position - pose.position))
    rerr = float(np.linalg.norm(rotation_error(pose.rotation, rotation))) if use_rot else 0.0
    return IKResult(q, perr, rerr, max_iter, perr < 1e-4 and rerr < 1e-3)


def side_grasp_rotation(azimuth: float) -> np.ndarray:
    """TCP frame for a horizontal side grasp at ``azimuth`` [rad] (measured about world z).

    Columns: x up (the cup's axis), y tangential (the fingers' closing direction), z radial outward
    (the approach direction, along the last link).
    """
    c, s = np.cos(azimuth), np.sin(azimuth)
    z = np.array([c, s, 0.0])
    x = np.array([0.0, 0.0, 1.0])
    y = np.cross(z, x)
    return np.column_stack([x, y, z])
