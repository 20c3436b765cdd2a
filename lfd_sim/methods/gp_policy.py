"""Learning a policy from demonstrations (thesis sections 3.1-3.5, 4.2, 4.3).

Resample to T points, align in time with DTW, and fit one GP per dimension over the time step:
theta1..theta5 and the gripper in joint space, and for each object the TCP position relative to the
object's initial position. Pure numerics: the demonstrations carry all that is needed.
"""

from __future__ import annotations

import json
import warnings
from functools import partial
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from lfd_sim.core.atomic import atomic_path
from lfd_sim.core.parallel import parallel_map
from lfd_sim.core.errors import InputError, PolicyFileError
from lfd_sim.learn.align import align
from lfd_sim.learn.multi import fit_independent
from lfd_sim.learn.predictive import band_multiplier
from lfd_sim.learn.resample import resample
from lfd_sim.data.demofile import DemonstrationSet
from lfd_sim import tasks

POLICY_FORMAT_VERSION = 1
JOINT_DIMS = 6  # theta1..theta5 and the gripper


@dataclass(frozen=True)
class Policy:
    """GP encoding of a task on a grid of T time steps.

    duration: playback duration [s] (the mean demonstration duration).
    joint_mean, joint_var: (T, 6) GP mean and predictive variance of theta1..5 [rad, rad^2] and the
    gripper gap [m, m^2]. frames: object names; rel_mean, rel_var: (M, T, 3) TCP position relative
    to each object's initial position [m, m^2]. info: how it was learned (JSON-serialisable);
    ``info["band_dof"]``: degrees of freedom of the Student-t band of a new demonstration (n - 1);
    joint_band_var (T, 6), rel_band_var (M, T, 3): the variance that band uses (the predictive
    variance plus the correlated-mean term of :func:`~lfd_sim.learn.predictive.correlated_mean_correction`);
    empty: the predictive variance. The fusion (Algorithm 3.2) weighs by joint_var and rel_var only.
    """

    task: str
    duration: float
    joint_mean: np.ndarray
    joint_var: np.ndarray
    frames: tuple[str, ...] = ()
    rel_mean: np.ndarray = field(default_factory=lambda: np.zeros((0, 0, 3)))
    rel_var: np.ndarray = field(default_factory=lambda: np.zeros((0, 0, 3)))
    info: dict[str, Any] = field(default_factory=dict)
    joint_band_var: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    rel_band_var: np.ndarray = field(default_factory=lambda: np.zeros((0, 0, 3)))

    @property
    def T(self) -> int:
        return int(self.joint_mean.shape[0])

    def band_multiplier(self, level: float = 0.95) -> float:
        """Half-width of the ``level`` band of a new demonstration in predictive sd's (Student-t,
        :mod:`lfd_sim.learn.predictive`); Gaussian for a policy that records no ``band_dof``."""
        return float(band_multiplier(level, self.info.get("band_dof", float("inf"))))

    def rel_band(self, frame: int, level: float = 0.95) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper), each (T, 3) [m]: where a new demonstration's TCP relative to ``frames[frame]``
        lies at ``level``, per axis (Student-t with ``band_dof``)."""
        var = self.rel_band_var[frame] if self.rel_band_var.size else self.rel_var[frame]
        half = self.band_multiplier(level) * np.sqrt(var)
        return self.rel_mean[frame] - half, self.rel_mean[frame] + half

    def time(self) -> np.ndarray:
        """(T,) playback time of each step [s]."""
        return np.linspace(0.0, self.duration, self.T)

    def save(self, path: str | Path) -> Path:
        """Write the policy to one .npz (no pickles), atomically."""
        path = Path(path)
        arrays = {"format_version": np.array(POLICY_FORMAT_VERSION), "joint_mean": self.joint_mean,
                  "joint_var": self.joint_var, "rel_mean": self.rel_mean, "rel_var": self.rel_var,
                  "joint_band_var": self.joint_band_var, "rel_band_var": self.rel_band_var,
                  "meta": np.array(json.dumps({"task": self.task, "duration": self.duration,
                                               "frames": list(self.frames), "info": self.info}))}
        with atomic_path(path, suffix=".npz") as tmp:
            np.savez(tmp, **arrays)
        return path

    @staticmethod
    def load(path: str | Path) -> "Policy":
        path = Path(path)
        try:
            with np.load(path, allow_pickle=False) as f:
                version = int(f["format_version"])
                if version != POLICY_FORMAT_VERSION:
                    raise PolicyFileError(f"{path}: policy format version {version}; this code reads {POLICY_FORMAT_VERSION}")
                meta = json.loads(str(f["meta"]))
                arrays = {k: f[k].astype(float) for k in ("joint_mean", "joint_var", "rel_mean", "rel_var")}
                for k, empty in (("joint_band_var", (0, 0)), ("rel_band_var", (0, 0, 3))):  # absent in older files
                    arrays[k] = f[k].astype(float) if k in f.files else np.zeros(empty)
        except PolicyFileError:
            raise
        except (OSError, ValueError, KeyError, json.JSONDecodeError) as exc:
            raise PolicyFileError(f"{path}: not a readable policy file ({type(exc).__name__}: {exc})") from exc
        for k, a in arrays.items():
            if not np.all(np.isfinite(a)):
                raise PolicyFileError(f"{path}: array {k!r} contains NaN or inf")
        return Policy(meta["task"], float(meta["duration"]), arrays["joint_mean"], arrays["joint_var"],
                      tuple(meta["frames"]), arrays["rel_mean"], arrays["rel_var"], meta["info"],
                      arrays["joint_band_var"], arrays["rel_band_var"])


def demo_matrix(demos: DemonstrationSet, frames: tuple[str, ...]) -> list[np.ndarray]:
    """Per demonstration an (n_i, 6 + 3M) matrix: joints, gripper, TCP relative to each frame's object."""
    out = []
    for d in demos.demos:
        cols = [d.joints, d.gripper[:, None]] + [d.tcp_pos - d.objects[f] for f in frames]
        out.append(np.hstack(cols))
    return out


REACH_TOLERANCE = 0.05  # [m] horizontal distance within which a demonstration must pass each object


def object_extents(demos: DemonstrationSet) -> dict[str, float]:
    """The horizontal reach of each object from its frame [m] as the demonstrations' task declares it
    (:attr:`lfd_sim.tasks.base.Task.object_extent_m`); {} for a set of no registered task."""

    return dict(tasks.get(demos.task).object_extent_m) if demos.task in tasks.names() else {}


def check_reaches_objects(demos: DemonstrationSet, frames: tuple[str, ...], tol: float = REACH_TOLERANCE,
                          extents: dict[str, float] | None = None) -> None:
    """Refuse a demonstration whose TCP never passes within ``tol`` (horizontally) of an object: of its
    frame's origin, or for an object that reaches ``extents[name]`` [m] from it (a wall's half length;
    None: :func:`object_extents`), within ``tol`` plus that.

    Such a demonstration shows nothing about that object, and its relative trajectory would only
    widen the variance the fusion relies on.
    """
    extents = object_extents(demos) if extents is None else extents
    for i, d in enumerate(demos.demos):
        for f in frames:
            closest = float(np.min(np.linalg.norm(d.tcp_pos[:, :2] - d.objects[f][:2], axis=1)))
            tol_f = tol + extents.get(f, 0.0)
            if closest > tol_f:
                raise InputError(f"demonstration {i} never comes within {tol_f * 100:.0f} cm of the {f} "
                                 f"(closest {closest * 100:.1f} cm, horizontally): it does not show the task")


def learn(demos: DemonstrationSet, T: int = 100, use_dtw: bool = True, heteroscedastic: bool = True,
          frames: tuple[str, ...] | None = None, seed: int = 0, dtw_window: int | None = None,
          workers: int | None = None) -> Policy:
    """Encode ``demos`` as a :class:`Policy`.

    Alignment (DTW against the medoid demonstration) is driven by the joint angles; all other
    dimensions follow the same warp. Outputs are standardised per dimension before the GP fit and
    the predictions mapped back, so the zero-mean prior suits every dimension.
    A single demonstration is refused (a GP over one sample per step has no spread to learn);
    two are allowed with a warning. The GPs are fitted in ``workers`` processes (None: up to 2);
    the policy does not depend on it.
    """
    n = len(demos.demos)
    if n < 2:
        raise InputError(f"{n} demonstration(s): at least 2 are needed to estimate the variance that "
                         "weights the constraints (4 is the thesis's number)")
    if n == 2:
        warnings.warn("only 2 demonstrations: the GP variances (the constraint weights) are unreliable", stacklevel=2)
    if T < 5:
        raise InputError(f"T: expected at least 5 time steps, got {T}")
    frames = tuple(sorted(demos.demos[0].objects)) if frames is None else tuple(frames)
    missing = [f for f in frames if f not in demos.demos[0].objects]
    if missing:
        raise InputError(f"frames {missing} not among the demonstrations' objects {sorted(demos.demos[0].objects)}")
    check_reaches_objects(demos, frames)
    map_fn = None if workers == 1 else partial(parallel_map, workers=workers)
    mats = demo_matrix(demos, frames)
    times = [d.time for d in demos.demos]
    if use_dtw:
        aligned = align(mats, T=T, by=list(range(5)), times=times, window=dtw_window,
                        map_fn=map_fn).aligned  # (n, T, D)
    else:
        aligned = np.stack([resample(m, T, time=t).values for m, t in zip(mats, times)])  # (n, T, D)
    D = aligned.shape[2]
    x = np.tile(np.arange(T, dtype=float), n)  # (n T,)
    Y = aligned.reshape(n * T, D)
    mu, sd = Y.mean(axis=0), Y.std(axis=0)
    sd = np.where(sd > 1e-12, sd, 1.0)
    model = fit_independent(x, (Y - mu) / sd, heteroscedastic=heteroscedastic, seed=seed, map_fn=map_fn)
    pred = model.predict(np.arange(T, dtype=float))
    mean, var = pred  # (T, D)
    band_var = (var + np.broadcast_to(pred.observation_noise, var.shape)) * sd**2  # (T, D)
    mean, var = mean * sd + mu, var * sd**2
    M = len(frames)
    info = {"T": T, "dtw": use_dtw, "heteroscedastic": heteroscedastic, "n_demos": n, "seed": seed,
            "demo_seed": demos.seed, "band_dof": float(np.min(pred.dof))}
    return Policy(demos.task, float(np.mean([d.duration for d in demos.demos])),
                  mean[:, :JOINT_DIMS], var[:, :JOINT_DIMS], frames,
                  mean[:, JOINT_DIMS:].reshape(T, M, 3).transpose(1, 0, 2),
                  var[:, JOINT_DIMS:].reshape(T, M, 3).transpose(1, 0, 2), info,
                  band_var[:, :JOINT_DIMS], band_var[:, JOINT_DIMS:].reshape(T, M, 3).transpose(1, 0, 2))
