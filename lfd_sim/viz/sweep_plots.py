"""Figures of the sweeps (:mod:`lfd_sim.studies.sweeps`), small PNGs written atomically."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

import numpy as np

from lfd_sim.stats.clustered import MIN_SETS_FOR_INTERVAL, rate_interval
from lfd_sim.viz.plots import save, subplots


def plot_rates(points: Sequence[Any], xlabel: str, title: str, path: Path, xscale: float = 1.0) -> Path:
    """Success rate with Wilson 95% intervals against a swept value (``RatePoint``s); x shown times ``xscale``."""
    x = np.array([p.value for p in points]) * xscale
    rate = np.array([p.successes / p.n for p in points])
    lo, hi = np.array([p.low for p in points]), np.array([p.high for p in points])
    fig, ax = subplots(figsize=(4.6, 3.0))
    ax.errorbar(x, rate, yerr=np.clip([rate - lo, hi - rate], 0.0, None), fmt="o-", capsize=4)
    for xi, p in zip(x, points):
        ax.annotate(f"{p.successes}/{p.n}", (xi, p.successes / p.n), textcoords="offset points", xytext=(4, 4), fontsize=7)
    ax.set(xlabel=xlabel, ylabel="success rate", ylim=(-0.05, 1.1), title=title)
    return save(fig, path)


def _region(ax: Any, region: Any, **kw: Any) -> None:
    a = np.linspace(*region.azimuth, 50)
    r0, r1 = region.radius
    xs = np.r_[r0 * np.cos(a), r1 * np.cos(a[::-1]), r0 * np.cos(a[:1])]
    ys = np.r_[r0 * np.sin(a), r1 * np.sin(a[::-1]), r0 * np.sin(a[:1])]
    ax.plot(xs, ys, **kw)


def plot_map(res: Any, path: Path) -> Path:
    """Left: success over the grid of cup positions, the demonstrated cups and the regions; right: success
    against the distance from the nearest demonstrated placement."""
    fig, (ax, bx) = subplots(1, 2, figsize=(9.0, 3.8))
    ok = res.success.astype(bool)
    ax.scatter(res.cup_xy[ok, 0], res.cup_xy[ok, 1], c="C2", marker="o", s=30, label="success")
    ax.scatter(res.cup_xy[~ok, 0], res.cup_xy[~ok, 1], c="C3", marker="x", s=30, label="failure")
    ax.scatter(res.demo_cups[:, 0], res.demo_cups[:, 1], c="k", marker="*", s=90, label="demonstrated cup")
    ax.scatter([res.trash_xy[0]], [res.trash_xy[1]], c="C1", marker="s", s=60, label="bin (fixed)")
    for k, (name, region) in enumerate(res.regions.items()):
        _region(ax, region, color=f"C{k}", lw=1, ls="-" if k == 0 else "--", label=f"{name} region")
    ax.set(xlabel="x [m]", ylabel="y [m]", aspect="equal", title="success over the table")
    ax.legend(fontsize=6, loc="lower left")
    bins = np.linspace(0, res.distance.max() + 1e-9, 6)
    idx = np.clip(np.digitize(res.distance, bins) - 1, 0, len(bins) - 2)
    centres = 0.5 * (bins[1:] + bins[:-1])
    rate = [res.success[idx == b].mean() if np.any(idx == b) else np.nan for b in range(len(centres))]
    bx.scatter(res.distance * 100, res.success + np.random.default_rng(0).uniform(-0.03, 0.03, res.success.size),
               s=10, alpha=0.6, c="k")
    bx.plot(centres * 100, rate, "o-", color="C0", label="rate per bin")
    bx.set(xlabel="distance from nearest demonstrated placement [cm]", ylabel="success", ylim=(-0.1, 1.1),
           title="interpolation vs extrapolation")
    bx.legend(fontsize=7)
    return save(fig, path)


def plot_recovery(points: Sequence[Any], path: Path) -> Path:
    n = [p.n_demos for p in points]
    fig, (ax, bx) = subplots(1, 2, figsize=(8.0, 3.0))
    ax.plot(n, [p.error_m * 1000 for p in points], "o-")
    ax.set(xlabel="demonstrations", ylabel="mean distance [mm]", title="GP mean vs unperturbed path (cup frame)")
    for level, key in ((0.5, "coverage_50"), (0.8, "coverage_80"), (0.95, "coverage")):
        line, = bx.plot(n, [getattr(p, key) for p in points], "o-", label=f"in {level:.0%} band (Student-t)")
        bx.axhline(level, color=line.get_color(), ls=":", lw=0.8)
    bx.plot(n, [p.coverage_gauss_95 for p in points], "x--", color="0.5", label="in mean +- 1.96 sd")
    bx.set(xlabel="demonstrations", ylabel="held-out coverage", ylim=(0, 1.02), title="band calibration")
    bx.legend(fontsize=7)
    return save(fig, path)


def plot_weights(rep: Any, policy: Any, path: Path) -> Path:
    """Fig. 4.11 style: the share of each constraint in the fused precision over time."""
    fig, ax = subplots(figsize=(6.0, 2.8))
    steps = np.arange(rep.weights.shape[0])
    for j, label in enumerate(["joint policy", *policy.frames]):
        ax.plot(steps, rep.weights[:, j], label=label, lw=1.6)
    ax.set(xlabel="time step", ylabel="share of fused precision", ylim=(0, 1.02),
           title="which constraint rules when (joint+task)")
    ax.legend(fontsize=7)
    return save(fig, path)


def plot_failures(summary: dict[str, Any], path: Path) -> Path:
    """Failures by reason per method, from an evaluation's summary.json."""
    names = list(summary["methods"])
    reasons = sorted({k for m in names for k in summary["methods"][m]["failures"]})
    fig, ax = subplots(figsize=(1.0 * len(names) + 2.5, 3.0))
    bottom = np.zeros(len(names))
    labels = [f"{m.split(':')[0].split('.')[-1]}\n({summary['methods'][m]['n']} trials)" for m in names]
    for i, reason in enumerate(reasons):
        c = np.array([summary["methods"][m]["failures"].get(reason, 0) for m in names])
        ax.bar(labels, c, bottom=bottom, label=reason, color=f"C{i + 1}")
        bottom += c
    level = (summary.get("condition") or {}).get("name", "nominal")
    ax.set(ylabel="failed trials", title=f"failures by reason, {summary.get('task', '')} at {level}")
    ax.tick_params(axis="x", labelsize=7)
    if reasons:
        ax.legend(fontsize=7)
    return save(fig, path)


def plot_factors(results: dict[str, list[dict[str, Any]]], path: Path) -> Path:
    """Success against each factor alone (:func:`lfd_sim.studies.factors.run_factors`): a panel per factor,
    a line per method over the factor's points, 95% intervals as error bars (over demonstration sets
    where the points have several, else Wilson's) and, with several sets, each set's rate as a faint dot
    beside its point: the spread the interval summarises."""
    names = list(results)
    cols = min(3, len(names))
    rows = (len(names) + cols - 1) // cols
    fig, axes = subplots(rows, cols, figsize=(4.4 * cols, 3.9 * rows), squeeze=False)
    fig.subplots_adjust(hspace=0.55)
    methods = list(dict.fromkeys(m for pts in results.values() for p in pts for m in p.get("method_order") or p["methods"]))
    for ax, factor in zip(axes.ravel(), names):
        points = results[factor]
        x = np.arange(len(points), dtype=float)
        present = [m for m in methods if any(m in p["methods"] for p in points)]
        for j, m in enumerate(present):
            shift = 0.06 * (j - (len(present) - 1) / 2)  # side by side, so the bars do not hide each other
            rows_m = [(i, p["methods"][m]) for i, p in enumerate(points) if m in p["methods"] and p["methods"][m]["n"]]
            if not rows_m:
                continue
            xi = x[[i for i, _ in rows_m]] + shift
            rate = np.array([s["rate"] for _, s in rows_m])
            bounds = [rate_interval(s) or (np.nan, np.nan) for _, s in rows_m]  # None: too few sets, no bar
            lo = np.array([b[0] for b in bounds], dtype=float)
            hi = np.array([b[1] for b in bounds], dtype=float)
            colour = f"C{methods.index(m) % 10}"
            ax.errorbar(xi, rate, yerr=np.clip([rate - lo, hi - rate], 0.0, None), fmt="o-", ms=3, lw=1.2,
                        capsize=2, color=colour, label=m.split(":")[0].split(".")[-1])
            for xv, (_, st) in zip(xi, rows_m):
                per = np.asarray(st.get("per_set", ()), dtype=float)
                if per.size > 1:
                    ax.scatter(np.full(per.size, xv + 0.03), per, s=5, color=colour, alpha=0.45, linewidths=0)
        ax.set_xticks(x, [p["label"].replace(" (", "\n(") for p in points], fontsize=7)
        n = max((s["n"] for p in points for s in p["methods"].values()), default=0)
        sets = max((int(p.get("demo_sets", 1)) for p in points), default=1)
        what = f"{sets} sets x {n // sets}" if sets > 1 else f"{n}"
        ax.set(ylabel="success rate", ylim=(-0.05, 1.05))
        ax.set_title(f"{factor}\n({what} placements per point)", fontsize=9)
        ax.grid(axis="y", lw=0.3)
    for ax in axes.ravel()[len(names):]:
        ax.set_visible(False)
    handles: dict[str, Any] = {}
    for ax in axes.ravel()[:len(names)]:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(lab, h)
    fig.legend(list(handles.values()), list(handles), fontsize=7, loc="lower center", ncol=min(5, len(handles)),
               bbox_to_anchor=(0.5, -0.02 - 0.025 * ((len(handles) - 1) // 5)), frameon=False)
    return save(fig, path)


def plot_sets(points: list[dict[str, Any]], path: Path) -> Path:
    """Each demonstration set's rate per method, a panel per point (say the levels of the discrimination
    table, :func:`lfd_sim.studies.factors.run_factors`): one dot per set, the pooled rate as a bar with its
    95% interval over sets. The spread of the dots is what one seed's table cannot show."""
    methods = list(dict.fromkeys(m for p in points for m in p.get("method_order") or p["methods"]))
    fig, axes = subplots(1, len(points), figsize=(max(4.0, 0.55 * len(methods) + 1.5) * len(points), 3.6),
                         squeeze=False, sharey=True)
    rng = np.random.default_rng(0)  # the dots' horizontal jitter only
    for ax, p in zip(axes[0], points):
        x = np.arange(len(methods), dtype=float)
        for i, m in enumerate(methods):
            s = p["methods"].get(m)
            if not s or not s["n"]:
                continue
            per = np.asarray(s.get("per_set", [s["rate"]]), dtype=float)
            ax.bar(x[i], s["rate"], color=f"C{i % 10}", alpha=0.35, width=0.7)
            ci = rate_interval(s)
            if ci is not None:  # none: too few sets for an interval over sets
                ax.errorbar(x[i], s["rate"], yerr=[[s["rate"] - ci[0]], [ci[1] - s["rate"]]], fmt="none", ecolor="k",
                            capsize=3)
            ax.scatter(x[i] + rng.uniform(-0.2, 0.2, per.size), per, s=14, color=f"C{i % 10}", edgecolor="k",
                       linewidth=0.4, zorder=3)
        sets = int(p.get("demo_sets", 1))
        n = max((s["n"] for s in p["methods"].values()), default=0)
        ax.set_xticks(x, [m.split(":")[0].split(".")[-1] for m in methods], rotation=40, ha="right", fontsize=7)
        ax.set(ylim=(-0.05, 1.05), title=f"{p['label']}: {sets} sets x {n // max(sets, 1)} placements")
        ax.grid(axis="y", lw=0.3)
    axes[0][0].set_ylabel("success rate (dot: one demonstration set)")
    return save(fig, path)


REASON_COLOURS = ("#d62728", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf", "#1f77b4")


def plot_placements(records: list[dict[str, Any]], objects: tuple[str, ...], path: Path) -> Path | None:
    """Where on the table each method succeeded or failed: a panel per method, each trial's first object
    (say the cup) at its placement, coloured by outcome (success green, each failure reason its own
    colour), the second object's placements (say the bin) as faint crosses. Seen from above, the robot
    at the bottom. None where the records carry no ``<object>_xy`` placement."""
    if not objects or not records or f"{objects[0]}_xy" not in records[0]:
        return None
    methods = list(dict.fromkeys(r["method"] for r in records))
    reasons = sorted({r["failure"] for r in records if not r["success"]})
    colour = {"success": "#2ca02c", **{reason: REASON_COLOURS[i % len(REASON_COLOURS)] for i, reason in enumerate(reasons)}}
    keys = [f"{o}_xy" for o in objects[:2] if f"{o}_xy" in records[0]]
    every = np.array([r[k] for r in records for k in keys], dtype=float)  # (n, 2) world x, y
    lo, hi = every.min(axis=0) - 0.03, every.max(axis=0) + 0.03
    aspect = (hi[0] - lo[0]) / max(hi[1] - lo[1], 1e-6)  # panel height / width: x up, y across
    cols = min(3, len(methods))
    rows = (len(methods) + cols - 1) // cols
    width = 3.6
    fig, axes = subplots(rows, cols, figsize=(width * cols, (width * aspect + 0.55) * rows + 0.5), squeeze=False)
    for ax, m in zip(axes.ravel(), methods):
        rs = [r for r in records if r["method"] == m]
        if len(keys) > 1:
            other = np.array([r[keys[1]] for r in rs])
            ax.scatter(other[:, 1], other[:, 0], marker="x", s=9, color="0.7", linewidths=0.7)
        for outcome in colour:
            xy = np.array([r[keys[0]] for r in rs if (r["failure"] if not r["success"] else "success") == outcome])
            if len(xy):
                ax.scatter(xy[:, 1], xy[:, 0], s=15, color=colour[outcome], edgecolor="k", linewidth=0.3, label=outcome)
        ok = sum(r["success"] for r in rs)
        ax.set_title(f"{m.split(':')[0].split('.')[-1]}: {ok}/{len(rs)}", fontsize=8)
        ax.set(xlim=(hi[1], lo[1]), ylim=(lo[0], hi[0]))  # world y runs to the left, seen from behind the robot
        ax.set_aspect("equal")
        ax.tick_params(labelsize=6)
        ax.set_xlabel("world y [m]", fontsize=6)
        ax.set_ylabel("world x [m]", fontsize=6)
    for ax in axes.ravel()[len(methods):]:
        ax.set_visible(False)
    handles: dict[str, Any] = {}
    for ax in axes.ravel()[:len(methods)]:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(lab, h)
    what = f"{objects[0]} placements by outcome" + (f" (x: {objects[1]})" if len(keys) > 1 else "")
    fig.legend(list(handles.values()), list(handles), fontsize=7, loc="upper center", ncol=min(7, len(handles)),
               frameon=False, title=what, title_fontsize=7, bbox_to_anchor=(0.5, 1.0))
    fig.subplots_adjust(top=1 - 0.55 / ((width * aspect + 0.55) * rows + 0.5), hspace=0.6)
    return save(fig, path)


def plot_data_efficiency(found: dict[str, Any], path: Path) -> Path:
    """Success against the number of demonstrations (log scale), a panel per level: each method's rate over
    sets and placements, each set's rate as a small mark, and from
    :data:`~lfd_sim.stats.clustered.MIN_SETS_FOR_INTERVAL` sets on
    the 95% interval over sets (:mod:`lfd_sim.studies.data_efficiency`); with fewer sets there is none."""
    levels = list(found["results"])
    methods = found["methods"]
    bars = found["demo_sets"] >= MIN_SETS_FOR_INTERVAL
    fig, axes = subplots(1, len(levels), figsize=(4.8 * len(levels), 3.6), squeeze=False, sharey=True)
    for ax, level in zip(axes[0], levels):
        by_n = found["results"][level]
        for j, m in enumerate(methods):
            cells = [(n, by_n.get(str(n), {}).get(m)) for n in found["counts"]]
            cells = [(n, c) for n, c in cells if c is not None and c.get("n")
                     and c["failures"].get("learn error", 0) < c["n"]]  # a method that cannot learn from n: no point
            if not cells:
                continue
            x = np.array([n for n, _ in cells]) * (1 + 0.04 * (j - (len(methods) - 1) / 2))  # side by side
            rate = np.array([c["rate"] for _, c in cells])
            if bars:
                lo = np.array([c["interval95"][0] for _, c in cells])
                hi = np.array([c["interval95"][1] for _, c in cells])
                line = ax.errorbar(x, rate, yerr=np.clip([rate - lo, hi - rate], 0.0, None), marker="o", ms=4,
                                   capsize=2, label=m.split(":")[0])[0]
            else:
                (line,) = ax.plot(x, rate, marker="o", ms=4, label=m.split(":")[0])
            for xi, (_, c) in zip(x, cells):
                ax.plot([xi] * len(c["per_set"]), c["per_set"], ls="none", marker="_", ms=7, color=line.get_color(),
                        alpha=0.6)
        ax.set_xscale("log")
        ax.set_xticks(found["counts"], [str(n) for n in found["counts"]])  # the study's counts, not powers of 10
        ax.minorticks_off()
        ax.set(xlabel="demonstrations", title=f"{found['task']}, {level}", ylim=(-0.05, 1.05))
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("success (95% over sets)" if bars else "success (marks: each set)")
    axes[0][-1].legend(fontsize=7, loc="best")
    return save(fig, path)
