"""The ``lfd-sim`` console script: the experiments, the harness and the teacher as subcommands.

    lfd-sim figure-eight [options]     Experiment I   (as python experiments/figure_eight.py)
    lfd-sim grasp-empty [options]      Experiment II  (as python experiments/grasp_empty.py)
    lfd-sim evaluate [options]         the harness    (as python experiments/evaluate.py)
    lfd-sim factors [options]          the levels and each factor alone (as python experiments/factors.py)
    lfd-sim replication [options]      sets and placements a verdict needs (as python experiments/replication.py)
    lfd-sim suite [options]            every task x the methods at a level (as python experiments/suite.py)
    lfd-sim teachers --task TASK       how often each teacher profile succeeds (as python experiments/teachers.py)
    lfd-sim compare RUN ... | --levels L ...  methods side by side across runs or levels, one table
    lfd-sim stale [--write] [--strict]  the results pages a change of a scene or a version makes stale
    lfd-sim conditions [--task TASK]   the condition knobs: unit, range, levels, the tasks each acts on
    lfd-sim data-efficiency [options]  success against the number of demonstrations (as python experiments/data_efficiency.py)
    lfd-sim lasa-writing [options]     the arm writes a LASA shape (as python experiments/lasa_writing.py)
    lfd-sim teach TASK [options]       record demonstrations (as python -m lfd_sim.teach)
    lfd-sim export DEMOS --format F OUT  a demonstrations file as robomimic HDF5 or a LeRobot v3.0 folder
    lfd-sim import SRC --format F DEMOS  an exported data set back into a demonstrations file
    lfd-sim replay TRIAL.npz [--video OUT.mp4 | --diagnose]  a trial's saved MuJoCo states: a video, the viewer,
                                       or why it blew up
    lfd-sim list                       the registered tasks and methods

Each subcommand takes the options of its script (``lfd-sim SUBCOMMAND --help``); outputs go under
``results/`` in the working folder unless ``--out`` says otherwise.

The command modules import their work inside ``main``, after the arguments are parsed: ``--help`` or a
mistyped option answers before NumPy, SciPy and MuJoCo load (about 0.8 s of start-up,
``benchmarks/bench_experiments.py``), and ``configure_command_line`` runs before any of them.
"""

from __future__ import annotations

import importlib
import sys
from pathlib import Path
from typing import Callable

SUBCOMMANDS = {
    "figure-eight": "lfd_sim.commands.figure_eight",
    "grasp-empty": "lfd_sim.commands.grasp_empty",
    "evaluate": "lfd_sim.commands.evaluate",
    "factors": "lfd_sim.commands.factors",
    "replication": "lfd_sim.commands.replication",
    "suite": "lfd_sim.commands.suite",
    "teachers": "lfd_sim.commands.teachers",
    "compare": "lfd_sim.commands.compare",
    "stale": "lfd_sim.commands.stale",
    "conditions": "lfd_sim.commands.conditions",
    "data-efficiency": "lfd_sim.commands.data_efficiency",
    "lasa-writing": "lfd_sim.commands.lasa_writing",
    "teach": "lfd_sim.teach.__main__",
    "export": "lfd_sim.commands.export",
    "import": "lfd_sim.commands.export:main_import",
    "replay": "lfd_sim.commands.replay",
}


def script(name: str, results: Path) -> Callable[[list[str] | None], int]:
    """The ``main`` of an ``experiments/`` script: subcommand ``name`` with its outputs under ``results``.

    Configures the process first (before NumPy and MuJoCo load), as every command line does.
    """
    from lfd_sim.core.runtime import configure_command_line

    configure_command_line()
    module = importlib.import_module(SUBCOMMANDS[name])
    return lambda argv=None: module.main(argv, results=results)


def _list(argv: list[str] | None = None) -> int:
    from lfd_sim import methods, tasks

    for name in tasks.names():
        print(f"task {name}: default methods {' '.join(tasks.get(name).default_methods)}")
    for name in methods.names():
        print(f"method {name}: {methods.get(name).description}")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``lfd-sim``; returns the exit code (1 for a usage error, naming the choices)."""
    argv = sys.argv[1:] if argv is None else argv
    if not argv or argv[0] in ("-h", "--help"):
        print(__doc__)
        return 0 if argv else 1
    sub, rest = argv[0], argv[1:]
    if sub != "list" and sub not in SUBCOMMANDS:
        print(f"error: lfd-sim: unknown subcommand {sub!r}; expected one of {[*SUBCOMMANDS, 'list']}", file=sys.stderr)
        return 1
    from lfd_sim.core.runtime import configure_command_line

    configure_command_line()  # before NumPy and MuJoCo load: one BLAS thread, EGL without a display
    from lfd_sim.core.cli import exit_now, run

    if sub == "list":
        return run(_list, rest)
    module_name, _, func = SUBCOMMANDS[sub].partition(":")
    entry = getattr(importlib.import_module(module_name), func or "main")
    prog = f"lfd-sim {sub}"
    exit_now(run(lambda a: entry(a, prog=prog), rest))
