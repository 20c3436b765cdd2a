"""Evaluate methods on many trials with confidence intervals: baselines and ablations in one harness.

    python experiments/evaluate.py [--task grasp-empty|figure-eight] [--methods M ...] [--trials N]
                                   [--seed S] [--workers W] [--out DIR] [--resume]
                                   [--scheduler local|tcp://host:port] [--demos N|FILE] [--report-videos N]

Options and outputs: ``--help``, or :mod:`lfd_sim.commands.evaluate`, where the command lives (also as
``lfd-sim evaluate``).
"""

from pathlib import Path

from lfd_sim.commands import script

main = script("evaluate", Path(__file__).resolve().parents[1] / "results")  # outputs under the repository's results/

if __name__ == "__main__":
    from lfd_sim.core.cli import exit_now, run

    exit_now(run(main))
