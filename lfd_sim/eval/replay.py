"""A trial's saved states (:mod:`lfd_sim.sim.states`) set back in its task's scene and rendered.

The scene comes from the task object (:meth:`~lfd_sim.tasks.base.Task.prepare` sets the model's
quantities of the trial's condition, as grasp-empty's bin position), so every registered task replays.
"""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from lfd_sim import tasks
from lfd_sim.core.errors import InputError
from lfd_sim.sim.render import Camera, write_video
from lfd_sim.sim.states import get_state, integrator_value, load_states, replay

VIDEO_FPS = 25.0
VIDEO_SIZE = (320, 240)


def scene_for(info: dict[str, Any]) -> tuple[mujoco.MjModel, mujoco.MjData]:
    """A private model and data of the trial's task as the trial played it (a level's realised values
    written in, :meth:`~lfd_sim.tasks.base.Task.play_model`), its condition's model quantities set, and the
    integrator and timestep the file's ``info["physics"]`` records (where it does)."""

    task = tasks.get(info["spec"]["task"])
    model = task.play_model(info["spec"]["condition"])
    model = copy.copy(model) if model is task.model() else model  # never the task's own
    physics = info.get("physics")  # the options the trial stepped with (files from before they were kept: the scene's)
    if physics:
        model.opt.integrator = integrator_value(physics["integrator"])
        model.opt.timestep = float(physics["timestep"])
    data = mujoco.MjData(model)
    task.prepare(model, data, info["spec"]["condition"])
    return model, data


def render_states(path: str | Path, video: str | Path, camera: str = "front") -> tuple[Path, int]:
    """Render the states file ``path`` into ``video`` (320x240, 25 fps); return the video's path and how
    many states differed from the saved ones when set back (0: bit for bit)."""

    saved = load_states(path)
    model, data = scene_for(saved.info)
    every = max(1, int(round(saved.rate_hz / VIDEO_FPS)))
    frames, differ = [], 0
    with Camera(model, camera, *VIDEO_SIZE) as cam:
        for i in replay(model, data, saved.states, saved.spec):
            differ += not np.array_equal(get_state(model, data, saved.spec), saved.states[i])
            if i % every == 0:
                frames.append(cam.render(data))
    return write_video(video, frames, VIDEO_FPS), differ


def render_frames(path: str | Path, times: list[float], camera: str = "front") -> list[tuple[float, np.ndarray]]:
    """The saved states nearest each of ``times`` [s from the first state] rendered (320x240): (time of
    the state, image) each, in the order asked. A time past the trial's end is an error naming its length."""

    saved = load_states(path)
    n = len(saved.states)
    length = (n - 1) / saved.rate_hz
    bad = [t for t in times if not 0.0 <= t <= length]
    if bad:
        raise InputError(f"{path}: times {bad} s outside the trial's 0-{length:.2f} s")
    model, data = scene_for(saved.info)
    index = [int(round(t * saved.rate_hz)) for t in times]
    with Camera(model, camera, *VIDEO_SIZE) as cam:  # replay checks the states fit this model
        return [(index[k] / saved.rate_hz, cam.render(data)) for k in replay(model, data, saved.states[index], saved.spec)]
