"""Several runs of the harness side by side: a method-by-run table and figure from their ``summary.json``.

A run is a folder that :func:`lfd_sim.eval.harness.evaluate` wrote (``lfd-sim evaluate --out RUN``);
its column is named by its level (``condition.name``), or by its folder where two runs share a level.
Every cell is the run's own numbers, formatted as in ``summary.md`` (one formatter,
:mod:`lfd_sim.stats.clustered`): successes / trials, the interval (over sets from three sets on,
Wilson's for one set, none for two) and the p-value against ``full`` on that run's sets and placements
(Cochran-Mantel-Haenszel stratified by set with several sets, McNemar's exact test with one).
Nothing is pooled across runs: each run is its own paired comparison.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from lfd_sim.core.errors import InputError
from lfd_sim.stats.clustered import interval_cell
from lfd_sim.viz.sweep_plots import plot_factors

SUMMARY = "summary.json"


def load_run(folder: Path) -> dict[str, Any]:
    """The ``summary.json`` of a harness run folder (an :class:`InputError` naming the folder or file
    where it is missing or is not a harness summary)."""
    folder = Path(folder)
    path = folder / SUMMARY if folder.is_dir() else folder
    if not path.is_file():
        raise InputError(f"{folder}: no {SUMMARY} (expected a folder that lfd-sim evaluate --out wrote)")
    try:
        summary = json.loads(path.read_text())
    except ValueError as exc:
        raise InputError(f"{path}: not JSON ({exc})") from None
    if not isinstance(summary, dict) or not isinstance(summary.get("methods"), dict) or "task" not in summary:
        raise InputError(f"{path}: not a harness summary (expected the fields 'task' and 'methods')")
    return summary


def _labels(runs: list[tuple[Path, dict[str, Any]]]) -> list[str]:
    levels = [str(s.get("condition", {}).get("name", "nominal")) for _, s in runs]
    return [lv if levels.count(lv) == 1 else f"{lv} ({Path(p).name})" for lv, (p, _) in zip(levels, runs)]


def _p_vs_full(summary: dict[str, Any], method: str) -> float | None:
    cmp = summary.get("vs_full", {}).get(method)
    if not cmp:
        return None
    return cmp.get("cmh_p") if "cmh_p" in cmp else cmp.get("mcnemar_exact_p")


def compare(runs: list[tuple[Path, dict[str, Any]]]) -> dict[str, Any]:
    """The comparison of ``runs`` ((folder, summary) each, in column order): the task, the columns
    (label, folder, level, sets, trials per set, MuJoCo), the methods in order of first appearance, and
    per method and column the run's summary of that method (None where the run has no such method) with
    its p-value against ``full``. All runs must be of one task."""
    if not runs:
        raise InputError("compare: expected at least one run folder")
    tasks = {s["task"] for _, s in runs}
    if len(tasks) > 1:
        raise InputError("compare: the runs are of different tasks (" + ", ".join(f"{p}: {s['task']}" for p, s in runs)
                         + "); compare runs of one task")
    labels = _labels(runs)
    methods = list(dict.fromkeys(m for _, s in runs for m in s["methods"]))
    columns = [{"label": lb, "run": str(p), "level": s.get("condition", {}).get("name", "nominal"),
                "demo_sets": s.get("demo_sets", 1), "trials_per_set": s.get("trials_per_method"),
                "demos": s.get("demos"), "mujoco": s.get("versions", {}).get("mujoco"),
                "lfd_sim_source": s.get("versions", {}).get("lfd_sim_source")}
               for lb, (p, s) in zip(labels, runs)]
    cells = {m: [None if m not in s["methods"] else {**s["methods"][m], "p_vs_full": _p_vs_full(s, m)}
                 for _, s in runs] for m in methods}
    return {"task": runs[0][1]["task"], "columns": columns, "methods": methods, "cells": cells}


def cell(c: dict[str, Any] | None) -> str:
    """One table cell: "k/n (lo-hi%)", ", p = x" against full, the failures by reason."""
    if c is None:
        return "-"
    if not c.get("n"):
        return "0 trials"
    text = f"{c['successes']}/{c['n']} ({interval_cell(c)})"
    if c.get("p_vs_full") is not None:
        text += f", p = {c['p_vs_full']:.2g}"
    fails = ", ".join(f"{k} {v}" for k, v in c.get("failures", {}).items())
    return text + (f": {fails}" if fails else "")


def markdown(result: dict[str, Any]) -> str:
    """``compare.md``: a line on what each column is, then a row per method and a column per run."""
    cols = result["columns"]
    head = [f"Task {result['task']}; " + "; ".join(
        f"{c['label']}: {c['run']}, {c['demo_sets']} set(s) x {c['trials_per_set']} placements, "
        f"{c['demos']} demonstrations, MuJoCo {c['mujoco']}, source {c['lfd_sim_source']}" for c in cols) + ".",
        "", "Each cell: successes/trials (95% interval: over sets from 3 sets, Wilson's for one set, none for 2), "
        "p against full on that run's sets and placements (CMH with several sets, McNemar with one), failures.", ""]
    rows = ["| method | " + " | ".join(c["label"] for c in cols) + " |", "|---" * (len(cols) + 1) + "|"]
    rows += [f"| {m} | " + " | ".join(cell(c) for c in result["cells"][m]) + " |" for m in result["methods"]]
    return "\n".join(head + rows) + "\n"


def plot(result: dict[str, Any], path: Path) -> Path:
    """``compare.png``: each method's rate per run with its interval and each set's rate (as the factors'
    figure draws a factor's points)."""

    points = [{"label": c["label"], "demo_sets": c["demo_sets"], "method_order": result["methods"],
               "methods": {m: result["cells"][m][i] for m in result["methods"] if result["cells"][m][i] is not None}}
              for i, c in enumerate(result["columns"])]
    return plot_factors({f"{result['task']}: the runs compared": points}, path)
