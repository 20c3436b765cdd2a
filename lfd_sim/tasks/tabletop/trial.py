"""What a table-top task's trial shares: its result, the settling after the motion, and the playback
watched by the task's monitor before the caller's hooks."""

from __future__ import annotations

from typing import Any, Callable, NamedTuple

import mujoco

from lfd_sim.sim.playback import RATE_HZ, JointTrajectory, PlaybackLog, play

FINAL_SETTLE = 1.5  # [s] after the motion, before the objects are scored (grasp-empty's, and every table-top task's)
Hook = Callable[[mujoco.MjData], None]


class Trial(NamedTuple):
    """A rollout of a table-top task: the recorded log and the task's score."""

    log: PlaybackLog
    score: Any


def watched_play(model: mujoco.MjModel, data: mujoco.MjData, traj: JointTrajectory, track: tuple[str, ...],
                 observe: Hook, contacts: Callable[[mujoco.MjModel, mujoco.MjData], None] | None = None,
                 on_sample: Hook | None = None, on_step: Hook | None = None) -> PlaybackLog:
    """:func:`~lfd_sim.sim.playback.play` of ``traj`` with :data:`FINAL_SETTLE` of settling, the bodies
    ``track`` recorded, the monitor's ``observe`` at every sample and its ``contacts`` (if any) at every
    physics step, each before the caller's ``on_sample`` and ``on_step``."""

    def sample(d: mujoco.MjData) -> None:
        observe(d)
        if on_sample is not None:
            on_sample(d)

    step = on_step
    if contacts is not None:
        def step(d: mujoco.MjData) -> None:
            contacts(model, d)
            if on_step is not None:
                on_step(d)

    return play(model, data, traj, rate_hz=RATE_HZ, settle=FINAL_SETTLE, track_bodies=track, on_sample=sample,
                on_step=step)
