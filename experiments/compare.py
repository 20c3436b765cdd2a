"""Methods side by side across runs or levels: one table and one figure.

    python experiments/compare.py RUN ... | --levels nominal realistic hard --methods full M

Options and outputs: ``--help``, or :mod:`lfd_sim.commands.compare` (also ``lfd-sim compare``).
"""

from pathlib import Path

from lfd_sim.commands import script

main = script("compare", Path(__file__).resolve().parents[1] / "results")

if __name__ == "__main__":
    from lfd_sim.core.cli import exit_now, run

    exit_now(run(main))
