"""Evaluate methods on many trials with confidence intervals: baselines and ablations in one harness.

    python experiments/evaluate.py [--task grasp-empty|figure-eight] [--methods M ...] [--trials N]
                                   [--seed S] [--workers W] [--out DIR] [--resume]
                                   [--scheduler local|tcp://host:port] [--demos N|FILE] [--report-videos N]

Writes DIR/trials.jsonl (one line per finished trial), DIR/summary.json, DIR/summary.md,
DIR/success.png, DIR/failures.png and DIR/report.html (the table, the plots, videos of N successes
and of one trial per failure reason under DIR/report/, each trial's seed, condition and rerun command). Built-in methods: full joint-only task-only homoscedastic
no-dtw nearest-demo gmr replay-ceiling; any other as package.module:function (README, "Bring your
own method") or through an installed package's entry point group lfd_sim.methods.
"""

from __future__ import annotations

from pathlib import Path

from lfd_sim.core.runtime import configure_command_line

configure_command_line()  # first, before NumPy and MuJoCo load: one BLAS thread, EGL without a display
from lfd_sim.commands.evaluate import main as command  # noqa: E402
from lfd_sim.core.cli import exit_now, run  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def main(argv: list[str] | None = None) -> int:
    """The command with its outputs under the repository's results/ by default."""
    return command(argv, results=ROOT / "results")


if __name__ == "__main__":
    exit_now(run(main))
