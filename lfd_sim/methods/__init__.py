"""Methods as plug-ins: one contract for the built-in methods and for anyone else's.

The contract (docs/how-to/plug-in.md, "Bring your own method")::

    def learn(demos: lfd_sim.DemonstrationSet) -> policy          # may also take seed: int
    policy(objects: dict[str, np.ndarray]) -> lfd_sim.Plan       # objects: name -> (3,) [m]

or, closed loop, a controller (:func:`is_controller`; docs/how-to/plug-in.md, "A controller instead of
a plan"; :mod:`lfd_sim.envs.controller`) where a plan or a policy would be: the policy returns one made
for the placement it is told, or ``learn`` returns one for every placement::

    policy(objects) -> controller                # or: learn(demos) -> controller
    controller.reset(observation); controller.act(observation) -> action (6,)   # every 0.01 s
    # action: 5 joint targets [rad], the finger servo's target [m] (lfd_sim.toolkit.gripper_action)

A method is found by name (:func:`get`): a built-in (:data:`BUILTIN`), an entry point of the group
``lfd_sim.methods`` in an installed package (its value a learn function or a :class:`Method`), or an
import path ``"package.module:function"``. The built-in methods are registered here through the same
contract, by import path, so that listing them imports nothing heavy; there is no private path.
"""

from __future__ import annotations

import importlib
import inspect
import os
import sys
from dataclasses import dataclass, replace
from typing import Any, Callable

from lfd_sim.core.errors import InputError

ENTRY_POINT_GROUP = "lfd_sim.methods"
CONDITIONS = ("new", "demonstrated")


def is_controller(obj: Any) -> bool:
    """True if ``obj`` is a controller, what a learn function may return instead of a policy and a policy
    instead of a plan: it has callable ``reset(observation)`` and ``act(observation) -> action`` (checked
    before a policy is called, and on what it returns)."""
    return callable(getattr(obj, "reset", None)) and callable(getattr(obj, "act", None))


@dataclass(frozen=True)
class Method:
    """A way to solve tasks from demonstrations.

    name: what the harness and the records call it; learn: the learn function or its import path
    ``"module:function"``; description: one line for the tables; optional: the extra package it needs
    (None: always available); conditions: "new" (trials at new placements or conditions) or
    "demonstrated" (one trial per demonstration, under the demonstration's own condition: a ceiling).
    """

    name: str
    learn: str | Callable[..., Any]
    description: str = ""
    optional: str | None = None
    conditions: str = "new"

    def __post_init__(self) -> None:
        if self.conditions not in CONDITIONS:
            raise InputError(f"method {self.name!r}: conditions {self.conditions!r}; expected one of {CONDITIONS}")

    def available(self) -> str | None:
        """None if the method can run here, else why not (the missing optional package and how to install it)."""
        if self.optional is None:
            return None
        try:
            importlib.import_module(self.optional)
        except ImportError:
            return f"the optional package {self.optional!r} is not installed (pip install 'lfd_sim[{self.optional}]')"
        return None

    def learn_function(self) -> Callable[..., Any]:
        return _resolve(self.learn, self.name) if isinstance(self.learn, str) else self.learn

    def fit(self, demos: Any, seed: int = 0) -> Callable[[dict], Any]:
        """Learn from ``demos``: the policy (which returns a plan, or a controller, for the objects it is
        told), or a controller (an object with ``reset`` and ``act``, :mod:`lfd_sim.envs.controller`).
        ``seed`` is passed when the learn function takes one."""
        fn = self.learn_function()
        try:
            params = inspect.signature(fn).parameters
        except (TypeError, ValueError):
            params = {}
        takes_seed = "seed" in params or any(p.kind is p.VAR_KEYWORD for p in params.values())
        policy = fn(demos, seed=seed) if takes_seed else fn(demos)
        if not (callable(policy) or is_controller(policy)):
            raise InputError(f"method {self.name!r}: learn returned a {type(policy).__name__}; expected a policy, "
                             "a callable objects -> lfd_sim.Plan (or -> controller), or a controller with "
                             "reset(observation) and act(observation) -> action")
        return policy


_THESIS = "lfd_sim.methods.thesis"
_BASELINES = "lfd_sim.methods.baselines"
_BC = "lfd_sim.methods.bc"
BUILTIN: dict[str, Method] = {m.name: m for m in (
    Method("full", f"{_THESIS}:learn_full", "heteroscedastic GPs, DTW, joint+task fusion (the thesis)"),
    Method("joint-only", f"{_THESIS}:learn_joint_only", "the joint-space GP means alone"),
    Method("task-only", f"{_THESIS}:learn_task_only", "the object-relative constraints alone"),
    Method("homoscedastic", f"{_THESIS}:learn_homoscedastic", "standard GPs with one noise level"),
    Method("no-dtw", f"{_THESIS}:learn_no_dtw", "no time alignment"),
    Method("nearest-demo", f"{_BASELINES}:learn_nearest_demo", "replay of the demonstration with the closest placement"),
    Method("gmr", f"{_BASELINES}:learn_gmr_policy", "time-based GMR per frame, fused like Algorithm 3.2 (Calinon)",
           optional="gmr"),
    Method("bc", f"{_BC}:learn_bc", "robomimic's BC, an MLP on the low-dim observation (closed loop)",
           optional="robomimic"),
    Method("bc-rnn", f"{_BC}:learn_bc_rnn", "robomimic's BC-RNN, an LSTM on the low-dim observation (closed loop)",
           optional="robomimic"),
    Method("replay-ceiling", f"{_BASELINES}:learn_nearest_demo", "each demonstration replayed at its own placement",
           conditions="demonstrated"),
    Method("act", "lfd_sim.methods.lerobot_policies:learn_act",
           "LeRobot's ACT, action chunks with temporal ensembling on the state (closed loop)", optional="lerobot"),
    Method("act-vision", "lfd_sim.methods.lerobot_policies:learn_act_vision",
           "LeRobot's ACT on the agentview camera's pictures and the state (closed loop)", optional="lerobot"),
    Method("diffusion", "lfd_sim.methods.lerobot_policies:learn_diffusion",
           "LeRobot's Diffusion Policy, DDIM action chunks on the state (closed loop)", optional="lerobot"),
)}


METHOD_PATH_ENV = "LFD_SIM_METHOD_PATH"
"""Folders (``os.pathsep``-separated) where an import path ``module:function`` is looked for, besides
the current folder and the installed packages; the CLIs' ``--method-path DIR`` sets it, so that the
harness's worker processes, which inherit the environment, find the module too."""


def method_folders() -> list[str]:
    """Where a method's module is looked for beyond ``sys.path``: the current folder, then
    :data:`METHOD_PATH_ENV`'s folders."""
    extra = [d for d in os.environ.get(METHOD_PATH_ENV, "").split(os.pathsep) if d]
    return [os.getcwd(), *(os.path.abspath(d) for d in extra)]


def add_method_path(folders: list[str]) -> None:
    """Look for methods' modules in ``folders`` too, in this process and in the processes it starts.
    A folder that does not exist is an :class:`InputError` naming it."""
    for d in folders:
        if not os.path.isdir(d):
            raise InputError(f"--method-path {d!r}: not a folder; expected the folder that holds your method's module")
    old = [d for d in os.environ.get(METHOD_PATH_ENV, "").split(os.pathsep) if d]
    os.environ[METHOD_PATH_ENV] = os.pathsep.join([*old, *(os.path.abspath(d) for d in folders)])


def _resolve(path: str, name: str) -> Callable[..., Any]:
    module_name, _, attr = path.partition(":")
    if not module_name or not attr:
        raise InputError(f"method {name!r}: {path!r} is not an import path; expected 'package.module:function'")
    folders = method_folders()
    for d in folders:  # a user's own module beside where they run the command, or in --method-path
        if d not in sys.path:
            sys.path.append(d)
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        top = module_name.split(".")[0]
        hint = (f"; lfd_sim looked in the installed packages and in {', '.join(folders)}: run from the folder that "
                f"holds {top}/ or {top}.py, or pass --method-path DIR (or set {METHOD_PATH_ENV})"
                if getattr(exc, "name", None) == top else "")
        raise InputError(f"method {name!r}: cannot import module {module_name!r} ({exc}){hint}") from exc
    obj = module
    for part in attr.split("."):
        if not hasattr(obj, part):
            raise InputError(f"method {name!r}: module {module_name!r} has no attribute {attr!r}")
        obj = getattr(obj, part)
    if not callable(obj):
        raise InputError(f"method {name!r}: {path!r} is a {type(obj).__name__}; expected a learn function")
    return obj


def _entry_points() -> dict[str, Any]:
    from importlib.metadata import entry_points

    return {ep.name: ep for ep in entry_points(group=ENTRY_POINT_GROUP)}


def names() -> tuple[str, ...]:
    """The built-in methods, then those installed packages register under ``lfd_sim.methods``."""
    return tuple(BUILTIN) + tuple(sorted(set(_entry_points()) - set(BUILTIN)))


def get(name: str) -> Method:
    """The method called ``name``: built-in, an entry point, or an import path ``module:function``.

    ``<method>@demonstrated`` is that method played at its demonstrations' own placements, one trial
    per demonstration (``conditions="demonstrated"``, as ``replay-ceiling``; a plan starts where it
    starts, a controller at the task's start posture): a learner's positive control, where a low rate
    at new placements would otherwise not tell a method's limit from a fault in its plumbing."""
    if isinstance(name, Method):
        return name
    base, at, where = name.rpartition("@")
    if at:
        if where != "demonstrated" or not base:
            raise InputError(f"method {name!r}: expected '<method>@demonstrated' (the method at its demonstrations' "
                             f"own placements), not {'@' + where!r}")
        method = get(base)
        return replace(method, name=name, conditions="demonstrated",
                       description=f"{method.description} (at its demonstrations' own placements)")
    if name in BUILTIN:
        return BUILTIN[name]
    eps = _entry_points()
    if name in eps:
        obj = eps[name].load()
        return obj if isinstance(obj, Method) else Method(name, obj, f"entry point {eps[name].value}")
    if ":" in name:
        _resolve(name, name)  # fail now, with the reason, not in a worker
        return Method(name, name, f"external method {name}")
    raise InputError(f"method {name!r}: expected one of {list(names())} or an import path 'package.module:function'")
