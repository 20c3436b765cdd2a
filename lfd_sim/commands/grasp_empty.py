"""Experiment II (thesis section 4.3): grasp the cup and empty it into the bin, at new object placements.

    python experiments/grasp_empty.py [--randomize-objects] [--trials N] [--seed S] [--demos N|FILE]
                                      [--out DIR] [--no-video]
"""

from __future__ import annotations

import argparse
import contextlib
import sys
from pathlib import Path

from lfd_sim.core.gl import physics_only
from lfd_sim.commands.condition import add_condition_args, condition_from_args
from lfd_sim.core.cli import CliError, add_debug_flag, demos_arg, prepare_out_dir
from lfd_sim.viz.figures import FigureServer

RESULTS = Path("results")  # relative to the working folder; the experiments/ scripts pass the repository's
MODES = ("joint+task", "task", "joint")


def main(argv: list[str] | None = None, results: Path = RESULTS, prog: str | None = None) -> int:
    parser = argparse.ArgumentParser(prog=prog, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--randomize-objects", action="store_true",
                        help="draw each trial's cup and bin positions from the task's regions (default: one fixed new placement)")
    parser.add_argument("--trials", type=int, default=None, help="number of trials (default 10 with --randomize-objects, else 1)")
    parser.add_argument("--seed", type=int, default=0, help="master seed (default 0)")
    parser.add_argument("--demos", type=demos_arg, default=4, help="number of demonstrations to record, or a .npz file (default 4)")
    parser.add_argument("--mode", choices=MODES, default="joint+task", help="Algorithm 3.2 variant (default joint+task)")
    parser.add_argument("--videos", type=int, default=1, help="videos of the first N trials (default 1)")
    parser.add_argument("--out", type=Path, default=results / "grasp_empty", help="output folder")
    parser.add_argument("--no-video", action="store_true", help="skip the MP4s (no OpenGL needed)")
    parser.add_argument("--no-plots", action="store_true", help="skip the PNG figures")
    parser.add_argument("--gif", action="store_true", help="also write each video as a GIF")
    parser.add_argument("--cup", type=float, nargs=2, metavar=("X", "Y"), help="cup position [m] for every trial (with --trash)")
    parser.add_argument("--trash", type=float, nargs=2, metavar=("X", "Y"), help="bin position [m] for every trial (with --cup)")
    parser.add_argument("--allow-outside", action="store_true", help="accept placements outside the documented regions")
    add_condition_args(parser)
    add_debug_flag(parser)
    args = parser.parse_args(argv)
    level = condition_from_args(args)
    trials = args.trials if args.trials is not None else (10 if args.randomize_objects else 1)
    for name, value, low in (("--trials", trials, 1), ("--seed", args.seed, 0), ("--videos", args.videos, 0)):
        if value < low:
            raise CliError(f"{name}: expected an integer >= {low}, got {value}")
    if isinstance(args.demos, int) and args.demos < 1:
        raise CliError(f"--demos: expected a positive number or a .npz file, got {args.demos}")
    from lfd_sim import tasks

    task = tasks.get("grasp-empty")
    conditions = None
    if (args.cup is None) != (args.trash is None):
        raise CliError("--cup and --trash: give both or neither")
    if args.cup is not None:
        condition = task.condition_at({"cup": args.cup, "trash": args.trash})
        task.check_condition(condition, args.allow_outside)  # before any work: refuse outside the regions
        conditions = [condition] * trials
    out = prepare_out_dir(args.out)
    if args.no_video:
        physics_only()  # before MuJoCo loads: no OpenGL back end
    # forked before the heavy imports, so matplotlib loads on the other core while this process imports the rest
    with FigureServer() if not args.no_plots else contextlib.nullcontext() as figures:
        from lfd_sim.studies.experiment import run_grasp_empty
        from lfd_sim.sim.log import logging_into

        with logging_into(out):  # MuJoCo's warnings beside the results, not in the working folder
            m = run_grasp_empty(task, out, args.demos, args.seed, trials, args.randomize_objects,
                                video=not args.no_video, n_videos=args.videos, mode=args.mode, plots=not args.no_plots,
                                conditions=conditions, allow_outside=args.allow_outside, gif=args.gif, figures=figures,
                                level=level, log=lambda s: print(s, file=sys.stderr, flush=True))
    n_ok = sum(t["success"] for t in m["trials"])
    print(f"grasp and empty ({m['mode']}): success {n_ok}/{len(m['trials'])} = {m['success_rate']:.2f}, "
          f"teacher {sum(m['demo_success'])}/{m['n_demos']}, {m['wall_time_s']:.1f} s; wrote {out}/metrics.json")
    return 0

