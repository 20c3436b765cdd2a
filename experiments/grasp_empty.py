"""Experiment II (thesis section 4.3): grasp the cup and empty it into the bin, at new object placements.

    python experiments/grasp_empty.py [--randomize-objects] [--trials N] [--seed S] [--demos N|FILE]
                                      [--out DIR] [--no-video]
"""

from __future__ import annotations

from pathlib import Path

from lfd_sim.core.runtime import configure_command_line

configure_command_line()  # first, before NumPy and MuJoCo load: one BLAS thread, EGL without a display
from lfd_sim.commands.grasp_empty import main as command  # noqa: E402
from lfd_sim.core.cli import exit_now, run  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def main(argv: list[str] | None = None) -> int:
    """The command with its outputs under the repository's results/ by default."""
    return command(argv, results=ROOT / "results")


if __name__ == "__main__":
    exit_now(run(main))
