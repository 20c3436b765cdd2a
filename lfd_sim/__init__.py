"""lfd_sim: learning from demonstration with Gaussian processes on a simulated Katana arm.

The numerics (:mod:`lfd_sim.learn`) never import MuJoCo; the names below are loaded
lazily so that ``import lfd_sim`` stays cheap and physics-free until asked.
"""

from __future__ import annotations

import importlib
import os
from typing import Any

# The matrices here are small (T = 100); OpenBLAS's threads make their factorisations 10-100x
# slower on a two-core machine. One thread unless the user says otherwise (read when numpy loads).
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

# MuJoCo picks its OpenGL back end when it is first imported: without a display, use EGL
# (headless, Mesa's llvmpipe on a CPU); a back end that cannot load disables rendering only.
# A user's own MUJOCO_GL always wins when it works.
from lfd_sim import _gl  # noqa: E402
from lfd_sim._gl import physics_only  # noqa: E402,F401  (public: a run without pictures loads no GL)

_gl.configure()

from lfd_sim.errors import (
    DemonstrationFileError,
    InputError,
    KinematicsError,
    LfdSimError,
    ModelError,
    NumericalError,
    PolicyFileError,
    RenderError,
    SimulationDiverged,
)

__version__ = "0.1.0"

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
    "Demonstration": "lfd_sim.teach.demofile",
    "DemonstrationSet": "lfd_sim.teach.demofile",
    "save_demonstrations": "lfd_sim.teach.demofile",
    "load_demonstrations": "lfd_sim.teach.demofile",
}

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
    "physics_only",
    *_LAZY,
]


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'lfd_sim' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
