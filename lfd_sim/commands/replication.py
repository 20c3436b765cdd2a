"""How many demonstration sets and placements a verdict needs (docs/results/verdicts.md).

    python experiments/replication.py [--factors FILE] [--reference-method M] [--reference-level L]
                                      [--reference-summary SUMMARY] [--sets K ...] [--trials N ...]
                                      [--studies S] [--seed S] [--out DIR]

Reads the discrimination table over sets (FILE: the factors.json that ``experiments/factors.py
--factors levels --demo-sets K`` wrote; default docs/figures/factors.json), measures the spread of the
sets' rates per level and method, and simulates from it the power of the two tests over sets
(Cochran-Mantel-Haenszel stratified by set, the t-test of the sets as replicates) to tell apart two
methods 10 and 20 points apart, and the coverage of the interval over sets against the pooled Wilson
interval. Writes DIR/replication.md and DIR/replication.json (default: FILE's folder).

The power is simulated at the reference method's rate and between-set spread at the reference level,
measured on FILE's sets; ``--reference-summary`` takes them instead from a harness ``summary.json``
over more sets (say ``experiments/evaluate.py --condition hard --seed 1 --demo-sets 10 --trials 10``):
five sets estimate a spread poorly (the method of moments gives 0 where their rates differ no more
than binomial noise on their placements), and the spread drives the power. Its rows join the spread
table, labelled with their seed.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from lfd_sim.core.cli import CliError, add_debug_flag, atomic_write_json, atomic_write_text, prepare_out_dir

RESULTS = Path("results")
DOCS_FACTORS = Path("docs") / "figures" / "factors.json"


def _shown(path: Path) -> str:
    """``path`` as written into the JSON: relative to the working folder where it lies under it (a file
    committed with the docs must not name the machine that wrote it)."""
    try:
        return str(path.resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


def _read_json(option: str, path: Path, hint: str) -> Any:
    """The JSON in the file ``option`` names; a :class:`CliError` naming the option and the file when it is
    missing (``hint``: how to make it) or not JSON."""
    if not path.is_file():
        raise CliError(f"{option}: {path} does not exist ({hint})")
    try:
        return json.loads(path.read_text())
    except ValueError as exc:
        raise CliError(f"{option}: {path} is not JSON ({exc})") from None


def _summary_rows(path: Path, level: str) -> list[dict]:
    """The spread rows of a harness summary.json at ``level``, labelled "LEVEL, seed S"."""
    from lfd_sim.core.errors import InputError
    from lfd_sim.stats.power import spread

    summary = _read_json("--reference-summary", path, "a harness run's summary.json, say results/evaluate/summary.json")
    condition = summary.get("condition")
    name = condition.get("name") if isinstance(condition, dict) else condition
    if not isinstance(summary.get("methods"), dict) or name is None:
        raise CliError(f"--reference-summary: {path} is not a harness summary (expected 'methods' and 'condition')")
    if name != level:
        raise CliError(f"--reference-summary: {path} is at level {name!r}, expected --reference-level {level!r}")
    try:
        return spread([{"label": f"{name}, seed {summary.get('seed', 0)}", "methods": summary["methods"]}])
    except InputError as exc:
        raise CliError(f"--reference-summary: {path}: {exc}") from None


def main(argv: list[str] | None = None, results: Path = RESULTS, prog: str | None = None) -> int:
    from lfd_sim.core.versions import versions
    from lfd_sim.stats.power import coverage_table, markdown, power_table, spread

    root = results.parent if results.name == "results" else Path.cwd()
    parser = argparse.ArgumentParser(prog=prog, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--factors", type=Path, default=root / DOCS_FACTORS, help="a factors.json with the levels over sets")
    parser.add_argument("--reference-method", default="full", help="whose rate and spread the power is for (default full)")
    parser.add_argument("--reference-level", default="hard", help="at which level (default hard)")
    parser.add_argument("--reference-summary", type=Path, default=None,
                        help="a harness summary.json over more sets to take the reference's rate and spread from")
    parser.add_argument("--sets", type=int, nargs="+", default=[3, 5, 10, 20], help="numbers of sets (default 3 5 10 20)")
    parser.add_argument("--trials", type=int, nargs="+", default=[10, 20, 50], help="placements per set (default 10 20 50)")
    parser.add_argument("--studies", type=int, default=2000, help="simulated studies per cell (default 2000)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=None, help="output folder (default FILE's folder)")
    add_debug_flag(parser)
    args = parser.parse_args(argv)
    found = _read_json("--factors", args.factors, "write it with experiments/factors.py --factors levels --demo-sets K "
                       "--figures DIR")
    if min(args.sets) < 2 or min(args.trials) < 1 or args.studies < 1 or args.seed < 0:
        raise CliError(f"expected --sets >= 2, --trials >= 1, --studies >= 1, --seed >= 0; got {args.sets}, {args.trials}, "
                       f"{args.studies}, {args.seed}")
    if "levels" not in found:
        raise CliError(f"--factors: {args.factors} has no 'levels' factor (it has {sorted(found)})")
    rows = spread(found["levels"])
    if args.reference_summary is None:
        ref = next((r for r in rows if r["method"] == args.reference_method and r["level"] == args.reference_level), None)
        if ref is None:
            raise CliError(f"--reference-method/--reference-level: no {args.reference_method!r} at {args.reference_level!r} "
                           f"in {args.factors} (there: {sorted({(r['method'], r['level']) for r in rows})})")
    else:
        extra = _summary_rows(args.reference_summary, args.reference_level)
        rows += extra
        ref = next((r for r in extra if r["method"] == args.reference_method), None)
        if ref is None:
            raise CliError(f"--reference-summary: {args.reference_summary} has no method {args.reference_method!r} with "
                           f"several sets (there: {sorted(r['method'] for r in extra)})")
        ref = {**ref, "source": _shown(args.reference_summary)}
    powers = power_table(ref["rate"], ref["sd_between"], (0.1, 0.2), args.sets, args.trials, seed=args.seed,
                         studies=args.studies)
    cases = [(ref["rate"], ref["sd_between"]), (ref["rate"], 0.0), (0.9, 0.08)]
    coverage = coverage_table(cases, [(5, 10), (5, 20), (10, 10)], seed=args.seed, studies=min(args.studies, 1000))
    out = prepare_out_dir(args.out or args.factors.parent)
    text = markdown(rows, powers, ref, coverage)
    atomic_write_text(out / "replication.md", text)
    atomic_write_json(out / "replication.json", {"source": _shown(args.factors), "reference": ref, "spread": rows,
                                                  "power": powers, "coverage": coverage, "seed": args.seed,
                                                  "studies": args.studies, "versions": versions()})
    print(text, end="")
    print(f"wrote {out / 'replication.md'}, {out / 'replication.json'}")
    return 0
