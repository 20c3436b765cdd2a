"""Regenerate the figures the README and the docs show (docs/figures/): both experiments at seed 0, a frame of each video."""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

from lfd_sim.core.runtime import configure_command_line

configure_command_line()  # first, before NumPy and MuJoCo load: one BLAS thread, EGL without a display
from lfd_sim.core.cli import add_debug_flag, run  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def frame(video: Path, fraction: float, out: Path) -> None:
    import imageio.v2 as imageio

    from lfd_sim.sim.render import save_png

    frames = [f for f in imageio.get_reader(video)]  # list() would ask len(), which ffmpeg readers answer with inf
    save_png(out, frames[int(fraction * (len(frames) - 1))])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "figures")
    add_debug_flag(parser)
    args = parser.parse_args(argv)
    from lfd_sim import tasks
    from lfd_sim.studies.experiment import run_figure_eight, run_grasp_empty

    work = ROOT / "results" / "readme"
    run_figure_eight(tasks.get("figure-eight"), work / "figure_eight", seed=0)
    run_grasp_empty(tasks.get("grasp-empty"), work / "grasp_empty", seed=0, trials=1, randomize=False)
    args.out.mkdir(parents=True, exist_ok=True)
    for src, dst in [("figure_eight/figure_eight.png", "figure_eight.png"),
                     ("figure_eight/joint_policy.png", "figure_eight_joints.png"),
                     ("grasp_empty/fusion.png", "grasp_fusion.png"),
                     ("grasp_empty/object_policies.png", "grasp_object_policies.png"),
                     ("grasp_empty/demonstrations.png", "grasp_demonstrations.png")]:
        shutil.copyfile(work / src, args.out / dst)
    frame(work / "figure_eight" / "figure_eight.mp4", 0.75, args.out / "figure_eight_frame.png")
    frame(work / "grasp_empty" / "grasp_empty_trial00.mp4", 0.30, args.out / "grasp_frame_grasp.png")
    frame(work / "grasp_empty" / "grasp_empty_trial00.mp4", 0.62, args.out / "grasp_frame_pour.png")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(run(main))
