"""The condition knobs: each one's unit, the values it accepts, its value at every named level, the
tasks it acts on and what it changes (:data:`lfd_sim.tasks.conditions.KNOB_TABLE`).

    lfd-sim conditions [--task TASK] [--write]

``--task`` lists only the knobs that act on TASK. ``--write`` regenerates the tables of
docs/topics/conditions.md from the code: the knobs (between ``<!-- knobs -->`` and ``<!-- /knobs -->``)
and the entries of a trial's condition (``<!-- entries -->``, :data:`lfd_sim.tasks.entries.ENTRIES`);
tests/tasks/test_knobs.py fails while either is stale.
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path

from lfd_sim.core.cli import CliError, add_debug_flag, atomic_write_text

RESULTS = Path("results")
PAGE = Path(__file__).resolve().parents[2] / "docs" / "topics" / "conditions.md"
BLOCKS = {"knobs": re.compile(r"(<!-- knobs -->\n).*?(<!-- /knobs -->)", re.S),
          "entries": re.compile(r"(<!-- entries -->\n).*?(<!-- /entries -->)", re.S)}


def main(argv: list[str] | None = None, results: Path = RESULTS, prog: str | None = None) -> int:
    from lfd_sim import tasks
    from lfd_sim.tasks.conditions import KNOB_TABLE, LEVELS, acts_on_words, knob_markdown
    from lfd_sim.tasks.entries import entry_markdown

    parser = argparse.ArgumentParser(prog=prog, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--task", choices=tasks.names(), help="only the knobs that act on this task")
    parser.add_argument("--write", action="store_true", help=f"regenerate the knob and entry tables of {PAGE.name}")
    add_debug_flag(parser)
    args = parser.parse_args(argv)
    if args.write:
        if not PAGE.is_file():
            raise CliError(f"{PAGE}: not found (--write regenerates the page of an lfd_sim checkout)")
        text = PAGE.read_text(encoding="utf-8")
        for name, table in (("knobs", knob_markdown(tasks.acting_on)), ("entries", entry_markdown())):
            if not BLOCKS[name].search(text):
                raise CliError(f"{PAGE}: has no <!-- {name} --> ... <!-- /{name} --> block to regenerate")
            text = BLOCKS[name].sub(lambda m, t=table: m.group(1) + t + m.group(2), text)
        atomic_write_text(PAGE, text)
        print(f"wrote the knob and entry tables of {PAGE}")
        return 0
    print(f"{'knob':22} {'unit':9} {'accepted':31} " + " ".join(f"{n:>10}" for n in LEVELS) + "  acts on")
    for k in KNOB_TABLE:
        names = tasks.acting_on(k.name)
        if args.task and args.task not in names:
            continue
        values = " ".join(f"{getattr(lv, k.name):>10}" if k.low is None else f"{getattr(lv, k.name):>10g}"
                          for lv in LEVELS.values())
        print(f"{k.name:22} {k.unit:9} {k.accepted():31} {values}  {acts_on_words(k.name, tasks.acting_on)}\n"
              f"{'':23}{k.changes}")
    return 0
