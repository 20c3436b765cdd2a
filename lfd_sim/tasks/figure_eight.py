"""Experiment I (thesis section 4.2): the figure eight, a lemniscate of Gerono rotated by 90 degrees.

The ideal curve is part of the task's definition; scoring compares an executed TCP path with it.
:data:`TASK` is the registered task (``lfd_sim.tasks.get("figure-eight")``).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any, Callable, NamedTuple

import numpy as np
from scipy.spatial import cKDTree

from lfd_sim.core.errors import InputError
from lfd_sim.data.demofile import DemonstrationSet
from lfd_sim.sim.plan import Plan, servo_trajectory
from lfd_sim.tasks.base import Condition, StepHook, Task, TrialResult


@dataclass(frozen=True)
class FigureEight:
    """x^4 - x^2 + y^2 = 0 scaled by ``half_length`` and rotated by 90 degrees in a horizontal plane.

    In curve coordinates (u, v) = (cos s, sin s cos s), s in [0, 2 pi]; the world offset from ``centre``
    is half_length * (-v, u, 0) * ``sense`` on the first axis: the long axis runs along world y (across the
    robot's front), the curve starts at the tip of the +y lobe and ``sense`` = +1 draws the +y lobe
    first anticlockwise seen from above.
    """

    centre: tuple[float, float, float] = (0.54, 0.0, 0.22)  # [m], world frame
    half_length: float = 0.09  # [m]: 18 cm across
    sense: int = 1
    duration: float = 8.0  # [s] of one eight, nominal

    def __post_init__(self) -> None:
        if self.half_length <= 0 or self.duration <= 0 or self.sense not in (1, -1):
            raise InputError(f"FigureEight: expected half_length > 0, duration > 0, sense in (1, -1); got {self}")

    def point(self, phase: np.ndarray) -> np.ndarray:
        """Ideal TCP position (..., 3) [m] at ``phase`` in [0, 1] along the curve."""
        s = 2.0 * np.pi * np.asarray(phase, dtype=float)
        u, v = np.cos(s), np.sin(s) * np.cos(s)
        off = self.half_length * np.stack([-self.sense * v, u, np.zeros_like(u)], axis=-1)
        return np.asarray(self.centre) + off

    def curve(self, n: int = 4000) -> np.ndarray:
        """(n, 3) dense samples of the ideal curve [m]."""
        return self.point(np.linspace(0.0, 1.0, n))

    def to_dict(self) -> dict[str, Any]:
        return {"name": "figure-eight", **asdict(self)}


class PathScore(NamedTuple):
    rms_error_m: float  # RMS distance of the path's samples to the ideal curve
    hausdorff_m: float  # symmetric Hausdorff distance between path and curve
    max_error_m: float  # largest distance of a path sample to the curve


def distances_to_curve(path: np.ndarray, curve: np.ndarray) -> np.ndarray:
    """Distance (n,) [m] of each point of ``path`` (n, 3) to the nearest sample of ``curve`` (m, 3)."""
    return cKDTree(curve).query(path)[0]


def score_path(path: np.ndarray, task: FigureEight, n_curve: int = 4000) -> PathScore:
    """Score an executed path (n, 3) [m] against the ideal curve.

    Distances use the 3-D positions (height errors count). The Hausdorff distance is symmetric:
    both lobes must be drawn for it to be small.
    """
    path = np.asarray(path, dtype=float)
    if path.ndim != 2 or path.shape[1] != 3 or len(path) < 2:
        raise InputError(f"path: expected shape (n >= 2, 3), got {path.shape}")
    if not np.all(np.isfinite(path)):
        raise InputError("path: contains NaN or inf")
    curve = task.curve(n_curve)
    d_path = distances_to_curve(path, curve)  # path -> curve
    d_curve = distances_to_curve(curve, path)  # curve -> path
    return PathScore(float(np.sqrt(np.mean(d_path**2))), float(max(d_path.max(), d_curve.max())),
                     float(d_path.max()))


class TimingScore(NamedTuple):
    rms_m: float  # RMS of the time-indexed error after the best constant shift [m]
    shift_s: float  # that shift [s] (positive: the path runs late)


def timing_score(time: np.ndarray, path: np.ndarray, task: FigureEight, max_shift: float = 3.0,
                 step: float = 0.01) -> TimingScore:
    """The time-indexed error of an executed path against the ideal eight drawn at its nominal pace.

    time (n,) [s] from the start, path (n, 3) [m]. The ideal point at t is the curve at phase
    (t - shift) / duration (held at its ends outside [0, 1]); the shift is the best constant one on a
    grid of ``step`` [s] in [-max_shift, max_shift]. The shape alone is scored by :func:`score_path`;
    this sees a method that draws the right shape at the wrong pace.
    """
    time = np.asarray(time, dtype=float)
    path = np.asarray(path, dtype=float)
    shifts = np.arange(-max_shift, max_shift + step / 2, step)  # (k,)
    phase = np.clip((time[None, :] - shifts[:, None]) / task.duration, 0.0, 1.0)  # (k, n)
    err = np.sqrt(np.mean(np.sum((task.point(phase) - path[None]) ** 2, axis=-1), axis=1))  # (k,)
    best = int(np.argmin(err))
    return TimingScore(float(err[best]), float(shifts[best]))


# --- the registered task ---------------------------------------------------------------------------

HAUSDORFF_LIMIT = 0.02  # [m] success: the drawn eight within 2 cm of the ideal curve ...
# ... and an RMS error below the best demonstration's (the policy is better than its teachers)


class FigureEightTask(Task):
    """Draw the figure eight in the air (Experiment I): no objects; each trial learns from a set of
    demonstrations of its own, recorded from the trial's seed; scored on the executed TCP path."""

    name = "figure-eight"
    scene = "figure_eight"
    objects = ()
    default_methods = ("full", "homoscedastic", "no-dtw")
    record_fields = ("rms_error_m", "hausdorff_m", "max_error_m", "best_demo_rms_m", "timing_rms_m", "timing_shift_s",
                     "demo_seed")
    trial_demonstrations = True

    def __init__(self, curve: FigureEight = FigureEight()) -> None:
        super().__init__()
        self.curve = curve

    def distances(self, path: np.ndarray, n_curve: int = 4000) -> np.ndarray:
        """Distance (n,) [m] of each point of ``path`` (n, 3) to the ideal curve."""
        return distances_to_curve(path, self.curve.curve(n_curve))

    def score_path(self, path: np.ndarray) -> PathScore:
        """:func:`score_path` against this task's curve."""
        return score_path(path, self.curve)

    def demonstrations(self, n: int, seed: int = 0, progress: Callable[[int, int], None] | None = None,
                       **teacher: Any) -> DemonstrationSet:
        from lfd_sim.teach.figure_eight import demonstrations

        return demonstrations(n, seed=seed, task=self.curve, progress=progress, **teacher)

    def conditions(self, n: int, seed: int, demos: DemonstrationSet | int | None, level: Any = None) -> list[Condition]:
        """Trial i records ``demos`` (a number) demonstrations from child i of SeedSequence([seed, 2]);
        the level's calibration error and dynamics apply (no perception: there are no objects)."""
        if not isinstance(demos, int):
            raise InputError("demos: figure-eight records new demonstrations for every trial; give a number, not a file")
        children = np.random.SeedSequence([seed, 2]).spawn(n)
        return self.varied([{"demo_seed": int(c.generate_state(1)[0]), "n_demos": demos} for c in children], seed, level)

    def teacher_options(self, level: Any) -> dict[str, Any]:
        teacher = getattr(level, "teacher", "proficient")
        return {} if teacher == "proficient" else {"profile": teacher}

    def vary(self, condition: Condition, level: Any, rng: np.random.Generator) -> Condition:
        """The arm's calibration and dynamics, and the teacher who records the trial's demonstrations."""
        return {**super().vary(condition, level, rng), **self.teacher_options(level)}

    def trial_demos(self, condition: Condition) -> DemonstrationSet:
        teacher = {"profile": condition["profile"]} if "profile" in condition else {}
        return self.demonstrations(int(condition["n_demos"]), seed=int(condition["demo_seed"]), **teacher)

    def objects_for(self, condition: Condition) -> dict[str, np.ndarray]:
        return {}

    def play(self, plan: Plan, condition: Condition, demos: DemonstrationSet, on_sample: StepHook | None = None,
             on_step: StepHook | None = None) -> TrialResult:
        """Played from rest at the plan's first step; scored against the curve and the demonstrations."""
        from lfd_sim.sim.playback import at_rest, play
        from lfd_sim.teach.common import RATE_HZ

        model = self.play_model(condition)
        traj = servo_trajectory(plan)
        log = play(model, at_rest(model, plan.joints[0], float(traj.gripper[0])), traj, rate_hz=RATE_HZ,
                   on_sample=on_sample, on_step=on_step)
        s = PathScore(float("inf"), float("inf"), float("inf")) if log.diverged else score_path(log.tcp_pos, self.curve)
        best = min(score_path(d.tcp_pos, self.curve).rms_error_m for d in demos.demos)
        inf = float("inf")
        timing = TimingScore(inf, 0.0) if log.diverged else timing_score(log.time, log.tcp_pos, self.curve)
        failure = None
        if log.diverged:
            failure = "diverged"
        elif s.hausdorff_m >= HAUSDORFF_LIMIT:
            failure = "hausdorff >= 2 cm"
        elif s.rms_error_m >= best:
            failure = "rms above best demo"
        record = {"success": failure is None, "failure": failure, "detail": log.diverged,
                  "rms_error_m": float(s.rms_error_m), "hausdorff_m": float(s.hausdorff_m),
                  "max_error_m": float(s.max_error_m), "best_demo_rms_m": float(best),
                  "timing_rms_m": timing.rms_m, "timing_shift_s": timing.shift_s,
                  "demo_seed": condition.get("demo_seed")}
        realised = {k: v for k, v in condition.items() if k not in ("demo_seed", "n_demos")}  # profile included
        if realised:
            record["realised"] = realised
        return TrialResult({**record, **dict(plan.info)}, log)

    def failed(self, condition: Condition, failure: str, detail: str) -> dict[str, Any]:
        inf = float("inf")
        return {"success": False, "failure": failure, "detail": detail, "rms_error_m": inf, "hausdorff_m": inf,
                "max_error_m": inf, "best_demo_rms_m": float("nan"), "timing_rms_m": inf, "timing_shift_s": 0.0,
                "demo_seed": condition.get("demo_seed")}


TASK = FigureEightTask()
