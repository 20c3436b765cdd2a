"""Every registered task as a dm_control environment (``dm_control.rl.control``).

:func:`load` builds a :class:`dm_control.rl.control.Environment` around :class:`EpisodeTask`, which
takes everything from the task object: its scene model, where an episode starts (:meth:`Task.start`),
how the scene is set up (:meth:`Task.prepare`), its scorer (:meth:`Task.scorer`) and its extra
observations. Nothing here knows a task by name.

Physics: the model is a private copy of the episode's ``task.play_model(condition)`` (the task's own
at nominal; under a level, the robot and objects as the condition realised them, exactly as a harness
trial plays them; placing objects may edit the model, as grasp-empty moves the bin) wrapped by
``dm_control.mujoco.Physics.from_model``, and reloaded when an episode's condition asks for another
model. Every physics step is one ``mujoco.mj_step`` (``legacy_step`` off), exactly as
:func:`lfd_sim.sim.playback.play` steps, so the same controls give the same states bit for bit; the
task's scorer watches every physics step's contacts as the trials' playback does
(``EpisodeScorer.step``, where the scorer has it).

Actions, (6,) float64: the five joints' position targets [rad] and the gripper's per-finger opening
command [m], held for one control step of 0.01 s (100 Hz, the demonstrations' rate; 5 physics steps).
The gripper entry is the finger servo's target itself, clamped to the fingers' travel [0, 0.06] m: a
plan's finger opening instead passes through :func:`lfd_sim.sim.plan.gripper_command` first
(``open - 4 (open - opening)``, ``open`` the plan's widest opening), which turns a demonstrated hold
(0.033 m around the cup, where a servo would squeeze nothing) into fingers commanded shut. To command a
demonstrated opening as a plan's playback does, send :func:`lfd_sim.toolkit.gripper_action` of it.

Observations (an OrderedDict of float64 arrays): ``joints`` (5,) [rad] (the encoders' angles),
``joint_velocities`` (5,) [rad/s], ``gripper`` (1,) per-finger opening [m], ``tcp_pos`` (3,) [m] and
``tcp_quat`` (4,) (w, x, y, z) of the tool centre point as the robot believes it (see below),
``<object>_pos`` (3,) [m] for each of the task's objects (as perceived: see below), the task's own
(figure eight: ``phase`` (1,), time / nominal duration), and ``success`` (1,): 1.0 if the task's
scorer would call the episode a success were it to end now. Reward: that same success as 1.0 or 0.0;
discount 1. The scorer's full verdict (``success``, ``failure``, ``detail``) is :attr:`EpisodeTask.result`
after every step.

The tool: ``tcp_pos`` and ``tcp_quat`` are the forward kinematics of the observed joints in the
planner's model (``task.kinematics()``, nominal), what a robot computes from its encoders and its
nominal link lengths. Under a calibration error (a level's link-length and joint-zero errors, written
into the played model only: :mod:`lfd_sim.tasks.conditions`) the true tool point differs from it by
millimetres; the truth stays with the scorer and the trial's record (its log), never with a controller,
as a plan method plans with the same nominal model. At nominal the two are the same kinematics of the
same angles.

Perception: an object's observed position is never more than a plan method is told. Under a condition
with a perception error it is the body's position plus the condition's drawn error (the perceived
position minus the true one, :meth:`~lfd_sim.tasks.base.Task.perception_offsets`: what a plan method is
told at t = 0, carried along as the object moves), plus per-frame noise N(0, ``perception_noise_m``^2)
on each horizontal axis drawn from :attr:`EpisodeTask.rng` (default 0: none). At nominal, without
noise, it is the body's true position. An object a perturbation moves (the condition's cup or bin shift,
:mod:`lfd_sim.tasks.pushes`) is observed where it now is; the perturbations run before every
physics step after the scorer's hook, in the order of a plan's playback.

Images, when asked (``cameras`` of :func:`load`): ``<camera>_image`` (H, W, 3) uint8 RGB for each named
camera, rendered after the step with EGL at ``image_size`` (84: 84 x 84; or (height, width)), after the
low-dimensional observations: the picture of the state after the step (:meth:`EpisodeTask.images`; the
objects' ``<object>_pos`` are the body poses the step's last physics step began from, 2 ms earlier). Every scene has ``agentview``, fixed, facing the robot across the table
(its workspace and objects in view; 45 deg vertical field of view) and ``wrist``, on the hand 5 cm
off the roll axis looking between the fingers past the tool centre point (75 deg); the videos'
``front``, ``side`` and ``top`` can be asked too. A pinhole of vertical field of view ``fovy`` at
height H has the focal length f = (H / 2) / tan(fovy / 2) pixels and the principal point at the
image's centre (``lfd_sim.sim.render.intrinsics``). Rendering is deterministic: the same seed and
actions give the same frames, byte for byte. It costs time at every step (measured:
``benchmarks/bench_envs.py``); a camera changes no physics (a scene's hash leaves cameras out).

An episode can start from a recorded state (robomimic's ``reset_to``): the option ``state``, a
``mj_getState(mjSTATE_INTEGRATION)`` vector such as a robomimic file's ``states[t]``, is set after the
scene is prepared for the episode's condition (which sets the model quantities a state lacks); stepping
the file's ``actions[t]`` from there gives ``states[t + 1]`` bit for bit.
"""

from __future__ import annotations

import copy
import json
from collections import OrderedDict
from collections.abc import Callable, Mapping
from typing import Any

import mujoco
import numpy as np
from dm_control import mujoco as dm_mujoco
from dm_control.rl import control
from dm_env import specs

from lfd_sim.core.errors import InputError
from lfd_sim.sim.model import GRIPPER_OPEN_MAX, arm_index, body_id
from lfd_sim.sim.playback import JointTrajectory, check_state, servo_lead, set_rest
from lfd_sim.sim.states import STATE_SPEC, get_state
from lfd_sim.tasks import get as get_task
from lfd_sim.tasks.base import Condition, Task
from lfd_sim.sim.render import Camera

CONTROL_TIMESTEP = 0.01  # [s] 100 Hz, the demonstrations' sampling rate
CONDITIONS = ("nominal", "random")  # or a condition dict of the task


class StepHookPhysics(dm_mujoco.Physics):
    """``dm_control.mujoco.Physics`` that calls :attr:`before_mj_step` ``(model, data)`` before every
    ``mj_step`` of a control step (the scorer's per-step contacts), as :func:`lfd_sim.sim.playback.play`
    calls its ``on_step``; without a hook it steps as dm_control does (one ``mj_step`` call of n steps)."""

    before_mj_step: Callable[[mujoco.MjModel, mujoco.MjData], None] | None = None

    def step(self, nstep: int = 1) -> None:
        hook = self.before_mj_step
        if hook is None or self.legacy_step:
            super().step(nstep)
            return
        model, data = self.model.ptr, self.data.ptr
        with self.check_invalid_state():
            for _ in range(nstep):
                hook(model, data)
                mujoco.mj_step(model, data)


class EpisodeTask(control.Task):
    """A registered lfd_sim task as a ``dm_control.rl.control.Task`` (see the module's docstring).

    condition: "nominal" (the task's :meth:`~lfd_sim.tasks.base.Task.nominal_condition` every episode),
    "random" (each episode's condition drawn with :attr:`rng`, :meth:`~lfd_sim.tasks.base.Task.draw_condition`)
    or a condition dict; rng: the one source of randomness; perception_noise_m [m]: the standard deviation
    of the per-frame noise on each horizontal axis of an object's observed position (0: none).
    :attr:`options` apply to the next episode only: ``condition``, ``joints`` (5,) [rad], ``gripper`` [m]
    and ``state`` (see the module's docstring). :attr:`demos`: the demonstrations the scorer measures
    against where the task's has a bar from them (the figure eight's median RMS; None: no such bar).
    """

    def __init__(self, task: Task, condition: str | Condition = "nominal", rng: np.random.Generator | None = None,
                 perception_noise_m: float = 0.0, cameras: tuple[str, ...] = (),
                 image_size: int | tuple[int, int] = 84) -> None:
        if not (isinstance(condition, Mapping) or condition in CONDITIONS):
            raise InputError(f"condition {condition!r}: expected one of {list(CONDITIONS)} or a condition dict of "
                             f"task {task.name!r}")
        if isinstance(condition, Mapping):
            task.check_condition(dict(condition))
        if (isinstance(perception_noise_m, bool) or not isinstance(perception_noise_m, (int, float))
                or not 0.0 <= perception_noise_m < float("inf")):
            raise InputError(f"perception_noise_m {perception_noise_m!r}: expected a finite number >= 0 [m]")
        self.task = task
        self.perception_noise_m = float(perception_noise_m)
        self.cameras, self.image_size = _check_cameras(cameras, image_size)
        self._renderers: dict[str, Any] = {}  # camera -> lfd_sim.sim.render.Camera of the physics' model ...
        self._renderers_for: Any = None  # ... that model (a reloaded model gets new renderers)
        self._scratch: Any = None  # an MjData of that model the images are drawn from
        self.demos: Any = None
        self._offsets: dict[str, np.ndarray] = {}  # object name -> (3,) perceived minus true [m]
        self._model_for: str | None = None  # the condition (JSON) the physics' model was built for ...
        self._model_for_nominal = False  # ... and whether that model is the task's nominal one
        self.condition_kind = condition
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self.condition: Condition = {}
        self.result: dict[str, Any] = {}
        self.options: dict[str, Any] = {}  # for the next episode only: "condition", "joints", "gripper", "state"
        self._scorer: Any = None
        self._perturber: Any = None  # the episode's perturbations (lfd_sim.tasks.pushes), if any
        self._index: Any = None
        self._step_start = 0.0  # [s] data.time when the step began (a diverged step resets the clock)

    # --- episodes ------------------------------------------------------------------------------
    def episode_condition(self) -> Condition:
        """The next episode's condition (draws from :attr:`rng` when "random")."""
        chosen = self.options.get("condition", self.condition_kind)
        if isinstance(chosen, Mapping):
            self.task.check_condition(dict(chosen), allow_outside=True)
            return dict(chosen)
        if chosen not in CONDITIONS:
            raise InputError(f"option condition {chosen!r}: expected one of {list(CONDITIONS)} or a condition dict")
        return self.task.nominal_condition() if chosen == "nominal" else self.task.draw_condition(self.rng)

    def initialize_episode(self, physics: dm_mujoco.Physics) -> None:
        self.condition = self.episode_condition()
        self._use_play_model(physics, self.condition)
        model, data = physics.model.ptr, physics.data.ptr
        self._index = arm_index(model)
        self._offsets = {k: np.asarray(v, dtype=float) for k, v in self.task.perception_offsets(self.condition).items()}
        joints, gripper = self.task.start(self.condition)
        joints = np.asarray(self.options.get("joints", joints), dtype=float)
        gripper = float(self.options.get("gripper", gripper))
        if joints.shape != (5,) or not np.all(np.isfinite(joints)):
            raise InputError(f"option joints: expected 5 finite joint angles [rad], got {joints.tolist()}")
        state = self.options.get("state")
        self.options = {}
        set_rest(model, data, joints, gripper)
        self.task.prepare(model, data, self.condition)
        if state is not None:  # robomimic's reset_to: a recorded state, in the scene of the condition
            set_state(model, data, state)
        mujoco.mj_forward(model, data)
        self._scorer = self.task.scorer(model, self.condition, self.demos)
        self._scorer.observe(data)
        self.result = self._scorer.result(model, data)
        self._perturber = self.task.perturber(model, self.condition)
        physics.before_mj_step = _before_step(getattr(self._scorer, "step", None), self._perturber)

    def physics_for(self, condition: Condition) -> StepHookPhysics:
        """A new physics of a private copy of ``task.play_model(condition)`` (the first episode's model)."""
        played = self.task.play_model(condition)
        self._model_for, self._model_for_nominal = _key(condition), played is self.task.model()
        return StepHookPhysics.from_model(dm_mujoco.wrapper.MjModel(copy.copy(played)))

    def _use_play_model(self, physics: dm_mujoco.Physics, condition: Condition) -> None:
        """Reload ``physics`` from a copy of ``task.play_model(condition)`` unless it holds that model already
        (built for the same condition, or both the task's nominal model)."""
        key = _key(condition)
        if key == self._model_for:
            return
        played = self.task.play_model(condition)
        nominal = played is self.task.model()
        if not (nominal and self._model_for_nominal):
            # dm_control's own reload (what its reload_from_xml_* call), of a model compiled already
            physics._reload_from_model(dm_mujoco.wrapper.MjModel(copy.copy(played)))  # noqa: SLF001
        self._model_for, self._model_for_nominal = key, nominal

    def verdict(self, physics: dm_mujoco.Physics, diverged: str | None = None) -> dict[str, Any]:
        """The task scorer's verdict now (``diverged``: why the rollout ended early, if it did), with
        what the episode's perturbations did (``perturbations``) where its condition has any."""
        result = self._scorer.result(physics.model.ptr, physics.data.ptr, diverged)
        return {**result, **self._perturber.report()} if self._perturber is not None else result

    def before_step(self, action: np.ndarray, physics: dm_mujoco.Physics) -> None:
        action = np.asarray(action, dtype=float)
        if action.shape != (6,) or not np.all(np.isfinite(action)):
            raise InputError(f"action: expected 6 finite numbers (5 joint targets [rad], gripper [m]), got {action!r}")
        data = physics.data.ptr
        data.ctrl[self._index.actuators] = action[:5]
        data.ctrl[self._index.gripper_actuator] = action[5]
        self._step_start = float(data.time)

    def after_step(self, physics: dm_mujoco.Physics) -> None:
        model, data = physics.model.ptr, physics.data.ptr
        # raises SimulationDiverged naming the reason and the time (MuJoCo's reset has zeroed data.time)
        check_state(model, data, self._step_start + model.opt.timestep)
        self._scorer.observe(data)
        self.result = self._scorer.result(model, data)

    # --- specs and observations ---------------------------------------------------------------
    def action_spec(self, physics: dm_mujoco.Physics) -> specs.BoundedArray:
        index = arm_index(physics.model.ptr)
        return specs.BoundedArray((6,), np.float64, np.append(index.lower, 0.0), np.append(index.upper, GRIPPER_OPEN_MAX),
                                  name="joint targets [rad] and gripper opening [m]")

    def observation_spec(self, physics: dm_mujoco.Physics) -> OrderedDict:
        return OrderedDict((k, specs.BoundedArray(v.shape, np.uint8, 0, 255, name=k) if v.dtype == np.uint8
                            else specs.Array(v.shape, np.float64, name=k))
                           for k, v in self._observe(physics, noise=False).items())  # draws nothing

    def images(self, physics: dm_mujoco.Physics) -> OrderedDict:
        """``<camera>_image`` (H, W, 3) uint8 of each of :attr:`cameras`: the picture of the physics' state
        now. Drawn from a scratch copy of that state brought forward (``mj_setState``, ``mj_forward``): after
        ``mj_step`` the live data's body poses are those the step began from, one physics step (2 ms)
        behind its state, and a stored state (a dataset's ``states[t]``) is drawn the same way, so the
        images of an export and of a live episode are the same pictures. The live data is not touched."""
        model = physics.model.ptr
        if self._renderers_for is not model:
            self.close()

            height, width = self.image_size
            self._renderers = {c: Camera(model, c, width, height) for c in self.cameras}
            self._renderers_for = model
            self._scratch = mujoco.MjData(model)
        mujoco.mj_setState(model, self._scratch, get_state(model, physics.data.ptr), STATE_SPEC)
        mujoco.mj_forward(model, self._scratch)
        return OrderedDict((f"{c}_image", r.render(self._scratch)) for c, r in self._renderers.items())

    def close(self) -> None:
        """Free the cameras' OpenGL contexts (they are made again when asked)."""
        for r in self._renderers.values():
            r.close()
        self._renderers, self._renderers_for = {}, None

    def get_observation(self, physics: dm_mujoco.Physics) -> OrderedDict:
        return self._observe(physics, noise=True)

    def _observe(self, physics: dm_mujoco.Physics, noise: bool) -> OrderedDict:
        model, data = physics.model.ptr, physics.data.ptr
        index = self._index or arm_index(model)
        joints = data.qpos[index.qpos].copy()  # (5,) the encoders
        believed = self.task.kinematics().pose(joints)  # the planner's nominal model, never the played one
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, believed.rotation.ravel())
        obs = OrderedDict(joints=joints, joint_velocities=data.qvel[index.dof].copy(),
                          gripper=np.array([data.qpos[index.gripper_qpos[0]]]), tcp_pos=believed.position,
                          tcp_quat=quat)
        for name in self.task.objects:  # as perceived (see the module's docstring), never the truth under an error
            pos = data.xpos[body_id(model, name)].copy()
            if name in self._offsets:
                pos += self._offsets[name]
            if noise and self.perception_noise_m > 0:
                pos[:2] += self.rng.normal(0.0, self.perception_noise_m, 2)
            obs[f"{name}_pos"] = pos
        obs.update(self.task.extra_observations(data))
        obs["success"] = np.array([1.0 if self.result.get("success") else 0.0])
        out = OrderedDict((k, np.asarray(v, dtype=np.float64)) for k, v in obs.items())
        if self.cameras:
            out.update(self.images(physics))
        return out

    def get_reward(self, physics: dm_mujoco.Physics) -> float:
        return 1.0 if self.result.get("success") else 0.0


def _before_step(scorer_step: Callable[[mujoco.MjModel, mujoco.MjData], None] | None,
                 perturber: Any) -> Callable[[mujoco.MjModel, mujoco.MjData], None] | None:
    """The hook before every physics step: the scorer's (the contacts of the step before), then the
    perturbations, in the order a trial's playback calls them (:func:`lfd_sim.tasks.grasp_empty.trial.run_trial`)."""
    if perturber is None:
        return scorer_step

    def step(model: mujoco.MjModel, data: mujoco.MjData) -> None:
        if scorer_step is not None:
            scorer_step(model, data)
        perturber.step(model, data)

    return step


def _key(condition: Condition) -> str:
    """A condition as text, to tell whether two episodes play the same model."""
    return json.dumps(condition, sort_keys=True, default=lambda v: np.asarray(v).tolist())


def set_state(model: mujoco.MjModel, data: mujoco.MjData, state: Any) -> None:
    """Set ``state``, a (D,) ``mj_getState(mjSTATE_INTEGRATION)`` vector (a robomimic file's ``states[t]``),
    into ``data``. Model quantities (grasp-empty's bin) are not state: the episode's condition sets them."""
    state = np.asarray(state, dtype=np.float64)
    size = mujoco.mj_stateSize(model, STATE_SPEC)
    if state.shape != (size,) or not np.all(np.isfinite(state)):
        raise InputError(f"option state: expected {size} finite numbers (mj_getState with mjSTATE_INTEGRATION of "
                         f"this task's model), got shape {state.shape}")
    mujoco.mj_setState(model, data, state, STATE_SPEC)


def _check_cameras(cameras: Any, image_size: Any) -> tuple[tuple[str, ...], tuple[int, int]]:
    """``cameras`` as a tuple of names and ``image_size`` as (height, width); an :class:`InputError`
    naming the value otherwise (the names themselves are checked against the scene at the first image)."""
    if isinstance(cameras, str) or not all(isinstance(c, str) and c for c in cameras):
        raise InputError(f"cameras {cameras!r}: expected a sequence of camera names, say ('agentview', 'wrist')")
    if len(set(cameras)) != len(cameras):
        raise InputError(f"cameras {list(cameras)}: a camera is named twice")
    size = (image_size, image_size) if isinstance(image_size, (int, np.integer)) else tuple(image_size)
    if len(size) != 2 or not all(isinstance(v, (int, np.integer)) and not isinstance(v, bool) and 8 <= v <= 480
                                 for v in size):
        raise InputError(f"image_size {image_size!r}: expected an integer or (height, width), each 8 to 480 pixels")
    return tuple(cameras), (int(size[0]), int(size[1]))


def load(task: str | Task, condition: str | Condition = "nominal", seed: int = 0,
         time_limit: float | None = None, perception_noise_m: float = 0.0, cameras: tuple[str, ...] = (),
         image_size: int | tuple[int, int] = 84) -> control.Environment:
    """A ``dm_control.rl.control.Environment`` of the registered ``task`` (see the module's docstring).

    condition: "nominal", "random" (drawn from ``seed``, a fresh draw every reset) or a condition dict;
    time_limit [s]: the episode's length (default the task's ``episode_seconds``); perception_noise_m
    [m]: per-frame noise on the objects' observed positions (default 0, drawn from ``seed``'s generator);
    cameras: the cameras whose images join the observations (say ``("agentview", "wrist")``; default
    none), at ``image_size`` pixels (an integer for square images, or (height, width)). A camera the
    scene lacks is a :class:`~lfd_sim.core.errors.ModelError` listing the scene's cameras; without an
    OpenGL back end a :class:`~lfd_sim.core.errors.RenderError` saying what to install.
    """
    task = get_task(task)
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InputError(f"seed {seed!r}: expected a non-negative integer")
    episode = EpisodeTask(task, condition, np.random.default_rng(int(seed)), perception_noise_m, cameras,
                          image_size)
    physics = episode.physics_for(dict(condition) if isinstance(condition, Mapping) else task.nominal_condition())
    if episode.cameras:
        episode.images(physics)  # fail now, naming the camera or the GL back end, not at the first step
    return control.Environment(physics, episode, time_limit=time_limit or task.episode_seconds,
                               control_timestep=CONTROL_TIMESTEP,
                               legacy_step=False)  # one mj_step per physics step, as lfd_sim's playback


def actions_for(trajectory: JointTrajectory, model: mujoco.MjModel, hold: float = 0.0,
                feedforward: bool = True) -> np.ndarray:
    """Actions (n, 6) that play ``trajectory`` through an environment: the servo references of
    :func:`lfd_sim.sim.playback.play` at the end of each 0.01 s control step (with its servo lead), then
    the last held for ``hold`` [s]. Playback changes the reference every physics step; an action holds it
    for a control step, so the two differ by up to a step's motion (see the tests' tolerance).
    """
    lead = np.append(servo_lead(model), 0.0) if feedforward else np.zeros(6)
    n = int(round((trajectory.duration + hold) / CONTROL_TIMESTEP))
    t = trajectory.time[0] + CONTROL_TIMESTEP * np.arange(1, n + 1)  # (n,)
    t_ref = np.clip(t[:, None] + lead[None, :], trajectory.time[0], trajectory.time[-1])  # (n, 6)
    spline = trajectory.spline()
    return np.stack([spline(t_ref[:, j])[:, j] for j in range(6)], axis=1)  # (n, 6)
