"""A two-cups trial: the cups and bin placed, the balls settled, a joint trajectory played through the
servos, the cups and balls scored (the same for the teacher, a method's plan and an environment's episode)."""

from __future__ import annotations

from typing import Callable

import mujoco
import numpy as np

from lfd_sim.sim.playback import JointTrajectory, at_rest
from lfd_sim.tasks.grasp_empty.scene import TRASH_INNER_HALF
from lfd_sim.tasks.tabletop.trial import Trial, watched_play
from lfd_sim.tasks.two_cups.scene import CUPS, Placement, prepare_scene
from lfd_sim.tasks.two_cups.score import CupsMonitor, score
from lfd_sim.teach.operator import OPEN_GAP


def run_trial(model: mujoco.MjModel, placement: Placement, traj: JointTrajectory, q_start: np.ndarray,
              gripper_start: float = OPEN_GAP, on_sample: Callable[[mujoco.MjData], None] | None = None,
              on_step: Callable[[mujoco.MjData], None] | None = None,
              inner_half: float = TRASH_INNER_HALF) -> Trial:
    """Place the objects, let the balls settle, play ``traj`` through the servos, settle
    :data:`~lfd_sim.tasks.tabletop.trial.FINAL_SETTLE`, score: the same for the teacher and for reproduction (played in Python:
    grasp-empty's native rollout watches one cup)."""
    data = at_rest(model, q_start, gripper_start)
    prepare_scene(model, data, placement)
    monitor = CupsMonitor(model)
    log = watched_play(model, data, traj, CUPS, monitor.observe, monitor.contacts, on_sample, on_step)
    return Trial(log, score(model, data, monitor, placement, diverged=log.diverged, inner_half=inner_half))
