"""Render the grasp-and-empty scene at its home keyframe to a PNG (a smoke test of headless rendering)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from lfd_sim.core.runtime import configure_command_line

configure_command_line()  # first, before NumPy and MuJoCo load: one BLAS thread, EGL without a display
from lfd_sim.core.errors import LfdSimError  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--camera", default="front", help="camera name (default: front)")
    parser.add_argument("--out", type=Path, default=ROOT / "results" / "scene.png", help="PNG to write")
    parser.add_argument("--width", type=int, default=640)
    parser.add_argument("--height", type=int, default=480)
    args = parser.parse_args(argv)
    try:
        import mujoco

        from lfd_sim.sim.render import Camera, save_png
        from lfd_sim.sim.model import load_model

        model = load_model("cup_trash")
        data = mujoco.MjData(model)
        mujoco.mj_resetDataKeyframe(model, data, 0)
        mujoco.mj_forward(model, data)
        with Camera(model, args.camera, args.width, args.height) as cam:
            path = save_png(args.out, cam.render(data))
    except LfdSimError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
