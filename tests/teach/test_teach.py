"""Scripted teachers: determinism, the promised perturbations, demonstrations that do the task."""

import numpy as np
import pytest

from lfd_sim.tasks.figure_eight.score import FigureEight, score_path
from lfd_sim.tasks.figure_eight import teacher as figure_eight
from lfd_sim.tasks.grasp_empty import teacher as grasp_empty
from lfd_sim.data.demofile import load_demonstrations, save_demonstrations
from lfd_sim.teach.hand import Perturbation


@pytest.fixture(scope="module")
def f8():
    return figure_eight.demonstrations(4, seed=0)


def test_same_seed_same_file_different_seed_differs(tmp_path, f8):
    a = save_demonstrations(tmp_path / "a.npz", f8)
    b = save_demonstrations(tmp_path / "b.npz", figure_eight.demonstrations(4, seed=0))
    assert a.read_bytes() == b.read_bytes()
    other = figure_eight.demonstrations(1, seed=1)
    assert not np.array_equal(other.demos[0].joints[:50], f8.demos[0].joints[:50])
    assert load_demonstrations(a) == f8


def test_figure_eight_demos_follow_the_curve_and_cover_both_lobes(f8):
    task = FigureEight()
    for d in f8.demos:
        s = score_path(d.tcp_pos, task)
        assert s.max_error_m < 0.02  # within a couple of centimetres everywhere
        assert s.hausdorff_m < 0.02  # and the whole curve is drawn: both lobes
        y = d.tcp_pos[:, 1] - task.centre[1]
        assert y.max() > 0.8 * task.half_length and y.min() < -0.8 * task.half_length


def test_perturbations_fall_in_the_promised_ranges(f8):
    p = Perturbation()
    task = FigureEight()
    durations = []
    for d in f8.demos:
        r = d.perturbation
        assert 0 <= r["delay_s"] <= p.max_delay
        assert task.duration * (1 - p.duration_jitter) <= r["duration_s"] <= task.duration * (1 + p.duration_jitter)
        assert r["max_warp_shift"] <= p.warp_amplitude / np.pi + 1e-9
        assert 0.3 * p.hand_rms < r["hand_rms_m"] <= p.hand_rms + 1e-9  # the envelope fades it at the ends
        durations.append(d.duration)
        # encoder noise: the second difference of a smooth 100 Hz signal is tiny; of white noise, sqrt(6) sigma
        sigma = np.std(np.diff(d.joints[:, 4], 2)) / np.sqrt(6)
        assert 0.7 * p.encoder_noise < sigma < 1.3 * p.encoder_noise
    # timing differs between demonstrations by several percent of their length
    assert (max(durations) - min(durations)) / np.mean(durations) > 0.02


def test_joint_speed_limit_respected(f8):
    for d in f8.demos:
        speed = np.abs(np.diff(d.joints, axis=0)).max(axis=0) * f8.rate_hz
        assert speed.max() < np.deg2rad(90) * 1.1  # encoder noise adds a little to finite differences


@pytest.mark.slow
def test_grasp_teacher_succeeds_over_a_batch_of_placements():
    demos = grasp_empty.demonstrations(3, seed=5)
    for d in demos.demos:
        assert d.outcome["lifted"] and d.outcome["success"], d.outcome
        assert d.outcome["balls_in_trash"] >= 0.8 * d.outcome["balls_total"]
    cups = np.array([d.objects["cup"] for d in demos.demos])
    assert np.ptp(cups[:, :2], axis=0).max() > 0.01  # each at its own placement


def test_worker_count_does_not_change_the_demonstrations(f8):
    one = figure_eight.demonstrations(4, seed=0, workers=1)
    assert one == f8  # f8 was recorded in two forked workers
