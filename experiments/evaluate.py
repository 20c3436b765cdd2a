"""Evaluate methods on many trials with confidence intervals: baselines and ablations in one harness.

    python experiments/evaluate.py [--task grasp-empty|figure-eight] [--methods M ...] [--trials N]
                                   [--seed S] [--workers W] [--out DIR] [--resume]
                                   [--scheduler local|tcp://host:port] [--demos N|FILE]

Writes DIR/trials.jsonl (one line per finished trial), DIR/summary.json, DIR/summary.md and
DIR/success.png, DIR/failures.png. Grasp-empty methods: full joint-only task-only homoscedastic
no-dtw nearest-demo gmr replay-ceiling; figure-eight: full homoscedastic no-dtw.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from lfd_sim.core.runtime import configure_command_line

configure_command_line()  # first, before NumPy and MuJoCo load: one BLAS thread, EGL without a display
from lfd_sim.core.cli import CliError, add_debug_flag, demos_arg, prepare_out_dir, run  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def main(argv: list[str] | None = None) -> int:
    from lfd_sim.eval.harness import DEFAULT_METHODS, FIGURE_EIGHT_DEFAULT_METHODS, EvalConfig, evaluate
    from lfd_sim.eval.trials import methods_for

    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--task", choices=("grasp-empty", "figure-eight"), default="grasp-empty")
    parser.add_argument("--methods", nargs="+", default=None,
                        help=f"methods to compare (default grasp-empty: {' '.join(DEFAULT_METHODS)}; "
                             f"figure-eight: {' '.join(FIGURE_EIGHT_DEFAULT_METHODS)})")
    parser.add_argument("--trials", type=int, default=20, help="trials per method (default 20)")
    parser.add_argument("--seed", type=int, default=0, help="master seed of demonstrations and placements (default 0)")
    parser.add_argument("--workers", type=int, default=2, help="worker processes (default 2)")
    parser.add_argument("--out", type=Path, default=ROOT / "results" / "evaluate", help="output folder")
    parser.add_argument("--resume", action="store_true", help="skip the trials already in OUT/trials.jsonl")
    parser.add_argument("--scheduler", default=None,
                        help="run on Dask: 'local' (a LocalCluster of --workers) or a scheduler address tcp://host:port")
    parser.add_argument("--demos", type=demos_arg, default=4,
                        help="number of demonstrations to record, or a .npz file (default 4; figure-eight: per trial)")
    parser.add_argument("--no-plots", action="store_true", help="skip the PNG figures")
    add_debug_flag(parser)
    args = parser.parse_args(argv)
    methods = args.methods or list(DEFAULT_METHODS if args.task == "grasp-empty" else FIGURE_EIGHT_DEFAULT_METHODS)
    valid = list(methods_for(args.task))
    bad = [m for m in methods if m not in valid]
    if bad:
        raise CliError(f"--methods: unknown for {args.task}: {bad}; valid: {valid}")
    for name, value, low in (("--trials", args.trials, 1), ("--seed", args.seed, 0), ("--workers", args.workers, 1)):
        if value < low:
            raise CliError(f"{name}: expected an integer >= {low}, got {value}")
    if isinstance(args.demos, int) and args.demos < 2:
        raise CliError(f"--demos: expected at least 2 demonstrations or a .npz file, got {args.demos}")
    if isinstance(args.demos, Path):
        args.demos = str(args.demos)  # EvalConfig keeps it as text (it goes into run.json)
    if isinstance(args.demos, str) and not Path(args.demos).is_file():
        raise CliError(f"--demos: {args.demos!r} is neither a number nor an existing .npz file")
    out = prepare_out_dir(args.out)
    config = EvalConfig(args.task, tuple(methods), args.trials, args.seed, args.demos, args.workers, args.scheduler)
    result = evaluate(config, out, resume=args.resume, plots=not args.no_plots)
    print((out / "summary.md").read_text(), end="")
    print(f"wrote {out}/summary.json, summary.md, trials.jsonl ({len(result.records)} trials)")
    return 0


if __name__ == "__main__":
    sys.exit(run(main))
