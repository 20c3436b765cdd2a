import os
import sys

# Headless rendering: choose EGL before anything imports mujoco (lfd_sim does the same).
if sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
    os.environ.setdefault("MUJOCO_GL", "egl")
