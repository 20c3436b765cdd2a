"""Wall time of the experiment commands end to end, as a user runs them (each a fresh process).

    python benchmarks/bench_experiments.py [--repeats 3]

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

ROOT = Path(__file__).resolve().parents[1]

CASES = [
    ("figure eight, with video", ["experiments/figure_eight.py"], None),
    ("figure eight, --no-video", ["experiments/figure_eight.py", "--no-video"], None),
    ("figure eight, --no-video --no-plots", ["experiments/figure_eight.py", "--no-video", "--no-plots"], None),
    ("grasp and empty, 10 random trials, --no-video --no-plots",
     ["experiments/grasp_empty.py", "--randomize-objects", "--trials", "10", "--no-video", "--no-plots"], "trials"),
]




def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    rows = []
    # As a user's Python runs: with its bytecode cache (some sandboxes set PYTHONDONTWRITEBYTECODE, which
    # recompiles lfd_sim's modules at every start, about 0.1-0.2 s) and after one untimed warm-up run.
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    for label, cmd, per_trial in CASES:
        walls, trial_times = [], []
        with tempfile.TemporaryDirectory() as out:
            subprocess.run([sys.executable, *cmd, "--out", out], cwd=ROOT, check=True, env=env,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        for _ in range(args.repeats):
            with tempfile.TemporaryDirectory() as out:
                t0 = time.perf_counter()
                subprocess.run([sys.executable, *cmd, "--out", out], cwd=ROOT, check=True, env=env,
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                walls.append(time.perf_counter() - t0)
                if per_trial:
                    m = json.loads((Path(out) / "metrics.json").read_text())
                    trial_times += [t["wall_time_s"] for t in m["trials"]]
        extra = (f"; one trial {statistics.median(trial_times):.2f} s (median of {len(trial_times)}, "
                 f"max {max(trial_times):.2f} s)") if trial_times else ""
        rows.append(f"| {label} | {statistics.median(walls):.2f} | {min(walls):.2f}-{max(walls):.2f}{extra} |")
        print(rows[-1], flush=True)
    table = "\n".join(["| command | median wall time [s] | range [s] |", "|---|---|---|", *rows])
    import mujoco
    import numpy

    machine = (f"{os.cpu_count()} cores ({cpu_model()}), Linux {platform.machine()}, Python {platform.python_version()}, "
               f"numpy {numpy.__version__}, mujoco {mujoco.__version__}, MUJOCO_GL={os.environ.get('MUJOCO_GL', 'egl')} "
               f"(Mesa llvmpipe)")
    text = (f"# Experiment wall times\n\nCommand: `python benchmarks/bench_experiments.py --repeats {args.repeats}` "
            f"(each case a fresh process, as a user runs it: bytecode cache on, one untimed warm-up run first).\n\nMachine: {machine}\n\n{table}\n")
    (ROOT / "benchmarks" / "RESULTS_experiments.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
