"""Figures in the manner of the thesis (Figures 4.3-4.11), written atomically as PNG.

matplotlib with the Agg back end; imported only when a plot is asked for.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402  (no pyplot: a tenth of a second less to import, no global state)

from lfd_sim.core.atomic import atomic_path  # noqa: E402

if TYPE_CHECKING:
    from lfd_sim.data.demofile import DemonstrationSet

JOINT_LABELS = [r"$\theta_1$", r"$\theta_2$", r"$\theta_3$", r"$\theta_4$", r"$\theta_5$", "gripper"]
DPI = 110


def subplots(nrows: int = 1, ncols: int = 1, *, figsize: tuple[float, float], margins: dict[str, float] | None = None,
             **kw: Any) -> tuple[Figure, Any]:
    """A figure and its axes, like ``pyplot.subplots`` but owned by no global state.

    ``margins`` (``left``, ``right``, ``bottom``, ``top``, ``hspace``, ``wspace``, as fractions) fix the
    layout for :func:`save` with ``tight=False``.
    """
    fig = Figure(figsize=figsize)
    if margins:
        fig.subplots_adjust(**margins)
    return fig, fig.subplots(nrows, ncols, **kw)


def save(fig: Figure, path: str | Path, tight: bool = True) -> Path:
    """Save a figure through a temporary file and a rename.

    ``tight`` crops the figure to its contents, which costs a second drawing pass; the experiments'
    figures set their margins instead (see :func:`subplots`) and pass False.
    """
    fmt = Path(path).suffix.lstrip(".")
    extra: dict[str, Any] = {"pil_kwargs": {"compress_level": 3}} if fmt == "png" else {}
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=DPI, bbox_inches="tight" if tight else None, format=fmt, **extra)
    return Path(path)


def plot_demonstrations(demos: DemonstrationSet, path: str | Path, curve: np.ndarray | None = None) -> Path:
    """x-y paths (Fig. 4.3), joints over time (Fig. 4.5) and, with objects, 3-D paths (Fig. 4.8a)."""
    has_objects = bool(demos.demos[0].objects)
    fig = Figure(figsize=(15, 5.5))
    fig.subplots_adjust(left=0.05, right=0.98, bottom=0.09, top=0.91, wspace=0.25, hspace=0.15)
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
    fig.suptitle(f"{demos.task}: {len(demos.demos)} demonstrations (seed {demos.seed})")
    return save(fig, path, tight=False)


def _band(ax: Any, x: np.ndarray, mean: np.ndarray, var: np.ndarray, color: str = "C3", label: str | None = None) -> None:
    sd = np.sqrt(np.maximum(var, 0.0))
    ax.fill_between(x, mean - 1.96 * sd, mean + 1.96 * sd, color=color, alpha=0.25, lw=0)
    ax.plot(x, mean, color=color, lw=1.5, label=label)


def plot_joint_policy(policy: Any, demos: DemonstrationSet, path: str | Path) -> Path:
    """Fig. 4.5 / 4.10 in one column: per joint the demonstrations (grey, on the policy's time steps by
    their own normalised time) under the GP mean and its 95% band."""
    fig, axes = subplots(6, 1, figsize=(8, 10), sharex=True,
                         margins=dict(left=0.11, right=0.97, bottom=0.06, top=0.96, hspace=0.16))
    steps = np.arange(policy.T)
    for j, ax in enumerate(axes):
        for d in demos.demos:
            u = (d.time - d.time[0]) / (d.time[-1] - d.time[0]) * (policy.T - 1)
            ax.plot(u, d.joints[:, j] if j < 5 else d.gripper, color="0.6", lw=0.6)
        _band(ax, steps, policy.joint_mean[:, j], policy.joint_var[:, j])
        ax.set_ylabel(JOINT_LABELS[j] + (" [m]" if j == 5 else " [rad]"))
    kind = "heteroscedastic GP" if policy.info.get("heteroscedastic") else "GP"
    axes[0].set_title(f"{kind}: mean and 95% band (red) over the {len(demos.demos)} demonstrations (grey, unaligned)",
                      fontsize=10)
    axes[-1].set_xlabel("time step")
    return save(fig, path, tight=False)


def plot_figure_eight(result: Any, demos: DemonstrationSet, curve: np.ndarray, distances: Any,
                      path: str | Path) -> Path:
    """Fig. 4.4: the executed path over the ideal curve, with the demonstrations and the policy's steps;
    right, each path's distance to the curve over time.

    curve: (n, 3) dense samples of the ideal curve [m]; distances: (per demonstration (n_i,), the
    executed path's (n,)) distances to it [m], as :func:`lfd_sim.tasks.figure_eight.score.distances_to_curve` gives.
    """
    demo_dist, executed_dist = distances
    fig, axes = subplots(1, 2, figsize=(13, 5.5), margins=dict(left=0.06, right=0.98, bottom=0.1, top=0.93, wspace=0.18))
    ax = axes[0]
    for d in demos.demos:
        ax.plot(d.tcp_pos[:, 1], d.tcp_pos[:, 0], color="0.6", lw=0.7)
    ax.plot(curve[:, 1], curve[:, 0], "k--", lw=1, label="ideal curve")
    ex = result.log.tcp_pos
    ax.plot(ex[:, 1], ex[:, 0], "C3", lw=1.6, label="executed (MuJoCo)")
    rep = result.reproduction.tcp
    ax.plot(rep[::3, 1], rep[::3, 0], "C0+", ms=6, label="policy steps")
    ax.set(xlabel="y [m]", ylabel="x [m]", aspect="equal",
           title=f"rms {result.record['rms_error_m'] * 1e3:.2f} mm, Hausdorff {result.record['hausdorff_m'] * 1e3:.1f} mm")
    ax.legend(fontsize=8, loc="lower center")
    ax = axes[1]
    for i, (d, dist) in enumerate(zip(demos.demos, demo_dist)):
        ax.plot(d.time / d.time[-1], dist * 1e3, lw=0.8, label=f"demo {i}")
    ax.plot(result.log.time / result.log.time[-1], executed_dist * 1e3, "k", lw=1.8, label="reproduction")
    ax.set(xlabel="normalised time", ylabel="distance to the ideal curve [mm]")
    ax.legend(fontsize=8, loc="upper right")
    return save(fig, path, tight=False)


def plot_object_policies(policy: Any, path: str | Path) -> Path:
    """Fig. 4.9: the TCP relative to each object's initial position, GP mean and 95% band per axis."""
    M = len(policy.frames)
    fig, axes = subplots(3, M, figsize=(5.5 * M, 7.5), sharex=True, squeeze=False,
                         margins=dict(left=0.09, right=0.98, bottom=0.07, top=0.95, wspace=0.3, hspace=0.1))
    steps = np.arange(policy.T)
    for m, frame in enumerate(policy.frames):
        for a in range(3):
            _band(axes[a, m], steps, policy.rel_mean[m, :, a], policy.rel_var[m, :, a], color=f"C{m}")
            axes[a, m].set_ylabel(f"{'xyz'[a]} - {frame} [m]")
        axes[0, m].set_title(f"relative to the {frame}")
        axes[-1, m].set_xlabel("time step")
    return save(fig, path, tight=False)


def plot_fusion(rep: Any, policy: Any, objects: dict, path: str | Path) -> Path:
    """Fig. 4.11: per-frame targets, the joint policy and the fused reproduction; the fusion weights."""
    fig, axes = subplots(4, 2, figsize=(13, 10), sharex=True,
                         margins=dict(left=0.07, right=0.98, bottom=0.06, top=0.96, wspace=0.18, hspace=0.1))
    steps = np.arange(policy.T)
    objs = {k: np.asarray(v, dtype=float) for k, v in objects.items()}
    styles = {"cup": ("C0", "--"), "trash": ("C2", "-.")}
    for a in range(3):
        ax = axes[a, 0]
        for m, frame in enumerate(policy.frames):
            c, ls = styles.get(frame, (f"C{m}", ":"))
            ax.plot(steps, objs[frame][a] + policy.rel_mean[m, :, a], color=c, ls=ls, label=f"policy rel. {frame}")
        ax.plot(steps, rep.tcp[:, a], "k", lw=1.6, label="fused (Algorithm 3.2)")
        ax.set_ylabel(f"{'xyz'[a]} [m]")
    axes[0, 0].legend(fontsize=7)
    axes[0, 0].set_title("task space")
    for j in range(3):
        ax = axes[j, 1]
        ax.plot(steps, policy.joint_mean[:, [0, 3, 4][j]], "C3:", label="joint policy")
        ax.plot(steps, rep.joints[:, [0, 3, 4][j]], "k", lw=1.6, label="fused")
        ax.set_ylabel([r"$\theta_1$", r"$\theta_4$", r"$\theta_5$"][j] + " [rad]")
    axes[0, 1].legend(fontsize=7)
    axes[0, 1].set_title("joint space")
    ax = axes[3, 0]
    ax.stackplot(steps, rep.weights.T, labels=["joint policy", *policy.frames], alpha=0.8)
    ax.set(ylabel="share of the TCP precision", xlabel="time step", ylim=(0, 1))
    ax.legend(fontsize=7, loc="upper right")
    ax = axes[3, 1]
    for m, frame in enumerate(policy.frames):
        ax.semilogy(steps, np.sqrt(policy.rel_var[m].mean(axis=1)), label=f"std rel. {frame} [m]")
    ax.semilogy(steps, np.sqrt(policy.joint_var[:, :5].mean(axis=1)), label="std joints [rad]")
    ax.set(xlabel="time step")
    ax.legend(fontsize=7)
    return save(fig, path, tight=False)


def plot_writing(executed: np.ndarray, train: list[np.ndarray], held: np.ndarray, title: str,
                 path: str | Path) -> Path:
    """The LASA writing task in its plane: the human strokes learned from (grey), the held-out one
    (dashed) and the arm's executed path (red); all (n, 2) [m] in the plane."""
    fig, ax = subplots(figsize=(5.5, 5.2))
    for k, s in enumerate(train):
        ax.plot(s[:, 0] * 100, s[:, 1] * 100, color="0.6", lw=0.8, label="human strokes learned from" if k == 0 else None)
    ax.plot(held[:, 0] * 100, held[:, 1] * 100, "k--", lw=1.2, label="held-out human stroke")
    ax.plot(executed[:, 0] * 100, executed[:, 1] * 100, "C3", lw=1.6, label="executed by the arm (MuJoCo)")
    ax.set(xlabel="across [cm]", ylabel="up [cm]", aspect="equal", title=title)
    ax.legend(fontsize=7, loc="best")
    return save(fig, path)


def plot_frames(frames: list[tuple[float, np.ndarray]], title: str, path: str | Path) -> Path:
    """Rendered frames side by side, each under its time: a failure as a strip of moments."""
    fig, axes = subplots(1, len(frames), figsize=(2.6 * len(frames), 2.4), squeeze=False)
    for ax, (t, image) in zip(axes[0], frames):
        ax.imshow(image)
        ax.set_title(f"t = {t:.2f} s", fontsize=8)
        ax.set_axis_off()
    fig.suptitle(title, fontsize=9)
    return save(fig, path)


def plot_played_path(played: str | Path, demos: DemonstrationSet, path: str | Path, title: str = "",
                     max_demos: int = 20) -> Path:
    """The tool's path in a trial against the demonstrations' (the file
    :func:`lfd_sim.eval.trials.record_trial_states` writes beside a states file): from above (x-y) and its
    height over time, the demonstrations in grey (at most ``max_demos``), the trial in red."""
    with np.load(played) as f:
        t, p = f["tcp_time"], f["tcp_pos"]
    fig = Figure(figsize=(7.2, 3.4))
    fig.subplots_adjust(left=0.1, right=0.98, bottom=0.27, top=0.86, wspace=0.3)
    top, side = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    shown = [d for d in demos.demos[:max_demos] if d.tcp_pos is not None]
    for i, d in enumerate(shown):
        label = f"demonstrations ({len(shown)} of {len(demos.demos)})" if i == 0 else None
        top.plot(d.tcp_pos[:, 0], d.tcp_pos[:, 1], color="0.6", lw=0.7, label=label)
        side.plot(d.time - d.time[0], d.tcp_pos[:, 2], color="0.6", lw=0.7)
    top.plot(p[:, 0], p[:, 1], color="C3", lw=1.4, label="this trial")
    top.scatter(p[0, 0], p[0, 1], color="C3", marker="o", s=12)
    side.plot(t, p[:, 2], color="C3", lw=1.4)
    top.set(xlabel="x [m]", ylabel="y [m]", title="tool point from above")
    top.set_aspect("equal", adjustable="datalim")
    side.set(xlabel="time [s]", ylabel="z [m]", title="tool point height")
    fig.legend(fontsize=7, loc="lower center", ncol=2, frameon=False)
    if title:
        fig.suptitle(title, fontsize=9)
    return save(fig, path, tight=False)
