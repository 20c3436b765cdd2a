"""How much data each method needs: success against the number of demonstrations, over demonstration sets.

    python experiments/data_efficiency.py [--task T] [--methods M ...] [--counts N ...] [--levels L ...]
                                          [--demo-sets K] [--trials N] [--seed S] [--workers W]
                                          [--out DIR] [--figures DIR] [--fresh]

For each level (default nominal and realistic) and each of K demonstration sets, the level's teacher
records the largest count once; the set of n is its first n, and every n is played on the set's same
placements (:mod:`lfd_sim.studies.data_efficiency`). Each method learns once per (n, set), timed, and
plays the placements. A rerun resumes what is on file in DIR (--fresh starts over). Writes
FIGURES/data_efficiency.md (rates with 95% over sets and the CMH p against full; learn and play cost),
data_efficiency.json and data_efficiency.png, by default into DIR. --methods takes outside methods
(package.module:function) as evaluate does; bc and bc-rnn need the robomimic extra.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from lfd_sim.commands.condition import parse_method_args
from lfd_sim.core.cli import CliError, atomic_write_json, atomic_write_text, prepare_out_dir
from lfd_sim.core.errors import InputError

RESULTS = Path("results")


def main(argv: list[str] | None = None, results: Path = RESULTS, prog: str | None = None) -> int:
    from lfd_sim import methods as method_registry
    from lfd_sim import tasks
    from lfd_sim.studies.data_efficiency import COUNTS, METHODS, Study, markdown, plot, run_study
    from lfd_sim.tasks.conditions import LEVELS, level

    parser = argparse.ArgumentParser(prog=prog, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--task", default=tasks.DEFAULT, help=f"a registered task whose trials share a set (default {tasks.DEFAULT})")
    parser.add_argument("--methods", nargs="+", default=list(METHODS),
                        help=f"methods (default {' '.join(METHODS)}; any of {' '.join(method_registry.names())} "
                             "or package.module:function)")
    parser.add_argument("--counts", type=int, nargs="+", default=list(COUNTS),
                        help=f"numbers of demonstrations, increasing (default {' '.join(map(str, COUNTS))})")
    parser.add_argument("--levels", nargs="+", default=["nominal", "realistic"], choices=list(LEVELS),
                        help="condition levels (default nominal realistic)")
    parser.add_argument("--demo-sets", type=int, default=3, metavar="K", help="demonstration sets per level (default 3)")
    parser.add_argument("--trials", type=int, default=5, help="placements per set (default 5)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", type=Path, default=results / "data_efficiency", help="the study's folder")
    parser.add_argument("--figures", type=Path, default=None, help="where the table, JSON and figure go (default OUT)")
    parser.add_argument("--fresh", action="store_true", help="rerun every trial instead of resuming")
    args, _ = parse_method_args(parser, argv, condition=False)
    if args.workers < 1:
        raise CliError(f"--workers: expected an integer >= 1, got {args.workers}")
    try:
        study = Study(task=args.task, methods=tuple(args.methods), counts=tuple(args.counts),
                      levels=tuple(level(name) for name in args.levels), demo_sets=args.demo_sets,
                      trials=args.trials, seed=args.seed)
    except InputError as exc:
        raise CliError(str(exc)) from None
    out = prepare_out_dir(args.out)
    figures = prepare_out_dir(args.figures or out)
    found = run_study(study, out, workers=args.workers, resume=not args.fresh,
                      log=lambda line: print(line, file=sys.stderr, flush=True))
    text = markdown(found)
    atomic_write_json(figures / "data_efficiency.json", found)
    atomic_write_text(figures / "data_efficiency.md", text)
    plot(found, figures / "data_efficiency.png")
    print(text, end="")
    print(f"wrote {figures / 'data_efficiency'}.md, .json, .png")
    return 0
