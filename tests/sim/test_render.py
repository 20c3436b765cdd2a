"""Headless rendering: a camera of the scene gives a non-blank image; a missing GL back end is a named error."""

import os
import subprocess
import sys

import mujoco
import numpy as np
import pytest

import lfd_sim  # noqa: F401
from lfd_sim.core.errors import InputError
from lfd_sim.sim.render import Camera, write_video
from lfd_sim.sim.model import load_model


@pytest.mark.render
def test_front_camera_renders_the_scene(tmp_path):
    model = load_model("cup_trash")
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    mujoco.mj_forward(model, data)
    with Camera(model, "front", 320, 240) as cam:
        img = cam.render(data)
        assert img.shape == (240, 320, 3) and img.dtype == np.uint8
        assert img.std() > 20  # not blank: table, robot, cup and bin differ in colour
        frames = [cam.render(data) for _ in range(3)]
    out = write_video(tmp_path / "clip.mp4", frames, fps=10)
    assert out.stat().st_size > 0
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temporary file left


def test_unknown_camera_lists_the_available_ones():
    model = load_model("cup_trash")
    with pytest.raises(lfd_sim.ModelError, match="front"):
        Camera(model, "nope")


def test_bad_video_suffix():
    with pytest.raises(InputError, match=".mp4 or .gif"):
        write_video("x.avi", [np.zeros((8, 8, 3), np.uint8)], 10)


def test_unavailable_backend_gives_render_error_with_advice():
    code = (
        "import lfd_sim\n"
        "from lfd_sim.sim.render import Camera\n"
        "from lfd_sim.sim.model import load_model\n"
        "try:\n"
        "    Camera(load_model('katana'), 'x' if False else 'front')\n"
        "except lfd_sim.ModelError:\n"
        "    pass\n"
        "m = load_model('cup_trash')\n"
        "try:\n"
        "    Camera(m, 'front')\n"
        "except lfd_sim.RenderError as e:\n"
        "    print('RenderError', e)\n"
    )
    env = dict(os.environ, MUJOCO_GL="osmesa", PYOPENGL_PLATFORM="osmesa")
    env.pop("DISPLAY", None)
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=60)
    # Either osmesa exists on this machine (then a camera works and nothing is printed) or the error names the fix.
    if "RenderError" in out.stdout:
        assert "MUJOCO_GL" in out.stdout and "--no-video" in out.stdout
    else:
        assert out.returncode == 0, out.stderr


def test_physics_only_loads_no_gl_and_says_so_when_a_picture_is_asked_for():
    code = (
        "import sys, lfd_sim\n"
        "lfd_sim.physics_only()\n"
        "from lfd_sim.sim.render import ensure_available\n"
        "print('gl loaded', any(m.split('.')[0] == 'OpenGL' for m in sys.modules))\n"
        "try:\n"
        "    ensure_available()\n"
        "except lfd_sim.RenderError as e:\n"
        "    print('RenderError', e)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert "gl loaded False" in out.stdout and "RenderError" in out.stdout and "switched off" in out.stdout
