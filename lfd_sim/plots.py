"""Figures in the manner of the thesis (Figures 4.3-4.11), written atomically as PNG.

matplotlib with the Agg back end; imported only when a plot is asked for.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from lfd_sim.teach.demofile import DemonstrationSet  # noqa: E402

JOINT_LABELS = [r"$\theta_1$", r"$\theta_2$", r"$\theta_3$", r"$\theta_4$", r"$\theta_5$", "gripper"]


def save(fig: Any, path: str | Path) -> Path:
    """Save a figure through a temporary file and a rename; close it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}.", suffix=path.suffix)
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=110, bbox_inches="tight", format=path.suffix.lstrip("."))
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    finally:
        plt.close(fig)
    return path


def plot_demonstrations(demos: DemonstrationSet, path: str | Path, curve: np.ndarray | None = None) -> Path:
    """x-y paths (Fig. 4.3), joints over time (Fig. 4.5) and, with objects, 3-D paths (Fig. 4.8a)."""
    has_objects = bool(demos.demos[0].objects)
    fig = plt.figure(figsize=(15, 5.5))
    ax = fig.add_subplot(1, 3, 1, projection="3d" if has_objects else None)
    for i, d in enumerate(demos.demos):
        p = d.tcp_pos
        if has_objects:
            ax.plot(p[:, 0], p[:, 1], p[:, 2], lw=1, label=f"demo {i}")
            ax.scatter(*p[0], c="g", marker="o")
            ax.scatter(*d.objects["cup"], c="k", marker="x", s=40)
            ax.scatter(*d.objects["trash"], c="k", marker="+", s=60)
        else:
            ax.plot(p[:, 1], p[:, 0], lw=1, label=f"demo {i}")
    if curve is not None and not has_objects:
        ax.plot(curve[:, 1], curve[:, 0], "k--", lw=1, label="ideal")
    if has_objects:
        ax.set(xlabel="x [m]", ylabel="y [m]", zlabel="z [m]", title="TCP paths (x cup, + trash, o start)")
    else:
        ax.set(xlabel="y [m]", ylabel="x [m]", title="TCP paths in the x-y plane", aspect="equal")
    ax.legend(fontsize=7)
    gs = fig.add_gridspec(6, 3)
    for j in range(6):
        a = fig.add_subplot(gs[j, 1:])
        for d in demos.demos:
            a.plot(d.time, d.joints[:, j] if j < 5 else d.gripper, lw=0.8)
        a.set_ylabel(JOINT_LABELS[j] + (" [m]" if j == 5 else " [rad]"), fontsize=8)
        if j < 5:
            a.tick_params(labelbottom=False)
    a.set_xlabel("time [s]")
    fig.suptitle(f"{demos.task}: {len(demos)} demonstrations (seed {demos.seed})")
    return save(fig, path)
