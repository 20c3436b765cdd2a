"""Shared behaviour of the command lines: one-line errors, exit codes, progress lines, atomic output."""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
import traceback
from pathlib import Path
from typing import Any, Callable, NoReturn

from lfd_sim.core.atomic import atomic_write_text, remove_stale_temporaries
from lfd_sim.core.errors import LfdSimError


class CliError(LfdSimError):
    """A command-line argument is invalid (the message names it)."""


def demos_arg(value: str) -> int | Path:
    """Argument type of ``--demos``: a number of demonstrations to record, or a demonstrations file."""
    return int(value) if value.isdigit() else Path(value)


def add_debug_flag(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--debug", action="store_true", help="show the full traceback on errors")


def run(main: Callable[[list[str] | None], int], argv: list[str] | None = None) -> int:
    """Run ``main``; turn errors a user can cause into one line on stderr and a non-zero exit.

    Exit codes: 0 success, 1 an lfd_sim error (bad input, unreachable, ...), 2 bad arguments
    (argparse), 3 an unexpected internal error, 130 interrupted.
    """
    debug = "--debug" in (argv if argv is not None else sys.argv[1:])
    try:
        return main(argv)
    except LfdSimError as exc:
        if debug:
            traceback.print_exc()
        print(f"error: {exc}", file=sys.stderr)
        return 1
    except OSError as exc:  # unwritable output folder, disk full, ...
        if debug:
            traceback.print_exc()
        where = f" {exc.filename!r}" if getattr(exc, "filename", None) else ""
        print(f"error: cannot access{where}: {exc.strerror or exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # noqa: BLE001 - the last resort: still one line, unless --debug
        if debug:
            traceback.print_exc()
        print(f"internal error: {type(exc).__name__}: {exc} (rerun with --debug for the traceback)", file=sys.stderr)
        return 3


def exit_now(code: int) -> NoReturn:
    """End a command with ``code`` at once: flush the standard streams and skip the interpreter's teardown.

    Freeing MuJoCo's, NumPy's and SciPy's module state takes about 0.1 s at exit; by then every file
    the command wrote is complete and renamed into place, and its worker processes are closed.
    For the ``__main__`` block of a script only (never in-process, as tests call :func:`run`).
    """
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


def prepare_out_dir(path: Path) -> Path:
    """Create the output folder and check that it is writable, before any long work starts."""
    path = Path(path)
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe = tempfile.NamedTemporaryFile(dir=path, prefix=".write-test-", delete=True)
        probe.close()
        remove_stale_temporaries(path)
    except OSError as exc:
        raise CliError(f"output folder {str(path)!r} is not writable: {exc.strerror or exc}") from exc
    return path


def atomic_write_json(path: Path, obj: Any) -> Path:
    return atomic_write_text(path, json.dumps(obj, indent=2, sort_keys=True) + "\n")


class Progress:
    """A progress line on stderr (or through ``log``, a function of the line): done/total, elapsed and
    estimated time left."""

    def __init__(self, label: str, total: int, stream: Any = None, log: Any = None) -> None:
        self.label, self.total, self.start = label, total, time.perf_counter()
        self.stream = stream if stream is not None else sys.stderr
        self.log = log

    def __call__(self, done: int, total: int | None = None, extra: str = "") -> None:
        total = total or self.total
        elapsed = time.perf_counter() - self.start
        left = elapsed / done * (total - done) if done else float("nan")
        tail = f", {extra}" if extra else ""
        line = f"[{self.label}] {done}/{total}{tail}, {elapsed:.1f} s elapsed, ~{left:.1f} s left"
        if self.log is not None:
            self.log(line)
        else:
            print(line, file=self.stream, flush=True)
