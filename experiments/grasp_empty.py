"""Experiment II (thesis section 4.3): grasp the cup and empty it into the bin, at new object placements.

    python experiments/grasp_empty.py [--randomize-objects] [--trials N] [--seed S] [--demos N|FILE]
                                      [--out DIR] [--no-video]

Options and outputs: ``--help``, or :mod:`lfd_sim.commands.grasp_empty`, where the command lives (also as
``lfd-sim grasp-empty``).
"""

from pathlib import Path

from lfd_sim.commands import script

main = script("grasp-empty", Path(__file__).resolve().parents[1] / "results")  # outputs under the repository's results/

if __name__ == "__main__":
    from lfd_sim.core.cli import exit_now, run

    exit_now(run(main))
