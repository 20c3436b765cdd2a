"""The Katana writes a LASA shape: human handwriting as a task for the arm (issue 14, item 5).

A shape of the LASA handwriting set is scaled into a 20 cm box in a vertical plane in front of the arm
(:class:`~lfd_sim.tasks.lasa_writing.teacher.WritingPlane`). A trial holds one of the shape's 7 human
demonstrations out: the arm is guided along the other 6 (the teacher,
:mod:`lfd_sim.tasks.lasa_writing.teacher`), a method learns from those recordings, and its plan is traced by the
arm under physics. The executed path, in the plane, is scored against the held-out human stroke and
against the mean of the 6 it learned from, each by the RMS distance along the DTW alignment.

Success: the reproduction predicts the held-out stroke at least as well as a typical other stroke of the
same person does (its DTW-RMS to the held-out one is at most the median of the 6 training strokes'),
and it did not diverge.
"""

from __future__ import annotations

from typing import Any, Callable, NamedTuple

import numpy as np

from lfd_sim.core.errors import InputError
from lfd_sim.data.demofile import DemonstrationSet
from lfd_sim.datasets.lasa import SHAPES, load_shape
from lfd_sim.learn.align import align
from lfd_sim.learn.dtw import dtw
from lfd_sim.learn.resample import resample
from lfd_sim.sim.ik import side_grasp_rotation, solve_ik
from lfd_sim.sim.model import arm_index, home_qpos
from lfd_sim.tasks.base import Condition, PathTask
from lfd_sim.tasks.lasa_writing.teacher import GRIPPER_GAP, WritingPlane, demonstrations

PATH_SAMPLES = 200  # both paths resampled (by time) to this many points before DTW
N_HUMAN = 7  # demonstrations per LASA shape


def dtw_rms(a: np.ndarray, b: np.ndarray) -> float:
    """RMS distance [units of a, b] between two paths (n, 2), (m, 2) along their DTW alignment."""

    ra, rb = (resample(p, PATH_SAMPLES).values for p in (a, b))
    path = dtw(ra, rb).path  # (L, 2)
    return float(np.sqrt(np.mean(np.sum((ra[path[:, 0]] - rb[path[:, 1]]) ** 2, axis=1))))


class Bar(NamedTuple):
    """What a reproduction is held to: the held-out stroke, the median DTW-RMS [m] of the other strokes to
    it (``human``) and those strokes' aligned mean (PATH_SAMPLES, 2); computed once per condition."""

    held: np.ndarray
    human: float
    mean: np.ndarray


def bar(held: np.ndarray, train: list[np.ndarray]) -> Bar:
    return Bar(held, float(np.median([dtw_rms(s, held) for s in train])), align(train, T=PATH_SAMPLES).aligned.mean(axis=0))


def verdict(executed: np.ndarray, target: Bar, diverged: str | None) -> dict[str, Any]:
    """The trial's verdict on an executed path (n, 2) in the plane [m]: its DTW-RMS to the held-out stroke
    against the median of the other strokes' (:func:`bar`), and to their mean."""
    if diverged or len(executed) < 2:
        inf = float("inf")
        return {"success": False, "failure": "diverged" if diverged else "no path", "detail": diverged,
                "rms_to_held_out_m": inf, "rms_to_mean_m": inf, "human_rms_to_held_out_m": target.human}
    err = dtw_rms(executed, target.held)
    ok = err <= target.human
    return {"success": bool(ok), "failure": None if ok else "farther than a human stroke", "detail": None,
            "rms_to_held_out_m": err, "rms_to_mean_m": dtw_rms(executed, target.mean),
            "human_rms_to_held_out_m": target.human}


class StrokeScorer:
    """The trials' verdict as an episode goes (:class:`~lfd_sim.tasks.base.EpisodeScorer`): the TCP in the
    plane at every sample, :func:`verdict` on the path so far (recomputed only when the path has grown)."""

    def __init__(self, model: Any, plane: Any, target: Bar) -> None:
        self.tcp, self.plane, self.target = arm_index(model).tcp, plane, target
        self._path: list[np.ndarray] = []
        self._last: tuple[int, str | None, dict[str, Any]] | None = None

    def observe(self, data: Any) -> None:
        self._path.append(data.site_xpos[self.tcp].copy())

    def result(self, model: Any, data: Any, diverged: str | None = None) -> dict[str, Any]:
        if self._last is None or self._last[:2] != (len(self._path), diverged):
            executed = self.plane.to_plane(np.array(self._path)) if self._path else np.zeros((0, 2))
            self._last = (len(self._path), diverged, verdict(executed, self.target, diverged))
        return dict(self._last[2])


class LasaWritingTask(PathTask):
    """Trace a human handwriting shape learned from 6 of its 7 demonstrations; scored against the 7th."""

    name = "lasa-writing"
    scene = "figure_eight"
    objects = ()
    default_methods = ("full", "homoscedastic", "no-dtw")
    record_fields = ("shape", "held_out", "demo_seed", "rms_to_held_out_m", "rms_to_mean_m",
                     "human_rms_to_held_out_m")
    trial_demonstrations = True
    suite_demos = 6  # the 6 human strokes a trial learns from (the 7th held out)

    def __init__(self, shapes: tuple[str, ...] | None = None) -> None:
        super().__init__()
        self._shapes = shapes

    @property
    def shapes(self) -> tuple[str, ...]:
        """The shapes the trials cycle through (default: all 30 of the data set)."""
        if self._shapes is None:
            return SHAPES
        return self._shapes

    def demonstrations(self, n: int, seed: int = 0, progress: Callable[[int, int], None] | None = None,
                       shape: str = "Angle", exclude: int | None = None, **teacher: Any) -> DemonstrationSet:
        """The arm guided along ``n`` of ``shape``'s human demonstrations (in order, skipping ``exclude``)."""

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

    def episode_record(self, scored: dict[str, Any], log: Any, condition: Condition,
                       demos: DemonstrationSet | None) -> dict[str, Any]:
        """The record :meth:`play` makes, from the logged TCP path (a controller's episode too)."""
        held, train, plane = self.strokes(condition)
        perturbed = {"perturbations": scored["perturbations"]} if "perturbations" in scored else {}
        return {"shape": condition["shape"], "held_out": int(condition["held_out"]),
                "demo_seed": condition.get("demo_seed"),
                **verdict(plane.to_plane(log.tcp_pos), bar(held, train), log.diverged), **perturbed}

    # --- episodes (lfd_sim.envs) -----------------------------------------------------------------
    episode_seconds = 10.0  # [s] the longest LASA stroke (about 6 s) with the holds and slack

    def nominal_condition(self) -> Condition:
        return {"shape": self.shapes[0], "held_out": 0, "n_demos": N_HUMAN - 1, "demo_seed": 0}

    def draw_condition(self, rng: np.random.Generator) -> Condition:
        return {"shape": self.shapes[int(rng.integers(len(self.shapes)))], "held_out": int(rng.integers(N_HUMAN)),
                "n_demos": N_HUMAN - 1, "demo_seed": int(rng.integers(2**32))}

    def strokes(self, condition: Condition) -> tuple[np.ndarray, list[np.ndarray], Any]:
        """The held-out stroke, the six others (the bar a reproduction is held to, whatever number of them
        the method learned from), in the plane [m], and the plane (fitted to all seven, as the teacher's)."""

        people = load_shape(condition["shape"])
        plane = WritingPlane().fit([np.asarray(d.joints) for d in people.demos])
        strokes = [plane.to_plane(plane.to_world(np.asarray(d.joints))) for d in people.demos]
        k = int(condition["held_out"])
        return strokes[k], [s for i, s in enumerate(strokes) if i != k], plane

    def start(self, condition: Condition) -> tuple[np.ndarray, float]:
        """The arm at rest at the start of the held-out stroke, gripper horizontal, fingers open."""

        _, _, plane = self.strokes(condition)
        first = plane.to_world(np.asarray(load_shape(condition["shape"]).demos[int(condition["held_out"])].joints[:1]))[0]
        kin = self.kinematics()
        res = solve_ik(kin, first, home_qpos(kin.model), side_grasp_rotation(float(np.arctan2(first[1], first[0]))))
        return res.q, GRIPPER_GAP

    def scorer(self, model: Any, condition: Condition, demos: DemonstrationSet | None = None) -> StrokeScorer:
        held, train, plane = self.strokes(condition)
        return StrokeScorer(model, plane, bar(held, train))

    def failed(self, condition: Condition, failure: str, detail: str) -> dict[str, Any]:
        inf = float("inf")
        return {"success": False, "failure": failure, "detail": detail, "shape": condition["shape"],
                "held_out": int(condition["held_out"]), "demo_seed": condition.get("demo_seed"),
                "rms_to_held_out_m": inf, "rms_to_mean_m": inf, "human_rms_to_held_out_m": float("nan")}


TASK = LasaWritingTask()
