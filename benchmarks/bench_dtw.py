"""Speed of lfd_sim.dtw and lfd_sim.align next to established DTW libraries.

Times ``dtw`` on 100 x 100 and 1000 x 1000 sequences with 9 dimensions, ``align`` on
4 demonstrations of 1000 samples x 9 dimensions, the coarse medoid's distances of 64 pairs
(``dtw`` one at a time against ``dtw_distances`` swept together), and, measured in the same run when
installed, dtaidistance's C implementation (``dtw_ndim.distance``) and dtw-python
(``dtw(..., step_pattern="symmetric1")``). Prints a Markdown table and writes it with
the machine's description to benchmarks/RESULTS_dtw.md.

Cost definitions differ: lfd_sim (Eq. 3.15) and dtw-python's symmetric1 sum the
Euclidean point distances along the path, so their distances must agree exactly;
dtaidistance sums *squared* Euclidean distances and returns the square root of the
total, so it is compared with ``sqrt(lfd_sim.dtw(..., distance=squared Euclidean))``.

Usage: python benchmarks/bench_dtw.py [--repeats 5]
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
from pathlib import Path

import numpy as np
from scipy.spatial.distance import cdist

import lfd_sim
from _machine import best_time, cpu_model  # noqa: E402  (benchmarks/ is on sys.path for its scripts)

RESULTS = Path(__file__).resolve().parent / "RESULTS_dtw.md"


def sqeuclidean(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    return cdist(x, y, "sqeuclidean")




def bench_pair(n: int, dim: int, repeats: int, rng: np.random.Generator) -> list[str]:
    a, b = rng.standard_normal((n, dim)), rng.standard_normal((n, dim))
    t_ours, ours = best_time(lambda: lfd_sim.dtw(a, b), repeats, warmup=True)
    rows = [f"| dtw {n}x{n}x{dim} | lfd_sim.dtw (distance + path) | {t_ours * 1e3:.2f} | 1.00 | d = {ours.distance:.6f} |"]
    try:
        from dtw import dtw as dtw_python
    except ImportError:
        rows.append(f"| dtw {n}x{n}x{dim} | dtw-python (not installed) | - | - | - |")
    else:
        t, res = best_time(lambda: dtw_python(a, b, dist_method="euclidean", step_pattern="symmetric1"), repeats, warmup=True)
        agree = abs(res.distance - ours.distance) <= 1e-9 * ours.distance
        rows.append(
            f"| dtw {n}x{n}x{dim} | dtw-python 1.x symmetric1 (distance + path) | {t * 1e3:.2f} | {t / t_ours:.2f} "
            f"| d = {res.distance:.6f}, {'agrees' if agree else 'DIFFERS'} |"
        )
    try:
        from dtaidistance import dtw_ndim
    except ImportError:
        rows.append(f"| dtw {n}x{n}x{dim} | dtaidistance (not installed) | - | - | - |")
    else:
        t, dist = best_time(lambda: dtw_ndim.distance(a, b, use_c=True), repeats, warmup=True)
        sq = float(np.sqrt(lfd_sim.dtw(a, b, distance=sqeuclidean).distance))
        agree = abs(dist - sq) <= 1e-9 * sq
        rows.append(
            f"| dtw {n}x{n}x{dim} | dtaidistance C dtw_ndim.distance (distance only) | {t * 1e3:.2f} | {t / t_ours:.2f} "
            f"| d = {dist:.6f} vs lfd_sim sqrt(sq. cost) {sq:.6f}, {'agrees' if agree else 'DIFFERS'} |"
        )
    return rows


def bench_align(repeats: int, rng: np.random.Generator) -> list[str]:
    u = np.linspace(0.0, 1.0, 1000)
    base = np.stack([np.sin(2 * np.pi * (k + 1) * u / 3 + k) for k in range(9)], axis=1)  # (1000, 9)
    demos = []
    for d in rng.integers(0, 200, 4):
        demos.append(np.r_[np.repeat(base[:1], d, axis=0), base][:1000] + 0.01 * rng.standard_normal((1000, 9)))
    t, res = best_time(lambda: lfd_sim.align(demos, T=100), repeats, warmup=True)
    return [f"| align 4 x 1000x9 (medoid: 6 DTWs) | lfd_sim.align | {t * 1e3:.2f} | - | reference = {res.reference} |"]


def bench_medoid(repeats: int, rng: np.random.Generator, pairs: int = 64) -> list[str]:
    """The coarse medoid's work: distances of many 200 x 200 x 5 pairs, one DTW at a time and swept together."""
    from lfd_sim.learn.align import MEDOID_LENGTH
    from lfd_sim.learn.dtw import dtw_distances

    a, b = np.cumsum(rng.standard_normal((2, pairs, MEDOID_LENGTH, 5)), axis=2)
    t_one, one = best_time(lambda: [lfd_sim.dtw(x, y).distance for x, y in zip(a, b)], repeats, warmup=True)
    t_all, swept = best_time(lambda: dtw_distances(a, b), repeats, warmup=True)
    same = "the same bit for bit" if np.array_equal(swept, one) else "DIFFER"
    case = f"medoid {pairs} pairs {MEDOID_LENGTH}x{MEDOID_LENGTH}x5"
    return [f"| {case} | lfd_sim.dtw, one pair at a time (distance + path) | {t_one * 1e3:.2f} | 1.00 | - |",
            f"| {case} | lfd_sim.learn.dtw.dtw_distances, swept together (distances) | {t_all * 1e3:.2f} | "
            f"{t_all / t_one:.2f} | {same} |"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5, help="timed calls per case (best is reported)")
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    rows = ["| case | implementation | time [ms] | ratio to lfd_sim | distance check |", "|---|---|---|---|---|"]
    rows += bench_pair(100, 9, args.repeats, rng)
    rows += bench_pair(1000, 9, args.repeats, rng)
    rows += bench_align(args.repeats, rng)
    rows += bench_medoid(args.repeats, rng)
    table = "\n".join(rows)
    print(table)
    versions = [f"python {platform.python_version()}", f"numpy {np.__version__}"]
    for mod in ("scipy", "dtaidistance", "dtw"):
        try:
            versions.append(f"{mod} {__import__(mod).__version__}")
        except (ImportError, AttributeError):
            pass
    text = (
        "# DTW benchmark\n\n"
        f"Command: `python benchmarks/bench_dtw.py --repeats {args.repeats}` (best of {args.repeats} after a warm-up call)\n\n"
        f"Machine: {cpu_model()}, nproc {os.cpu_count()}, {platform.system()} {platform.machine()}; "
        f"{', '.join(versions)}\n\n"
        f"{table}\n\n"
        "Ratio > 1 means the library is slower than lfd_sim. lfd_sim and dtw-python's symmetric1 use the\n"
        "same cost (sum of Euclidean distances, Eq. 3.15); dtaidistance accumulates squared Euclidean\n"
        "distances and returns the square root, so it is checked against lfd_sim with a squared-Euclidean\n"
        "local cost. dtaidistance's `distance` computes no path and keeps only two rows of the matrix.\n"
    )
    RESULTS.write_text(text)
    print(f"\nwrote {RESULTS.relative_to(Path.cwd()) if RESULTS.is_relative_to(Path.cwd()) else RESULTS}", file=sys.stderr)


if __name__ == "__main__":
    main()
