"""The harness's results: ``summary.json``, the Markdown table ``summary.md`` and two plots.

Everything here is computed from the sorted trial records alone, so a run that was killed and
resumed writes the same summary as one that was not (the mean wall times aside).
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

from lfd_sim.core.cli import atomic_write_json, atomic_write_text
from lfd_sim.eval.stats import compare_paired, wilson_interval

REFERENCE = "full"
INTERVAL_METHOD = "Newcombe (1998) hybrid score interval for paired proportions (method 10)"


def method_summary(records: list[dict[str, Any]]) -> dict[str, Any]:
    """n, successes, rate, Wilson 95% interval, failure counts by reason, mean wall time [s] (and path errors)."""
    n = len(records)
    k = sum(bool(r["success"]) for r in records)
    ci = wilson_interval(k, n)
    out: dict[str, Any] = {
        "n": n, "successes": k, "rate": ci.estimate if n else None, "wilson95": [ci.low, ci.high],
        "failures": dict(sorted(Counter(r["failure"] for r in records if not r["success"]).items())),
        "mean_wall_time_s": float(np.mean([r["wall_time_s"] for r in records])) if n else None,
    }
    for field in ("rms_error_m", "hausdorff_m"):
        if records and field in records[0]:
            out[f"mean_{field}"] = float(np.mean([r[field] for r in records]))
    return out


def pairwise(by_method: dict[str, list[dict[str, Any]]], paired: set[str]) -> dict[str, Any]:
    """Each method in ``paired`` against :data:`REFERENCE` on the trials both have (same placements)."""
    if REFERENCE not in by_method:
        return {}
    ref = {r["trial"]: bool(r["success"]) for r in by_method[REFERENCE]}
    out = {}
    for name, records in by_method.items():
        if name == REFERENCE or name not in paired:
            continue
        other = {r["trial"]: bool(r["success"]) for r in records}
        common = sorted(ref.keys() & other.keys())
        cmp = compare_paired([ref[i] for i in common], [other[i] for i in common])
        out[name] = {"n_paired": len(common), "table": cmp.table._asdict(), "mcnemar_exact_p": cmp.p_value,
                     "difference": cmp.difference.estimate, "difference95": [cmp.difference.low, cmp.difference.high],
                     "difference_is": f"rate({name}) - rate({REFERENCE})", "interval": INTERVAL_METHOD}
    return out


def summarize(config: Any, records: list[dict[str, Any]], skipped: dict[str, str]) -> dict[str, Any]:
    from lfd_sim import methods

    by_method = {m: [r for r in records if r["method"] == m] for m in config.methods if m not in skipped}
    paired = {m for m in by_method if methods.get(m).conditions == "new"}
    return {
        "task": config.task, "seed": config.seed, "demos": config.demos, "trials_per_method": config.trials,
        "condition": config.condition.to_dict(),
        "methods": {m: {"description": methods.get(m).description, **method_summary(rs)}
                    for m, rs in by_method.items()},
        "vs_full": pairwise(by_method, paired),
        "skipped": dict(skipped),
        "notes": {"wilson95": "95% Wilson score interval of the success rate",
                  "vs_full": "paired on the same placements; McNemar's exact test (two-sided binomial on the "
                             "discordant pairs); " + INTERVAL_METHOD,
                  "demonstrated": "methods run under the demonstrations' own conditions (the replay ceiling): "
                                  "one trial per demonstration, not paired with the others"},
    }


def _pct(x: float | None) -> str:
    return "-" if x is None or x != x else f"{100 * x:.0f}%"


def markdown(summary: dict[str, Any]) -> str:
    """The results table: one row per method."""
    rows = ["| method | trials | success | 95% Wilson | vs full: difference [95% CI] | McNemar p | failures | s/trial |",
            "|---|---|---|---|---|---|---|---|"]
    for name, s in summary["methods"].items():
        cmp = summary["vs_full"].get(name)
        diff = (f"{100 * cmp['difference']:+.0f} pp [{100 * cmp['difference95'][0]:+.0f}, "
                f"{100 * cmp['difference95'][1]:+.0f}]" if cmp else "-")
        p = f"{cmp['mcnemar_exact_p']:.3g}" if cmp else "-"
        fails = ", ".join(f"{k} {v}" for k, v in s["failures"].items()) or "-"
        wall = f"{s['mean_wall_time_s']:.1f}" if s["mean_wall_time_s"] is not None else "-"
        path = (f" (mean RMS {1e3 * s['mean_rms_error_m']:.1f} mm, Hausdorff {1e3 * s['mean_hausdorff_m']:.1f} mm)"
                if "mean_rms_error_m" in s else "")
        rows.append(f"| {name} | {s['n']} | {s['successes']}/{s['n']} ({_pct(s['rate'])}){path} | "
                    f"{_pct(s['wilson95'][0])}-{_pct(s['wilson95'][1])} | {diff} | {p} | {fails} | {wall} |")
    for name, why in summary["skipped"].items():
        rows.append(f"| {name} | 0 | skipped: {why} | | | | | |")
    level = summary.get("condition", {}).get("name", "nominal")
    head = f"Task {summary['task']}, seed {summary['seed']}, demonstrations {summary['demos']}, condition {level}.\n\n"
    return head + "\n".join(rows) + "\n"


def plot_summary(summary: dict[str, Any], out: Path) -> list[Path]:
    """success.png (rate per method with its Wilson interval) and failures.png (counts by reason)."""
    from lfd_sim.viz.plots import save, subplots

    names = list(summary["methods"])
    if not names:
        return []
    rates = np.array([summary["methods"][m]["rate"] or 0.0 for m in names])
    lo = np.array([summary["methods"][m]["wilson95"][0] for m in names])
    hi = np.array([summary["methods"][m]["wilson95"][1] for m in names])
    fig, ax = subplots(figsize=(1.1 * len(names) + 2, 3.2))
    ax.bar(names, rates, color="C0", alpha=0.8)
    ax.errorbar(names, rates, yerr=np.clip([rates - lo, hi - rates], 0.0, None), fmt="none", ecolor="k", capsize=4)
    ax.set(ylabel="success rate", ylim=(0, 1.05), title=f"{summary['task']}: success with 95% Wilson intervals")
    ax.tick_params(axis="x", rotation=30)
    paths = [save(fig, out / "success.png")]
    from lfd_sim.viz.sweep_plots import plot_failures

    paths.append(plot_failures(summary, out / "failures.png"))
    return paths


def write_report(out: Path, config: Any, records: list[dict[str, Any]], skipped: dict[str, str],
                 plots: bool = True) -> dict[str, Any]:
    summary = summarize(config, records, skipped)
    atomic_write_json(out / "summary.json", summary)
    atomic_write_text(out / "summary.md", markdown(summary))
    if plots:
        plot_summary(summary, out)
    return summary
