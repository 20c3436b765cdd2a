"""The choices a command of lfd_sim makes for its own process (the library makes none on import).

:func:`configure_command_line` is called first thing by every entry point (the ``experiments/``
scripts, ``python -m lfd_sim.teach``, the ``lfd-sim`` console script):

- one BLAS thread: the matrices here are small (T = 100), and OpenBLAS's threads make their
  factorisations 10-100 times slower on two cores. ``OPENBLAS_NUM_THREADS=1`` is set (unless the user
  set it) for this process and the workers it spawns, and where NumPy is already loaded the running
  BLAS is limited with threadpoolctl, the well-kept way to do it at run time;
- MuJoCo's OpenGL back end: EGL when there is no display, vetted before MuJoCo loads
  (:func:`lfd_sim.core.gl.configure`); a user's own ``MUJOCO_GL`` wins when it works.
"""

from __future__ import annotations

import os
import sys

from lfd_sim.core import gl

BLAS_THREADS = 1


def limit_blas_threads(n: int = BLAS_THREADS) -> None:
    """Limit the BLAS libraries NumPy and SciPy have loaded in this process to ``n`` threads."""
    from threadpoolctl import threadpool_limits

    threadpool_limits(limits=n, user_api="blas")


def configure_command_line() -> None:
    """One BLAS thread and a usable OpenGL back end for this command and its workers (see the module)."""
    os.environ.setdefault("OPENBLAS_NUM_THREADS", str(BLAS_THREADS))  # read when NumPy loads, here and in workers
    if "numpy" in sys.modules:
        limit_blas_threads(int(os.environ["OPENBLAS_NUM_THREADS"]))
    gl.configure()
