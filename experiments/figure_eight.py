"""Experiment I (thesis section 4.2): learn the figure eight from kinesthetic demonstrations and draw it.

    python experiments/figure_eight.py [--seed S] [--demos N|--demos FILE] [--out DIR] [--no-video]

Options and outputs: ``--help``, or :mod:`lfd_sim.commands.figure_eight`, where the command lives (also as
``lfd-sim figure-eight``).
"""

from pathlib import Path

from lfd_sim.commands import script

main = script("figure-eight", Path(__file__).resolve().parents[1] / "results")  # outputs under the repository's results/

if __name__ == "__main__":
    from lfd_sim.core.cli import exit_now, run

    exit_now(run(main))
