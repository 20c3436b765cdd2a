"""A grasp-and-empty trial: the objects placed, the balls settled, a joint trajectory played through the
servos, the balls counted (the same for the teacher, a method's plan and an environment's episode)."""

from __future__ import annotations

from typing import Callable

import mujoco
import numpy as np

from lfd_sim.sim.model import model_path
from lfd_sim.sim.native import play_native
from lfd_sim.sim.playback import RATE_HZ, JointTrajectory, at_rest
from lfd_sim.tasks.grasp_empty.scene import TRASH_INNER_HALF, Placement, prepare_scene
from lfd_sim.tasks.grasp_empty.score import PROBES, GraspMonitor, native_ready, score

#X from lfd_sim.teach.profiles import Profile, operator_bias, operators, strategy
from lfd_sim.tasks.tabletop.trial import FINAL_SETTLE, Trial, watched_play
from lfd_sim.teach.operator import OPEN_GAP


def run_trial(model: mujoco.MjModel, placement: Placement, traj: JointTrajectory, q_start: np.ndarray,
              gripper_start: float = OPEN_GAP, on_sample: Callable[[mujoco.MjData], None] | None = None,
              on_step: Callable[[mujoco.MjData], None] | None = None, inner_half: float = TRASH_INNER_HALF,
              native: bool = True) -> Trial:
    """Place the objects, let the balls settle, play ``traj`` through the servos, settle, score.

    Used alike by the teacher and by reproduction: the same physics and the same scoring. Without hooks
    the rollout is native (:func:`~lfd_sim.sim.native.play_native`, watched by
    :meth:`GraspMonitor.replay`): the same trial bit for bit, with no Python at every step. With hooks,
    with ``native=False`` or where MuJoCo warned (a divergence), it is played in Python.
    """
    data = at_rest(model, q_start, gripper_start)
    prepare_scene(model, data, placement)
    if native and on_sample is None and on_step is None and native_ready(model):
        run = play_native(model, data, traj, model_path("cup_trash"), PROBES, rate_hz=RATE_HZ,
                          settle=FINAL_SETTLE, track_bodies=("cup",))
        if run is not None:
            monitor = GraspMonitor(model)
            monitor.replay(run)
            return Trial(run.log, score(model, data, monitor, placement, inner_half=inner_half))
        data = at_rest(model, q_start, gripper_start)  # play() names what went wrong
        prepare_scene(model, data, placement)
    monitor = GraspMonitor(model)
    log = watched_play(model, data, traj, ("cup",), monitor, monitor.contacts, on_sample, on_step)
    return Trial(log, score(model, data, monitor, placement, diverged=log.diverged, inner_half=inner_half))
