"""The teacher's imperfections: monotone warps, smooth hand deviations of the promised size."""

import numpy as np
import pytest

from lfd_sim.core.errors import InputError
from lfd_sim.teach.perturb import Perturbation, min_jerk, smooth_noise, time_warp


def test_time_warp_is_monotone_onto_and_bounded():
    u = np.linspace(0, 1, 2001)
    for seed in range(50):
        phi = time_warp(np.random.default_rng(seed), 0.35)(u)
        assert phi[0] == 0 and abs(phi[-1] - 1) < 1e-12
        assert np.all(np.diff(phi) > 0)
        assert np.abs(phi - u).max() <= 0.35 / np.pi + 1e-9


def test_smooth_noise_has_the_rms_and_no_high_frequencies():
    t = np.arange(0, 20, 0.01)
    x = smooth_noise(np.random.default_rng(1), t, 3, rms=0.006, max_freq=0.8)
    assert np.sqrt(np.mean(np.sum(x**2, axis=1))) == pytest.approx(0.006, rel=1e-9)
    spectrum = np.abs(np.fft.rfft(x, axis=0)) ** 2
    freqs = np.fft.rfftfreq(t.size, 0.01)
    assert spectrum[freqs > 1.2].sum() < 0.01 * spectrum.sum()


def test_min_jerk_ends():
    assert min_jerk(0.0) == 0 and min_jerk(1.0) == 1 and min_jerk(0.5) == pytest.approx(0.5)


def test_bad_perturbation_parameters():
    with pytest.raises(InputError, match="warp_amplitude"):
        Perturbation(warp_amplitude=1.5)
    with pytest.raises(InputError, match="hand_rms"):
        Perturbation(hand_rms=-1)
