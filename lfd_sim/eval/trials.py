"""The methods of the evaluation harness and the one function that runs a trial, anywhere.

:func:`run_trial_spec` takes a picklable :class:`TrialSpec` and returns a JSON-ready record. It
runs in the calling process, in a :class:`concurrent.futures.ProcessPoolExecutor` worker or on a
Dask worker alike; each process loads the model, the demonstrations file and each method's policy
once and keeps them in module-level caches (an ``MjModel`` is costly to pickle, a path is not).
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np

from lfd_sim.core.errors import InputError

TASKS = ("grasp-empty", "figure-eight")
FIGURE_EIGHT_HAUSDORFF = 0.02  # [m] success: the drawn eight within 2 cm of the ideal curve ...
# ... and an RMS error below the best demonstration's (the policy is better than its teachers)


@dataclass(frozen=True)
class Method:
    """A way to solve a task. kind: "policy" (learn + Algorithm 3.2), "gmr", "nearest-demo" or "replay".

    learn: keyword arguments of :func:`lfd_sim.methods.gp_policy.learn` as (name, value) pairs; mode: the
    Algorithm 3.2 variant; optional: the extra package the method needs (None: always available).
    """

    name: str
    kind: str
    description: str
    learn: tuple[tuple[str, Any], ...] = ()
    mode: str = "joint+task"
    optional: str | None = None


GRASP_METHODS: dict[str, Method] = {m.name: m for m in (
    Method("full", "policy", "heteroscedastic GPs, DTW, joint+task fusion (the thesis)"),
    Method("joint-only", "policy", "the joint-space GP means alone", mode="joint"),
    Method("task-only", "policy", "the object-relative constraints alone", mode="task"),
    Method("homoscedastic", "policy", "standard GPs with one noise level", learn=(("heteroscedastic", False),)),
    Method("no-dtw", "policy", "no time alignment", learn=(("use_dtw", False),)),
    Method("nearest-demo", "nearest-demo", "replay of the demonstration with the closest placement"),
    Method("gmr", "gmr", "time-based GMR per frame, fused like Algorithm 3.2 (Calinon)", optional="gmr"),
    Method("replay-ceiling", "replay", "each demonstration replayed at its own placement"),
)}
FIGURE_EIGHT_METHODS: dict[str, Method] = {m.name: m for m in (
    Method("full", "policy", "heteroscedastic GPs, DTW, joint space (the thesis)", mode="joint"),
    Method("homoscedastic", "policy", "standard GPs with one noise level", learn=(("heteroscedastic", False),),
           mode="joint"),
    Method("no-dtw", "policy", "no time alignment", learn=(("use_dtw", False),), mode="joint"),
)}


def methods_for(task: str) -> dict[str, Method]:
    if task not in TASKS:
        raise InputError(f"task {task!r}: expected one of {TASKS}")
    return GRASP_METHODS if task == "grasp-empty" else FIGURE_EIGHT_METHODS


def get_method(task: str, name: str) -> Method:
    methods = methods_for(task)
    if name not in methods:
        raise InputError(f"method {name!r} for task {task!r}: expected one of {list(methods)}")
    return methods[name]


def method_available(method: Method) -> str | None:
    """None if the method can run here, else why not (the missing optional package, how to install it)."""
    if method.optional is None:
        return None
    try:
        __import__(method.optional)
    except ImportError:
        return f"the optional package {method.optional!r} is not installed (pip install 'lfd_sim[{method.optional}]')"
    return None


@dataclass(frozen=True)
class TrialSpec:
    """Everything one trial needs, picklable and small.

    task, method: names; trial: index within the method; seed: the master seed (the policy's too);
    demos_path: the demonstrations file (grasp-empty); cup_xy, trash_xy: the placement [m]
    (grasp-empty; a replay-ceiling trial uses demonstration ``trial``'s own); demo_seed, n_demos: the
    demonstrations recorded for this trial (figure-eight: each trial is a new set of demonstrations).
    """

    task: str
    method: str
    trial: int
    seed: int
    demos_path: str | None = None
    cup_xy: tuple[float, float] | None = None
    trash_xy: tuple[float, float] | None = None
    demo_seed: int | None = None
    n_demos: int | None = None

    @property
    def key(self) -> tuple[str, int]:
        return (self.method, self.trial)


# per-process caches (a worker keeps them across the trials it is given)
_MODELS: dict[str, Any] = {}
_DEMOS: dict[str, Any] = {}
_POLICIES: dict[tuple, Any] = {}
_CACHE_LIMIT = 16  # policies and demonstration sets kept per process (figure-eight makes one per trial)


def _model(name: str) -> Any:
    if name not in _MODELS:
        from lfd_sim.sim.model import load_model

        _MODELS[name] = load_model(name)
    return _MODELS[name]


def _remember(cache: dict, key: Any, value: Any) -> Any:
    if len(cache) >= _CACHE_LIMIT:
        cache.pop(next(iter(cache)))
    cache[key] = value
    return value


def _demos(spec: TrialSpec) -> Any:
    if spec.task == "figure-eight":
        key = f"figure-eight:{spec.demo_seed}:{spec.n_demos}"
        if key not in _DEMOS:
            from lfd_sim.teach.figure_eight import demonstrations

            _remember(_DEMOS, key, demonstrations(int(spec.n_demos or 4), seed=int(spec.demo_seed or 0)))
        return _DEMOS[key]
    if spec.demos_path not in _DEMOS:
        from lfd_sim.data.demofile import load_demonstrations

        _remember(_DEMOS, spec.demos_path, load_demonstrations(spec.demos_path))
    return _DEMOS[spec.demos_path]


def policy_for(method: Method, demos: Any, demos_key: str, seed: int) -> Any:
    """The method's policy for ``demos``, learned once per process (cached by demos, method and seed)."""
    key = (demos_key, method.name, seed)
    if key not in _POLICIES:
        with warnings.catch_warnings():  # "only 2 demonstrations": the harness says it once, not per worker
            warnings.simplefilter("ignore", UserWarning)
            if method.kind == "gmr":
                from lfd_sim.methods.baselines import learn_gmr

                policy = learn_gmr(demos, seed=seed)
            else:
                from lfd_sim.methods.gp_policy import learn

                policy = learn(demos, seed=seed, workers=1, **dict(method.learn))  # trials run in parallel already
        _remember(_POLICIES, key, policy)
    return _POLICIES[key]


def run_trial_spec(spec: TrialSpec) -> dict[str, Any]:
    """Run one trial; return its record (JSON-ready; ``wall_time_s`` is the only timing field).

    Deterministic: the same spec gives the same record (timing aside) in any process and in any order.
    """


    start = time.perf_counter()
    method = get_method(spec.task, spec.method)
    why = method_available(method)
    if why is not None:
        raise InputError(f"method {method.name!r} cannot run: {why}")
    record = _figure_eight(spec, method) if spec.task == "figure-eight" else _grasp(spec, method)
    return {"method": spec.method, "trial": spec.trial, "task": spec.task, "seed": spec.seed, **record,
            "wall_time_s": time.perf_counter() - start}


def _grasp(spec: TrialSpec, method: Method) -> dict[str, Any]:
    from lfd_sim.tasks.grasp_empty import Placement

    model = _model("cup_trash")
    demos = _demos(spec)
    extra: dict[str, Any] = {}
    if method.kind == "replay":
        from lfd_sim.methods.baselines import replay_trial

        score = replay_trial(model, demos, spec.trial)
    else:
        placement = Placement(np.array(spec.cup_xy, dtype=float), np.array(spec.trash_xy, dtype=float))
        if method.kind == "nearest-demo":
            from lfd_sim.methods.baselines import nearest_demo_trial

            score, index = nearest_demo_trial(model, demos, placement)
            extra["replayed_demo"] = index
        else:
            from lfd_sim.eval.pipeline import grasp_trial

            policy = policy_for(method, demos, str(spec.demos_path), spec.seed)
            score = grasp_trial(policy, model, placement, mode=method.mode).score
    return {"success": bool(score.success), "failure": score.failure, "detail": score.detail,
            "balls_in_trash": int(score.balls_in_trash), "balls_total": int(score.balls_total),
            "lifted": bool(score.lifted), "max_lift_m": float(score.max_lift_m),
            "max_tilt_before_pour_deg": float(score.max_tilt_before_pour_deg),
            "cup_xy": list(score.cup_xy), "trash_xy": list(score.trash_xy), **extra}


def _figure_eight(spec: TrialSpec, method: Method) -> dict[str, Any]:
    from lfd_sim.eval.pipeline import figure_eight_trial
    from lfd_sim.tasks.figure_eight import FigureEight, score_path

    task = FigureEight()
    demos = _demos(spec)
    policy = policy_for(method, demos, f"figure-eight:{spec.demo_seed}", spec.seed)
    result = figure_eight_trial(policy, _model("figure_eight"), task)
    best = min(score_path(d.tcp_pos, task).rms_error_m for d in demos.demos)
    s = result.score
    failure = None
    if result.log.diverged:
        failure = "diverged"
    elif s.hausdorff_m >= FIGURE_EIGHT_HAUSDORFF:
        failure = "hausdorff >= 2 cm"
    elif s.rms_error_m >= best:
        failure = "rms above best demo"
    return {"success": failure is None, "failure": failure, "detail": result.log.diverged,
            "rms_error_m": float(s.rms_error_m), "hausdorff_m": float(s.hausdorff_m),
            "max_error_m": float(s.max_error_m), "best_demo_rms_m": float(best), "demo_seed": spec.demo_seed}
