"""Experiment I (thesis section 4.2): the figure eight, a lemniscate of Gerono rotated by 90 degrees.

The ideal curve and the score of an executed TCP path against it are in :mod:`lfd_sim.tasks.figure_eight.score`,
the operator in :mod:`lfd_sim.tasks.figure_eight.teacher`.
:data:`TASK` is the registered task (``lfd_sim.tasks.get("figure-eight")``).
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np

from lfd_sim.core.errors import InputError
from lfd_sim.data.demofile import DemonstrationSet
from lfd_sim.tasks.base import Condition, PathTask
from lfd_sim.tasks.conditions import ROBOT_KNOBS
from lfd_sim.tasks.figure_eight.score import (
    FigureEight,
    PathScore,
    PathScorer,
    TimingScore,
    distances_to_curve,
    score_path,
    timing_score,
    verdict,
)
from lfd_sim.tasks.figure_eight.teacher import (
    GRIPPER_GAP,
    demonstrations,
    start_posture,
)


class FigureEightTask(PathTask):
    """Draw the figure eight in the air (Experiment I): no objects; each trial learns from a set of
    demonstrations of its own, recorded from the trial's seed; scored on the executed TCP path."""

    name = "figure-eight"
    scene = "figure_eight"
    objects = ()
    knobs = ROBOT_KNOBS | {"teacher"}
    default_methods = ("full", "homoscedastic", "no-dtw")
    record_fields = ("rms_error_m", "hausdorff_m", "max_error_m", "best_demo_rms_m", "median_demo_rms_m",
                     "beats_every_demo", "timing_rms_m", "timing_shift_s", "demo_seed")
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

    def episode_record(self, scored: dict[str, Any], log: Any, condition: Condition,
                       demos: DemonstrationSet | None) -> dict[str, Any]:
        """The record :meth:`play` makes, from the logged TCP path (a controller's episode too): the
        path against the curve and against the demonstrations (of ``scored``, only what the episode's
        perturbations did is taken)."""
        demo_rms = self.demo_rms(demos)
        best, median = float(np.min(demo_rms)), float(np.median(demo_rms))
        inf = float("inf")
        timing = TimingScore(inf, 0.0) if log.diverged else timing_score(log.time, log.tcp_pos, self.curve)
        record = verdict(log.tcp_pos, self.curve, log.diverged, median)
        record.update({"best_demo_rms_m": best, "median_demo_rms_m": median,
                       "beats_every_demo": bool(not log.diverged and record["rms_error_m"] < best),
                       "timing_rms_m": timing.rms_m, "timing_shift_s": timing.shift_s,
                       "demo_seed": condition.get("demo_seed")})
        realised = {k: v for k, v in condition.items() if k not in ("demo_seed", "n_demos")}  # profile included
        if realised:
            record["realised"] = realised
        if "perturbations" in scored:  # what an episode's perturbations did (EpisodeTask.verdict)
            record["perturbations"] = scored["perturbations"]
        return record

    def demo_rms(self, demos: DemonstrationSet) -> np.ndarray:
        """The RMS error (n_demos,) [m] of each demonstration's TCP path to the curve."""
        return np.array([score_path(d.tcp_pos, self.curve).rms_error_m for d in demos.demos])

    def best_demo_rms(self, demos: DemonstrationSet) -> float:
        """The smallest RMS error [m] of a demonstration's TCP path to the curve."""
        return float(np.min(self.demo_rms(demos)))

    def median_demo_rms(self, demos: DemonstrationSet) -> float:
        """The median RMS error [m] of the demonstrations' TCP paths to the curve (the success's bar)."""
        return float(np.median(self.demo_rms(demos)))

    # --- episodes (lfd_sim.envs) -----------------------------------------------------------------
    @property
    def episode_seconds(self) -> float:  # type: ignore[override]
        return 1.5 * self.curve.duration  # [s] the eight, the teacher's delay and hold, and slack

    push_window_s = (0.5, 8.0)  # [s] a push lands while the eight is drawn (8 s nominal)

    def start(self, condition: Condition) -> tuple[np.ndarray, float]:
        """The teacher's start: the TCP at the curve's start, gripper horizontal, fingers as drawn."""

        return start_posture(self.kinematics(), self.curve), GRIPPER_GAP

    def scorer(self, model: Any, condition: Condition, demos: DemonstrationSet | None = None) -> PathScorer:
        return PathScorer(model, self.curve, None if demos is None else self.median_demo_rms(demos))

    def extra_observations(self, data: Any) -> dict[str, np.ndarray]:
        """``phase``: (1,) time / the curve's nominal duration (1 where an unhurried eight ends)."""
        return {"phase": np.array([data.time / self.curve.duration])}

    def failed(self, condition: Condition, failure: str, detail: str) -> dict[str, Any]:
        inf = float("inf")
        return {"success": False, "failure": failure, "detail": detail, "rms_error_m": inf, "hausdorff_m": inf,
                "max_error_m": inf, "best_demo_rms_m": float("nan"), "median_demo_rms_m": float("nan"),
                "beats_every_demo": False, "timing_rms_m": inf, "timing_shift_s": 0.0,
                "demo_seed": condition.get("demo_seed")}


TASK = FigureEightTask()
