"""Choose and vet MuJoCo's OpenGL back end before MuJoCo is imported.

``import mujoco`` itself fails when ``MUJOCO_GL`` names a back end whose library is missing (or is
misspelt). Physics needs no OpenGL, so the back end is checked here first, cheaply, with ctypes;
an unusable one is recorded in :data:`GL_PROBLEM` and rendering is disabled for this process,
so that physics works and :class:`lfd_sim.sim.render.Camera` raises a RenderError that says what to do.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import sys

VALID = ("egl", "osmesa", "glfw", "cgl")
LIBRARIES = {"egl": ("EGL",), "osmesa": ("OSMesa",), "glfw": ("glfw", "GL")}

GL_PROBLEM: str | None = None
REQUESTED: str = ""


def _loads(name: str) -> bool:
    try:  # the usual soname first: find_library runs ldconfig in a subprocess (~10 ms)
        ctypes.CDLL(f"lib{name}.so.1")
        return True
    except OSError:
        pass
    path = ctypes.util.find_library(name)
    if path is None:
        return False
    try:
        ctypes.CDLL(path)
    except OSError:
        return False
    return True


def configure() -> None:
    """Default to EGL without a display; disable rendering if the requested back end cannot load."""
    global GL_PROBLEM, REQUESTED
    if "mujoco" in sys.modules:
        return  # too late to choose; lfd_sim.sim falls back if the import failed
    if sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
        os.environ.setdefault("MUJOCO_GL", "egl")
    REQUESTED = os.environ.get("MUJOCO_GL", "").strip().lower()
    if not REQUESTED or REQUESTED in ("disable", "disabled", "off", "false", "0"):
        return
    if REQUESTED not in VALID:
        GL_PROBLEM = f"MUJOCO_GL={REQUESTED!r} is not one of {VALID}"
    elif REQUESTED == "glfw" and sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
        GL_PROBLEM = "MUJOCO_GL=glfw needs a display (DISPLAY is not set)"
    elif REQUESTED in LIBRARIES and sys.platform.startswith("linux"):
        missing = [lib for lib in LIBRARIES[REQUESTED] if not _loads(lib)]
        if missing:
            GL_PROBLEM = f"MUJOCO_GL={REQUESTED} but the library {', '.join('lib' + m for m in missing)} cannot be loaded"
    if GL_PROBLEM is not None:
        os.environ["MUJOCO_GL"] = "disable"


def physics_only() -> None:
    """Let MuJoCo load no OpenGL back end, for a run that renders nothing (``--no-video``).

    Call before MuJoCo is imported (later it does nothing): EGL and PyOpenGL stay unloaded, about
    50 ms less at start-up, and rendering in this process then reports why it is unavailable.
    """
    global GL_PROBLEM
    if "mujoco" in sys.modules:
        return
    os.environ["MUJOCO_GL"] = "disable"
    GL_PROBLEM = "rendering was switched off for this run (physics only, e.g. --no-video)"
