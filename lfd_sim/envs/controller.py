"""A controller played through its task's environment: the closed-loop counterpart of a plan's playback.

A method may hand the harness a *controller* where it would hand a plan: any object with
``reset(observation)`` and ``act(observation) -> action`` (:class:`Controller`), returned by its learn
function instead of a policy (one controller for every placement), or by its policy instead of a plan
(one made for the placement, from the objects the policy is told). :func:`run_controller`
plays one episode of it in the task's environment (:func:`lfd_sim.envs.load`) under a trial's
condition: the condition's play model and placement, the task's start (:meth:`Task.start`), the
observations and actions of :mod:`lfd_sim.envs.control` (objects as perceived, never the truth), one
action per 0.01 s control step for exactly :func:`step_limit` steps, the task's scorer watching every
sample and every physics step; the rollout is logged at the control rate as a plan's playback is, so
the task makes the same record of it (:meth:`Task.episode_record`).

An action's gripper entry is the finger servo's target [m] as it is, where a plan's finger opening is
first mapped by :func:`lfd_sim.sim.plan.gripper_command` (closing amplified about the open opening, so
that the fingers squeeze); :func:`lfd_sim.toolkit.gripper_action` applies that mapping for a controller
that replays or learns demonstrated openings.

A controller that sees pictures names its cameras in an attribute ``cameras`` (say ``("agentview",)``)
and their size in ``image_size`` (pixels, default 84): the environment then renders them into every
observation as ``<camera>_image`` (:func:`lfd_sim.envs.load`); without the attribute it renders none.

A controller that raises, or returns an action that is not 6 finite numbers, ends the episode with a
:class:`~lfd_sim.core.errors.ControllerError` that names the call, the step, the time and the value.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Callable, NamedTuple, Protocol, runtime_checkable

import mujoco
import numpy as np

from lfd_sim.core.errors import ControllerError, InputError, SimulationDiverged
from lfd_sim.envs.control import CONTROL_TIMESTEP, load
from lfd_sim.sim.model import arm_index
from lfd_sim.sim.playback import PlaybackLog
from lfd_sim.tasks.base import Condition, Task

__all__ = ["Controller", "Episode", "run_controller", "step_limit"]


@runtime_checkable
class Controller(Protocol):
    """What a learn function may return instead of a policy, and a policy instead of a plan.

    A learn function's controller serves every placement; a policy's, returned for the objects it is
    told (``policy(objects) -> controller``), is made for that placement. Either way each of the
    harness's trials plays a fresh copy (``copy.deepcopy``, :func:`lfd_sim.eval.trials.play_controller_trial`),
    so a controller may keep what it likes between the calls of an episode: no other trial sees it.

    ``reset(observation)`` once, with the episode's first observation; then ``act(observation)`` once
    per control step, the first with that same observation, each returning the action (6,) held for
    the next 0.01 s: five joint position targets [rad] and the per-finger gripper opening command [m].
    That gripper entry is the finger servo's target itself (clamped to [0, 0.06] m), not an opening as
    the demonstrations record it: a plan's opening goes through :func:`lfd_sim.sim.plan.gripper_command`
    (``open - 4 (open - opening)``), and a controller that wants the same grip sends
    ``lfd_sim.toolkit.gripper_action(opening, open_gap=demo.gripper.max())``. Observations are those of
    the task's environment (:mod:`lfd_sim.envs.control`).
    """

    def reset(self, observation: Mapping[str, np.ndarray]) -> None: ...

    def act(self, observation: Mapping[str, np.ndarray]) -> Any: ...


def step_limit(task: Task) -> int:
    """The control steps of a controller's episode: the task's ``episode_seconds`` at 100 Hz.

    Each task sets ``episode_seconds`` from the length of its demonstrations with slack: grasp-empty
    25 s (a demonstration lasts 13-18 s, and a plan trial then holds 1.5 s before the balls are
    counted), the figure eight 12 s (1.5 times its nominal 8 s), LASA writing 10 s (the longest stroke
    about 6 s). A controller that does the task at the demonstrated pace finishes well within it;
    the episode always lasts the whole limit and is scored at its end, so a controller that has
    finished holds still (it cannot stop the clock, nor run on for ever)."""
    return int(round(task.episode_seconds / CONTROL_TIMESTEP))


class Episode(NamedTuple):
    """One controller episode: ``scored``, the task scorer's verdict at the end (``success``,
    ``failure``, ``detail`` and its own fields); ``log``, the rollout sampled at every control step
    (the first sample at t = 0), as a plan's playback logs it; ``steps``, the control steps taken."""

    scored: dict[str, Any]
    log: PlaybackLog
    steps: int


def check_action(action: Any, step: int, time: float) -> np.ndarray:
    """``action`` as (6,) float64, or :class:`ControllerError` ("invalid action") naming what is wrong."""
    where = f"act at step {step} (t = {time:.2f} s)"
    try:
        a = np.asarray(action, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ControllerError("invalid action", f"{where} returned {type(action).__name__} {action!r:.80}, not "
                              f"numbers ({exc}); expected (6,): 5 joint targets [rad], gripper [m]") from None
    if a.shape != (6,):
        raise ControllerError("invalid action", f"{where} returned shape {a.shape}; expected (6,): 5 joint "
                              "targets [rad] and the gripper opening command [m]")
    bad = np.flatnonzero(~np.isfinite(a))
    if bad.size:
        raise ControllerError("invalid action", f"{where} returned a non-finite value {a[bad[0]]} at index "
                              f"{int(bad[0])} of {a.tolist()}")
    return a


def _call(fn: Callable[[Any], Any], observation: Any, what: str) -> Any:
    try:
        return fn(observation)
    except Exception as exc:  # noqa: BLE001  (a controller's bug fails its trial, not the run)
        raise ControllerError("controller error", f"{what} raised {type(exc).__name__}: {exc}") from exc


def run_controller(task: Task, controller: Any, condition: Condition, demos: Any = None, steps: int | None = None,
                   on_sample: Callable[[mujoco.MjData], None] | None = None, perception_noise_m: float = 0.0,
                   seed: int = 0) -> Episode:
    """Play ``controller`` for ``steps`` control steps (default :func:`step_limit`) under ``condition``.

    demos: the trial's demonstrations where the task's scorer measures against them (the figure eight);
    on_sample: called with the MuJoCo data at every sample (t = 0 and after every control step);
    perception_noise_m, seed: the environment's per-frame perception noise and its generator's seed
    (:func:`lfd_sim.envs.load`); the controller's ``cameras`` and ``image_size``, where it has them, the
    images the environment renders into its observations. Raises :class:`ControllerError` if the controller raises or returns a
    malformed action; a diverged simulation ends the episode early and is in the verdict and the log.
    """
    n = step_limit(task) if steps is None else int(steps)
    if n < 1:
        raise InputError(f"steps: expected at least 1 control step, got {steps!r}")
    env = load(task, condition=dict(condition), seed=seed, time_limit=(n + 0.5) * CONTROL_TIMESTEP,
               perception_noise_m=perception_noise_m, cameras=tuple(getattr(controller, "cameras", ())),
               image_size=getattr(controller, "image_size", 84))
    env.task.demos = demos
    ts = env.reset()
    physics = env.physics
    model, data = physics.model.ptr, physics.data.ptr  # after the reset: the episode's model
    index = arm_index(model)
    rows: list[tuple] = []

    def sample() -> None:
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, data.site_xmat[index.tcp])
        rows.append((float(data.time), data.qpos[index.qpos].copy(), float(data.qpos[index.gripper_qpos[0]]),
                     data.site_xpos[index.tcp].copy(), quat))
        if on_sample is not None:
            on_sample(data)

    sample()
    _call(controller.reset, ts.observation, "reset")
    diverged, taken = None, 0
    with physics.suppress_physics_errors():  # a divergence is named by the environment's own check
        for step in range(n):
            t = float(data.time)
            action = check_action(_call(controller.act, ts.observation, f"act at step {step} (t = {t:.2f} s)"), step, t)
            try:
                ts = env.step(action)
            except SimulationDiverged as exc:
                diverged = str(exc)
                break
            taken += 1
            sample()
    env.task.close()  # the cameras' OpenGL contexts, if any
    time, joints, grip, pos, quat = (np.array(c) for c in zip(*rows))
    log = PlaybackLog(time - time[0], joints, grip, pos, quat, {}, diverged)
    return Episode(env.task.verdict(physics, diverged), log, taken)
