"""Forward kinematics and Jacobians of the Katana's tool centre point.

Two independent sources: MuJoCo (:class:`Kinematics`, used by the planners and Algorithm 3.2)
and the thesis's closed form of appendix B.1 (:func:`thesis_fk`, used to check the model).
"""

from __future__ import annotations

from typing import NamedTuple

import mujoco
import numpy as np

from lfd_sim.core.errors import InputError
from lfd_sim.sim.model import arm_index, joint_id, load_model

# Link lengths of the Katana 6M180 [m] (thesis appendix B.1) and the shoulder height above the base plate.
L1, L2, L3, L4 = 0.190, 0.139, 0.1473, 0.166
SHOULDER_HEIGHT = 0.2015


def thesis_fk(theta: np.ndarray) -> np.ndarray:
    """Tool-centre-point position of appendix B.1, relative to the shoulder, in the base frame.

    theta: (..., 5) encoder angles [rad]. Returns (..., 3) [m].
    """
    theta = np.asarray(theta, dtype=float)
    t1 = theta[..., 0]
    t2 = theta[..., 1] - np.pi / 2
    t3 = t2 + theta[..., 2] - np.pi
    t4 = t3 + np.pi - theta[..., 3]
    reach = L1 * np.sin(t2) + L2 * np.sin(t3) + (L3 + L4) * np.sin(t4)
    height = L1 * np.cos(t2) + L2 * np.cos(t3) + (L3 + L4) * np.cos(t4)
    return np.stack([np.cos(t1) * reach, np.sin(t1) * reach, height], axis=-1)


def _as_slice(index: np.ndarray) -> slice | np.ndarray:
    """A run of consecutive indices as a slice (a view, cheaper to index with), else the indices."""
    if index.size and np.array_equal(index, np.arange(index[0], index[0] + index.size)):
        return slice(int(index[0]), int(index[0]) + index.size)
    return index


class Pose(NamedTuple):
    """The tool centre point's pose, as `Kinematics.pose` gives it.

    Attributes:
        position: (3,) [m], in the world frame.
        rotation: (3, 3), the tool frame's axes as columns, in the world frame.
    """

    position: np.ndarray
    rotation: np.ndarray


class Kinematics:
    """Side-effect-free TCP kinematics from MuJoCo.

    Holds a private :class:`mujoco.MjData`, so calling it never disturbs a simulation's state.
    Only the five arm joints move; everything else stays at the model's ``qpos0``.
    """

    def __init__(self, model: mujoco.MjModel | str = "katana") -> None:
        self.model = load_model(model) if isinstance(model, str) else model
        self._data = mujoco.MjData(self.model)
        self.index = arm_index(self.model)
        self._jacp = np.zeros((3, self.model.nv))
        self._jacr = np.zeros((3, self.model.nv))
        self._joint_ids = _as_slice(np.array([self.model.dof_jntid[a] for a in self.index.dof]))
        self._qpos = _as_slice(self.index.qpos)

    @property
    def lower(self) -> np.ndarray:
        return self.index.lower

    @property
    def upper(self) -> np.ndarray:
        return self.index.upper

    def _set(self, q: np.ndarray, check: bool = True) -> None:
        if check:
            q = np.asarray(q, dtype=float)
            if q.shape != (5,):
                raise InputError(f"joint angles: expected shape (5,), got {q.shape}")
            if not np.all(np.isfinite(q)):
                raise InputError(f"joint angles: expected finite values, got {q}")
        self._data.qpos[self._qpos] = q
        mujoco.mj_kinematics(self.model, self._data)

    def fk(self, q: np.ndarray) -> np.ndarray:
        """TCP position (3,) [m] in the world frame for joint angles q (5,) [rad]."""
        self._set(q)
        return self._data.site_xpos[self.index.tcp].copy()

    def pose(self, q: np.ndarray) -> Pose:
        """TCP position and orientation for joint angles q (5,) [rad]."""
        self._set(q)
        return Pose(self._data.site_xpos[self.index.tcp].copy(),
                    self._data.site_xmat[self.index.tcp].reshape(3, 3).copy())

    def jacobian(self, q: np.ndarray, orientation: bool = False) -> np.ndarray:
        """TCP Jacobian d x / d theta: (3, 5), or (6, 5) with the angular part below, world frame."""
        return self.fk_and_jacobian(q, orientation)[1]

    def fk_and_jacobian(self, q: np.ndarray, orientation: bool = False, check: bool = True
                        ) -> tuple[Pose, np.ndarray]:
        """Pose and Jacobian from one kinematics pass; both are new arrays, the caller's to keep.

        All five arm joints are hinges, so column j is axis_j x (p - anchor_j) (and axis_j for the
        angular part), read from ``mj_kinematics``'s joint axes and anchors: the same numbers
        ``mj_jacSite`` gives, without its centre-of-mass pass (tests compare both with finite
        differences). ``check=False`` skips validating q, for loops that made q themselves (IK).
        """
        self._set(q, check)
        d = self._data
        p = d.site_xpos[self.index.tcp].copy()
        a = d.xaxis[self._joint_ids]  # (5, 3)
        r = p - d.xanchor[self._joint_ids]  # (5, 3)
        # the memory layouts the Jacobian always had (callers' BLAS products round by layout):
        # (6, 5) C-ordered with the angular part, else (3, 5) F-ordered
        jac = np.empty((6, 5)) if orientation else np.empty((5, 3)).T
        jac[0] = a[:, 1] * r[:, 2] - a[:, 2] * r[:, 1]  # the cross products, written out (np.cross is slow)
        jac[1] = a[:, 2] * r[:, 0] - a[:, 0] * r[:, 2]
        jac[2] = a[:, 0] * r[:, 1] - a[:, 1] * r[:, 0]
        if orientation:
            jac[3:] = a.T
        return Pose(p, d.site_xmat[self.index.tcp].reshape(3, 3).copy()), jac

    def jacobian_mujoco(self, q: np.ndarray) -> np.ndarray:
        """(6, 5) TCP Jacobian from ``mj_jacSite`` (reference for the closed form above)."""
        self._set(q)
        mujoco.mj_comPos(self.model, self._data)
        mujoco.mj_jacSite(self.model, self._data, self._jacp, self._jacr, self.index.tcp)
        return np.vstack([self._jacp[:, self.index.dof], self._jacr[:, self.index.dof]])

    def shoulder(self) -> np.ndarray:
        """Position (3,) [m] of the shoulder point (joint 2's anchor) in the world frame."""
        mujoco.mj_kinematics(self.model, self._data)
        return self._data.xanchor[joint_id(self.model, "joint2")].copy()
