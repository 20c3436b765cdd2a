"""The shared options of the experiments and the harness: ``--condition LEVEL`` and ``--set knob=value``, and ``--method-path DIR``."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from lfd_sim.core.cli import CliError, add_debug_flag
from lfd_sim.core.errors import InputError


def add_condition_args(parser: argparse.ArgumentParser) -> None:
    from lfd_sim.tasks.conditions import LEVELS, set_help

    parser.add_argument("--condition", choices=list(LEVELS), default="nominal",
                        help="the trials' condition level (default nominal: today's testbed; docs/topics/conditions.md)")
    parser.add_argument("--set", action="append", default=[], metavar="KNOB=VALUE", dest="settings",
                        help=set_help())


def condition_from_args(args: argparse.Namespace) -> Any:
    """The :class:`~lfd_sim.tasks.conditions.Level` the options ask for (a CliError names the bad one)."""
    from lfd_sim.tasks.conditions import level

    try:
        return level(args.condition, args.settings)
    except InputError as exc:
        raise CliError(str(exc)) from None


def note_idle_knobs(task: str, settings: list[str]) -> list[str]:
    """A note on stderr for each ``--set`` knob that does not act on ``task`` (its trials are as they
    would be without it: :attr:`~lfd_sim.tasks.base.Task.knobs`), naming the tasks it acts on; returned."""
    from lfd_sim import tasks

    notes = []
    for item in settings:
        knob = item.partition("=")[0].strip()
        if knob not in tasks.get(task).knobs:
            notes.append(f"note: --set {item} does not act on task {task} (it acts on {', '.join(tasks.acting_on(knob))}; "
                         "lfd-sim conditions)")
            print(notes[-1], file=sys.stderr)
    return notes


def add_method_path_arg(parser: argparse.ArgumentParser) -> None:
    """``--method-path DIR`` (repeatable): where an outside method's module is looked for, besides the
    current folder and the installed packages."""
    parser.add_argument("--method-path", action="append", default=[], metavar="DIR",
                        help="a folder that holds an outside method's module (repeatable; besides the current folder "
                             "and the installed packages; the environment variable LFD_SIM_METHOD_PATH does the same)")


def use_method_path(args: argparse.Namespace) -> None:
    """Make ``--method-path``'s folders searched, here and in the worker processes (a CliError names a
    folder that does not exist)."""
    from lfd_sim.methods import add_method_path

    try:
        add_method_path(args.method_path)
    except InputError as exc:
        raise CliError(str(exc)) from None


def check_methods(names: list[str]) -> None:
    """Resolve every name of ``--methods`` now (registry, entry point or import path), before any work:
    a :class:`CliError` names the bad one and the choices."""
    from lfd_sim import methods

    for m in names:
        try:
            methods.get(m)
        except InputError as exc:
            raise CliError(f"--methods: {exc}") from None


def parse_method_args(parser: argparse.ArgumentParser, argv: list[str] | None,
                      condition: bool = True) -> tuple[argparse.Namespace, Any]:
    """Finish and parse the parser of a command that runs methods: ``--condition`` and ``--set`` (with
    ``condition``), ``--debug`` and ``--method-path``, the method path put to use. Returns the arguments
    and the :class:`~lfd_sim.tasks.conditions.Level` they ask for (None without ``condition``)."""
    if condition:
        add_condition_args(parser)
    add_debug_flag(parser)
    add_method_path_arg(parser)
    args = parser.parse_args(argv)
    use_method_path(args)
    return args, (condition_from_args(args) if condition else None)
