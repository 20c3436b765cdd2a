"""Forward kinematics and Jacobians of the Katana's tool centre point.

Two independent sources: MuJoCo (:class:`Kinematics`, used by the planners and Algorithm 3.2)
and the thesis's closed form of appendix B.1 (:func:`thesis_fk`, used to check the model).
"""

from __future__ import annotations

from typing import NamedTuple

import mujoco
import numpy as np

from lfd_sim.errors import InputError
from lfd_sim.sim.model import arm_index, load_model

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


class Pose(NamedTuple):
    position: np.ndarray  # (3,) [m], world frame
    rotation: np.ndarray  # (3, 3) tcp frame axes as columns, world frame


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

    @property
    def lower(self) -> np.ndarray:
        return self.index.lower

    @property
    def upper(self) -> np.ndarray:
        return self.index.upper

    def _set(self, q: np.ndarray) -> None:
        q = np.asarray(q, dtype=float)
        if q.shape != (5,):
            raise InputError(f"joint angles: expected shape (5,), got {q.shape}")
        if not np.all(np.isfinite(q)):
            raise InputError(f"joint angles: expected finite values, got {q}")
        self._data.qpos[self.index.qpos] = q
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
        self._set(q)
        mujoco.mj_comPos(self.model, self._data)
        mujoco.mj_jacSite(self.model, self._data, self._jacp, self._jacr, self.index.tcp)
        jp = self._jacp[:, self.index.dof]
        if not orientation:
            return jp.copy()
        return np.vstack([jp, self._jacr[:, self.index.dof]])

    def fk_and_jacobian(self, q: np.ndarray, orientation: bool = False) -> tuple[Pose, np.ndarray]:
        """Pose and Jacobian with one kinematics pass."""
        jac = self.jacobian(q, orientation)
        return Pose(self._data.site_xpos[self.index.tcp].copy(),
                    self._data.site_xmat[self.index.tcp].reshape(3, 3).copy()), jac

    def shoulder(self) -> np.ndarray:
        """Position (3,) [m] of the shoulder point (joint 2's anchor) in the world frame."""
        mujoco.mj_kinematics(self.model, self._data)
        return self._data.xanchor[mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_JOINT, "joint2")].copy()
