"""Teacher profiles: how skilled the person guiding the arm is, as documented seeded parameters.

Modelled on robomimic's proficient-human and multi-human datasets (operators rated better, okay,
worse). ``proficient`` is today's scripted teacher, unchanged bit for bit (no draw is added for it);
the others add, per demonstration, a strategy of their own (grasp height, an oblique approach, carry
height, pour roll), segment speeds varying up to +-50%, pauses, a hand deviation that is never zero
in the careful phases, and a per-operator bias drawn once for the operator (from the set's seed) that
averaging the demonstrations does not remove. ``mixed``: a set from three operators (proficient,
okay, worse), demonstration i by operator i mod 3. docs/topics/conditions.md gives the reasons for each range.

Pure numpy; every draw from a ``numpy.random.Generator``.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from lfd_sim.core.errors import InputError
from lfd_sim.teach.hand import Perturbation


@dataclass(frozen=True)
class Profile:
    """One operator's skill. All ranges are half widths of uniform draws.

    perturbation: timing and hand (:class:`~lfd_sim.teach.hand.Perturbation`).
    careful_hand: floor of the hand deviation's scale in the careful phases (descent, closing,
        lifting, pouring), where the scripted teacher uses 0-0.15 of the free-motion deviation.
    grasp_height_m, carry_height_m [m], pour_roll_rad [rad]: per-demonstration strategy about the
        script's 5 cm, 16 cm and -2.3 rad.
    approach_m [m]: the point above the cup is shifted across the radial direction by up to this: an
        oblique descent.
    segment_speed: each segment's duration is scaled by 1 + U(-s, s) (s <= 0.5).
    pause_prob, pause_s: each waypoint is followed by a pause of U(0, pause_s) [s] with probability p.
    bias_m, bias_roll_rad: the operator's own constant offsets of the grasp and carry heights and the
        pour roll (drawn once per operator).
    figure_lobe, figure_crossing_m, figure_pace: the figure eight's operator bias: one lobe wider by up
        to this fraction, the crossing shifted along the long axis by up to this [m], the pace scaled
        by 1 + U(-p, p).
    """

    name: str
    perturbation: Perturbation = field(default_factory=Perturbation)
    careful_hand: float = 0.0
    grasp_height_m: float = 0.0
    carry_height_m: float = 0.0
    pour_roll_rad: float = 0.0
    approach_m: float = 0.0
    segment_speed: float = 0.0
    pause_prob: float = 0.0
    pause_s: float = 0.0
    bias_m: float = 0.0
    bias_roll_rad: float = 0.0
    figure_lobe: float = 0.0
    figure_crossing_m: float = 0.0
    figure_pace: float = 0.0

    def __post_init__(self) -> None:
        if not 0 <= self.segment_speed <= 0.5 or not 0 <= self.pause_prob <= 1 or not 0 <= self.careful_hand <= 1:
            raise InputError(f"Profile {self.name}: expected 0 <= segment_speed <= 0.5, 0 <= pause_prob <= 1, "
                             f"0 <= careful_hand <= 1")

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


PROFICIENT = Profile("proficient")
OKAY = Profile("okay", Perturbation(max_delay=0.8, duration_jitter=0.15, warp_amplitude=0.45, hand_rms=0.008),
               careful_hand=0.12, grasp_height_m=0.008, carry_height_m=0.02, pour_roll_rad=np.deg2rad(10.0),
               approach_m=0.01, segment_speed=0.25, pause_prob=0.1, pause_s=0.4, bias_m=0.004,
               bias_roll_rad=np.deg2rad(5.0), figure_lobe=0.08, figure_crossing_m=0.006, figure_pace=0.15)
WORSE = Profile("worse", Perturbation(max_delay=1.0, duration_jitter=0.25, warp_amplitude=0.6, hand_rms=0.010),
                careful_hand=0.15, grasp_height_m=0.01, carry_height_m=0.03, pour_roll_rad=np.deg2rad(20.0),
                approach_m=0.015, segment_speed=0.5, pause_prob=0.25, pause_s=0.8, bias_m=0.008,
                bias_roll_rad=np.deg2rad(10.0), figure_lobe=0.15, figure_crossing_m=0.012, figure_pace=0.3)
PROFILES: dict[str, Profile] = {p.name: p for p in (PROFICIENT, OKAY, WORSE)}
MIXED = (PROFICIENT, OKAY, WORSE)  # the operators of a "mixed" set, demonstration i by operator i mod 3
NAMES = ("proficient", "okay", "worse", "mixed")


def operators(name: str) -> tuple[Profile, ...]:
    """The operators of profile ``name`` (one, or three for ``mixed``)."""
    if name == "mixed":
        return MIXED
    if name not in PROFILES:
        raise InputError(f"teacher profile {name!r}: expected one of {list(NAMES)}")
    return (PROFILES[name],)


def operator_bias(profile: Profile, seed: int, index: int) -> dict[str, float]:
    """Operator ``index``'s constant offsets (drawn from SeedSequence([seed, 7, index]))."""
    rng = np.random.default_rng(np.random.SeedSequence([seed, 7, index]))
    return {"grasp_m": float(rng.uniform(-profile.bias_m, profile.bias_m)),
            "carry_m": float(rng.uniform(-profile.bias_m, profile.bias_m)),
            "roll_rad": float(rng.uniform(-profile.bias_roll_rad, profile.bias_roll_rad)),
            "lobe": float(rng.uniform(-profile.figure_lobe, profile.figure_lobe)),
            "crossing_m": float(rng.uniform(-profile.figure_crossing_m, profile.figure_crossing_m)),
            "pace": float(1.0 + rng.uniform(-profile.figure_pace, profile.figure_pace))}


def strategy(profile: Profile, bias: dict[str, float], rng: np.random.Generator) -> dict[str, float]:
    """One demonstration's grasp-empty strategy: offsets [m, rad] about the script's, bias included."""
    u = lambda a: float(rng.uniform(-a, a))  # noqa: E731
    return {"grasp_m": bias["grasp_m"] + u(profile.grasp_height_m), "carry_m": bias["carry_m"] + u(profile.carry_height_m),
            "roll_rad": bias["roll_rad"] + u(profile.pour_roll_rad), "approach_m": u(profile.approach_m)}
