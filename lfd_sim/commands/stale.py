"""Which results pages a change of a scene or a version makes stale, and what each was measured on.

    lfd-sim stale [--root DIR] [--write] [--strict]

Reads every results page (the README, docs/results/*.md, docs/tasks/index.md, lfd_sim/tasks/*/page.md) of the checkout DIR (default:
the one lfd_sim runs from), the sources each declares (``<!-- results: FILE ... -->``) and their
recorded builds, and prints per page: current, stale (with what changed: a version, a scene's hash) or
unchecked (no source, or a source that records no build). ``--write`` refreshes the build line
between ``<!-- build -->`` and ``<!-- /build -->`` in each page that has one. ``--strict`` exits 1
where a page is stale or unchecked (for a CI job after a change of physics). See
:mod:`lfd_sim.studies.stale`.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from lfd_sim.core.cli import CliError, add_debug_flag

RESULTS = Path("results")


def main(argv: list[str] | None = None, results: Path = RESULTS, prog: str | None = None) -> int:
    from lfd_sim.studies import stale

    parser = argparse.ArgumentParser(prog=prog, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--root", type=Path, default=Path(__file__).resolve().parents[2],
                        help="the checkout whose pages to check (default: lfd_sim's own)")
    parser.add_argument("--write", action="store_true", help="refresh each page's build line")
    parser.add_argument("--strict", action="store_true", help="exit 1 if a page is stale or unchecked")
    add_debug_flag(parser)
    args = parser.parse_args(argv)
    if not (args.root / "docs").is_dir():
        raise CliError(f"--root {args.root}: has no docs/ folder (expected an lfd_sim checkout)")
    found = [stale.check_page(args.root, p) for p in stale.pages(args.root)]
    for page in found:
        print(f"{page.state:9} {page.path}" + "".join(f"\n          - {r}" for r in page.reasons))
        if args.write:
            stale.write_build_line(args.root, page)
    counts = {s: sum(p.state == s for p in found) for s in ("current", "stale", "unchecked")}
    print(f"{len(found)} pages: " + ", ".join(f"{n} {s}" for s, n in counts.items()))
    return 1 if args.strict and (counts["stale"] or counts["unchecked"]) else 0
