"""Evaluate methods on many trials with confidence intervals: baselines and ablations in one harness.

    python experiments/evaluate.py [--task TASK] [--methods M ...] [--trials N]
                                   [--seed S] [--workers W] [--out DIR] [--resume | --fresh]
                                   [--scheduler local|tcp://host:port] [--demos N|FILE] [--report-videos N]
                                   [--condition LEVEL] [--set KNOB=VALUE ...]
                                   [--demo-sets K] [--only-trial I] [--method-path DIR ...]

TASK: any registered task (the --task choices below; ``lfd-sim list``); LEVEL: a named level
(the --condition choices below), each knob changed from it with --set.

Writes DIR/trials.jsonl (one line per finished trial), DIR/summary.json, DIR/summary.md,
DIR/success.png, DIR/failures.png and DIR/report.html (the table, the plots, videos of N successes
and of one trial per failure reason under DIR/report/, each trial's seed, condition and rerun command). Built-in methods: full joint-only task-only homoscedastic
no-dtw nearest-demo gmr bc bc-rnn replay-ceiling (gmr, bc and bc-rnn need an extra); any other as package.module:function (docs/how-to/plug-in.md, "Bring your
own method"; its learn function returns a plan's policy or a controller, "A controller instead of a plan")
or through an installed package's entry point group lfd_sim.methods.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from lfd_sim.commands.condition import check_methods, note_idle_knobs, parse_method_args
from lfd_sim.core.cli import CliError, demos_arg, prepare_out_dir

RESULTS = Path("results")  # relative to the working folder; the experiments/ scripts pass the repository's


def _trials_on_file(out: Path) -> int:
    """How many trial records ``out``'s trials.jsonl holds (0: no earlier run to lose)."""
    path = out / "trials.jsonl"
    if not path.is_file():
        return 0
    with open(path, "rb") as f:
        return sum(1 for line in f if line.strip())


def main(argv: list[str] | None = None, results: Path = RESULTS, prog: str | None = None) -> int:
    from lfd_sim import methods as method_registry
    from lfd_sim import tasks
    from lfd_sim.eval.harness import EvalConfig, evaluate
    from lfd_sim.tasks.grasp_empty.scene import NOVELTY, NOVELTY_DEMOS

    defaults = "; ".join(f"{t}: {' '.join(tasks.get(t).default_methods)}" for t in tasks.names())
    parser = argparse.ArgumentParser(prog=prog, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--task", choices=tasks.names(), default="grasp-empty")
    parser.add_argument("--methods", nargs="+", default=None,
                        help=f"methods to compare: built-in or installed ({' '.join(method_registry.names())}) or "
                             f"an import path package.module:function (default {defaults})")
    parser.add_argument("--trials", type=int, default=20,
                        help="trials per method and demonstration set: new placements (default 20)")
    parser.add_argument("--demo-sets", type=int, default=1, metavar="K",
                        help="independent demonstration sets, each with its own teacher seed drawn from --seed and "
                             "its own --trials placements; the summary gives each set's rate and an interval over "
                             "sets (default 1)")
    parser.add_argument("--only-trial", type=int, default=None, metavar="I",
                        help="run only trial I (< --trials) of each method and set: that trial alone, the same record "
                             "(report.html's rerun commands use it)")
    parser.add_argument("--seed", type=int, default=0, help="master seed of demonstrations and placements (default 0)")
    parser.add_argument("--workers", type=int, default=2, help="worker processes (default 2)")
    parser.add_argument("--out", type=Path, default=results / "evaluate", help="output folder")
    again = parser.add_mutually_exclusive_group()
    again.add_argument("--resume", action="store_true", help="skip the trials already in OUT/trials.jsonl")
    again.add_argument("--fresh", action="store_true", help="replace the results already in OUT")
    parser.add_argument("--scheduler", default=None,
                        help="run on Dask: 'local' (a LocalCluster of --workers) or a scheduler address tcp://host:port")
    parser.add_argument("--demos", type=demos_arg, default=4,
                        help="number of demonstrations to record, or a .npz file (default 4; figure-eight: per trial); "
                             f"trial placements keep each object at least {100 * NOVELTY:.0f} cm from where it stood in the "
                             f"set's first {NOVELTY_DEMOS} (the novelty rule)")
    parser.add_argument("--no-plots", action="store_true", help="skip the PNG figures and the report's videos")
    parser.add_argument("--report-videos", type=int, default=2,
                        help="successes with a video in report.html (default 2; each failure reason gets one too; 0: none)")
    args, condition = parse_method_args(parser, argv)
    note_idle_knobs(args.task, args.settings)
    methods = args.methods or list(tasks.get(args.task).default_methods)
    check_methods(methods)
    for name, value, low in (("--trials", args.trials, 1), ("--seed", args.seed, 0), ("--workers", args.workers, 1),
                             ("--demo-sets", args.demo_sets, 1)):
        if value < low:
            raise CliError(f"{name}: expected an integer >= {low}, got {value}")
    if isinstance(args.demos, int) and args.demos < 2:
        raise CliError(f"--demos: expected at least 2 demonstrations or a .npz file, got {args.demos}")
    if isinstance(args.demos, Path):
        args.demos = str(args.demos)  # EvalConfig keeps it as text (it goes into run.json)
    if isinstance(args.demos, str) and not Path(args.demos).is_file():
        raise CliError(f"--demos: {args.demos!r} is neither a number nor an existing .npz file")
    if args.only_trial is not None and not 0 <= args.only_trial < args.trials:
        raise CliError(f"--only-trial: expected a trial index in [0, {args.trials - 1}] for --trials {args.trials}, "
                       f"got {args.only_trial}")
    if isinstance(args.demos, str) and args.demo_sets > 1:
        raise CliError(f"--demos {args.demos}: a file is one demonstration set; --demo-sets {args.demo_sets} records "
                       f"its own sets (give a number of demonstrations)")
    out = prepare_out_dir(args.out)
    earlier = _trials_on_file(out)
    if earlier and not (args.resume or args.fresh):
        raise CliError(f"--out {out}: holds {earlier} trials of an earlier run (trials.jsonl); --resume continues it, "
                       f"--fresh replaces it, or give another --out")
    config = EvalConfig(args.task, tuple(methods), args.trials, args.seed, args.demos, args.workers, args.scheduler,
                        condition, args.demo_sets, args.only_trial)
    if args.report_videos < 0:
        raise CliError(f"--report-videos: expected an integer >= 0, got {args.report_videos}")
    result = evaluate(config, out, resume=args.resume, plots=not args.no_plots, report_videos=args.report_videos)
    print((out / "summary.md").read_text(), end="")
    print(f"wrote {out}/summary.json, summary.md, report.html, trials.jsonl ({len(result.records)} trials)")
    return 0

