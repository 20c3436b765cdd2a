"""The Katana writes a LASA handwriting shape: learned from 6 of its 7 human demonstrations, traced
under physics, scored against the held-out one.

    python experiments/lasa_writing.py [--shape NAME] [--held-out K] [--method M] [--seed S] [--out DIR]
                                       [--no-video] [--no-plots]

Writes DIR/metrics.json (the trial's record), DIR/writing.png (the strokes and the executed path) and
DIR/writing.mp4 (the arm writing, front camera). The harness runs the same task over many shapes:
``python experiments/evaluate.py --task lasa-writing --trials 30 --demos 6``.
"""

from __future__ import annotations

from pathlib import Path

from lfd_sim.core.runtime import configure_command_line

configure_command_line()  # first, before NumPy and MuJoCo load: one BLAS thread, EGL without a display
from lfd_sim.commands.lasa_writing import main as command  # noqa: E402
from lfd_sim.core.cli import exit_now, run  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def main(argv: list[str] | None = None) -> int:
    """The command with its outputs under the repository's results/ by default."""
    return command(argv, results=ROOT / "results")


if __name__ == "__main__":
    exit_now(run(main))
