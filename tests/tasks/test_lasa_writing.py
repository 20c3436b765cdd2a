"""The LASA writing task: the plane's mapping, the DTW-RMS score, and the command end to end."""

import json

import numpy as np
import pytest

from lfd_sim.core.cli import run
from lfd_sim.tasks.lasa_writing.task import dtw_rms
from lfd_sim.tasks.lasa_writing.teacher import WritingPlane


def test_the_plane_fits_every_stroke_inside_its_box_and_maps_back():
    rng = np.random.default_rng(0)
    strokes = [rng.normal(size=(50, 2)) * [30.0, 10.0] - [20.0, 0.0] for _ in range(3)]
    plane = WritingPlane().fit(strokes)
    world = np.concatenate([plane.to_world(s) for s in strokes])
    assert np.allclose(world[:, 0], plane.x)
    span = world[:, 1:].max(axis=0) - world[:, 1:].min(axis=0)
    assert span.max() == pytest.approx(plane.box)  # the longer side fills the box, the aspect ratio is kept
    back = plane.to_plane(plane.to_world(strokes[0]))
    assert np.allclose(back, (strokes[0] - plane.origin) * plane.scale)
    with pytest.raises(Exception, match="do not move"):
        WritingPlane().fit([np.zeros((5, 2))])


def test_dtw_rms_is_zero_for_the_same_path_and_ignores_the_pace():
    t = np.linspace(0, 1, 300)
    a = np.column_stack([t, np.sin(3 * t)])
    slow = np.column_stack([t**2, np.sin(3 * t**2)])  # the same curve at another pace
    assert dtw_rms(a, a) == 0.0
    assert dtw_rms(a, slow) < 0.01 < dtw_rms(a, a + [0.0, 0.05])


@pytest.mark.slow
def test_the_command_writes_a_shape_and_scores_it(tmp_path):
    from lfd_sim.commands.lasa_writing import main

    assert run(lambda a: main(a), ["--shape", "Sshape", "--held-out", "3", "--out", str(tmp_path), "--no-video"]) == 0
    m = json.loads((tmp_path / "metrics.json").read_text())
    assert m["shape"] == "Sshape" and m["held_out"] == 3 and (tmp_path / "writing.png").is_file()
    assert 0 < m["rms_to_mean_m"] < m["rms_to_held_out_m"] < 0.05  # near what it learned, not far from the person
    assert run(lambda a: main(a), ["--shape", "Bogus", "--out", str(tmp_path)]) == 1
