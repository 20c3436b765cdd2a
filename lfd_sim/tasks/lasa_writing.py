"""The Katana writes a LASA shape: human handwriting as a task for the arm (issue 14, item 5).

A shape of the LASA handwriting set is scaled into a 20 cm box in a vertical plane in front of the arm
(:class:`~lfd_sim.teach.lasa_writing.WritingPlane`). A trial holds one of the shape's 7 human
demonstrations out: the arm is guided along the other 6 (the teacher,
:mod:`lfd_sim.teach.lasa_writing`), a method learns from those recordings, and its plan is traced by the
arm under physics. The executed path, in the plane, is scored against the held-out human stroke and
against the mean of the 6 it learned from, each by the RMS distance along the DTW alignment.

Success: the reproduction predicts the held-out stroke at least as well as a typical other stroke of the
same person does (its DTW-RMS to the held-out one is at most the median of the 6 training strokes'),
and it did not diverge.
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np

from lfd_sim.core.errors import InputError
from lfd_sim.data.demofile import DemonstrationSet
from lfd_sim.sim.plan import Plan, servo_trajectory
from lfd_sim.tasks.base import Condition, StepHook, Task, TrialResult

PATH_SAMPLES = 200  # both paths resampled (by time) to this many points before DTW
N_HUMAN = 7  # demonstrations per LASA shape


def dtw_rms(a: np.ndarray, b: np.ndarray) -> float:
    """RMS distance [units of a, b] between two paths (n, 2), (m, 2) along their DTW alignment."""
    from lfd_sim.learn.dtw import dtw
    from lfd_sim.learn.resample import resample

    ra, rb = (resample(p, PATH_SAMPLES).values for p in (a, b))
    path = dtw(ra, rb).path  # (L, 2)
    return float(np.sqrt(np.mean(np.sum((ra[path[:, 0]] - rb[path[:, 1]]) ** 2, axis=1))))


class LasaWritingTask(Task):
    """Trace a human handwriting shape learned from 6 of its 7 demonstrations; scored against the 7th."""

    name = "lasa-writing"
    scene = "figure_eight"
    objects = ()
    default_methods = ("full", "homoscedastic", "no-dtw")
    record_fields = ("shape", "held_out", "demo_seed", "rms_to_held_out_m", "rms_to_mean_m",
                     "human_rms_to_held_out_m")
    trial_demonstrations = True

    def __init__(self, shapes: tuple[str, ...] | None = None) -> None:
        super().__init__()
        self._shapes = shapes

    @property
    def shapes(self) -> tuple[str, ...]:
        """The shapes the trials cycle through (default: all 30 of the data set)."""
        if self._shapes is None:
            from lfd_sim.datasets.lasa import SHAPES

            return SHAPES
        return self._shapes

    def demonstrations(self, n: int, seed: int = 0, progress: Callable[[int, int], None] | None = None,
                       shape: str = "Angle", exclude: int | None = None, **teacher: Any) -> DemonstrationSet:
        """The arm guided along ``n`` of ``shape``'s human demonstrations (in order, skipping ``exclude``)."""
        from lfd_sim.teach.lasa_writing import demonstrations

        human = [k for k in range(N_HUMAN) if k != exclude][:n]
        if len(human) < n:
            raise InputError(f"demonstrations: {shape} has {len(human)} human demonstrations to use; {n} asked for")
        return demonstrations(shape, human, seed=seed, task=self.name, progress=progress, **teacher)

    def conditions(self, n: int, seed: int, demos: DemonstrationSet | int | None, level: Any = None) -> list[Condition]:
        """Trial i writes shape i (cycling through :attr:`shapes`) with a held-out demonstration drawn
        from child i of SeedSequence([seed, 3]); ``demos``: how many of the other 6 to learn from."""
        if not isinstance(demos, int) or not 2 <= demos <= N_HUMAN - 1:
            raise InputError(f"demos: expected a number of human demonstrations from 2 to {N_HUMAN - 1}, got {demos!r}")
        out = []
        for i, child in enumerate(np.random.SeedSequence([seed, 3]).spawn(n)):
            rng = np.random.default_rng(child)
            out.append({"shape": self.shapes[i % len(self.shapes)], "held_out": int(rng.integers(N_HUMAN)),
                        "n_demos": demos, "demo_seed": int(child.generate_state(1)[0])})
        return self.varied(out, seed, level)

    def trial_demos(self, condition: Condition) -> DemonstrationSet:
        return self.demonstrations(int(condition["n_demos"]), seed=int(condition["demo_seed"]),
                                   shape=condition["shape"], exclude=int(condition["held_out"]))

    def objects_for(self, condition: Condition) -> dict[str, np.ndarray]:
        return {}

    def _human(self, demos: DemonstrationSet, condition: Condition) -> tuple[np.ndarray, list[np.ndarray], Any]:
        """The held-out stroke and the training strokes in the plane [m], and the plane."""
        from lfd_sim.datasets.lasa import load_shape
        from lfd_sim.teach.lasa_writing import WritingPlane

        plane = WritingPlane(**{k: tuple(v) if isinstance(v, list) else v
                                for k, v in demos.task_params["plane"].items()})
        people = load_shape(condition["shape"])
        strokes = [plane.to_plane(plane.to_world(np.asarray(d.joints))) for d in people.demos]
        return strokes[int(condition["held_out"])], [strokes[k] for k in demos.task_params["human_demos"]], plane

    def play(self, plan: Plan, condition: Condition, demos: DemonstrationSet, on_sample: StepHook | None = None,
             on_step: StepHook | None = None) -> TrialResult:
        from lfd_sim.learn.align import align
        from lfd_sim.sim.playback import at_rest, play
        from lfd_sim.teach.common import RATE_HZ

        model = self.play_model(condition)
        traj = servo_trajectory(plan)
        log = play(model, at_rest(model, plan.joints[0], float(traj.gripper[0])), traj, rate_hz=RATE_HZ,
                   on_sample=on_sample, on_step=on_step)
        held, train, plane = self._human(demos, condition)
        human = [dtw_rms(s, held) for s in train]
        record = {"shape": condition["shape"], "held_out": int(condition["held_out"]),
                  "demo_seed": condition.get("demo_seed"), "human_rms_to_held_out_m": float(np.median(human))}
        if log.diverged:
            record.update(success=False, failure="diverged", detail=log.diverged, rms_to_held_out_m=float("inf"),
                          rms_to_mean_m=float("inf"))
            return TrialResult({**record, **dict(plan.info)}, log)
        executed = plane.to_plane(log.tcp_pos)
        mean = align(train, T=PATH_SAMPLES).aligned.mean(axis=0)  # (T, 2) the strokes' mean
        err = dtw_rms(executed, held)
        ok = err <= record["human_rms_to_held_out_m"]
        record.update(success=bool(ok), failure=None if ok else "farther than a human stroke", detail=None,
                      rms_to_held_out_m=err, rms_to_mean_m=dtw_rms(executed, mean))
        return TrialResult({**record, **dict(plan.info)}, log)

    def failed(self, condition: Condition, failure: str, detail: str) -> dict[str, Any]:
        inf = float("inf")
        return {"success": False, "failure": failure, "detail": detail, "shape": condition["shape"],
                "held_out": int(condition["held_out"]), "demo_seed": condition.get("demo_seed"),
                "rms_to_held_out_m": inf, "rms_to_mean_m": inf, "human_rms_to_held_out_m": float("nan")}


TASK = LasaWritingTask()
