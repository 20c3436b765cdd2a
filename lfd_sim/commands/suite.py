"""The whole suite at a level: every registered task x the methods, over demonstration sets, one table.

    python experiments/suite.py [--condition nominal|realistic|hard] [--set KNOB=VALUE ...] [--methods M ...]
                                [--tasks T ...] [--demo-sets K] [--trials N] [--seed S] [--workers W]
                                [--out DIR] [--figures DIR] [--fresh]

Each task is one harness evaluation in DIR/<task>/ (its trials.jsonl, summary.json, report.html); a rerun
resumes what is on file (--fresh starts over). Writes FIGURES/suite_<level>.md (method x task: rate, 95%
over sets, CMH p against full; the mean over tasks), suite_<level>.json and suite_<level>.png (a panel per
task, each set's rate as a dot), by default into DIR. --methods takes outside methods as evaluate does.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from lfd_sim.commands.condition import check_methods, parse_method_args
from lfd_sim.core.cli import CliError, atomic_write_json, atomic_write_text, prepare_out_dir

RESULTS = Path("results")
DEFAULT_METHODS = ("full", "task-only", "no-dtw", "homoscedastic", "gmr", "nearest-demo")


def main(argv: list[str] | None = None, results: Path = RESULTS, prog: str | None = None) -> int:
    from lfd_sim import methods as method_registry
    from lfd_sim import tasks
    from lfd_sim.studies.suite import markdown, plot_suite, run_suite

    parser = argparse.ArgumentParser(prog=prog, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--methods", nargs="+", default=list(DEFAULT_METHODS),
                        help=f"methods (default {' '.join(DEFAULT_METHODS)}; any of {' '.join(method_registry.names())} "
                             "or package.module:function)")
    parser.add_argument("--tasks", nargs="+", default=None, help=f"tasks (default all: {' '.join(tasks.names())})")
    parser.add_argument("--demo-sets", type=int, default=5, metavar="K", help="demonstration sets per task (default 5)")
    parser.add_argument("--trials", type=int, default=10, help="placements per set, task and method (default 10)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", type=Path, default=results / "suite", help="the tasks' evaluation folders")
    parser.add_argument("--figures", type=Path, default=None, help="where the table, JSON and figure go (default OUT)")
    parser.add_argument("--fresh", action="store_true", help="rerun every task instead of resuming")
    args, condition = parse_method_args(parser, argv)
    for name, value, low in (("--demo-sets", args.demo_sets, 1), ("--trials", args.trials, 1),
                             ("--seed", args.seed, 0), ("--workers", args.workers, 1)):
        if value < low:
            raise CliError(f"{name}: expected an integer >= {low}, got {value}")
    check_methods(args.methods)
    for t in args.tasks or []:
        if t not in tasks.names():
            raise CliError(f"--tasks: unknown task {t!r}; expected some of {list(tasks.names())}")
    out = prepare_out_dir(args.out)
    figures = prepare_out_dir(args.figures or out)
    found = run_suite(args.methods, out, condition, demo_sets=args.demo_sets, trials=args.trials, seed=args.seed,
                      workers=args.workers, task_names=args.tasks, resume=not args.fresh,
                      log=lambda line: print(line, file=sys.stderr, flush=True))
    stem = f"suite_{condition.name.replace('+', '__').replace('=', '-')}"
    text = markdown(found)
    atomic_write_json(figures / f"{stem}.json", found)
    atomic_write_text(figures / f"{stem}.md", text)
    plot_suite(found, figures / f"{stem}.png")
    print(text, end="")
    print(f"wrote {figures / stem}.md, .json, .png")
    return 0
