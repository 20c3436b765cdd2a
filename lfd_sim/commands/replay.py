"""Replay a trial's saved MuJoCo states: into a video (headless, EGL) or into MuJoCo's viewer.

    lfd-sim replay trial.npz --video out.mp4     # 320x240 H.264 at 25 fps
    lfd-sim replay trial.npz                     # mujoco.viewer, where a display exists

Every state is set back (mj_setState + mj_forward) and checked against the saved one, bit for bit.
A states file comes from ``lfd_sim.eval.trials.record_trial_states`` (the evaluation report writes
one beside each of its videos).
"""

from __future__ import annotations

import argparse
import copy
import os
import time
from pathlib import Path
from typing import Any

import numpy as np

from lfd_sim.core.cli import CliError, add_debug_flag

VIDEO_FPS = 25.0
VIDEO_SIZE = (320, 240)


def scene_for(info: dict[str, Any]) -> tuple[Any, Any]:
    """A private model and data of the trial's task, its condition's model quantities set (the bin's place)."""
    import mujoco

    from lfd_sim import tasks

    task = tasks.get(info["spec"]["task"])
    model = copy.copy(task.model())
    data = mujoco.MjData(model)
    task.prepare(model, data, info["spec"]["condition"])
    return model, data


def render_states(path: str | Path, video: str | Path, camera: str = "front") -> tuple[Path, int]:
    """Render the states file ``path`` into ``video``; return the path and how many states differed when set."""
    from lfd_sim.sim.render import Camera, write_video
    from lfd_sim.sim.states import get_state, load_states, replay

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


def main(argv: list[str] | None = None, prog: str | None = None) -> int:
    parser = argparse.ArgumentParser(prog=prog, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("states", type=Path, help="a trial's states file (.npz)")
    parser.add_argument("--video", type=Path, default=None, help="write an MP4 (or .gif) instead of opening the viewer")
    parser.add_argument("--camera", default="front", help="the model's camera for the video (default front)")
    add_debug_flag(parser)
    args = parser.parse_args(argv)
    if args.video is not None:
        path, differ = render_states(args.states, args.video, args.camera)
        print(f"wrote {path}; {'every state set back bit for bit' if not differ else f'{differ} states differed when set'}")
        return 0 if not differ else 1
    if not os.environ.get("DISPLAY"):
        raise CliError("no display (DISPLAY is not set) for mujoco.viewer; pass --video OUT.mp4 to render headless")
    import mujoco.viewer

    from lfd_sim.sim.states import load_states, replay

    saved = load_states(args.states)
    model, data = scene_for(saved.info)
    with mujoco.viewer.launch_passive(model, data) as viewer:
        for _ in replay(model, data, saved.states, saved.spec):
            if not viewer.is_running():
                break
            viewer.sync()
            time.sleep(1.0 / saved.rate_hz)
    return 0
