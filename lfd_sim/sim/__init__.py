"""The MuJoCo layer: models, kinematics, actuated playback.

MuJoCo loads its OpenGL back end (``MUJOCO_GL``) when it is imported, and a back end that is
unavailable or misspelt makes ``import mujoco`` itself fail. Physics needs no OpenGL, so this
package imports MuJoCo once with the requested back end and, if that fails, again with
rendering disabled; :mod:`lfd_sim.sim.render` then reports :data:`GL_IMPORT_ERROR` with advice.
"""

from __future__ import annotations

import os
import sys

from lfd_sim.core import gl as _gl

GL_IMPORT_ERROR: str | None = _gl.GL_PROBLEM
REQUESTED_GL: str = _gl.REQUESTED or os.environ.get("MUJOCO_GL", "")


def _import_mujoco() -> None:
    global GL_IMPORT_ERROR
    try:
        import mujoco  # noqa: F401
    except (RuntimeError, ImportError, AttributeError, OSError) as exc:
        GL_IMPORT_ERROR = f"{type(exc).__name__}: {exc}"
        for name in list(sys.modules):
            if name.split(".")[0] in ("mujoco", "OpenGL"):
                del sys.modules[name]
        os.environ["MUJOCO_GL"] = "disable"
        import mujoco  # noqa: F401  (physics only)


_import_mujoco()
