"""The condition levels (lfd_sim.tasks.conditions): data, knobs, realisation per trial, no leaks."""

import json

import numpy as np
import pytest

from lfd_sim import tasks
from lfd_sim.core.errors import InputError
from lfd_sim.tasks import conditions as cond
from lfd_sim.tasks.grasp_empty import NOVELTY, trial_placements


def test_the_levels_are_named_and_nominal_is_the_ideal_testbed():
    assert set(cond.LEVELS) == {"nominal", "realistic", "hard"}
    assert cond.NOMINAL == cond.Level() and not cond.NOMINAL.varies_robot
    for name, lv in cond.LEVELS.items():
        assert lv.name == name
        assert set(lv.to_dict()) == {"name", *cond.KNOBS}
        assert cond.from_dict(lv.to_dict()) == lv


def test_set_changes_one_knob_and_renames_the_level():
    lv = cond.level("hard", ["perception_sigma_m=0.004"])
    assert lv.perception_sigma_m == 0.004 and lv.gravcomp == cond.HARD.gravcomp
    assert lv.name == "hard+perception_sigma_m=0.004"
    assert cond.level("realistic") is cond.REALISTIC


@pytest.mark.parametrize("settings, words", [(["foo=1"], "unknown knob 'foo'"), (["gravcomp=3"], "[0.0, 1.0]"),
                                             (["gravcomp=x"], "expected a number"), (["gravcomp"], "knob=value")])
def test_bad_knobs_and_values_name_the_valid_ones(settings, words):
    with pytest.raises(InputError) as exc:
        cond.level("nominal", settings)
    assert words in str(exc.value)
    if "unknown" in words:
        assert "perception_sigma_m" in str(exc.value)


def test_unknown_level_names_the_levels():
    with pytest.raises(InputError, match="nominal"):
        cond.level("brutal")


class _Demo:
    def __init__(self, cup, trash):
        self.objects = {"cup": np.append(cup, 0.0), "trash": np.append(trash, 0.0)}


class _Demos:
    def __init__(self, demos):
        self.demos = demos


def _fake_demos(seed=5):
    from lfd_sim.tasks.grasp_empty import sample_placement

    rng = np.random.default_rng(seed)
    return _Demos([_Demo(*sample_placement(rng)) for _ in range(4)])


def test_nominal_adds_nothing_to_a_condition():
    demos = _fake_demos()
    g = tasks.get("grasp-empty")
    assert g.conditions(5, 0, demos, cond.NOMINAL) == g.conditions(5, 0, demos)
    assert all(set(c) == {"cup_xy", "trash_xy"} for c in g.conditions(5, 0, demos, cond.NOMINAL))
    f = tasks.get("figure-eight")
    assert f.conditions(3, 0, 4, cond.NOMINAL) == f.conditions(3, 0, 4)


def test_a_level_never_moves_a_placement_and_is_reproducible_as_json():
    demos = _fake_demos()
    g = tasks.get("grasp-empty")
    base = g.conditions(6, 0, demos)
    hard = g.conditions(6, 0, demos, cond.HARD)
    assert [{k: c[k] for k in ("cup_xy", "trash_xy")} for c in hard] == base
    assert json.loads(json.dumps(hard)) == hard == g.conditions(6, 0, demos, cond.HARD)
    assert hard != g.conditions(6, 1, demos, cond.HARD)
    assert all(abs(c["trash_yaw_rad"]) <= np.deg2rad(45) and c["gravcomp"] == 0.0 for c in hard)
    # the method is told the perceived positions, the physics keeps the true ones
    told = g.objects_for(hard[0])["cup"][:2]
    assert np.allclose(told, hard[0]["perceived_cup_xy"]) and not np.allclose(told, hard[0]["cup_xy"])


def test_the_novelty_rule_keeps_cup_and_bin_3_cm_from_every_demonstrated_one():
    demos = _fake_demos(seed=987)
    for p in trial_placements(40, 987, True, demos):
        for d in demos.demos:
            assert np.linalg.norm(p.cup_xy - d.objects["cup"][:2]) >= NOVELTY
            assert np.linalg.norm(p.trash_xy - d.objects["trash"][:2]) >= NOVELTY


def test_the_played_model_is_a_copy_and_the_planner_stays_nominal():
    g = tasks.get("grasp-empty")
    model, kin = g.model(), g.kinematics()
    before = (model.body_pos.copy(), model.qpos0.copy(), model.body_gravcomp.copy(), model.geom_size.copy(),
              model.body_quat.copy(), model.geom_friction.copy(), model.body_mass.copy())
    c = g.conditions(1, 0, _fake_demos(), cond.level("hard", ["bin_size_rel=0.1", "cup_size_rel=0.05"]))[0]
    played = g.play_model(c)
    assert played is not model
    after = (model.body_pos, model.qpos0, model.body_gravcomp, model.geom_size, model.body_quat, model.geom_friction,
             model.body_mass)
    assert all(np.array_equal(a, b) for a, b in zip(before, after))
    assert not np.array_equal(played.qpos0, model.qpos0) and not np.array_equal(played.body_pos, model.body_pos)
    assert np.all(played.body_gravcomp == 0.0)
    assert kin.model is not played
    assert g.play_model(g.conditions(1, 0, _fake_demos())[0]) is model  # nominal: the task's own


def test_figure_eight_gets_calibration_and_dynamics_but_no_perception():
    f = tasks.get("figure-eight")
    (c,) = f.conditions(1, 0, 4, cond.HARD)
    assert set(c) == {"demo_seed", "n_demos", *cond.ROBOT_KEYS}


def test_timing_score_finds_a_constant_shift():
    from lfd_sim.tasks.figure_eight import FigureEight, timing_score

    curve = FigureEight()
    t = np.arange(0.0, 8.0, 0.01)
    late = curve.point(np.clip((t - 0.4) / curve.duration, 0, 1))
    s = timing_score(t, late, curve)
    assert abs(s.shift_s - 0.4) < 0.011 and s.rms_m < 1e-3
    fast = curve.point(np.clip(t / (0.7 * curve.duration), 0, 1))  # right shape, wrong pace
    assert timing_score(t, fast, curve).rms_m > 0.02
