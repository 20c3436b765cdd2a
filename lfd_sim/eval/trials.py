"""The one function that runs a trial, anywhere: spec -> task and method -> plan -> physics -> record.

:func:`run_trial_spec` takes a picklable :class:`TrialSpec` and returns a JSON-ready record. It
runs in the calling process, in a :class:`concurrent.futures.ProcessPoolExecutor` worker or on a
Dask worker alike; each process loads the task's model, the demonstrations and each method's policy
once and keeps them in module-level caches (an ``MjModel`` is costly to pickle, a path is not).
Nothing here knows a task or a method by name: both come from their registries.

A policy that raises, or returns a malformed plan, fails that trial with the reason (failure
``policy error``, ``invalid plan`` or, for an unreachable target, ``unreachable``); a learn function
that raises fails every trial of its method (``learn error``); the next trial runs either way.

A controller (``reset``/``act``, :mod:`lfd_sim.envs.controller`) may take a plan's place at either
end of the contract: a learn function may return one instead of a policy, and a policy may return one
instead of a plan, made for the placement from the objects it is told (:meth:`Task.objects_for`, as a
plan is). Either way each trial plays a fresh copy of it (``copy.deepcopy``: a learned controller is
shared by its method's trials, and a policy may hand out one instance again) through the task's
environment under the trial's condition, and the task makes the record from the episode as from a plan's
playback (:meth:`~lfd_sim.tasks.base.Task.episode_record`); a controller that raises or returns a
malformed action fails its trial as ``controller error`` or ``invalid action``.
"""

from __future__ import annotations

import copy
import json
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from lfd_sim import methods, tasks
from lfd_sim.core.errors import ControllerError, InputError, KinematicsError, PlanError
from lfd_sim.core.atomic import atomic_path
from lfd_sim.data.demofile import load_demonstrations
from lfd_sim.envs.controller import run_controller
from lfd_sim.sim.model import TCP_SITE
from lfd_sim.sim.plan import check_plan
from lfd_sim.sim.states import StateRecorder, physics_info, save_states


@dataclass(frozen=True)
class TrialSpec:
    """Everything one trial needs, picklable and small.

    task, method: registry names (or a method's import path); trial: index within the method's trials
    of the demonstration set; seed: the set's seed (its demonstrations', its placements' and the
    policy's); demos_path: the demonstrations file the set's trials share (None where each trial records
    its own); condition: the task's JSON-ready condition of this trial; demo_set: the set's index in
    the run (:func:`lfd_sim.eval.harness.set_seed` gives its seed from the master seed).
    """

    task: str
    method: str
    trial: int
    seed: int
    demos_path: str | None = None
    condition: dict[str, Any] = field(default_factory=dict)
    demo_set: int = 0

    @property
    def key(self) -> tuple[str, int, int]:
        """(method, demonstration set, trial): a trial's place in a run (``harness.key_of`` of its record)."""
        return (self.method, self.demo_set, self.trial)


# per-process caches (a worker keeps them across the trials it is given)
_DEMOS: dict[str, Any] = {}
_POLICIES: dict[tuple, Any] = {}
_CACHE_LIMIT = 16  # policies and demonstration sets kept per process (figure-eight makes one per trial)


def _remember(cache: dict, key: Any, value: Any) -> Any:
    if len(cache) >= _CACHE_LIMIT:
        cache.pop(next(iter(cache)))
    cache[key] = value
    return value


def _demos(task: Any, spec: TrialSpec) -> tuple[str, Any]:
    """The trial's demonstrations and their cache key."""
    if spec.demos_path is None:
        key = f"{task.name}:{json.dumps(spec.condition, sort_keys=True)}"
        if key not in _DEMOS:
            _remember(_DEMOS, key, task.trial_demos(spec.condition))
    else:
        key = spec.demos_path
        if key not in _DEMOS:
            _remember(_DEMOS, key, load_demonstrations(key))
    return key, _DEMOS[key]


def policy_for(method: methods.Method, demos: Any, demos_key: str, seed: int) -> Any:
    """The method's policy for ``demos``, learned once per process (cached by demos, method and seed);
    the exception if learning failed (remembered too: it would fail again)."""
    key = (demos_key, method.name, seed)
    if key not in _POLICIES:
        with warnings.catch_warnings():  # "only 2 demonstrations": the harness says it once, not per worker
            warnings.simplefilter("ignore", UserWarning)
            try:
                policy: Any = method.fit(demos, seed=seed)
            except Exception as exc:  # noqa: BLE001  (an outside method's bug is its trials' failure)
                policy = exc
        _remember(_POLICIES, key, policy)
    return _POLICIES[key]


def _describe(exc: BaseException) -> str:
    return f"{type(exc).__name__}: {exc}"


def play_trial(task: Any, policy: Any, condition: dict[str, Any], demos: Any, on_sample: Any = None,
               on_step: Any = None, on_plan: Any = None) -> dict[str, Any]:
    """Ask ``policy`` for a plan under ``condition``, check it, play it and score it: the record
    (``on_sample``: called at every sample of the playback, say a :class:`~lfd_sim.sim.states.StateRecorder`;
    ``on_step``: before every physics step of a plan's playback; ``on_plan``: called with the checked
    plan before it is played).

    A controller (:func:`lfd_sim.methods.is_controller`) is played closed loop instead
    (:func:`play_controller_trial`, without ``on_step``): ``policy`` itself where the learn function
    returned one, or what ``policy`` returned for the objects it was told. ``policy`` may also be the
    exception its learn function raised (``learn error``).
    """
    # MuJoCo and SciPy come with the plan module (about 1 s to import, measured): loaded where a trial is
    # played, not in a process that only makes, schedules or stores trial specs and records

    if isinstance(policy, BaseException):
        return task.failed(condition, "learn error", _describe(policy))
    if methods.is_controller(policy):
        return play_controller_trial(task, policy, condition, demos, on_sample)
    try:
        made = policy(task.objects_for(condition))
        closed_loop = methods.is_controller(made)  # a controller for this placement: played, not checked
        if not closed_loop:
            kin = task.kinematics()
            made = check_plan(made, kin.lower, kin.upper)
    except KinematicsError as exc:
        return task.failed(condition, "unreachable", str(exc))
    except PlanError as exc:
        return task.failed(condition, "invalid plan", str(exc))
    except Exception as exc:  # noqa: BLE001  (a policy's bug fails its trial, not the run)
        return task.failed(condition, "policy error", _describe(exc))
    if closed_loop:
        return play_controller_trial(task, made, condition, demos, on_sample)
    if on_plan is not None:
        on_plan(made)
    return task.play(made, condition, demos, on_sample=on_sample, on_step=on_step).record


def play_controller_trial(task: Any, controller: Any, condition: dict[str, Any], demos: Any,
                          on_sample: Any = None) -> dict[str, Any]:
    """Play a fresh copy of ``controller`` (``copy.deepcopy``: no trial sees what another left in it,
    whatever the order or the worker, and whether the learn function or the policy made it) through the
    task's environment under ``condition``; the record (``on_sample``: called at every sample, t = 0 and
    after every 0.01 s control step)."""
    # the environments add dm_control (0.13 s on top of MuJoCo's 1 s, measured): loaded where a controller
    # is played, as check_plan is where a trial is

    try:
        fresh = copy.deepcopy(controller)
    except Exception as exc:  # noqa: BLE001
        return task.failed(condition, "controller error", f"the controller cannot be copied for a trial: {_describe(exc)}")
    try:
        episode = run_controller(task, fresh, condition, demos, on_sample=on_sample)
    except ControllerError as exc:
        return task.failed(condition, exc.failure, str(exc))
    return task.episode_record(episode.scored, episode.log, condition, demos)


def run_trial_spec(spec: TrialSpec) -> dict[str, Any]:
    """Run one trial; return its record (JSON-ready; ``wall_time_s`` is the only timing field).

    Deterministic: the same spec gives the same record (timing aside) in any process and in any order.
    """
    start = time.perf_counter()
    task = tasks.get(spec.task)
    method = methods.get(spec.method)
    why = method.available()
    if why is not None:
        raise InputError(f"method {method.name!r} cannot run: {why}")
    demos_key, demos = _demos(task, spec)
    policy = policy_for(method, demos, demos_key, spec.seed)
    record = play_trial(task, policy, spec.condition, demos)
    return {"method": spec.method, "set": spec.demo_set, "trial": spec.trial, "task": spec.task, "seed": spec.seed,
            **record, "wall_time_s": time.perf_counter() - start}


PLAYED_SUFFIX = ".played.npz"  # beside a states file: the plan that was played and the tool's path


def played_path(states_path: Any) -> Path:
    """The file :func:`record_trial_states` writes beside the states file ``states_path``."""
    p = Path(states_path)
    return p.with_name(p.name.removesuffix(".npz") + PLAYED_SUFFIX)


def record_trial_states(spec: TrialSpec, path: Any, on_sample: Any = None) -> dict[str, Any]:
    """Run the trial ``spec`` again, saving its MuJoCo state at every sample to the states file ``path``
    (:func:`lfd_sim.sim.states.save_states`), with every physics step's inputs where the trial plays a plan;
    return the record (the same as the harness's, timing aside). A trial that never reached the physics
    saves no file. ``on_sample``: a further hook (a video).

    Beside it (:func:`played_path`) goes what was played: the plan (``plan_time`` [s], ``plan_joints``
    [rad], ``plan_gripper`` [m]) where the method made one, and always the simulated tool point at every
    sample (``tcp_time`` [s], ``tcp_pos`` [m], world frame), so the path can be set against the
    demonstrations'."""
    from dataclasses import asdict

    task = tasks.get(spec.task)
    demos_key, demos = _demos(task, spec)
    policy = policy_for(methods.get(spec.method), demos, demos_key, spec.seed)
    recorder = StateRecorder(task.model())
    tcp: list[np.ndarray] = []
    tcp_time: list[float] = []
    plans: list[Any] = []

    def sample(data: Any) -> None:
        recorder(data)
        tcp.append(np.array(data.site(TCP_SITE).xpos))
        tcp_time.append(float(data.time))
        if on_sample is not None:
            on_sample(data)

    record = play_trial(task, policy, spec.condition, demos, on_sample=sample, on_step=recorder.step,
                        on_plan=plans.append)
    if tcp:
        arrays = {"tcp_time": np.asarray(tcp_time) - tcp_time[0], "tcp_pos": np.stack(tcp)}
        if plans:
            arrays.update(plan_time=np.asarray(plans[0].time), plan_joints=np.asarray(plans[0].joints),
                          plan_gripper=np.asarray(plans[0].gripper))
        with atomic_path(played_path(path)) as tmp:
            with open(tmp, "wb") as f:
                np.savez(f, **arrays)
    if len(recorder.states):
        inputs = recorder.inputs
        save_states(path, recorder.states, demos.rate_hz,
                    {"spec": asdict(spec), "record": record, "physics": physics_info(task.model())},
                    inputs=inputs, sample_step=None if inputs is None else recorder.sample_step)
    return record
