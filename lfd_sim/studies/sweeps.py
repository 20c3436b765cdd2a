"""The questions the harness answers, as sweeps: one function each, data out, plots in :mod:`lfd_sim.viz.sweep_plots`.

- :func:`sweep_demos`: success against the number of demonstrations (2, 3, 4, 6, 8).
- :func:`sweep_perturbation`: success against the teacher's hand noise or the size of the time warps.
- :func:`sweep_distance`: success over a grid of cup positions (a map over the table) and against the
  distance of the placement from the demonstrated ones (interpolation versus extrapolation).
- :func:`sweep_recovery`: how well the GP mean recovers the teacher's unperturbed path, and whether the
  95% bands hold held-out demonstrations 95% of the time.
- :func:`fusion_weights`: the share of each frame in the fused precision over time (Fig. 4.11).

Every sweep takes a task with objects on the table (its ``regions``, :meth:`~lfd_sim.tasks.base.Task.condition_at`)
and one ``seed``; its trials run through :func:`lfd_sim.eval.trials.run_trial_spec` on ``workers``
processes, so results do not depend on the worker count.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any, NamedTuple, Sequence

import numpy as np

from lfd_sim import tasks
from lfd_sim.stats.proportions import wilson_interval
from lfd_sim.eval.trials import TrialSpec, run_trial_spec
from lfd_sim.teach.hand import Perturbation
from lfd_sim.core.parallel import parallel_map
from lfd_sim.data.demofile import save_demonstrations
from lfd_sim.learn.dtw import dtw
from lfd_sim.learn.resample import resample
from lfd_sim.methods.baselines import object_distance
from lfd_sim.methods.gp_policy import learn
from lfd_sim.methods.thesis import GPPlanner

Condition = dict[str, Any]


class RatePoint(NamedTuple):
    """Success at one setting of a sweep: value, successes, trials and the Wilson 95% interval."""

    value: float
    successes: int
    n: int
    low: float
    high: float
    failures: dict[str, int]


def _record_set(args: tuple[str, int, int, dict, list | None]) -> Any:
    name, n, seed, perturbation, conditions = args
    return tasks.get(name).demonstrations(n, seed=seed, perturbation=Perturbation(**perturbation), conditions=conditions)


def _map(fn: Any, items: list, workers: int) -> list:
    """``fn`` over ``items`` in order, on ``workers`` spawned processes (in this one if 1)."""

    return parallel_map(fn, items, workers, start="spawn")


def record_sets(task: Any, specs: list[tuple[int, int, Perturbation, list[Condition] | None]], workers: int) -> list[Any]:
    """Demonstration sets (n, seed, perturbation, conditions of each demonstration or None) recorded in parallel."""
    return _map(_record_set, [(task.name, n, s, p.to_dict(), c) for n, s, p, c in specs], workers)


def _save(demos: Any, folder: Path, name: str) -> str:
    folder.mkdir(parents=True, exist_ok=True)
    return str(save_demonstrations(folder / f"{name}.npz", demos).resolve())


def run_conditions(task: Any, conditions: list[tuple[str, list[Condition]]], seed: int, workers: int,
                   method: str = "full") -> list[list[dict]]:
    """Trials of ``method`` for each (demonstrations file, trial conditions); records per group, in order."""
    specs = [TrialSpec(task.name, method, i, seed, path, c) for path, cs in conditions for i, c in enumerate(cs)]
    records = _map(run_trial_spec, specs, workers)
    out, k = [], 0
    for _, cs in conditions:
        out.append(records[k:k + len(cs)])
        k += len(cs)
    return out


def rate_point(value: float, records: list[dict]) -> RatePoint:
    k = sum(r["success"] for r in records)
    ci = wilson_interval(k, len(records))
    fails: dict[str, int] = {}
    for r in records:
        if not r["success"]:
            fails[r["failure"]] = fails.get(r["failure"], 0) + 1
    return RatePoint(value, k, len(records), ci.low, ci.high, fails)


def subset(demos: Any, k: int) -> Any:
    """The first ``k`` demonstrations of a set, as a set."""
    return replace(demos, demos=tuple(demos.demos[:k]))


def sweep_demos(task: Any, work: Path, counts: Sequence[int] = (2, 3, 4, 6, 8), trials: int = 20, seed: int = 0,
                workers: int = 2) -> list[RatePoint]:
    """Success of ``full`` against the number of demonstrations (the first k of one recorded set)."""
    (full,) = record_sets(task, [(max(counts), seed, Perturbation(), None)], workers)
    pls = task.conditions(trials, seed, full)
    conds = [(_save(subset(full, k), work, f"demos_{k}"), pls) for k in counts]
    return [rate_point(k, rs) for k, rs in zip(counts, run_conditions(task, conds, seed, workers))]


def sweep_perturbation(task: Any, work: Path, field: str, values: Sequence[float], n_demos: int = 4, trials: int = 20,
                       seed: int = 0, workers: int = 2) -> list[RatePoint]:
    """Success of ``full`` when the teacher's ``field`` (hand_rms [m] or warp_amplitude) takes ``values``.

    The same seed at every level: the placements and the random draws differ only by the scale.
    """
    sets = record_sets(task, [(n_demos, seed, replace(Perturbation(), **{field: v}), None) for v in values], workers)
    pls = task.conditions(trials, seed, sets[0])
    conds = [(_save(d, work, f"{field}_{i}"), pls) for i, d in enumerate(sets)]
    return [rate_point(v, rs) for v, rs in zip(values, run_conditions(task, conds, seed, workers))]


class MapResult(NamedTuple):
    """cup_xy: (n, 2) grid of positions [m] of the task's first object (the cup); success: (n,); distance: (n,)
    [m] of each placement from the nearest demonstrated one; demo_cups: (k, 2); trash_xy: (2,) the second
    object (the bin), fixed at the demonstrated mean."""

    cup_xy: np.ndarray
    success: np.ndarray
    distance: np.ndarray
    demo_cups: np.ndarray
    trash_xy: np.ndarray
    failures: list[str | None]
    regions: dict[str, Any]  # object name -> its documented region (drawn on the map)


def sweep_distance(task: Any, work: Path, grid: tuple[int, int] = (10, 8), n_demos: int = 4, seed: int = 0,
                   workers: int = 2, margin: float = 0.04) -> MapResult:
    """Success over a polar grid of positions of the task's first object around its region, ``margin``
    [m / rad-equivalent] wider; the other object stays at its demonstrated mean."""

    moving, fixed = task.objects[0], task.objects[1]
    region = task.regions[moving]
    (demos,) = record_sets(task, [(n_demos, seed, Perturbation(), None)], workers)
    path = _save(demos, work, "map_demos")
    still = np.mean([d.objects[fixed][:2] for d in demos.demos], axis=0)
    r = np.linspace(region.radius[0] - margin, region.radius[1] + margin, grid[0])
    a = np.linspace(region.azimuth[0] - margin / 0.5, region.azimuth[1] + margin / 0.5, grid[1])
    rr, aa = np.meshgrid(r, a, indexing="ij")
    xy = np.column_stack([(rr * np.cos(aa)).ravel(), (rr * np.sin(aa)).ravel()])  # (n, 2)
    conds = [task.condition_at({moving: c, fixed: still}) for c in xy]
    (records,) = run_conditions(task, [(path, conds)], seed, workers)
    dist = np.array([min(object_distance(task.objects_for(c), d.objects) for d in demos.demos) for c in conds])
    return MapResult(xy, np.array([r["success"] for r in records]), dist,
                     np.array([d.objects[moving][:2] for d in demos.demos]), still, [r["failure"] for r in records],
                     dict(task.regions))


class RecoveryPoint(NamedTuple):
    """n_demos; error_m: mean distance [m] of the learned TCP path (relative to the cup) to the teacher's
    unperturbed one; coverage: fraction of held-out samples inside the 95% band of a new demonstration
    (Student-t, :meth:`Policy.band_multiplier`); n_held_out; coverage_50, coverage_80: the same for the 50%
    and 80% bands; coverage_gauss_95: inside mean +- 1.96 sd (the Gaussian band, for comparison)."""

    n_demos: int
    error_m: float
    coverage: float
    n_held_out: int
    coverage_50: float = float("nan")
    coverage_80: float = float("nan")
    coverage_gauss_95: float = float("nan")


RECOVERY_LEVELS = (0.5, 0.8, 0.95)


def _band_coverage(policy: Any, demo: Any, frame: int, levels: Sequence[float] = RECOVERY_LEVELS) -> list[float]:
    """Fractions of ``demo``'s TCP-relative-to-object samples, DTW-aligned to the policy's time base by the
    joint angles, inside the policy's band of a new demonstration (:meth:`Policy.rel_band`) along each axis,
    one per level; then the fraction inside mean +- 1.96 sd of the predictive variance (the Gaussian band)."""

    rel = np.asarray(demo.tcp_pos) - np.asarray(demo.objects[policy.frames[frame]])  # (n, 3)
    cols = resample(np.hstack([demo.joints, rel]), policy.T, time=np.asarray(demo.time)).values  # (T, 8)
    path = dtw(policy.joint_mean[:, :5], cols[:, :5]).path  # (L, 2): (policy step, demo step)
    y, steps = cols[path[:, 1], 5:], path[:, 0]
    out = []
    for lv in levels:
        lo, hi = policy.rel_band(frame, lv)
        out.append(float(np.mean((y >= lo[steps]) & (y <= hi[steps]))))
    mean, sd = policy.rel_mean[frame][steps], np.sqrt(policy.rel_var[frame][steps])
    return out + [float(np.mean(np.abs(y - mean) <= 1.959963984540054 * sd))]


def sweep_recovery(task: Any, counts: Sequence[int] = (2, 3, 4, 6, 8), pool: int = 12, seed: int = 0,
                   workers: int = 2) -> list[RecoveryPoint]:
    """All demonstrations at one placement; the teacher's unperturbed path is recorded with every
    imperfection set to zero. Train on the first n of ``pool``, hold out the rest."""
    from scipy.spatial import cKDTree

    place = task.condition_at({k: task.regions[k].sample(np.random.default_rng(seed)) for k in task.objects})
    ideal = Perturbation(max_delay=0.0, duration_jitter=0.0, warp_amplitude=0.0, hand_rms=0.0, encoder_noise=0.0)
    noisy, clean = record_sets(task, [(pool, seed, Perturbation(), [place] * pool), (1, seed, ideal, [place])], workers)
    d0 = clean.demos[0]
    first = task.objects[0]
    frame = sorted(d0.objects).index(first)
    truth = cKDTree(np.asarray(d0.tcp_pos) - np.asarray(d0.objects[first]))
    out = []
    for n in counts:
        policy = learn(subset(noisy, n), seed=seed)
        err = float(np.mean(truth.query(policy.rel_mean[frame])[0]))
        held = noisy.demos[n:]
        cov = np.mean([_band_coverage(policy, d, frame) for d in held], axis=0) if held else np.full(4, np.nan)
        out.append(RecoveryPoint(n, err, float(cov[2]), len(held), float(cov[0]), float(cov[1]), float(cov[3])))
    return out


def fusion_weights(task: Any, n_demos: int = 4, seed: int = 0) -> tuple[Any, Any, Condition]:
    """One reproduction at a new placement: (Reproduction with ``weights`` (T, 1 + M), Policy, condition)."""

    (demos,) = record_sets(task, [(n_demos, seed, Perturbation(), None)], 1)
    policy = learn(demos, seed=seed)
    place = task.conditions(1, seed, demos)[0]
    return GPPlanner(policy, "joint+task").reproduce(task.objects_for(place)), policy, place
