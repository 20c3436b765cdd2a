"""The Katana writes a LASA handwriting shape: learned from 6 of its 7 human demonstrations, traced

    python experiments/lasa_writing.py [--shape NAME] [--held-out K] [--method M] [--seed S] [--out DIR]
                                       [--no-video] [--no-plots]

Options and outputs: ``--help``, or :mod:`lfd_sim.commands.lasa_writing`, where the command lives (also as
``lfd-sim lasa-writing``).
"""

from pathlib import Path

from lfd_sim.commands import script

main = script("lasa-writing", Path(__file__).resolve().parents[1] / "results")  # outputs under the repository's results/

if __name__ == "__main__":
    from lfd_sim.core.cli import exit_now, run

    exit_now(run(main))
