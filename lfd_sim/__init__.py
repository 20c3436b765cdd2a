"""lfd_sim: learning from demonstration with Gaussian processes on a simulated Katana arm.

The numerics (:mod:`lfd_sim.learn`) never import MuJoCo; the names below are loaded
lazily so that ``import lfd_sim`` stays cheap and physics-free until asked. Importing lfd_sim
changes nothing of the host process (no environment variable, no BLAS setting, no OpenGL choice):
the command lines make those choices (:func:`lfd_sim.core.runtime.configure_command_line`).
"""

from __future__ import annotations

import importlib
from typing import Any

from lfd_sim.core.versions import VERSION
from lfd_sim.core.gl import physics_only  # noqa: F401  (public: a run without pictures loads no GL)
from lfd_sim.core.errors import (
    ControllerError,
    DemonstrationFileError,
    InputError,
    KinematicsError,
    LfdSimError,
    ModelError,
    NumericalError,
    OptionalDependencyError,
    PlanError,
    PolicyFileError,
    RenderError,
    SimulationDiverged,
)

__version__ = VERSION

# public name -> module that defines it
_LAZY = {
    "SquaredExponential": "lfd_sim.learn.kernels",
    "Matern32": "lfd_sim.learn.kernels",
    "Matern52": "lfd_sim.learn.kernels",
    "GaussianProcess": "lfd_sim.learn.gp",
    "HeteroscedasticGP": "lfd_sim.learn.hgp",
    "fit_independent": "lfd_sim.learn.multi",
    "gaussian_product": "lfd_sim.learn.gaussian",
    "sample_mvn": "lfd_sim.learn.gaussian",
    "dtw": "lfd_sim.learn.dtw",
    "DTWResult": "lfd_sim.learn.dtw",
    "align": "lfd_sim.learn.align",
    "resample": "lfd_sim.learn.resample",
    "Demonstration": "lfd_sim.data.demofile",
    "DemonstrationSet": "lfd_sim.data.demofile",
    "save_demonstrations": "lfd_sim.data.demofile",
    "load_demonstrations": "lfd_sim.data.demofile",
    "Plan": "lfd_sim.sim.plan",
    "Task": "lfd_sim.tasks.base",
    "Method": "lfd_sim.methods",
}
_SUBPACKAGES = ("tasks", "methods")  # lfd_sim.tasks.get(name), lfd_sim.methods.get(name)

__all__ = [
    "LfdSimError",
    "InputError",
    "NumericalError",
    "DemonstrationFileError",
    "ModelError",
    "KinematicsError",
    "SimulationDiverged",
    "RenderError",
    "PolicyFileError",
    "PlanError",
    "ControllerError",
    "OptionalDependencyError",
    "physics_only",
    *_LAZY,
    *_SUBPACKAGES,
]


def __getattr__(name: str) -> Any:
    if name in _SUBPACKAGES:
        return importlib.import_module(f"lfd_sim.{name}")
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'lfd_sim' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
