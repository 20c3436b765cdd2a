"""What the cameras see: each task's agent view and wrist view at two moments of one demonstration.

    MUJOCO_GL=egl python experiments/camera_views.py [--size 128] [--fractions 0 0.35] [--out docs/figures/cameras.png]

For every registered task, one teacher demonstration (seed 0) is played back in its scene and both
image cameras (``agentview``, ``wrist``) are rendered at ``--size`` x ``--size`` at each fraction of the
demonstration's duration: the images :func:`lfd_sim.envs.load` gives with ``cameras=("agentview", "wrist")``.
Writes one PNG, a row per task.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from lfd_sim.core.runtime import configure_command_line

configure_command_line()  # first, before NumPy and MuJoCo load: one BLAS thread, EGL without a display
from lfd_sim.core.errors import LfdSimError  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
CAMERAS = ("agentview", "wrist")


def main(argv: list[str] | None = None) -> int:
    from lfd_sim import tasks

    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--size", type=int, default=128, help="image width and height [px] (default 128)")
    parser.add_argument("--fractions", type=float, nargs="+", default=[0.0, 0.35],
                        help="moments as fractions of the demonstration's duration (default 0 0.35)")
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "figures" / "cameras.png", help="PNG to write")
    args = parser.parse_args(argv)
    if not all(0.0 <= f <= 1.0 for f in args.fractions):
        print(f"error: --fractions {args.fractions}: expected values in [0, 1]", file=sys.stderr)
        return 1
    try:
        from lfd_sim import Plan
        from lfd_sim.sim.render import Camera
        from lfd_sim.viz.plots import save, subplots

        names = list(tasks.names())
        cols = [(c, f) for c in CAMERAS for f in args.fractions]
        fig, axes = subplots(len(names), len(cols), figsize=(1.6 * len(cols) + 0.6, 1.6 * len(names)), squeeze=False)
        for row, name in enumerate(names):
            task = tasks.get(name)
            demos = task.demonstrations(1, seed=0, workers=1)
            d = demos.demos[0]
            times = [d.time[0] + f * (d.time[-1] - d.time[0]) for f in args.fractions]
            condition = task.demonstrated_conditions(demos)[0] if task.objects else task.nominal_condition()
            model = task.play_model(condition)
            shots: dict[tuple[str, float], object] = {}
            cams = {c: Camera(model, c, args.size, args.size) for c in CAMERAS}

            def grab(data) -> None:
                for c, f in cols:
                    t = times[args.fractions.index(f)]
                    if (c, f) not in shots and data.time >= t - 1e-9:
                        shots[(c, f)] = cams[c].render(data)

            task.play(Plan(d.time, d.joints, d.gripper), condition, demos, on_sample=grab)
            for cam in cams.values():
                cam.close()
            for j, key in enumerate(cols):
                ax = axes[row, j]
                ax.imshow(shots[key])
                ax.set_xticks([])
                ax.set_yticks([])
                if row == 0:
                    ax.set_title(f"{key[0]}, {key[1]:.0%}", fontsize=8)
                if j == 0:
                    ax.set_ylabel(name, fontsize=8)
            print(f"[cameras] {row + 1}/{len(names)}: {name}", file=sys.stderr, flush=True)
        path = save(fig, args.out)
    except LfdSimError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
