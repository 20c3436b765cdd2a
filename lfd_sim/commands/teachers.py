"""How often each teacher profile's demonstrations succeed on a task (the task pages' teacher tables).

    python experiments/teachers.py --task TASK [--demos N] [--profiles P ...] [--seeds S ...] [--workers W]
                                   [--out FILE.json]

Writes FILE.json (the rows and the build) and FILE.md (the table) and prints the table.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from lfd_sim.core.cli import (
    CliError,
    add_debug_flag,
    atomic_write_json,
    atomic_write_text,
    prepare_out_dir,
)

RESULTS = Path("results")


def main(argv: list[str] | None = None, results: Path = RESULTS, prog: str | None = None) -> int:
    from lfd_sim import tasks
    from lfd_sim.studies.teachers import PROFILES, markdown, run_teachers
    from lfd_sim.teach.profiles import NAMES

    parser = argparse.ArgumentParser(prog=prog, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--task", required=True, choices=tasks.names())
    parser.add_argument("--demos", type=int, default=4, help="demonstrations per profile and seed (default 4)")
    parser.add_argument("--profiles", nargs="+", default=list(PROFILES), choices=NAMES)
    parser.add_argument("--seeds", nargs="+", type=int, default=[0])
    parser.add_argument("--workers", type=int, default=None, help="processes recording (default up to 2)")
    parser.add_argument("--out", type=Path, default=None, help="the JSON (default results/teachers_TASK.json)")
    add_debug_flag(parser)
    args = parser.parse_args(argv)
    if args.demos < 1:
        raise CliError(f"--demos: expected an integer >= 1, got {args.demos}")
    if any(s < 0 for s in args.seeds):
        raise CliError(f"--seeds: expected integers >= 0, got {args.seeds}")
    out = args.out or results / f"teachers_{args.task}.json"
    if out.suffix != ".json":
        raise CliError(f"--out: expected a .json file, got {out}")
    prepare_out_dir(out.parent)
    found = run_teachers(args.task, {p: args.demos for p in args.profiles}, tuple(args.seeds), args.workers,
                         log=lambda line: print(line, file=sys.stderr, flush=True))
    text = markdown(found)
    atomic_write_json(out, found)
    atomic_write_text(out.with_suffix(".md"), text)
    print(text, end="")
    print(f"wrote {out} and {out.with_suffix('.md')}")
    return 0
