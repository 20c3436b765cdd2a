"""Which factor breaks a method: the named levels, and success against each factor of a level alone.

    python experiments/factors.py [--factors levels teacher perception calibration dynamics objects]
                                  [--methods M ...] [--trials N] [--seed S] [--workers W] [--out DIR]
                                  [--figures DIR] [--fresh]

Options and outputs: ``--help``, or :mod:`lfd_sim.commands.factors`, where the command lives (also as
``lfd-sim factors``).
"""

from pathlib import Path

from lfd_sim.commands import script

main = script("factors", Path(__file__).resolve().parents[1] / "results")  # outputs under the repository's results/

if __name__ == "__main__":
    from lfd_sim.core.cli import exit_now, run

    exit_now(run(main))
