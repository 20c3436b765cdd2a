import os
import sys

# Before numpy loads: one BLAS thread (small factorisations are 10-100x slower with OpenBLAS's
# threads on two cores), as lfd_sim itself does.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

# Headless rendering: choose EGL before anything imports mujoco (lfd_sim does the same).
if sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
    os.environ.setdefault("MUJOCO_GL", "egl")

# Property tests draw the same examples on every run (no flaky CI, no example database to carry),
# as everything else here is seeded.
from hypothesis import settings  # noqa: E402

settings.register_profile("lfd_sim", derandomize=True, database=None)
settings.load_profile("lfd_sim")
