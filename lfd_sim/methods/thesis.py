"""The thesis's method under the public contract: GP encoding (:mod:`lfd_sim.methods.gp_policy`),
then Algorithm 3.2 (:mod:`lfd_sim.methods.reproduce`) on the task's kinematics, as a :class:`~lfd_sim.Plan`.

The variants of the harness (joint-only, task-only, homoscedastic, no-dtw) differ only in the
arguments of :func:`~lfd_sim.methods.gp_policy.learn` and the mode of Algorithm 3.2.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from lfd_sim.core.errors import InputError
from lfd_sim.data.demofile import DemonstrationSet
from lfd_sim.methods.gp_policy import Policy, learn
from lfd_sim.methods.reproduce import MODES, Reproduction, reproduce
from lfd_sim.sim.plan import Plan
from lfd_sim import tasks

UNREACHABLE_RESIDUAL = 0.01  # [m] a frame's target missed by more than this along a tight axis
TIGHT_STD = 0.005  # [m] an axis along which the demonstrations agree this well is a constraint
ALPHA = 0.5  # step size of Algorithm 3.2's update


def unreachable_reason(rep: Reproduction, policy: Policy) -> str | None:
    """Name a frame whose target the reproduction misses along an axis where the frame is tight.

    Tight: the policy's standard deviation along that axis is below TIGHT_STD; missed: the residual
    there exceeds UNREACHABLE_RESIDUAL. Where the demonstrations disagree (loose axes) a miss is
    the fusion working as intended, not a failure.

    A miss along a tight axis need not be a kinematic limit either: the fused posture is the
    precision-weighted compromise of Algorithm 3.2, and where a new target lies off the postures the
    demonstrations used, the joint policy can outweigh the frame along that direction. Measured at seed
    8080, hard (four demonstrations whose cups lie nearly on a line): 11-14 mm along x at step 37, the top
    of the lift, where the cup frame's sd is 4.8 mm and the joint policy's, pushed through the Jacobian,
    6-8 mm; the same step iterated to convergence misses by the same to 0.1 mm. The reason is the method's
    account of its plan; the trial's record keeps it as ``method_note`` beside the scorer's verdict.
    """
    for m, frame in enumerate(policy.frames):
        tight = np.sqrt(policy.rel_var[m]) < TIGHT_STD  # (T, 3)
        miss = np.abs(rep.residual[:, m]) * tight  # (T, 3)
        if miss.max() > UNREACHABLE_RESIDUAL:
            t, axis = np.unravel_index(int(miss.argmax()), miss.shape)
            return (f"{frame} target missed by {miss.max() * 1e3:.0f} mm along {'xyz'[axis]} at step {t}, "
                    f"where the demonstrations agree within {np.sqrt(policy.rel_var[m, t, axis]) * 1e3:.1f} mm")
    return None


class GPPlanner:
    """A learned :class:`Policy` with Algorithm 3.2 in ``mode``: the policy of the contract.

    With no object frames (the figure eight) every mode plans in joint space, as the thesis does.
    """

    def __init__(self, policy: Policy, mode: str = "joint+task", alpha: float = ALPHA) -> None:
        if mode not in MODES:
            raise InputError(f"mode {mode!r}: expected one of {MODES}")
        if mode == "task" and not policy.frames:
            raise InputError(f"mode 'task' needs object frames; the {policy.task!r} demonstrations have none")
        self.policy, self.alpha = policy, alpha
        self.mode = mode if policy.frames else "joint"

    def reproduce(self, objects: dict[str, np.ndarray]) -> Reproduction:
        """Algorithm 3.2 for ``objects`` on the kinematics of the demonstrations' task."""

        kin = tasks.get(self.policy.task).kinematics()
        return reproduce(self.policy, objects if self.mode != "joint" else {}, kin.fk, kin.jacobian, kin.lower,
                         kin.upper, mode=self.mode, alpha=self.alpha)

    def plan(self, rep: Reproduction) -> Plan:
        """The contract's Plan of a reproduction, with what the method knows of its misses."""
        if self.mode == "joint":
            return Plan(rep.time, rep.joints, rep.gripper)
        return Plan(rep.time, rep.joints, rep.gripper, unreachable=unreachable_reason(rep, self.policy),
                    clipped=int(rep.clipped), clipped_at=dict(rep.clipped_at))

    def __call__(self, objects: dict[str, np.ndarray]) -> Plan:
        return self.plan(self.reproduce(objects))


def _learn(demos: DemonstrationSet, seed: int, mode: str, **kw: Any) -> GPPlanner:
    # trials run in parallel already: one process per policy
    return GPPlanner(learn(demos, seed=seed, workers=1, **kw), mode)


def learn_full(demos: DemonstrationSet, seed: int = 0) -> GPPlanner:
    """The thesis: heteroscedastic GPs, DTW, joint + task fusion."""
    return _learn(demos, seed, "joint+task")


def learn_joint_only(demos: DemonstrationSet, seed: int = 0) -> GPPlanner:
    """The joint-space GP means alone (the objects ignored)."""
    return _learn(demos, seed, "joint")


def learn_task_only(demos: DemonstrationSet, seed: int = 0) -> GPPlanner:
    """The object-relative constraints alone."""
    return _learn(demos, seed, "task")


def learn_homoscedastic(demos: DemonstrationSet, seed: int = 0) -> GPPlanner:
    """Standard GPs with one noise level per output, fused as the thesis does."""
    return _learn(demos, seed, "joint+task", heteroscedastic=False)


def learn_no_dtw(demos: DemonstrationSet, seed: int = 0) -> GPPlanner:
    """No time alignment: the demonstrations resampled to T points and averaged as they are."""
    return _learn(demos, seed, "joint+task", use_dtw=False)
