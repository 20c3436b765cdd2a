"""How much data each method needs: success against the number of demonstrations (1 to 200), over sets.

    python experiments/data_efficiency.py [--task T] [--methods M ...] [--counts N ...] [--levels L ...]
                                          [--demo-sets K] [--trials N] [--workers W] [--out DIR]

Options and outputs: ``--help``, or :mod:`lfd_sim.commands.data_efficiency` (also ``lfd-sim data-efficiency``).
"""

from pathlib import Path

from lfd_sim.commands import script

main = script("data-efficiency", Path(__file__).resolve().parents[1] / "results")

if __name__ == "__main__":
    from lfd_sim.core.cli import exit_now, run

    exit_now(run(main))
