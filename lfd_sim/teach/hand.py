"""The ways a human teacher is imperfect: timing, hand and sensors, each a seeded parameter.

Pure numpy. Every function takes a ``numpy.random.Generator``.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Callable

import numpy as np

from lfd_sim.core.errors import InputError


@dataclass(frozen=True)
class Perturbation:
    """Imperfections of a scripted kinesthetic teacher.

    max_delay: start delay drawn uniformly from [0, max_delay] [s].
    duration_jitter: the task's duration is scaled by a factor drawn from [1 - j, 1 + j].
    warp_amplitude: strength a of the monotone schedule warp (0 <= a < 1, see :func:`time_warp`).
    hand_rms: RMS of the smooth hand deviation from the ideal path [m].
    hand_max_freq: highest frequency in the hand deviation [Hz] (a hand, not white noise).
    encoder_noise: standard deviation of the joint-encoder noise [rad].
    """

    max_delay: float = 0.6
    duration_jitter: float = 0.08
    warp_amplitude: float = 0.35
    hand_rms: float = 0.006
    hand_max_freq: float = 0.8
    encoder_noise: float = 3e-4

    def __post_init__(self) -> None:
        checks = {
            "max_delay": self.max_delay >= 0,
            "duration_jitter": 0 <= self.duration_jitter < 1,
            "warp_amplitude": 0 <= self.warp_amplitude < 1,
            "hand_rms": self.hand_rms >= 0,
            "hand_max_freq": self.hand_max_freq > 0,
            "encoder_noise": self.encoder_noise >= 0,
        }
        bad = [k for k, ok in checks.items() if not ok]
        if bad:
            raise InputError(f"Perturbation: invalid {bad}; expected max_delay >= 0, 0 <= duration_jitter < 1, "
                             f"0 <= warp_amplitude < 1, hand_rms >= 0, hand_max_freq > 0, encoder_noise >= 0")

    def to_dict(self) -> dict[str, float]:
        return asdict(self)


def time_warp(rng: np.random.Generator, amplitude: float) -> Callable[[np.ndarray], np.ndarray]:
    """A smooth monotone map phi of [0, 1] onto itself: the teacher's schedule.

    phi(u) = u + sum_k a_k sin(k pi u) / (k pi), k = 1, 2, with sum_k |a_k| <= amplitude < 1, so
    phi'(u) = 1 + sum_k a_k cos(k pi u) > 0: the warp never stops or reverses time. The largest
    shift, max |phi(u) - u|, is about amplitude / pi of the duration.
    """
    if not 0 <= amplitude < 1:
        raise InputError(f"warp amplitude: expected 0 <= a < 1, got {amplitude}")
    w = rng.dirichlet([1.0, 1.0]) * amplitude * rng.choice([-1.0, 1.0], size=2)
    k = np.array([1.0, 2.0])

    def phi(u: np.ndarray) -> np.ndarray:
        u = np.asarray(u, dtype=float)
        return u + (np.sin(np.pi * np.multiply.outer(u, k)) / (np.pi * k)) @ w

    return phi


def smooth_noise(rng: np.random.Generator, time: np.ndarray, dims: int, rms: float, max_freq: float,
                 n_components: int = 6) -> np.ndarray:
    """Smooth random deviation (n, dims): a sum of sinusoids below ``max_freq`` [Hz], scaled to ``rms``.

    A human hand wanders slowly; this has no energy above ``max_freq``. The scaling is exact on the
    given samples: the RMS over time of the deviation's Euclidean norm is ``rms``.
    """
    time = np.asarray(time, dtype=float)
    if rms == 0 or time.size == 0:
        return np.zeros((time.size, dims))
    freqs = rng.uniform(0.05, max_freq, size=(n_components, dims))
    phases = rng.uniform(0, 2 * np.pi, size=(n_components, dims))
    amps = rng.uniform(0.5, 1.0, size=(n_components, dims))
    x = (amps[None] * np.sin(2 * np.pi * freqs[None] * time[:, None, None] + phases[None])).sum(axis=1)
    x -= x.mean(axis=0)
    norm_rms = np.sqrt(np.mean(np.sum(x**2, axis=1)))
    return x * (rms / norm_rms) if norm_rms > 0 else x


def min_jerk(u: np.ndarray) -> np.ndarray:
    """Minimum-jerk blend 10u^3 - 15u^4 + 6u^5 of u in [0, 1] (zero velocity and acceleration at the ends)."""
    u = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
    return u**3 * (10 - 15 * u + 6 * u**2)
