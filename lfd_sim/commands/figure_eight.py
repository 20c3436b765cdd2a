"""Experiment I (thesis section 4.2): learn the figure eight from kinesthetic demonstrations and draw it.

    python experiments/figure_eight.py [--seed S] [--demos N|--demos FILE] [--out DIR] [--no-video]
"""

from __future__ import annotations

import argparse
import contextlib
from pathlib import Path

from lfd_sim.core.gl import physics_only
from lfd_sim.commands.condition import add_condition_args, condition_from_args
from lfd_sim.core.cli import CliError, add_debug_flag, demos_arg, prepare_out_dir
from lfd_sim.viz.figures import FigureServer

RESULTS = Path("results")  # relative to the working folder; the experiments/ scripts pass the repository's


def main(argv: list[str] | None = None, results: Path = RESULTS, prog: str | None = None) -> int:
    parser = argparse.ArgumentParser(prog=prog, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seed", type=int, default=0, help="master seed (default 0)")
    parser.add_argument("--demos", type=demos_arg, default=4, help="number of demonstrations to record, or a .npz file (default 4)")
    parser.add_argument("--out", type=Path, default=results / "figure_eight", help="output folder")
    parser.add_argument("--no-video", action="store_true", help="skip the MP4 (no OpenGL needed)")
    parser.add_argument("--no-plots", action="store_true", help="skip the PNG figures")
    parser.add_argument("--gif", action="store_true", help="also write each video as a GIF")
    add_condition_args(parser)
    add_debug_flag(parser)
    args = parser.parse_args(argv)
    level = condition_from_args(args)
    if args.seed < 0:
        raise CliError(f"--seed: expected a non-negative integer, got {args.seed}")
    if isinstance(args.demos, int) and args.demos < 1:
        raise CliError(f"--demos: expected a positive number or a .npz file, got {args.demos}")
    out = prepare_out_dir(args.out)
    if args.no_video:
        physics_only()  # before MuJoCo loads: no OpenGL back end
    # forked before the heavy imports, so matplotlib loads on the other core while this process imports the rest
    with FigureServer() if not args.no_plots else contextlib.nullcontext() as figures:
        from lfd_sim import tasks
        from lfd_sim.studies.experiment import run_figure_eight
        from lfd_sim.sim.log import logging_into

        with logging_into(out):  # MuJoCo's warnings beside the results, not in the working folder
            m = run_figure_eight(tasks.get("figure-eight"), out, args.demos, args.seed, video=not args.no_video,
                                 plots=not args.no_plots, gif=args.gif, figures=figures, level=level)
    best = min(m["demo_rms_error_m"])
    print(f"figure eight: rms {m['rms_error_m'] * 1e3:.2f} mm (best demonstration {best * 1e3:.2f} mm), "
          f"Hausdorff {m['hausdorff_m'] * 1e3:.1f} mm, {m['wall_time_s']:.1f} s; wrote {out}/metrics.json")
    return 0

