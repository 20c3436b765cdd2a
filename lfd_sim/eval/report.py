"""The harness's results: ``summary.json``, the Markdown table ``summary.md`` and two plots.

Everything here is computed from the sorted trial records alone, so a run that was killed and
resumed writes the same summary as one that was not (the mean wall times aside).
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from lfd_sim.core.cli import atomic_write_json, atomic_write_text
from lfd_sim.stats.clustered import (CMH_METHOD, KG_METHOD, MIN_SETS_FOR_INTERVAL, T_METHOD, clustered_interval, cmh_test,
                                    rate_interval, set_t_test, too_few_sets_for_interval)
from lfd_sim.stats.proportions import compare_paired, wilson_interval
from lfd_sim import methods, tasks
from lfd_sim.core.versions import versions
from lfd_sim.viz.plots import save, subplots
from lfd_sim.viz.sweep_plots import plot_failures, plot_placements

REFERENCE = "full"
INTERVAL_METHOD = "Newcombe (1998) hybrid score interval for paired proportions (method 10)"


def _sets(records: list[dict[str, Any]]) -> list[list[dict[str, Any]]]:
    """The records grouped by demonstration set, in set order (a record from before the sets: set 0)."""
    by: dict[int, list[dict[str, Any]]] = {}
    for r in records:
        by.setdefault(int(r.get("set", 0)), []).append(r)
    return [by[k] for k in sorted(by)]


def method_summary(records: list[dict[str, Any]]) -> dict[str, Any]:
    """n, successes, rate (every trial pooled), Wilson 95% interval (the trials as one set's), per set
    (rates and trial counts in set order), the interval over sets and placements (None with
    ``interval95_why`` from 2 to :data:`~lfd_sim.stats.clustered.MIN_SETS_FOR_INTERVAL` - 1 sets; Wilson's
    with one set), failure counts by reason, mean wall time [s] (and path errors)."""
    n = len(records)
    k = sum(bool(r["success"]) for r in records)
    ci = wilson_interval(k, n)
    sets = _sets(records)
    per_k = [sum(bool(r["success"]) for r in rs) for rs in sets]
    per_n = [len(rs) for rs in sets]
    extra: dict[str, Any] = {}
    if len(sets) >= MIN_SETS_FOR_INTERVAL:
        kg = clustered_interval(per_k, per_n)
        interval = [kg.low, kg.high]
        extra = {"design_effect": kg.design_effect, "effective_n": kg.effective_n}
    elif len(sets) >= 2:
        interval, extra = None, {"interval95_why": too_few_sets_for_interval(len(sets))}
    else:
        interval = [ci.low, ci.high]
    out: dict[str, Any] = {
        "n": n, "successes": k, "rate": ci.estimate if n else None, "wilson95": [ci.low, ci.high],
        "sets": len(sets), "per_set": [kk / nn for kk, nn in zip(per_k, per_n)], "per_set_n": per_n,
        "interval95": interval, **extra,
        "failures": dict(sorted(Counter(r["failure"] for r in records if not r["success"]).items())),
        "mean_wall_time_s": float(np.mean([r["wall_time_s"] for r in records])) if n else None,
    }
    for field in ("rms_error_m", "hausdorff_m"):
        if records and field in records[0]:
            out[f"mean_{field}"] = float(np.mean([r[field] for r in records]))
    return out


def _outcomes(records: list[dict[str, Any]]) -> dict[tuple[int, int], bool]:
    return {(int(r.get("set", 0)), int(r["trial"])): bool(r["success"]) for r in records}


def pairwise(by_method: dict[str, list[dict[str, Any]]], paired: set[str]) -> dict[str, Any]:
    """Each method in ``paired`` against :data:`REFERENCE` on the trials both have (same sets and
    placements): McNemar and Newcombe on the pooled pairs; with several sets also the per-set
    differences, Cochran-Mantel-Haenszel stratified by set and the t-test of the sets as replicates."""
    if REFERENCE not in by_method:
        return {}
    ref = _outcomes(by_method[REFERENCE])
    out = {}
    for name, records in by_method.items():
        if name == REFERENCE or name not in paired:
            continue
        other = _outcomes(records)
        common = sorted(ref.keys() & other.keys())
        cmp = compare_paired([ref[i] for i in common], [other[i] for i in common])
        entry: dict[str, Any] = {
            "n_paired": len(common), "table": cmp.table._asdict(), "mcnemar_exact_p": cmp.p_value,
            "difference": cmp.difference.estimate, "difference95": [cmp.difference.low, cmp.difference.high],
            "difference_is": f"rate({name}) - rate({REFERENCE})", "interval": INTERVAL_METHOD}
        sets = sorted({k for k, _ in common})
        if len(sets) >= 2:
            a = [[ref[i] for i in common if i[0] == k] for k in sets]
            b = [[other[i] for i in common if i[0] == k] for k in sets]
            diffs = [float(np.mean(bb) - np.mean(aa)) for aa, bb in zip(a, b)]
            t = set_t_test(diffs)
            entry.update({"per_set_difference": diffs, "cmh_p": cmh_test(a, b), "t_p_over_sets": t.p_value,
                          "difference95_over_sets": None if t.reason else [t.low, t.high]})
            if t.reason:
                entry["t_over_sets_why"] = t.reason
        out[name] = entry
    return out


def summarize(config: Any, records: list[dict[str, Any]], skipped: dict[str, str]) -> dict[str, Any]:
    by_method = {m: [r for r in records if r["method"] == m] for m in config.methods if m not in skipped}
    paired = {m for m in by_method if methods.get(m).conditions == "new"}
    sets = getattr(config, "demo_sets", 1)
    return {
        "task": config.task, "seed": config.seed, "demos": config.demos, "trials_per_method": config.trials,
        "demo_sets": sets, "set_seeds": config.set_seeds() if hasattr(config, "set_seeds") else [config.seed],
        "condition": config.condition.to_dict(),
        "methods": {m: {"description": methods.get(m).description, **method_summary(rs)}
                    for m, rs in by_method.items()},
        "vs_full": pairwise(by_method, paired),
        "skipped": dict(skipped),
        "versions": versions(),
        "notes": {"wilson95": "95% Wilson score interval of the success rate, every trial taken as independent "
                              "(exact for one demonstration set)",
                  "interval95": "95% interval of the rate over demonstration sets and placements: " + KG_METHOD
                                + f" (with one set: wilson95; with 2 to {MIN_SETS_FOR_INTERVAL - 1} sets: null, "
                                  "the reason in interval95_why)",
                  "per_set": "success rate of each demonstration set, in set order (set_seeds)",
                  "trials_per_method": "trials per demonstration set",
                  "vs_full": "paired on the same sets and placements; McNemar's exact test (two-sided binomial on "
                             "the discordant pairs) and " + INTERVAL_METHOD + " on the pooled pairs; with several "
                             "sets: cmh_p, " + CMH_METHOD + "; t_p_over_sets and difference95_over_sets, " + T_METHOD
                             + " (null where the sets cannot tell, the reason in t_over_sets_why)",
                  "demonstrated": "methods run under the demonstrations' own conditions (the replay ceiling): "
                                  "one trial per demonstration, not paired with the others"},
    }


def pct(x: float | None) -> str:
    """A rate as a whole percentage ("-" for none)."""
    return "-" if x is None or x != x else f"{100 * x:.0f}%"


def p_value(x: float | None) -> str:
    """A p-value to two significant digits ("-" for none)."""
    return "-" if x is None else f"{x:.2g}"


def pp(x: float) -> str:
    """A difference of rates in signed percentage points."""
    return f"{100 * x:+.0f}"


class Table(NamedTuple):
    """The results table as plain-text cells, every number formatted once: ``summary.md`` writes it as
    Markdown, ``report.html`` as HTML (:func:`table`). ``notes``: the footnotes the cells point to
    (why a statistic is missing), numbered from 1; ``skipped``: (method, why)."""

    header: list[str]
    rows: list[list[str]]
    notes: list[str]
    skipped: list[tuple[str, str]]


def table(summary: dict[str, Any]) -> Table:
    """The results table of a summary: one row per method; with several demonstration sets the per-set
    rates, the interval over sets, the difference from ``full`` with its interval over sets and the
    stratified tests. A statistic the sets cannot give is "-" with a footnote saying why."""
    sets = summary.get("demo_sets", 1)
    notes: list[str] = []

    def note(why: str) -> str:
        if why not in notes:
            notes.append(why)
        return f"- [{notes.index(why) + 1}]"

    if sets > 1:
        header = ["method", "sets x trials", "success", "per set", "95% over sets",
                  "vs full: difference [95% over sets]", "CMH p", "t p over sets", "McNemar p", "failures", "s/trial"]
    else:
        header = ["method", "trials", "success", "95% Wilson", "vs full: difference [95% CI]", "McNemar p",
                  "failures", "s/trial"]
    rows = []
    for name, s in summary["methods"].items():
        cmp = summary["vs_full"].get(name)
        fails = ", ".join(f"{k} {v}" for k, v in s["failures"].items()) or "-"
        wall = f"{s['mean_wall_time_s']:.1f}" if s["mean_wall_time_s"] is not None else "-"
        path = (f" (mean RMS {1e3 * s['mean_rms_error_m']:.1f} mm, Hausdorff {1e3 * s['mean_hausdorff_m']:.1f} mm)"
                if "mean_rms_error_m" in s else "")
        success = f"{s['successes']}/{s['n']} ({pct(s['rate'])}){path}"
        mcnemar = p_value(cmp["mcnemar_exact_p"] if cmp else None)
        if sets == 1:
            diff = (f"{pp(cmp['difference'])} pp [{pp(cmp['difference95'][0])}, {pp(cmp['difference95'][1])}]"
                    if cmp else "-")
            rows.append([name, str(s["n"]), success, f"{pct(s['wilson95'][0])}-{pct(s['wilson95'][1])}", diff,
                         mcnemar, fails, wall])
            continue
        per = " ".join(f"{100 * r:.0f}" for r in s.get("per_set", []))
        interval = rate_interval(s)
        spread = (f"{pct(interval[0])}-{pct(interval[1])}" if interval is not None
                  else note(s.get("interval95_why") or too_few_sets_for_interval(s.get("sets", sets))))
        diff, t_p = "-", "-"
        if cmp and "per_set_difference" in cmp:
            d95 = cmp.get("difference95_over_sets")
            why = cmp.get("t_over_sets_why")
            diff = (f"{pp(cmp['difference'])} pp [{pp(d95[0])}, {pp(d95[1])}]" if d95 is not None
                    else f"{pp(cmp['difference'])} pp {note(why or 'the sets cannot tell')}")
            t_p = p_value(cmp.get("t_p_over_sets")) if cmp.get("t_p_over_sets") is not None else note(why or "")
        rows.append([name, f"{s.get('sets', 1)} x {max(s.get('per_set_n', [s['n']]))}", success, per, spread, diff,
                     p_value(cmp.get("cmh_p") if cmp else None), t_p, mcnemar, fails, wall])
    return Table(header, rows, notes, list(summary["skipped"].items()))


def headline(summary: dict[str, Any]) -> str:
    """One sentence: the task, seed, demonstrations, condition, sets and MuJoCo's version."""
    sets = summary.get("demo_sets", 1)
    level = summary.get("condition", {}).get("name", "nominal")
    head = f"Task {summary['task']}, seed {summary['seed']}, demonstrations {summary['demos']}, condition {level}"
    if sets > 1:
        head += f", {sets} demonstration sets of {summary['trials_per_method']} placements each"
    mj = summary.get("versions", {}).get("mujoco")
    return head + (f" (MuJoCo {mj})" if mj else "") + "."


def markdown(summary: dict[str, Any]) -> str:
    """``summary.md``: the headline and :func:`table` as Markdown, its footnotes below."""
    t = table(summary)
    lines = ["| " + " | ".join(t.header) + " |", "|---" * len(t.header) + "|"]
    lines += ["| " + " | ".join(row) + " |" for row in t.rows]
    lines += [f"| {name} | 0 | skipped: {why} |" + " |" * (len(t.header) - 3) for name, why in t.skipped]
    foot = "".join(f"\n[{i}] {why}." for i, why in enumerate(t.notes, 1))
    return headline(summary) + "\n\n" + "\n".join(lines) + "\n" + ("\n" + foot.lstrip("\n") + "\n" if foot else "")


def plot_summary(summary: dict[str, Any], out: Path) -> list[Path]:
    """success.png (rate per method with its interval over sets, or Wilson's for one set, and each set's
    rate as a dot) and failures.png (counts by reason)."""

    names = list(summary["methods"])
    if not names:
        return []
    ms = summary["methods"]
    rates = np.array([ms[m]["rate"] or 0.0 for m in names])
    bounds = [rate_interval(ms[m]) or [np.nan, np.nan] for m in names]  # None: too few sets
    lo = np.array([b[0] for b in bounds], dtype=float)
    hi = np.array([b[1] for b in bounds], dtype=float)
    fig, ax = subplots(figsize=(1.1 * len(names) + 2, 3.2))
    x = np.arange(len(names))
    ax.bar(x, rates, color="C0", alpha=0.6)
    ax.errorbar(x, rates, yerr=np.clip([rates - lo, hi - rates], 0.0, None), fmt="none", ecolor="k", capsize=4)
    sets = summary.get("demo_sets", 1)
    if sets > 1:
        for i, m in enumerate(names):
            per = np.asarray(ms[m].get("per_set", []), dtype=float)
            if per.size:
                ax.scatter(i + np.linspace(-0.25, 0.25, per.size), per, s=12, color="C3", zorder=3,
                           label="one demonstration set" if i == 0 else None)
        ax.legend(loc="lower right", fontsize=7, frameon=False)
    what = (f"over {sets} demonstration sets (Korn-Graubard)" if sets >= MIN_SETS_FOR_INTERVAL else
            f"none: {sets} sets, an interval needs {MIN_SETS_FOR_INTERVAL}" if sets > 1 else "Wilson")
    ax.set(ylabel="success rate", ylim=(0, 1.05), title=f"{summary['task']}: success, 95% intervals {what}")
    ax.set_xticks(x, names, rotation=30, ha="right")
    paths = [save(fig, out / "success.png")]

    paths.append(plot_failures(summary, out / "failures.png"))
    return paths


def write_report(out: Path, config: Any, records: list[dict[str, Any]], skipped: dict[str, str],
                 plots: bool = True) -> dict[str, Any]:
    summary = summarize(config, records, skipped)
    atomic_write_json(out / "summary.json", summary)
    atomic_write_text(out / "summary.md", markdown(summary))
    if plots:
        plot_summary(summary, out)

        plot_placements(records, tasks.get(config.task).objects, out / "placements.png")
    return summary
