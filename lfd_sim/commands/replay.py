"""Replay a trial's saved MuJoCo states: into a video (headless, EGL) or into MuJoCo's viewer.

    lfd-sim replay trial.npz --video out.mp4     # 320x240 H.264 at 25 fps
    lfd-sim replay trial.npz --frames 8 9 9.5 --strip out.png   # those moments side by side
    lfd-sim replay trial.npz                     # mujoco.viewer, where a display exists
    lfd-sim replay trial.npz --diagnose          # why it blew up: spin, contacts, other integrators

Every state is set back (mj_setState + mj_forward) and checked against the saved one, bit for bit.
A states file comes from ``lfd_sim.eval.trials.record_trial_states`` (the evaluation report writes
one beside each of its videos).
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

from lfd_sim.core.cli import CliError, add_debug_flag

def main(argv: list[str] | None = None, prog: str | None = None) -> int:
    parser = argparse.ArgumentParser(prog=prog, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("states", type=Path, help="a trial's states file (.npz)")
    parser.add_argument("--video", type=Path, default=None, help="write an MP4 (or .gif) instead of opening the viewer")
    parser.add_argument("--camera", default="front", help="the model's camera for the video (default front)")
    parser.add_argument("--frames", type=float, nargs="+", default=None, metavar="T",
                        help="with --strip: the moments [s from the trial's start] to show")
    parser.add_argument("--strip", type=Path, default=None, help="write the --frames side by side into this PNG")
    parser.add_argument("--title", default=None, help="the strip's title (default: the trial's method, trial and failure)")
    parser.add_argument("--diagnose", action="store_true",
                        help="print what led to a blow-up (the fastest free body's spin, the contacts) and re-simulate "
                             "its run-up under --integrators (lfd_sim.eval.diagnose)")
    parser.add_argument("--integrators", nargs="+", default=None, metavar="NAME",
                        help="with --diagnose: MuJoCo integrators to re-simulate under (default implicitfast implicit "
                             "RK4 Euler)")
    add_debug_flag(parser)
    args = parser.parse_args(argv)
    from lfd_sim.eval.replay import render_frames, render_states, scene_for

    if args.integrators is not None and not args.diagnose:
        raise CliError("--integrators goes with --diagnose")
    if args.diagnose:  # a bad states file or integrator name is an InputError: one line, exit 1
        from lfd_sim.eval.diagnose import INTEGRATORS, diagnose, report

        print(report(diagnose(args.states, tuple(args.integrators or INTEGRATORS))), end="")
        return 0
    if (args.frames is None) != (args.strip is None):
        raise CliError("--frames and --strip go together: --frames T [T ...] --strip OUT.png")
    if args.strip is not None:
        if args.strip.suffix != ".png":
            raise CliError(f"--strip {str(args.strip)!r}: expected a .png file")
        from lfd_sim.sim.states import load_states
        from lfd_sim.viz.plots import plot_frames

        frames = render_frames(args.states, args.frames, args.camera)
        info = load_states(args.states).info
        title = args.title or (f"{info.get('spec', {}).get('method', '?')}, trial {info.get('spec', {}).get('trial', '?')}"
                               f": {info.get('record', {}).get('failure') or 'success'}")
        print(f"wrote {plot_frames(frames, title, args.strip)}")
        return 0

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
