"""A peg-in-hole trial: the peg and block placed, a joint trajectory played through the servos, the peg
scored (the same for the teacher, a method's plan and an environment's episode)."""

from __future__ import annotations

from typing import Callable

import mujoco
import numpy as np

from lfd_sim.sim.playback import JointTrajectory, at_rest
from lfd_sim.tasks.peg_in_hole.scene import Placement, prepare_scene
from lfd_sim.tasks.peg_in_hole.score import PegMonitor, score
from lfd_sim.tasks.tabletop.trial import Trial, watched_play
from lfd_sim.teach.operator import OPEN_GAP


def run_trial(model: mujoco.MjModel, placement: Placement, traj: JointTrajectory, q_start: np.ndarray,
              gripper_start: float = OPEN_GAP, on_sample: Callable[[mujoco.MjData], None] | None = None,
              on_step: Callable[[mujoco.MjData], None] | None = None) -> Trial:
    """Place the objects, play ``traj`` through the servos, settle :data:`~lfd_sim.tasks.tabletop.trial.FINAL_SETTLE`, score: the same
    for the teacher and for reproduction."""
    data = at_rest(model, q_start, gripper_start)
    prepare_scene(model, data, placement)
    monitor = PegMonitor(model)
    log = watched_play(model, data, traj, ("peg",), monitor, on_sample=on_sample, on_step=on_step)
    return Trial(log, score(model, data, monitor, placement.peg_xy, placement.block_xy, placement.block_yaw,
                            diverged=log.diverged))
