"""Experiment III: leave-one-out over the LASA handwriting shapes, five methods side by side.

For each shape and each of its 7 demonstrations in turn: the other 6 are resampled and aligned
with DTW to their medoid (thesis section 3.5.1), every method of :mod:`lfd_sim.methods.trajectory`
learns from them, and the held-out demonstration -- aligned by DTW to the same reference -- is
scored against each method's mean and predictive distribution:

- ``rms``: RMS distance [mm] between the mean and the aligned held-out demonstration, step by step;
- ``dtw``: DTW distance [mm per step] between the mean and the held-out demonstration resampled to T
  (not aligned), the cumulative symmetric-pattern cost divided by 2T;
- ``sea``: swept error area [mm^2] (Khansari-Zadeh and Billard 2014): the sum over steps of the
  area of the quadrilateral (m_t, m_t+1, y_t+1, y_t) between mean and aligned held-out demonstration;
- ``coverage_50/80/95``: fraction of the held-out coordinates (steps x dimensions) inside the
  method's central band at that level; ``coverage_gauss_95``: the same for mean +- 1.96 sd
  with the predictive variance alone (the band before this issue's Student-t and correlated-mean term);
- ``nlpd``: negative log predictive density of the held-out points, summed over the two
  dimensions and averaged over steps [nats, positions in mm].
"""

from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np
from numpy.typing import NDArray

from lfd_sim.core.errors import InputError
from lfd_sim.core.versions import versions
from lfd_sim.methods.trajectory import LABELS, METHODS, get_method
from lfd_sim.learn.align import align
from lfd_sim.learn.dtw import dtw
from lfd_sim.learn.resample import resample
from lfd_sim.core.parallel import parallel_map
from lfd_sim.datasets.lasa import _check_shape, load_shape

Array = NDArray[np.float64]

T_STEPS = 100  # time base of the learned trajectories, as the policy's
WORKING_LENGTH = 250  # samples DTW runs on (the recordings have 1000)
LEVELS = (0.5, 0.8, 0.95)
METRICS = ("rms", "dtw", "sea", "coverage_50", "coverage_80", "coverage_95", "coverage_gauss_95", "nlpd")


def swept_error_area(a: Array, b: Array) -> float:
    """Swept error area [unit^2] between two equally long 2-D paths a, b (T, 2), point t with point t.

    Khansari-Zadeh and Billard (2014): sum over t of the area of the quadrilateral with corners
    a_t, a_t+1, b_t+1, b_t (shoelace formula; a self-crossing quadrilateral counts as its two triangles).
    """
    if a.shape != b.shape or a.ndim != 2 or a.shape[1] != 2:
        raise InputError(f"swept_error_area: expected two (T, 2) paths, got {a.shape} and {b.shape}")

    def tri(p: Array, q: Array, r: Array) -> Array:
        return 0.5 * np.abs((q[:, 0] - p[:, 0]) * (r[:, 1] - p[:, 1]) - (r[:, 0] - p[:, 0]) * (q[:, 1] - p[:, 1]))

    p0, p1, q1, q0 = a[:-1], a[1:], b[1:], b[:-1]
    # split along the diagonal p0-q1; for a convex quadrilateral both splits agree, else the smaller is
    # the area swept without double counting the crossing
    s1 = tri(p0, p1, q1) + tri(p0, q1, q0)
    s2 = tri(p0, p1, q0) + tri(p1, q1, q0)
    return float(np.sum(np.minimum(s1, s2)))


def _working(demo: Any) -> Array:
    return resample(demo.joints, WORKING_LENGTH, time=demo.time).values  # (N, 2)


def medoid(distances: Array, members: Sequence[int]) -> int:
    """The member with the least total DTW distance to the other members (ties: the lowest index)."""
    sub = distances[np.ix_(members, members)]
    return int(members[int(np.argmin(sub.sum(axis=1)))])


def evaluate_shape(shape: str, methods: Sequence[str] = tuple(METHODS), seed: int = 0) -> dict[str, Any]:
    """Leave-one-out over the 7 demonstrations of ``shape``; per method the mean of each metric over folds,
    and for the figure the fold-0 training set, the methods' means and 95% bands."""

    fits = [get_method(m) for m in methods]
    demos = load_shape(shape).demos
    k = len(demos)
    work = [_working(d) for d in demos]
    dist = np.zeros((k, k))
    for i in range(k):
        for j in range(i + 1, k):
            dist[i, j] = dist[j, i] = dtw(work[i], work[j]).distance
    per: dict[str, dict[str, list[float]]] = {m: {x: [] for x in METRICS} for m in methods}
    figure: dict[str, Any] = {}
    for held in range(k):
        train_ids = [i for i in range(k) if i != held]
        ref = medoid(dist, train_ids)
        order = train_ids + [held]
        res = align([demos[i].joints for i in order], reference=order.index(ref), T=T_STEPS,
                    times=[demos[i].time for i in order], working_length=WORKING_LENGTH)
        train, y = res.aligned[:-1], res.aligned[-1]  # (6, T, 2), (T, 2)
        raw = resample(demos[held].joints, T_STEPS, time=demos[held].time).values  # (T, 2) not aligned
        for name, fit in zip(methods, fits):
            p = fit(train, seed)
            mean = np.asarray(p.mean)
            m = per[name]
            m["rms"].append(float(np.sqrt(np.mean(np.sum((y - mean) ** 2, axis=1)))))
            m["dtw"].append(dtw(mean, raw).distance / (2 * T_STEPS))
            m["sea"].append(swept_error_area(mean, y))
            for lv in LEVELS:
                lo, hi = p.interval(lv)
                m[f"coverage_{round(lv * 100)}"].append(float(np.mean((y >= lo) & (y <= hi))))
            sd = np.sqrt(np.maximum(np.asarray(p.variance), 0.0))  # the predictive variance alone: the old band
            m["coverage_gauss_95"].append(float(np.mean(np.abs(y - mean) <= 1.959963984540054 * sd)))
            m["nlpd"].append(-float(np.mean(np.sum(p.log_density(y), axis=1))))
            if held == 0:
                figure[name] = {"mean": mean.tolist(), "band": [b.tolist() for b in p.interval(0.95)]}
        if held == 0:
            figure["train"] = train.tolist()
            figure["held_out"] = y.tolist()
    return {"shape": shape, "n_demos": k, "metrics": {m: {x: float(np.mean(v)) for x, v in per[m].items()}
                                                      for m in methods},
            "folds": {m: {x: v for x, v in per[m].items()} for m in methods}, "figure": figure}


def _shape_job(args: tuple[str, tuple[str, ...], int]) -> dict[str, Any]:
    return evaluate_shape(*args)


def run_lasa(shapes: Sequence[str], methods: Sequence[str] = tuple(METHODS), seed: int = 0,
             workers: int = 2) -> dict[str, Any]:
    """Every shape (in ``workers`` processes; the result does not depend on it), then the summary."""

    for s in shapes:
        _check_shape(s)
    for m in methods:
        get_method(m)
    per_shape = parallel_map(_shape_job, [(s, tuple(methods), seed) for s in shapes], workers)
    return {"shapes": list(shapes), "methods": list(methods), "seed": seed, "T": T_STEPS,
            "working_length": WORKING_LENGTH, "summary": summarize(per_shape, methods), "per_shape": per_shape,
            "versions": versions()}


def summarize(per_shape: Sequence[dict[str, Any]], methods: Sequence[str]) -> dict[str, dict[str, dict[str, float]]]:
    """Per method and metric: mean, median and worst over shapes (worst: max, or for coverages the
    one farthest from its level)."""
    out: dict[str, dict[str, dict[str, float]]] = {}
    for m in methods:
        out[m] = {}
        for x in METRICS:
            v = np.array([s["metrics"][m][x] for s in per_shape])
            if x.startswith("coverage"):
                level = float(x.rsplit("_", 1)[1]) / 100.0
                worst = float(v[np.argmax(np.abs(v - level))])
            else:
                worst = float(v.max())
            out[m][x] = {"mean": float(v.mean()), "median": float(np.median(v)), "worst": worst}
    return out


def markdown_table(result: dict[str, Any]) -> str:
    """The summary as a markdown table: one row per method, mean / median / worst over shapes."""
    head = ("| method | RMS [mm] | DTW [mm/step] | swept area [mm^2] | in 50% band | in 80% band | in 95% band "
            "| in mean +- 1.96 sd | NLPD [nats] |")
    lines = [f"LASA handwriting, {len(result['shapes'])} shapes x 7 demonstrations, leave-one-out; "
             "each cell: mean / median / worst over shapes.", "", head, "|---" * 9 + "|"]
    for m in result["methods"]:
        s = result["summary"][m]

        def cell(x: str, fmt: str) -> str:
            return " / ".join(format(s[x][k], fmt) for k in ("mean", "median", "worst"))

        pct = lambda x: " / ".join(f"{100 * s[x][k]:.0f}%" for k in ("mean", "median", "worst"))  # noqa: E731
        lines.append(f"| {LABELS.get(m, m)} | {cell('rms', '.2f')} | {cell('dtw', '.2f')} | {cell('sea', '.0f')} | "
                     f"{pct('coverage_50')} | {pct('coverage_80')} | {pct('coverage_95')} | "
                     f"{pct('coverage_gauss_95')} | {cell('nlpd', '.2f')} |")
    return "\n".join(lines) + "\n"


def plot_grid(result: dict[str, Any], path: Any, methods: Sequence[str] | None = None, band: str | None = None) -> Any:
    """Grid of figures: one panel per shape (fold 0): training demonstrations (grey), the held-out one
    (black, dashed), each method's mean, and the 95% band of ``band`` (default the first method) as the
    boxes of its per-dimension intervals at every 4th step."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    methods = list(methods or result["methods"])
    band = band or methods[0]
    shapes = result["per_shape"]
    cols = min(6, len(shapes))
    rows = math.ceil(len(shapes) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(2.6 * cols, 2.6 * rows), squeeze=False)
    colours = dict(zip(methods, plt.rcParams["axes.prop_cycle"].by_key()["color"]))
    for ax, s in zip(axes.ravel(), shapes):
        f = s["figure"]
        for tr in np.asarray(f["train"]):
            ax.plot(tr[:, 0], tr[:, 1], color="0.75", lw=0.8)
        held = np.asarray(f["held_out"])
        ax.plot(held[:, 0], held[:, 1], "k--", lw=0.8)
        for m in methods:
            mean = np.asarray(f[m]["mean"])
            lo, hi = (np.asarray(b) for b in f[m]["band"])
            ax.plot(mean[:, 0], mean[:, 1], color=colours[m], lw=1.0, label=LABELS.get(m, m))
            if m != band:
                continue
            for t in range(0, mean.shape[0], 4):  # the band as boxes (x and y bands are marginal)
                ax.add_patch(plt.Rectangle((lo[t, 0], lo[t, 1]), hi[t, 0] - lo[t, 0], hi[t, 1] - lo[t, 1],
                                           color=colours[m], alpha=0.12, lw=0))
        ax.set_title(s["shape"], fontsize=8)
        ax.set_aspect("equal", adjustable="datalim")
        ax.tick_params(labelsize=6)
    for ax in axes.ravel()[len(shapes):]:
        ax.axis("off")
    axes.ravel()[0].legend(fontsize=5, loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_calibration(result: dict[str, Any], path: Any) -> Any:
    """Calibration plot: held-out coverage (mean over shapes) against the nominal level, per method."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(4, 4))
    ax.plot([0, 1], [0, 1], color="0.6", lw=0.8)
    for m in result["methods"]:
        cov = [result["summary"][m][f"coverage_{round(lv * 100)}"]["mean"] for lv in LEVELS]
        ax.plot(LEVELS, cov, "o-", label=LABELS.get(m, m))
    ax.set_xlabel("nominal level")
    ax.set_ylabel("held-out coverage (mean over shapes)")
    ax.set_xlim(0.4, 1.0)
    ax.set_ylim(0.4, 1.0)
    ax.legend(fontsize=7)
    ax.set_title("LASA leave-one-out: calibration", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
