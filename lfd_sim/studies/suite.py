"""The whole suite at a level: every registered task, every method, over demonstration sets.

Each (task) is one harness evaluation (:func:`lfd_sim.eval.harness.evaluate`) in ``out/<task>/``, so a
rerun resumes what is on file and every cell can be opened as an ordinary evaluation (its
``report.html``). The table: a row per method, a column per task (rate over sets and placements, its
95% interval over sets, the CMH p-value against ``full``), and the mean rate over the tasks where the
method ran. A method that cannot apply to a task (say, one that needs objects on a task with none)
fails every trial there as ``learn error``; the table says "n/a" with the reason rather than 0%.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Callable

import numpy as np

from lfd_sim import tasks as task_registry
from lfd_sim.core.errors import InputError
from lfd_sim.stats.clustered import interval_cell
from lfd_sim.tasks.conditions import Level
from lfd_sim.eval.harness import EvalConfig, evaluate
from lfd_sim.viz.sweep_plots import plot_sets


def run_suite(methods: list[str], out: Path, condition: Level, demo_sets: int = 5, trials: int = 10, seed: int = 0,
              workers: int = 2, task_names: list[str] | None = None, resume: bool = True,
              log: Callable[[str], None] = print) -> dict[str, Any]:
    """Evaluate ``methods`` on every task (or ``task_names``) at ``condition``; return the suite's results
    (JSON-ready): per task the harness summary's per-method rates, intervals, per-set rates, failures and
    tests against full, and per method its mean over tasks."""

    names = list(task_names or task_registry.names())
    for name in names:
        task_registry.get(name)
    results: dict[str, Any] = {"condition": condition.to_dict(), "demo_sets": demo_sets, "trials": trials,
                               "seed": seed, "methods": list(methods), "tasks": {}}
    for i, name in enumerate(names, start=1):
        task = task_registry.get(name)
        log(f"[suite] task {i}/{len(names)}: {name}")
        config = EvalConfig(task=name, methods=tuple(methods), trials=trials, seed=seed, demos=task.suite_demos,
                            workers=workers, condition=condition, demo_sets=demo_sets)
        folder = Path(out) / name
        result = evaluate(config, folder, resume=resume and (folder / "run.json").exists(), plots=False, log=log,
                          report_videos=0)
        results["tasks"][name] = cell_results(result.summary, result.records)
        results["versions"] = result.summary.get("versions")
    results["mean_over_tasks"] = means(results)
    return results


def cell_results(summary: dict[str, Any], records: list[dict[str, Any]]) -> dict[str, Any]:
    """One task's column: per method the rate, intervals, per-set rates, failures, CMH p against full,
    and ``applies`` False with the reason where every trial failed to learn."""
    out = {}
    for m, s in summary["methods"].items():
        rs = [r for r in records if r["method"] == m]
        cmp = summary["vs_full"].get(m, {})
        applies = not rs or any(r["failure"] != "learn error" for r in rs)
        out[m] = {k: s[k] for k in ("n", "successes", "rate", "wilson95", "interval95", "per_set", "failures")
                  if k in s}
        out[m].update({"cmh_p": cmp.get("cmh_p"), "mcnemar_exact_p": cmp.get("mcnemar_exact_p"), "applies": applies})
        if not applies:
            out[m]["why"] = str(rs[0].get("detail") or "")[:160]
    for m, why in summary.get("skipped", {}).items():
        out[m] = {"n": 0, "applies": False, "why": why}
    return out


def means(results: dict[str, Any]) -> dict[str, Any]:
    """Per method: the mean rate over the tasks where it applies, and on how many tasks."""
    out = {}
    for m in results["methods"]:
        rates = [c[m]["rate"] for c in results["tasks"].values() if m in c and c[m].get("applies") and c[m]["n"]]
        out[m] = {"mean_rate": float(np.mean(rates)) if rates else None, "tasks": len(rates)}
    return out


def _cell(c: dict[str, Any]) -> str:
    """A method's cell: successes/trials (95% over sets), the CMH p against full, the failures by count."""
    interval = interval_cell(c)
    p = f", p = {c['cmh_p']:.2g}" if c.get("cmh_p") is not None else ""
    failures = sorted((c.get("failures") or {}).items(), key=lambda kv: (-kv[1], kv[0]))
    why = (": " + ", ".join(f"{k} {v}" for k, v in failures)) if failures else ""
    return f"{c['successes']}/{c['n']} ({interval}){p}{why}"


def markdown(results: dict[str, Any]) -> str:
    """The suite's table: method x task (successes/trials, 95% over sets, CMH p against full, the failures)
    and the mean rate over tasks."""
    task_names = list(results["tasks"])
    level = results["condition"]["name"]
    lines = [f"Suite at {level}: {results['demo_sets']} demonstration sets x {results['trials']} placements per "
             f"task and method, seed {results['seed']}; successes/trials (95% over sets), p = CMH against full "
             "stratified by set, the failures by count.",
             "", "| method | " + " | ".join(task_names) + " | mean over tasks |", "|---" * (len(task_names) + 2) + "|"]
    for m in results["methods"]:
        cells = []
        for t in task_names:
            c = results["tasks"][t].get(m)
            if c is None or not c.get("n"):
                cells.append("-" if c is None else f"n/a ({c.get('why', '')[:40]})")
            elif not c.get("applies", True):
                cells.append("n/a")
            else:
                cells.append(_cell(c))
        mean = results["mean_over_tasks"][m]
        tasks = mean["tasks"]
        cells.append("-" if mean["mean_rate"] is None
                     else f"{100 * mean['mean_rate']:.0f}% ({tasks} task{'' if tasks == 1 else 's'})")
        lines.append(f"| {m} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def plot_suite(results: dict[str, Any], path: Path) -> Path:
    """A panel per task: each method's rate with its interval over sets, and each set's rate as a dot."""

    points = [{"label": t, "demo_sets": results["demo_sets"], "method_order": results["methods"],
               "methods": {m: c for m, c in cells.items() if c.get("applies") and c.get("n")}}
              for t, cells in results["tasks"].items()]
    if not points:
        raise InputError("plot_suite: no task in the results")
    return plot_sets(points, path)
