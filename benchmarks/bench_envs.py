"""What a control step of the environments costs, without and with cameras (the images' rendering).

    python benchmarks/bench_envs.py [--steps 200] [--repeats 3] [--task grasp-empty]

For each case a fresh environment (:func:`lfd_sim.envs.load`), one reset, then ``--steps`` control
steps of 0.01 s (5 physics steps each) holding the start posture, timed; the best of ``--repeats``.
Cases: the state alone; the agent-view camera; both cameras (agent view and wrist) at 84 x 84 and at
128 x 128. Writes benchmarks/RESULTS_envs.md with the machine (EGL on Mesa's llvmpipe here: the CPU
renders).
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np
from _machine import cpu_model  # noqa: E402  (benchmarks/ is on sys.path for its scripts)

from lfd_sim.core.atomic import atomic_write_text

ROOT = Path(__file__).resolve().parents[1]
CASES = [("state only", (), 84), ("agentview, 84 x 84", ("agentview",), 84),
         ("agentview and wrist, 84 x 84", ("agentview", "wrist"), 84),
         ("agentview and wrist, 128 x 128", ("agentview", "wrist"), 128)]


def per_step(task: str, cameras: tuple[str, ...], size: int, steps: int) -> float:
    """Milliseconds per control step of a fresh environment (after its reset)."""
    from lfd_sim import envs

    env = envs.load(task, cameras=cameras, image_size=size)
    ts = env.reset()
    hold = np.append(ts.observation["joints"], 0.05)
    t0 = time.perf_counter()
    for _ in range(steps):
        env.step(hold)
    ms = 1e3 * (time.perf_counter() - t0) / steps
    env.task.close()
    return ms


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=200)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--task", default="grasp-empty")
    args = parser.parse_args()
    if args.steps < 1 or args.repeats < 1:
        parser.error("--steps and --repeats: expected integers >= 1")
    rows, base = [], None
    for label, cameras, size in CASES:
        best = min(per_step(args.task, cameras, size, args.steps) for _ in range(args.repeats))
        base = best if base is None else base
        rows.append(f"| {label} | {best:.2f} | {best - base:+.2f} | {10.0 / best:.1f} |")
        print(rows[-1], file=sys.stderr, flush=True)
    import mujoco

    text = (f"# Environment step cost\n\nCommand: `python benchmarks/bench_envs.py --steps {args.steps} --repeats "
            f"{args.repeats} --task {args.task}` (a fresh environment per case, one reset, then control steps of "
            f"0.01 s holding the start posture; the best of the repeats).\n\nMachine: {os.cpu_count()} cores "
            f"({cpu_model()}), Linux {platform.machine()}, Python {platform.python_version()}, mujoco "
            f"{mujoco.__version__}, MUJOCO_GL={os.environ.get('MUJOCO_GL', 'egl')} (Mesa llvmpipe: the CPU renders)."
            f"\n\n| observations | ms per control step | beyond the state [ms] | times real time |\n|---|---|---|---|\n"
            + "\n".join(rows) + "\n")
    atomic_write_text(ROOT / "benchmarks" / "RESULTS_envs.md", text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
