"""How often each teacher profile's demonstrations succeed on a task (the task pages' teacher tables).

    python experiments/teachers.py --task TASK [--demos N] [--profiles P ...] [--seeds S ...]

Options and outputs: ``--help``, or :mod:`lfd_sim.commands.teachers` (also ``lfd-sim teachers``).
"""

from pathlib import Path

from lfd_sim.commands import script

main = script("teachers", Path(__file__).resolve().parents[1] / "results")

if __name__ == "__main__":
    from lfd_sim.core.cli import exit_now, run

    exit_now(run(main))
