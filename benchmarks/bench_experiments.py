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
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from _machine import cpu_model  # noqa: E402  (benchmarks/ is on sys.path for its scripts)

from lfd_sim.core.atomic import atomic_write_text

ROOT = Path(__file__).resolve().parents[1]

BARE = "bare import of mujoco, numpy and scipy (the reference)"
CASES = [
    (BARE, ["-c", "import mujoco, numpy, scipy"], None),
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


def spin() -> None:
    """Keep one core busy (a loop in a process of its own), as another job on a shared machine does."""
    while True:
        pass


def cpu_of_children() -> float:
    """CPU seconds (user and system) of this process's children that have ended, their own children in."""
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run_case(cmd: list[str], env: dict[str, str], per_trial: str | None) -> tuple[float, list[float], dict]:
    """Wall time [s] of one fresh run of ``cmd``, for the grasp case its trials' wall times, and the
    stage timings its metrics.json records (start-up: the wall time less the run's own), with ``cpu_s``:
    the CPU seconds of the command and of every worker it forked (what the run costs the cores)."""
    with tempfile.TemporaryDirectory() as out:
        c0, t0 = cpu_of_children(), time.perf_counter()
        subprocess.run([sys.executable, *cmd, *([] if cmd[0] == "-c" else ["--out", out])], cwd=ROOT, check=True,
                       env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        wall = time.perf_counter() - t0
        cpu = cpu_of_children() - c0
        metrics = Path(out) / "metrics.json"
        m = json.loads(metrics.read_text()) if metrics.is_file() else {}
        trials = [t["wall_time_s"] for t in m["trials"]] if per_trial else []
        stages = {**m.get("timings", {}), "start_up_s": wall - m["wall_time_s"]} if "wall_time_s" in m else {}
    return wall, trials, {**stages, "cpu_s": cpu}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=5, help="rounds; each runs every case once (default 5)")
    parser.add_argument("--busy", type=int, default=0, metavar="N",
                        help="keep N cores busy meanwhile (a spinning process each), as on a shared machine (default 0)")
    args = parser.parse_args()
    if args.repeats < 1:
        parser.error(f"--repeats: expected >= 1, got {args.repeats}")
    # As a user's Python runs: with its bytecode cache (some sandboxes set PYTHONDONTWRITEBYTECODE, which
    # recompiles lfd_sim's modules at every start, about 0.1-0.2 s) and after one untimed warm-up run.
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    import multiprocessing

    hogs = [multiprocessing.Process(target=spin, daemon=True) for _ in range(args.busy)]
    for h in hogs:
        h.start()
    for _, cmd, per_trial in CASES:
        run_case(cmd, env, per_trial)
    walls: dict[str, list[float]] = {label: [] for label, _, _ in CASES}
    stages: dict[str, list[dict]] = {label: [] for label, _, _ in CASES}
    trial_times: list[float] = []
    refs = []
    # rounds, each running every case once: a slow spell of the shared machine falls on all cases alike
    for r in range(args.repeats):
        refs.append(cpu_reference())
        for label, cmd, per_trial in CASES:
            wall, trials, stage = run_case(cmd, env, per_trial)
            walls[label].append(wall)
            stages[label].append(stage)
            trial_times += trials
        print(f"round {r + 1}/{args.repeats}: " + ", ".join(f"{w[-1]:.2f}" for w in walls.values())
              + f" s (reference loop {refs[-1]:.3f} s)", file=sys.stderr, flush=True)
    rows = []
    bare = statistics.median(walls[BARE])
    for label, _, per_trial in CASES:
        w = walls[label]
        extra = (f"; one trial {statistics.median(trial_times):.2f} s (median of {len(trial_times)}, "
                 f"max {max(trial_times):.2f} s)") if per_trial and trial_times else ""
        # each round's ratio to the same round's bare import: a slow spell of the machine falls on both
        ratios = [a / b for a, b in zip(w, walls[BARE])]
        rows.append(f"| {label} | {statistics.median(w):.2f} | {min(w):.2f}-{max(w):.2f}{extra} | "
                    f"{statistics.median(w) / bare:.1f} (rounds {min(ratios):.1f}-{max(ratios):.1f}) |")
    table = "\n".join(["| command | median wall time [s] | range [s] | times the bare import |", "|---|---|---|---|", *rows])
    for h in hogs:
        h.terminate()
    names = sorted({k for rs in stages.values() for r in rs for k in r} - {"cpu_s"})
    where = ["| command | " + " | ".join(n.removesuffix("_s").replace("_", " ") + " [s]" for n in names) + " |",
             "|---" * (len(names) + 1) + "|"]
    for label, rs in stages.items():
        if rs and "start_up_s" in rs[0]:  # a command that writes metrics.json (the bare import has only cpu_s)
            where.append(f"| {label} | " + " | ".join(f"{statistics.median(r.get(n, 0.0) for r in rs):.2f}" for n in names)
                         + " |")
    table += ("\n\nWhere the time goes (medians of the rounds; the stages as metrics.json times them, start-up the "
              "wall time less the run's own; the demonstrations, the learning and the figures run in worker "
              "processes beside the main one):\n\n" + "\n".join(where))
    cores = os.cpu_count() or 1
    work = [f"| command | CPU [s] (range) | wall [s] | CPU / {cores} cores [s] | that, times the bare import |",
            "|---|---|---|---|---|"]
    for label, rs in stages.items():
        cpu = [r["cpu_s"] for r in rs]
        floor = statistics.median(cpu) / cores
        work.append(f"| {label} | {statistics.median(cpu):.2f} ({min(cpu):.2f}-{max(cpu):.2f}) | "
                    f"{statistics.median(walls[label]):.2f} | {floor:.2f} | {floor / bare:.1f} |")
    table += ("\n\nThe work (CPU seconds of the command and of every process it forked, user and system, medians "
              f"of the rounds): no schedule on {cores} cores runs a command in less than its CPU time over "
              f"{cores}, so the last column is the least a command's ratio to the bare import can be with this "
              "much work:\n\n" + "\n".join(work))
    import mujoco
    import numpy

    machine = (f"{os.cpu_count()} cores ({cpu_model()}), Linux {platform.machine()}, Python {platform.python_version()}, "
               f"numpy {numpy.__version__}, mujoco {mujoco.__version__}, MUJOCO_GL={os.environ.get('MUJOCO_GL', 'egl')} "
               f"(Mesa llvmpipe)")
    speed = (f"Machine speed while it ran: a fixed pure-Python loop took {statistics.median(refs):.3f} s "
             f"(median; {min(refs):.3f}-{max(refs):.3f} s over the rounds). This virtual machine's speed varies by "
             f"up to 1.5x from minute to minute; the rounds interleave the cases so that a slow spell falls on all.")
    busy = f" --busy {args.busy}" if args.busy else ""
    load = (f"\n\n{args.busy} core(s) kept busy by a spinning process throughout (--busy): a shared machine."
            if args.busy else "")
    text = (f"# Experiment wall times\n\nCommand: `python benchmarks/bench_experiments.py --repeats {args.repeats}{busy}` "
            f"(each case a fresh process, as a user runs it: bytecode cache on, one untimed warm-up run of each "
            f"first, then {args.repeats} rounds of every case).\n\nMachine: {machine}{load}\n\n{speed}\n\n{table}\n")
    name = f"RESULTS_experiments_busy{args.busy}.md" if args.busy else "RESULTS_experiments.md"
    atomic_write_text(ROOT / "benchmarks" / name, text)
    from lfd_sim.core.versions import versions  # the build the numbers describe (lfd-sim stale reads it)

    atomic_write_text((ROOT / "benchmarks" / name).with_suffix(".json"),
                      json.dumps({"versions": versions(), "results": text}, indent=1) + "\n")
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
