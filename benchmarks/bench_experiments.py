"""Wall time of the experiment commands end to end, as a user runs them (each a fresh process).

    python benchmarks/bench_experiments.py [--repeats 5]

Prints a Markdown table (median and range of the repeats) and writes it to
benchmarks/RESULTS_experiments.md with the machine it ran on.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from _machine import cpu_model  # noqa: E402  (benchmarks/ is on sys.path for its scripts)

from lfd_sim.core.atomic import atomic_write_text

ROOT = Path(__file__).resolve().parents[1]

CASES = [
    ("figure eight, with video", ["experiments/figure_eight.py"], None),
    ("figure eight, --no-video", ["experiments/figure_eight.py", "--no-video"], None),
    ("figure eight, --no-video --no-plots", ["experiments/figure_eight.py", "--no-video", "--no-plots"], None),
    ("grasp and empty, 10 random trials, --no-video --no-plots",
     ["experiments/grasp_empty.py", "--randomize-objects", "--trials", "10", "--no-video", "--no-plots"], "trials"),
]




def cpu_reference(n: int = 3_000_000) -> float:
    """Seconds for a fixed pure-Python loop: how fast this (shared, virtual) machine runs right now."""
    t0 = time.perf_counter()
    s = 0
    for i in range(n):
        s += i
    return time.perf_counter() - t0


def run_case(cmd: list[str], env: dict[str, str], per_trial: str | None) -> tuple[float, list[float]]:
    """Wall time [s] of one fresh run of ``cmd`` and, for the grasp case, its trials' wall times."""
    with tempfile.TemporaryDirectory() as out:
        t0 = time.perf_counter()
        subprocess.run([sys.executable, *cmd, "--out", out], cwd=ROOT, check=True, env=env,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        wall = time.perf_counter() - t0
        trials = [t["wall_time_s"] for t in json.loads((Path(out) / "metrics.json").read_text())["trials"]] \
            if per_trial else []
    return wall, trials


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=5, help="rounds; each runs every case once (default 5)")
    args = parser.parse_args()
    if args.repeats < 1:
        parser.error(f"--repeats: expected >= 1, got {args.repeats}")
    # As a user's Python runs: with its bytecode cache (some sandboxes set PYTHONDONTWRITEBYTECODE, which
    # recompiles lfd_sim's modules at every start, about 0.1-0.2 s) and after one untimed warm-up run.
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    for _, cmd, per_trial in CASES:
        run_case(cmd, env, per_trial)
    walls: dict[str, list[float]] = {label: [] for label, _, _ in CASES}
    trial_times: list[float] = []
    refs = []
    # rounds, each running every case once: a slow spell of the shared machine falls on all cases alike
    for r in range(args.repeats):
        refs.append(cpu_reference())
        for label, cmd, per_trial in CASES:
            wall, trials = run_case(cmd, env, per_trial)
            walls[label].append(wall)
            trial_times += trials
        print(f"round {r + 1}/{args.repeats}: " + ", ".join(f"{w[-1]:.2f}" for w in walls.values())
              + f" s (reference loop {refs[-1]:.3f} s)", file=sys.stderr, flush=True)
    rows = []
    for label, _, per_trial in CASES:
        w = walls[label]
        extra = (f"; one trial {statistics.median(trial_times):.2f} s (median of {len(trial_times)}, "
                 f"max {max(trial_times):.2f} s)") if per_trial and trial_times else ""
        rows.append(f"| {label} | {statistics.median(w):.2f} | {min(w):.2f}-{max(w):.2f}{extra} |")
    table = "\n".join(["| command | median wall time [s] | range [s] |", "|---|---|---|", *rows])
    import mujoco
    import numpy

    machine = (f"{os.cpu_count()} cores ({cpu_model()}), Linux {platform.machine()}, Python {platform.python_version()}, "
               f"numpy {numpy.__version__}, mujoco {mujoco.__version__}, MUJOCO_GL={os.environ.get('MUJOCO_GL', 'egl')} "
               f"(Mesa llvmpipe)")
    speed = (f"Machine speed while it ran: a fixed pure-Python loop took {statistics.median(refs):.3f} s "
             f"(median; {min(refs):.3f}-{max(refs):.3f} s over the rounds). This virtual machine's speed varies by "
             f"up to 1.5x from minute to minute; the rounds interleave the cases so that a slow spell falls on all.")
    text = (f"# Experiment wall times\n\nCommand: `python benchmarks/bench_experiments.py --repeats {args.repeats}` "
            f"(each case a fresh process, as a user runs it: bytecode cache on, one untimed warm-up run of each "
            f"first, then {args.repeats} rounds of every case).\n\nMachine: {machine}\n\n{speed}\n\n{table}\n")
    atomic_write_text(ROOT / "benchmarks" / "RESULTS_experiments.md", text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
