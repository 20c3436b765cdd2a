"""Experiment III: the LASA handwriting set, leave-one-out, five methods side by side.

    python experiments/lasa.py [--shapes NAME ...] [--methods hgp gp mean gmr promp] [--out DIR]
                               [--seed S] [--workers W]

For each shape, each of its 7 human demonstrations is held out in turn; the other 6 are resampled,
aligned with DTW to their medoid and learned by every method; the held-out one is scored against each
method's mean and predictive band (RMS, DTW distance, swept error area, coverage of the 50/80/95%
bands, NLPD). Writes DIR/lasa.json, DIR/lasa.md (mean / median / worst over shapes), DIR/lasa_grid.png
(demonstrations, means and 95% bands of the first fold) and DIR/lasa_calibration.png. Needs the
optional packages of the extras ``lasa`` and ``peers`` (pip install -e '.[lasa,peers]').
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from lfd_sim.core.runtime import configure_command_line

configure_command_line()  # first, before NumPy loads: one BLAS thread
from lfd_sim.core.cli import CliError, add_debug_flag, atomic_write_json, exit_now, prepare_out_dir, run  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def main(argv: list[str] | None = None) -> int:
    from lfd_sim.datasets.lasa import SHAPES
    from lfd_sim.methods.trajectory import METHODS

    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--shapes", nargs="+", default=list(SHAPES), help="LASA shape names (default all 30)")
    parser.add_argument("--methods", nargs="+", default=list(METHODS), help=f"default all: {' '.join(METHODS)}")
    parser.add_argument("--out", type=Path, default=ROOT / "results" / "lasa", help="output folder")
    parser.add_argument("--seed", type=int, default=0, help="seed of the GP and GMR fits (default 0)")
    parser.add_argument("--workers", type=int, default=2, help="processes, one shape at a time each (default 2)")
    add_debug_flag(parser)
    args = parser.parse_args(argv)
    bad = [s for s in args.shapes if s not in SHAPES]
    if bad:
        raise CliError(f"--shapes: unknown {bad}; valid: {', '.join(SHAPES)}")
    bad = [m for m in args.methods if m not in METHODS]
    if bad:
        raise CliError(f"--methods: unknown {bad}; valid: {', '.join(METHODS)}")
    if args.workers < 1 or args.seed < 0:
        raise CliError(f"--workers >= 1 and --seed >= 0 expected, got {args.workers}, {args.seed}")
    out = prepare_out_dir(args.out)
    from lfd_sim.core.atomic import atomic_path, atomic_write_text
    from lfd_sim.studies.lasa import markdown_table, plot_calibration, plot_grid, run_lasa

    start = time.perf_counter()
    result = run_lasa(args.shapes, args.methods, seed=args.seed, workers=args.workers)
    result["wall_time_s"] = time.perf_counter() - start
    table = markdown_table(result)
    atomic_write_json(out / "lasa.json", result)
    atomic_write_text(out / "lasa.md", table)
    with atomic_path(out / "lasa_grid.png", suffix=".png") as tmp:
        plot_grid(result, tmp)
    with atomic_path(out / "lasa_calibration.png", suffix=".png") as tmp:
        plot_calibration(result, tmp)
    print(table)
    print(f"{len(args.shapes)} shapes x {len(args.methods)} methods in {result['wall_time_s']:.1f} s; wrote {out}")
    return 0


if __name__ == "__main__":
    exit_now(run(main))
