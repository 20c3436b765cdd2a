"""The two experiments of the thesis end to end: demonstrations -> policy -> reproduction -> physics -> score.

The scripts in ``experiments/`` parse arguments, take the task from the registry and call
:func:`run_figure_eight` and :func:`run_grasp_empty` with it; the trials are played and scored by
the task object exactly as the harness plays every method's. Everything they write goes through
temporary files and renames.
"""

from __future__ import annotations

import contextlib
import time
from pathlib import Path
from typing import Any, Callable, Iterator, NamedTuple

import mujoco
import numpy as np

from lfd_sim.core.cli import atomic_write_json
from lfd_sim.core.errors import InputError, KinematicsError
from lfd_sim.tasks.conditions import NOMINAL
from lfd_sim.core.parallel import shared_pool
from lfd_sim.core.versions import versions
from lfd_sim.data.demofile import DemonstrationSet, load_demonstrations
from lfd_sim.methods.gp_policy import Policy, learn
from lfd_sim.methods.thesis import GPPlanner
from lfd_sim.sim.model import arm_index
from lfd_sim.tasks.base import Condition, Task
from lfd_sim.viz.figures import FigureServer
from lfd_sim.sim.render import ensure_available, write_video

@contextlib.contextmanager
def _figure_server(plots: bool, given: FigureServer | None) -> Iterator[FigureServer | None]:
    """The caller's figure server, or one of our own (closed on leaving), or None without plots."""
    if not plots:
        yield None
    elif given is not None:
        yield given
    else:
        with FigureServer() as server:
            yield server


@contextlib.contextmanager
def _timed(timings: dict[str, float], key: str) -> Iterator[None]:
    """Add the wall time [s] of the ``with`` block to ``timings[key]``."""
    t0 = time.perf_counter()
    try:
        yield
    finally:
        timings[key] = time.perf_counter() - t0


def demos_and_policy(spec: int | str | Path, task: Task, seed: int, timings: dict[str, float],
                     level: Any = None) -> tuple[DemonstrationSet, Policy]:
    """The demonstrations (recorded or read, see :func:`get_demos`) and the policy learned from them, timed.

    Both stages run in one pool of two forked workers (recording, DTW pairs, GP columns).
    """
    with shared_pool():
        with _timed(timings, "demonstrations_s"):
            demos = get_demos(spec, task, seed, level=level)
        with _timed(timings, "learn_s"):
            policy = learn(demos, seed=seed)
    return demos, policy


VIDEO_FPS = 25.0
VIDEO_SIZE = (320, 240)


def get_demos(spec: int | str | Path, task: Task, seed: int, progress: Callable[[int, int], None] | None = None,
              level: Any = None) -> DemonstrationSet:
    """``spec`` is a number of demonstrations to record now (seeded by ``seed``, by ``level``'s teacher)
    or a .npz file."""
    if isinstance(spec, int):
        return task.demonstrations(spec, seed=seed, progress=progress, **task.teacher_options(level))
    demos = load_demonstrations(spec)
    if demos.task != task.name:
        raise InputError(f"{spec}: holds {demos.task!r} demonstrations; this experiment needs {task.name!r}")
    return demos


class VideoRecorder:
    """Collects frames at VIDEO_FPS from a rollout sampled at 100 Hz (an ``on_sample`` callback)."""

    def __init__(self, model: mujoco.MjModel, camera: str, markers: Callable[[], list] | None = None) -> None:
        from lfd_sim.sim.render import Camera  # rendering only when asked for

        self.camera = Camera(model, camera, *VIDEO_SIZE)
        self.frames: list[np.ndarray] = []
        self.every = int(round(100.0 / VIDEO_FPS))
        self.count = 0
        self.markers = markers
        self.trail: list[np.ndarray] = []
        self._tcp = arm_index(model).tcp  # looked up once, not at every sample

    def __call__(self, data: mujoco.MjData) -> None:
        tcp = data.site_xpos[self._tcp]
        if self.count % 2 == 0:
            self.trail.append(tcp.copy())
        if self.count % self.every == 0:
            extra = self.markers() if self.markers else []
            trail = [(np.array(self.trail[-400:]), (0.9, 0.1, 0.1, 1.0), 3.0)] if len(self.trail) > 1 else []
            self.frames.append(self.camera.render(data, extra + trail))
        self.count += 1

    def write(self, path: Path, gif: bool = False) -> list[Path]:
        """Write the MP4 (and a GIF beside it, at half the frame rate, when asked)."""

        self.camera.close()
        out = [write_video(path, self.frames, VIDEO_FPS)]
        if gif:
            out.append(write_video(path.with_suffix(".gif"), self.frames[::2], VIDEO_FPS / 2))
        return out


def run_figure_eight(task: Any, out: Path, demos_spec: int | str | Path = 4, seed: int = 0, video: bool = True,
                     plots: bool = True, gif: bool = False, log: Callable[[str], None] = print,
                     figures: FigureServer | None = None, level: Any = None) -> dict[str, Any]:
    """Experiment I: learn the figure eight in joint space and draw it; write metrics, plots, video.

    ``level``: a :class:`~lfd_sim.tasks.conditions.Level` (None: nominal) whose calibration error and
    arm dynamics the reproduction is played under (drawn from ``seed``).

    ``task``: the figure-eight task object (``lfd_sim.tasks.get("figure-eight")``).

    ``figures``: a :class:`~lfd_sim.viz.figures.FigureServer` the caller started early (a command does, so
    that matplotlib loads while it imports the rest); None: one is started here when ``plots``.
    """
    start = time.perf_counter()
    if video:
        ensure_available()  # say so now, not after the work
    shape = task.curve
    timings: dict[str, float] = {}
    with _figure_server(plots, figures) as figures:
        demos, policy = demos_and_policy(demos_spec, task, seed, timings, level)
        if figures is not None:  # Fig. 4.5, drawn while the reproduction plays
            figures.draw("plot_joint_policy", policy, demos, out / "joint_policy.png")
        condition = task.varied([{}], seed, level)[0]
        recorder = None
        if video:  # rendered from the model played (a level's calibration written in), not the nominal one
            marks = shape.curve(150)
            recorder = VideoRecorder(task.play_model(condition), "front", lambda: [(marks, (0.1, 0.1, 0.1, 1.0), 2.0)])
        with _timed(timings, "reproduce_and_play_s"):
            planner = GPPlanner(policy, "joint")
            reproduction = planner.reproduce({})
            trial = task.play(planner.plan(reproduction), condition, demos, on_sample=recorder)
        result = FigureEightResult(reproduction, trial.log, trial.record)
        if figures is not None:  # Fig. 4.4, with the demonstrations of Fig. 4.3 in grey
            curve = shape.curve()
            distances = ([task.distances(d.tcp_pos) for d in demos.demos], task.distances(result.log.tcp_pos))
            figures.draw("plot_figure_eight", result, demos, curve, distances, out / "figure_eight.png")
        demo_scores = [task.score_path(d.tcp_pos) for d in demos.demos]
        files = []
        if recorder is not None:
            with _timed(timings, "video_s"):
                files += [p.name for p in recorder.write(out / "figure_eight.mp4", gif)]
        if figures is not None:
            with _timed(timings, "plots_s"):  # the wait for the figures once all else is done
                files += [p.name for p in figures.results()]
    metrics = {
        "task": task.name, "seed": seed, "n_demos": len(demos.demos),
        "rms_error_m": trial.record["rms_error_m"], "hausdorff_m": trial.record["hausdorff_m"],
        "max_error_m": trial.record["max_error_m"],
        "timing_rms_m": trial.record["timing_rms_m"], "timing_shift_s": trial.record["timing_shift_s"],
        "condition": (level or NOMINAL).to_dict(), "realised": trial.record.get("realised", {}),
        "demo_rms_error_m": [s.rms_error_m for s in demo_scores],
        "demo_hausdorff_m": [s.hausdorff_m for s in demo_scores],
        "diverged": result.log.diverged, "curve": shape.to_dict(), "files": files,
        "versions": versions(), "timings": timings, "wall_time_s": time.perf_counter() - start,
    }
    atomic_write_json(out / "metrics.json", metrics)
    return metrics


class FigureEightResult(NamedTuple):
    """What the figure eight's figures draw: the reproduction, the executed log and the trial's record."""

    reproduction: Any
    log: Any
    record: dict[str, Any]


def run_grasp_empty(task: Any, out: Path, demos_spec: int | str | Path = 4, seed: int = 0, trials: int = 10,
                    randomize: bool = True, video: bool = True, n_videos: int = 1, mode: str = "joint+task",
                    plots: bool = True, conditions: list[Condition] | None = None, allow_outside: bool = False,
                    gif: bool = False, log: Callable[[str], None] = print,
                    figures: FigureServer | None = None, level: Any = None) -> dict[str, Any]:
    """Experiment II: learn grasp-and-empty at four placements, reproduce at new ones, score each trial.

    ``level``: a :class:`~lfd_sim.tasks.conditions.Level` (None: nominal), realised per trial from ``seed``.

    ``task``: the grasp-empty task object (any task with objects to place); ``conditions``: where to
    place them in each trial (None: ``trials`` new placements if ``randomize``, else the task's fixed one);
    ``figures``: as for :func:`run_figure_eight`.
    """
    start = time.perf_counter()
    if trials < 1:
        raise InputError(f"trials: expected >= 1, got {trials}")
    if video and n_videos > 0:
        ensure_available()
    timings: dict[str, float] = {}
    with _figure_server(plots, figures) as figures:
        demos, policy = demos_and_policy(demos_spec, task, seed, timings, level)
        if conditions is None:
            conditions = (task.conditions(trials, seed, demos, level) if randomize
                          else task.varied([task.fixed_condition()] * trials, seed, level))
        else:
            conditions = task.varied(conditions, seed, level)
        for c in conditions:
            task.check_condition(c, allow_outside)
        if figures is not None:  # drawn while the trials run (Figs. 4.8a, 4.9, 4.10)
            figures.draw("plot_demonstrations", demos, out / "demonstrations.png")
            figures.draw("plot_object_policies", policy, out / "object_policies.png")
            figures.draw("plot_joint_policy", policy, demos, out / "joint_policy.png")
        planner = GPPlanner(policy, mode)
        records, files = [], []
        t0 = time.perf_counter()
        for i, condition in enumerate(conditions):
            # rendered from a model like the one played: a level's turned or resized bin is drawn as it is
            recorder = VideoRecorder(task.play_model(condition), "front") if video and i < n_videos else None
            tt = time.perf_counter()
            reproduction, rec = reproduce_and_play(task, planner, condition, demos, on_sample=recorder)
            rec = {"trial": i, **rec, "wall_time_s": time.perf_counter() - tt}
            records.append(rec)
            if i == 0 and figures is not None and reproduction is not None:  # Fig. 4.11
                figures.draw("plot_fusion", reproduction, policy, task.objects_for(condition), out / "fusion.png")
            if recorder is not None and recorder.frames:
                files += [p.name for p in recorder.write(out / f"grasp_empty_trial{i:02d}.mp4", gif)]
            ok = sum(r["success"] for r in records)
            log(f"[{task.name}] trial {i + 1}/{len(conditions)}: {'success' if rec['success'] else rec['failure']}"
                f"{task.describe(rec)}, success so far {ok}/{i + 1}")
        timings["trials_s"] = time.perf_counter() - t0
        if figures is not None:
            with _timed(timings, "plots_s"):  # the wait for the figures once the trials are done
                files += [p.name for p in figures.results()]
    demo_ok = [bool(d.outcome.get("success")) for d in demos.demos]
    teacher = demos.teacher
    metrics = {
        "task": task.name, "seed": seed, "mode": mode, "randomize_objects": randomize,
        "n_demos": len(demos.demos), "success_rate": float(np.mean([r["success"] for r in records])),
        "trials": records, "demo_success": demo_ok, "demo_success_rate": float(np.mean(demo_ok)),
        "demo_placements": [{f"{k}_xy": d.objects[k][:2].tolist() for k in task.objects} for d in demos.demos],
        "regions": {k: r.describe() for k, r in task.regions.items()},
        "condition": (level or NOMINAL).to_dict(), "files": files, "versions": versions(),
        **({"teacher": teacher} if teacher else {}), "timings": timings, "wall_time_s": time.perf_counter() - start,
    }
    atomic_write_json(out / "metrics.json", metrics)
    return metrics


def reproduce_and_play(task: Task, planner: GPPlanner, condition: dict[str, Any], demos: DemonstrationSet,
                       on_sample: Callable[[mujoco.MjData], None] | None = None
                       ) -> tuple[Any, dict[str, Any]]:
    """The thesis's reproduction under ``condition`` (kept for the figures) and the trial's record, played
    and scored by the task as the harness does it (an unreachable target is that trial's failure)."""

    try:
        reproduction = planner.reproduce(task.objects_for(condition))
    except KinematicsError as exc:
        return None, task.failed(condition, "unreachable", str(exc))
    return reproduction, task.play(planner.plan(reproduction), condition, demos, on_sample=on_sample).record
