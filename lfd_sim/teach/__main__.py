"""Record scripted kinesthetic demonstrations to a .npz file.

    python -m lfd_sim.teach figure-eight --demos 4 --seed 0 --out demos.npz
    python -m lfd_sim.teach grasp-empty --demos 4 --seed 0 --out demos.npz --plot
    python -m lfd_sim.teach grasp-empty --profile worse --out worse.npz   (or --condition hard)

The teacher of a level is the only part of it that applies here; the rest acts at reproduction.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from lfd_sim.core.runtime import configure_command_line

configure_command_line()  # first, before NumPy and MuJoCo load: one BLAS thread, EGL without a display
from lfd_sim.core.cli import CliError, Progress, add_debug_flag, prepare_out_dir, run  # noqa: E402
from lfd_sim import tasks  # noqa: E402
from lfd_sim.data.demofile import describe, save_demonstrations  # noqa: E402
from lfd_sim.commands.condition import add_condition_args, condition_from_args  # noqa: E402
from lfd_sim.teach.profiles import NAMES  # noqa: E402
from dataclasses import replace  # noqa: E402
from lfd_sim.sim.log import logging_into  # noqa: E402


def main(argv: list[str] | None = None, prog: str = "python -m lfd_sim.teach") -> int:
    parser = argparse.ArgumentParser(prog=prog, description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("task", choices=tasks.names())
    parser.add_argument("--demos", type=int, default=4, help="number of demonstrations (default 4)")
    parser.add_argument("--seed", type=int, default=0, help="master seed (default 0)")
    parser.add_argument("--out", type=Path, default=Path("demos.npz"), help="output .npz (default demos.npz)")
    parser.add_argument("--plot", action="store_true", help="also write a plot of the demonstrations next to the file")
    parser.add_argument("--profile", choices=NAMES, default=None,
                        help="the teacher's skill (default: the --condition level's, nominal: proficient, today's)")
    add_condition_args(parser)
    add_debug_flag(parser)
    args = parser.parse_args(argv)
    level = condition_from_args(args)
    if args.profile is not None:
        level = replace(level, teacher=args.profile)
    if args.demos < 1:
        raise CliError(f"--demos: expected a positive number, got {args.demos}")
    if args.seed < 0:
        raise CliError(f"--seed: expected a non-negative integer, got {args.seed}")
    task = tasks.get(args.task)
    if args.profile is not None and "teacher" not in task.knobs:
        raise CliError(f"--profile {args.profile}: task {args.task}'s teacher has no profiles (the tasks with "
                       f"teacher profiles: {', '.join(tasks.acting_on('teacher'))})")
    if level.teacher != "proficient" and "teacher" not in task.knobs:
        print(f"note: the level's teacher {level.teacher} does not act on task {args.task} (it has no teacher "
              "profiles; lfd-sim conditions)", file=sys.stderr)
    note_unused_settings(args.settings)
    progress = Progress(f"teach {args.task}", args.demos)

    with logging_into(prepare_out_dir(args.out.resolve().parent)):  # MuJoCo's warnings beside the file
        demos = task.demonstrations(args.demos, seed=args.seed, progress=progress, **task.teacher_options(level))
    path = save_demonstrations(args.out, demos)
    if args.plot:
        from lfd_sim.viz.plots import plot_demonstrations  # matplotlib only when asked (its import is 0.3 s)

        plot_demonstrations(demos, path.with_suffix(".png"))
    summary = task.teacher_summary(demos)
    print(f"wrote {path}: {describe(demos)}" + (f", {summary}" if summary else ""))
    return 0


def note_unused_settings(settings: list[str]) -> list[str]:
    """A note on stderr for each ``--set`` knob other than the teacher: it acts when a method's trials are
    played, not on the demonstrations recorded here (they are as they would be without it); returned."""
    notes = []
    for item in settings:
        knob = item.partition("=")[0].strip()
        if knob != "teacher":
            notes.append(f"note: --set {item} acts on trials, not on demonstrations; it is ignored here "
                         "(only the teacher applies: lfd-sim conditions)")
            print(notes[-1], file=sys.stderr)
    return notes


if __name__ == "__main__":
    sys.exit(run(main))
