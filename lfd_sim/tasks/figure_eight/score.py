"""The figure eight's definition and score: the ideal curve (a lemniscate of Gerono rotated by 90
degrees) and the executed TCP path measured against it (thesis section 4.2).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any, NamedTuple

import numpy as np
from scipy.spatial import cKDTree

from lfd_sim.core.errors import InputError
from lfd_sim.sim.model import arm_index


@dataclass(frozen=True)
class FigureEight:
    """x^4 - x^2 + y^2 = 0 scaled by ``half_length`` and rotated by 90 degrees in a horizontal plane.

    In curve coordinates (u, v) = (cos s, sin s cos s), s in [0, 2 pi]; the world offset from ``centre``
    is half_length * (-v, u, 0) * ``sense`` on the first axis: the long axis runs along world y (across the
    robot's front), the curve starts at the tip of the +y lobe and ``sense`` = +1 draws the +y lobe
    first anticlockwise seen from above.
    """

    centre: tuple[float, float, float] = (0.54, 0.0, 0.22)  # [m], world frame
    half_length: float = 0.09  # [m]: 18 cm across
    sense: int = 1
    duration: float = 8.0  # [s] of one eight, nominal

    def __post_init__(self) -> None:
        if self.half_length <= 0 or self.duration <= 0 or self.sense not in (1, -1):
            raise InputError(f"FigureEight: expected half_length > 0, duration > 0, sense in (1, -1); got {self}")

    def point(self, phase: np.ndarray) -> np.ndarray:
        """Ideal TCP position (..., 3) [m] at ``phase`` in [0, 1] along the curve."""
        s = 2.0 * np.pi * np.asarray(phase, dtype=float)
        u, v = np.cos(s), np.sin(s) * np.cos(s)
        off = self.half_length * np.stack([-self.sense * v, u, np.zeros_like(u)], axis=-1)
        return np.asarray(self.centre) + off

    def curve(self, n: int = 4000) -> np.ndarray:
        """(n, 3) dense samples of the ideal curve [m]."""
        return self.point(np.linspace(0.0, 1.0, n))

    def to_dict(self) -> dict[str, Any]:
        return {"name": "figure-eight", **asdict(self)}


class PathScore(NamedTuple):
    rms_error_m: float  # RMS distance of the path's samples to the ideal curve
    hausdorff_m: float  # symmetric Hausdorff distance between path and curve
    max_error_m: float  # largest distance of a path sample to the curve


def distances_to_curve(path: np.ndarray, curve: np.ndarray) -> np.ndarray:
    """Distance (n,) [m] of each point of ``path`` (n, 3) to the nearest sample of ``curve`` (m, 3)."""
    return cKDTree(curve).query(path)[0]


def score_path(path: np.ndarray, task: FigureEight, n_curve: int = 4000) -> PathScore:
    """Score an executed path (n, 3) [m] against the ideal curve.

    Distances use the 3-D positions (height errors count). The Hausdorff distance is symmetric:
    both lobes must be drawn for it to be small.
    """
    path = np.asarray(path, dtype=float)
    if path.ndim != 2 or path.shape[1] != 3 or len(path) < 2:
        raise InputError(f"path: expected shape (n >= 2, 3), got {path.shape}")
    if not np.all(np.isfinite(path)):
        raise InputError("path: contains NaN or inf")
    curve = task.curve(n_curve)
    d_path = distances_to_curve(path, curve)  # path -> curve
    d_curve = distances_to_curve(curve, path)  # curve -> path
    return PathScore(float(np.sqrt(np.mean(d_path**2))), float(max(d_path.max(), d_curve.max())),
                     float(d_path.max()))


class TimingScore(NamedTuple):
    rms_m: float  # RMS of the time-indexed error after the best constant shift [m]
    shift_s: float  # that shift [s] (positive: the path runs late)


def timing_score(time: np.ndarray, path: np.ndarray, task: FigureEight, max_shift: float = 3.0,
                 step: float = 0.01) -> TimingScore:
    """The time-indexed error of an executed path against the ideal eight drawn at its nominal pace.

    time (n,) [s] from the start, path (n, 3) [m]. The ideal point at t is the curve at phase
    (t - shift) / duration (held at its ends outside [0, 1]); the shift is the best constant one on a
    grid of ``step`` [s] in [-max_shift, max_shift]. The shape alone is scored by :func:`score_path`;
    this sees a method that draws the right shape at the wrong pace.
    """
    time = np.asarray(time, dtype=float)
    path = np.asarray(path, dtype=float)
    shifts = np.arange(-max_shift, max_shift + step / 2, step)  # (k,)
    phase = np.clip((time[None, :] - shifts[:, None]) / task.duration, 0.0, 1.0)  # (k, n)
    err = np.sqrt(np.mean(np.sum((task.point(phase) - path[None]) ** 2, axis=-1), axis=1))  # (k,)
    best = int(np.argmin(err))
    return TimingScore(float(err[best]), float(shifts[best]))


# --- the registered task ---------------------------------------------------------------------------

HAUSDORFF_LIMIT = 0.02  # [m] success: the drawn eight within 2 cm of the ideal curve ...
# ... and an RMS error at most the median demonstration's: the reproduction draws the eight at least as
# well as a typical demonstration of the person it learned from. The thesis's stronger claim, closer
# than every demonstration (Figure 4.4), holds by construction when the demonstrations' errors are
# independent (averaging beats the best one) and fails by construction when an operator's bias is
# shared by all their demonstrations (no average removes it), so it is reported (``beats_every_demo``)
# rather than required: a rule that every method fails at a level tells no method from another.


def verdict(path: np.ndarray, curve: FigureEight, diverged: str | None, reference_rms: float | None) -> dict[str, Any]:
    """A trial's success, failure, detail and path scores from its TCP path (n, 3) [m]; the RMS criterion
    only where the median demonstration's RMS is known (``reference_rms``; an environment has none)."""
    inf = float("inf")
    s = PathScore(inf, inf, inf) if diverged or len(path) < 2 else score_path(path, curve)
    return _verdict(s, diverged, reference_rms)


def _verdict(s: PathScore, diverged: str | None, reference_rms: float | None) -> dict[str, Any]:
    failure, detail = None, diverged
    if diverged:
        failure = "diverged"
    elif s.hausdorff_m >= HAUSDORFF_LIMIT:
        failure = "hausdorff >= 2 cm"
        detail = f"Hausdorff distance {1e3 * s.hausdorff_m:.1f} mm to the curve (limit {1e3 * HAUSDORFF_LIMIT:.0f} mm)"
    elif reference_rms is not None and s.rms_error_m > reference_rms:
        failure = "rms above median demo"
        detail = (f"RMS distance {1e3 * s.rms_error_m:.2f} mm to the curve, the median demonstration's "
                  f"{1e3 * reference_rms:.2f} mm")
    return {"success": failure is None, "failure": failure, "detail": detail,
            "rms_error_m": float(s.rms_error_m), "hausdorff_m": float(s.hausdorff_m), "max_error_m": float(s.max_error_m)}


class PathScorer:
    """The trials' scoring as an episode goes (:class:`~lfd_sim.tasks.base.EpisodeScorer`): the TCP
    path at every sample, :func:`verdict` on the path so far.

    Incremental, for an environment's every step: each new sample's distance to the curve is one
    KD-tree query (the tree built once), the curve's distances to the path a running minimum; the
    numbers equal :func:`score_path`'s on the same path (the tests compare the records).
    """

    def __init__(self, model: Any, curve: FigureEight, reference_rms: float | None, n_curve: int = 4000) -> None:


        self.tcp = arm_index(model).tcp
        self.curve, self.best = curve, reference_rms
        self._points = curve.curve(n_curve)  # (m, 3)
        self._tree = cKDTree(self._points)
        self._d_path: list[float] = []  # each sample's distance to the curve
        self._d_curve = np.full(len(self._points), np.inf)  # each curve point's distance to the path so far

    def observe(self, data: Any) -> None:
        p = data.site_xpos[self.tcp].copy()
        self._d_path.append(float(self._tree.query(p[None, :])[0][0]))
        d = self._points - p  # (m, 3); the distances as cKDTree computes them (squares summed in axis order,
        # then the root: the same bits, 10x faster than a tree of one point queried with every curve point)
        self._d_curve = np.minimum(self._d_curve, np.sqrt(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1] + d[:, 2] * d[:, 2]))

    def result(self, model: Any, data: Any, diverged: str | None = None) -> dict[str, Any]:
        inf = float("inf")
        d = np.array(self._d_path)
        if diverged or len(d) < 2:
            s = PathScore(inf, inf, inf)
        else:
            s = PathScore(float(np.sqrt(np.mean(d**2))), float(max(d.max(), self._d_curve.max())), float(d.max()))
        return _verdict(s, diverged, self.best)
