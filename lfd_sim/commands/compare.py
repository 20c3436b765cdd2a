"""Compare methods across runs in one table: a method-by-level view of several harness runs.

    lfd-sim compare RUN [RUN ...] [--out DIR]
    lfd-sim compare --levels nominal realistic hard --methods full mymodule:learn [--task T] [--trials N]
                    [--demo-sets K] [--demos N] [--seed S] [--workers W] [--method-path DIR] [--out DIR]

The first form reads the runs that ``lfd-sim evaluate --out RUN`` wrote (each RUN's summary.json); the
second runs the harness once per level into DIR/<level> (continuing what is there: a rerun plays
nothing new) and compares those. Writes DIR/compare.md (a row per method, a column per run: successes,
the interval, the p-value against full on that run's sets and placements, the failures), compare.json
and compare.png (default DIR: results/compare). Every number is the run's own
(:mod:`lfd_sim.studies.compare`).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from lfd_sim.commands.condition import check_methods, parse_method_args
from lfd_sim.core.cli import CliError, atomic_write_json, atomic_write_text, prepare_out_dir
from lfd_sim.core.errors import InputError

RESULTS = Path("results")


def main(argv: list[str] | None = None, results: Path = RESULTS, prog: str | None = None) -> int:
    from lfd_sim import tasks
    from lfd_sim.studies import compare
    from lfd_sim.tasks.conditions import LEVELS, level

    parser = argparse.ArgumentParser(prog=prog, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("runs", nargs="*", type=Path, metavar="RUN", help="harness run folders (each with summary.json)")
    parser.add_argument("--levels", nargs="+", choices=list(LEVELS), default=None,
                        help="run the harness at these levels first (into OUT/<level>) and compare them")
    parser.add_argument("--methods", nargs="+", default=None, help="with --levels: the methods (default the task's)")
    parser.add_argument("--task", choices=tasks.names(), default="grasp-empty", help="with --levels (default grasp-empty)")
    parser.add_argument("--trials", type=int, default=10, help="with --levels: placements per set (default 10)")
    parser.add_argument("--demo-sets", type=int, default=3, metavar="K", help="with --levels: sets (default 3)")
    parser.add_argument("--demos", type=int, default=4, help="with --levels: demonstrations per set (default 4)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--no-plots", action="store_true", help="with --levels: no figures or videos in the runs")
    parser.add_argument("--out", type=Path, default=results / "compare", help="output folder")
    args, _ = parse_method_args(parser, argv, condition=False)
    if bool(args.runs) == bool(args.levels):
        raise CliError("give run folders (RUN ...) or --levels LEVEL ... to run, one of the two")
    out = prepare_out_dir(args.out)
    if args.levels:
        from lfd_sim.eval.harness import EvalConfig, evaluate

        for name, value, low in (("--trials", args.trials, 1), ("--demo-sets", args.demo_sets, 1),
                                 ("--demos", args.demos, 2), ("--workers", args.workers, 1), ("--seed", args.seed, 0)):
            if value < low:
                raise CliError(f"{name}: expected an integer >= {low}, got {value}")
        methods = args.methods or list(tasks.get(args.task).default_methods)
        check_methods(methods)
        args.runs = []
        for i, name in enumerate(args.levels, start=1):
            print(f"[compare] {i}/{len(args.levels)}: level {name}", flush=True)
            config = EvalConfig(args.task, tuple(methods), args.trials, args.seed, args.demos, args.workers, None,
                                level(name, []), args.demo_sets)
            evaluate(config, out / name, resume=(out / name / "trials.jsonl").exists(), plots=not args.no_plots)
            args.runs.append(out / name)
    try:
        result = compare.compare([(p, compare.load_run(p)) for p in args.runs])
    except InputError as exc:
        raise CliError(str(exc)) from None
    atomic_write_json(out / "compare.json", result)
    atomic_write_text(out / "compare.md", compare.markdown(result))
    compare.plot(result, out / "compare.png")
    print((out / "compare.md").read_text(), end="")
    print(f"wrote {out}/compare.md, compare.json, compare.png")
    return 0
