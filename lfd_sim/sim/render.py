"""Headless rendering of named cameras and video writing.

Import this module only when pictures are wanted: physics never needs an OpenGL context.
``lfd_sim`` sets ``MUJOCO_GL=egl`` when no display is present, before MuJoCo is imported.
"""

from __future__ import annotations

from pathlib import Path

from lfd_sim import sim  # first: imports MuJoCo safely whatever MUJOCO_GL says

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from lfd_sim.core.atomic import atomic_path  # noqa: E402
from lfd_sim.core.errors import InputError, RenderError
from lfd_sim.sim.model import camera_id

INSTALL_HINT = (
    "headless rendering needs an OpenGL context: on a machine without a display set MUJOCO_GL=egl "
    "and install Mesa's EGL (apt-get install libegl1 libgl1 libgles2 libegl-mesa0) or, on an NVIDIA GPU, "
    "the NVIDIA driver's EGL; MUJOCO_GL=osmesa needs libosmesa6. Pass --no-video to run without rendering"
)


def ensure_available() -> None:
    """Raise RenderError now (before long work) if this process cannot render."""
    if sim.GL_IMPORT_ERROR is not None:
        raise RenderError(f"MuJoCo could not load the OpenGL back end MUJOCO_GL={sim.REQUESTED_GL or '(unset)'} "
                          f"({sim.GL_IMPORT_ERROR}); {INSTALL_HINT}")


class Camera:
    """Renders one named camera of a model to RGB arrays (height, width, 3) uint8."""

    def __init__(self, model: mujoco.MjModel, camera: str = "front", width: int = 320, height: int = 240) -> None:
        if width <= 0 or height <= 0:
            raise InputError(f"image size: expected positive width and height, got {width}x{height}")
        if width > model.vis.global_.offwidth or height > model.vis.global_.offheight:
            raise InputError(
                f"image size {width}x{height} exceeds the model's offscreen buffer "
                f"{model.vis.global_.offwidth}x{model.vis.global_.offheight} (<visual><global offwidth/offheight>)")
        self.camera = camera_id(model, camera)
        backend = sim.REQUESTED_GL or "(unset)"
        ensure_available()
        try:
            self._renderer = mujoco.Renderer(model, height=height, width=width, max_geom=4000)
        except Exception as exc:  # the GL back ends raise assorted RuntimeError/ImportError/OSError types
            raise RenderError(f"cannot create an OpenGL context with MUJOCO_GL={backend}: {exc}; {INSTALL_HINT}") from exc

    def render(self, data: mujoco.MjData, polylines: list[tuple[np.ndarray, tuple[float, ...], float]] = ()) -> np.ndarray:
        """RGB image (height, width, 3) of ``data``; ``polylines`` are (points (n, 3) [m], rgba, width [px])
        drawn as connected line segments (the ideal curve, an executed trail), visual only."""
        self._renderer.update_scene(data, camera=self.camera)
        scene = self._renderer.scene
        for points, rgba, width in polylines:
            points = np.asarray(points, dtype=float)
            for a, b in zip(points[:-1], points[1:]):
                if scene.ngeom >= scene.maxgeom:
                    break
                geom = scene.geoms[scene.ngeom]
                mujoco.mjv_initGeom(geom, mujoco.mjtGeom.mjGEOM_LINE, np.zeros(3), np.zeros(3), np.eye(3).ravel(),
                                    np.asarray(rgba, dtype=np.float32))
                mujoco.mjv_connector(geom, mujoco.mjtGeom.mjGEOM_LINE, width, a, b)
                scene.ngeom += 1
        return self._renderer.render()

    def close(self) -> None:
        self._renderer.close()

    def __enter__(self) -> "Camera":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def write_video(path: str | Path, frames: list[np.ndarray], fps: float) -> Path:
    """Write frames (each (H, W, 3) uint8) to an MP4 (H.264) or GIF by the suffix, atomically."""
    path = Path(path)
    if path.suffix not in (".mp4", ".gif"):
        raise InputError(f"{path}: video suffix must be .mp4 or .gif")
    if not frames:
        raise InputError(f"{path}: no frames to write")
    import imageio.v2 as imageio  # imported here: only video writing needs it

    with atomic_path(path) as tmp:
        if path.suffix == ".mp4":
            with imageio.get_writer(tmp, fps=fps, codec="libx264", quality=7, macro_block_size=8,
                                    ffmpeg_log_level="error", format="FFMPEG") as writer:
                for frame in frames:
                    writer.append_data(frame)
        else:
            imageio.mimsave(tmp, frames, format="GIF", duration=1.0 / fps, loop=0)
    return path


def save_png(path: str | Path, image: np.ndarray) -> Path:
    """Write one RGB image atomically."""
    import imageio.v2 as imageio

    with atomic_path(path) as tmp:
        imageio.imwrite(tmp, image, format="PNG")
    return Path(path)


def intrinsics(model: mujoco.MjModel, camera: str, height: int, width: int) -> np.ndarray:
    """The (3, 3) pinhole matrix of ``camera`` rendered at ``height`` x ``width``: focal length
    f = (height / 2) / tan(fovy / 2) pixels on both axes (square pixels, as MuJoCo renders), the
    principal point at the image's centre."""
    fovy = np.deg2rad(model.cam_fovy[camera_id(model, camera)])
    f = 0.5 * height / np.tan(0.5 * fovy)
    return np.array([[f, 0.0, 0.5 * width], [0.0, f, 0.5 * height], [0.0, 0.0, 1.0]])
