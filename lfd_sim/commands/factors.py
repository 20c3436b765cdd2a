"""Which factor breaks a method: the named levels, and success against each factor of a level alone.

    python experiments/factors.py [--factors levels teacher perception calibration dynamics objects]
                                  [--methods M ...] [--trials N] [--seed S] [--workers W] [--out DIR]
                                  [--figures DIR] [--fresh] [--demo-sets K]

Each point (the nominal level with one factor's knobs set as at realistic, at hard, beyond) is one
harness evaluation in DIR/<level name>/ (its trials.jsonl, summary.json, report.html); a rerun resumes
what is on file (--fresh starts over). Writes FIGURES/factors.json (merged by factor: a run of some
factors keeps the others'), FIGURES/factors.md (a table per factor) and FIGURES/factors.png (a panel
per factor), by default into DIR. 50 placements and 5 methods per point take about 3 minutes on two cores.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from lfd_sim.commands.condition import check_methods, parse_method_args
from lfd_sim.core.cli import CliError, atomic_write_json, atomic_write_text, prepare_out_dir

RESULTS = Path("results")
DEFAULT_METHODS = ("full", "task-only", "no-dtw", "gmr")


def main(argv: list[str] | None = None, results: Path = RESULTS, prog: str | None = None) -> int:
    from lfd_sim import methods as method_registry
    from lfd_sim.studies.factors import FACTORS, markdown, run_factors

    parser = argparse.ArgumentParser(prog=prog, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--factors", nargs="+", default=list(FACTORS), help=f"which (default all: {' '.join(FACTORS)})")
    parser.add_argument("--methods", nargs="+", default=list(DEFAULT_METHODS),
                        help=f"methods (default {' '.join(DEFAULT_METHODS)}; any of {' '.join(method_registry.names())} "
                             "or package.module:function)")
    parser.add_argument("--trials", type=int, default=50,
                        help="placements per point, method and demonstration set (default 50)")
    parser.add_argument("--demo-sets", type=int, default=1, metavar="K",
                        help="independent demonstration sets per point, each with its own --trials placements (default 1)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", type=Path, default=results / "factors", help="the points' evaluation folders")
    parser.add_argument("--figures", type=Path, default=None,
                        help="where factors.json, factors.md and factors.png go (default OUT; the docs': docs/figures)")
    parser.add_argument("--fresh", action="store_true", help="rerun every point instead of resuming")
    args, _ = parse_method_args(parser, argv, condition=False)
    bad = [f for f in args.factors if f not in FACTORS]
    if bad:
        raise CliError(f"--factors: unknown {bad}; valid: {list(FACTORS)}")
    if args.trials < 1 or args.workers < 1 or args.seed < 0 or args.demo_sets < 1:
        raise CliError(f"expected --trials >= 1, --workers >= 1, --seed >= 0, --demo-sets >= 1; got {args.trials}, "
                       f"{args.workers}, {args.seed}, {args.demo_sets}")
    check_methods(args.methods)
    out = prepare_out_dir(args.out)
    figures = prepare_out_dir(args.figures or out)
    found = run_factors("grasp-empty", args.factors, args.methods, out, trials=args.trials, seed=args.seed,
                        workers=args.workers, resume=not args.fresh, demo_sets=args.demo_sets)
    store = figures / "factors.json"
    merged = json.loads(store.read_text()) if store.exists() else {}
    merged = {**merged, **found}
    merged = {f: merged[f] for f in FACTORS if f in merged}  # the documented order
    atomic_write_json(store, merged)
    atomic_write_text(figures / "factors.md", markdown(merged))
    from lfd_sim.viz.sweep_plots import plot_factors, plot_sets

    plot_factors(merged, figures / "factors.png")
    written = [store, figures / "factors.md", figures / "factors.png"]
    if "levels" in found and args.demo_sets > 1:  # the per-set spread of the discrimination table
        written.append(plot_sets(found["levels"], figures / "levels_sets.png"))
    print(markdown(found), end="")
    print("wrote " + ", ".join(str(p) for p in written))
    return 0
