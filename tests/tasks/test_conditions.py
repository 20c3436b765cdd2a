"""The condition levels (lfd_sim.tasks.conditions): data, knobs, realisation per trial, no leaks."""

import copy
import json

import numpy as np
import pytest

from lfd_sim import tasks
from lfd_sim.core.errors import InputError
from lfd_sim.tasks import conditions as cond
from lfd_sim.tasks.grasp_empty.task import NOVELTY, trial_placements


def test_the_levels_are_named_and_nominal_is_the_ideal_testbed():
    assert set(cond.LEVELS) == {"nominal", "realistic", "hard", "perturbed"}
    assert cond.NOMINAL == cond.Level() and not cond.NOMINAL.varies_robot
    for name, lv in cond.LEVELS.items():
        assert lv.name == name
        # a level without perturbations writes the dict it wrote before they existed
        assert set(lv.to_dict()) == {"name", "teacher", *cond.KNOBS, *(cond.PERTURBATION_KNOBS if lv.perturbs else ())}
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


def test_the_teacher_is_a_knob_of_the_level():
    assert cond.REALISTIC.teacher == "okay" and cond.HARD.teacher == "worse" and cond.NOMINAL.teacher == "proficient"
    assert cond.level("nominal", ["teacher=mixed"]).teacher == "mixed"
    with pytest.raises(InputError, match="proficient"):
        cond.level("nominal", ["teacher=sloppy"])
    assert tasks.get("grasp-empty").teacher_options(cond.NOMINAL) == {}
    assert tasks.get("grasp-empty").teacher_options(cond.HARD) == {"profile": "worse"}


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
    from lfd_sim.tasks.grasp_empty.task import sample_placement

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
    assert set(c) == {"demo_seed", "n_demos", "profile", *cond.ROBOT_KEYS}


def test_timing_score_finds_a_constant_shift():
    from lfd_sim.tasks.figure_eight.score import FigureEight, timing_score

    curve = FigureEight()
    t = np.arange(0.0, 8.0, 0.01)
    late = curve.point(np.clip((t - 0.4) / curve.duration, 0, 1))
    s = timing_score(t, late, curve)
    assert abs(s.shift_s - 0.4) < 0.011 and s.rms_m < 1e-3
    fast = curve.point(np.clip(t / (0.7 * curve.duration), 0, 1))  # right shape, wrong pace
    assert timing_score(t, fast, curve).rms_m > 0.02


def test_profiles_are_seeded_data_and_proficient_is_todays_teacher():
    from lfd_sim.teach import profiles

    assert profiles.PROFICIENT.to_dict() == profiles.Profile("proficient").to_dict()
    assert [op.name for op in profiles.operators("mixed")] == ["proficient", "okay", "worse"]
    with pytest.raises(InputError, match="mixed"):
        profiles.operators("sloppy")
    for p in (profiles.OKAY, profiles.WORSE):
        assert p.careful_hand > 0  # never zero in the careful phases
        assert p.segment_speed <= 0.5
        b = profiles.operator_bias(p, 0, 1)
        assert b == profiles.operator_bias(p, 0, 1) != profiles.operator_bias(p, 1, 1)
        st = profiles.strategy(p, b, np.random.default_rng(0))
        assert abs(st["grasp_m"] - b["grasp_m"]) <= p.grasp_height_m and abs(st["approach_m"]) <= p.approach_m


def test_a_figure_eight_operator_records_its_profile_and_bias():
    f = tasks.get("figure-eight")
    demos = f.demonstrations(2, seed=3, profile="mixed", workers=1)
    t = demos.task_params["teacher"]
    assert t["profile"] == "mixed" and t["operator_of_demo"] == ["proficient", "okay"]
    today = f.demonstrations(2, seed=3, workers=1)
    assert "teacher" not in today.task_params
    assert today.demos[1].joints.shape != demos.demos[1].joints.shape  # the okay operator paces the eight their own way
    (c,) = f.conditions(1, 0, 2, cond.HARD)
    assert c["profile"] == "worse"


@pytest.mark.parametrize("scale", [0.9, 1.0, 1.1, 1.2])
def test_a_resized_cup_stays_closed(scale):
    """Each stave's outer corner lies on its neighbour (within 0.05 mm), at every size the knob allows:
    staves that kept their width left grooves between them (1 mm at 1.09), which the pads sank into."""
    import mujoco

    from lfd_sim.sim.model import body_id
    from lfd_sim.tasks.tabletop.objects import apply_objects

    g = tasks.get("grasp-empty")
    model = copy.deepcopy(g.model())
    apply_objects(model, {"cup_size_scale": scale})
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    cup = body_id(model, "cup")
    staves = [i for i in np.flatnonzero(model.geom_bodyid == cup) if model.geom_type[i] == mujoco.mjtGeom.mjGEOM_BOX]
    assert len(staves) == 16
    for a, b in zip(staves, staves[1:] + staves[:1]):
        ha, hb = model.geom_size[a], model.geom_size[b]
        assert np.isclose(ha[0], 0.002) and np.isclose(ha[1], 0.0066 * scale)  # thickness kept, width scaled
        ra, rb = data.geom_xmat[a].reshape(3, 3), data.geom_xmat[b].reshape(3, 3)
        corner = data.geom_xpos[a] + ra @ np.array([ha[0], ha[1], 0.0])  # outer face, towards b
        local = rb.T @ (corner - data.geom_xpos[b])
        outside = np.maximum(np.abs(local[:2]) - hb[:2], 0.0)
        assert np.linalg.norm(outside) < 5e-5, (scale, outside)


@pytest.mark.parametrize("scene", ["cup_trash", "cup_coaster_wall", "peg_hole", "two_cups"])
def test_refitting_a_compiled_scenes_collision_boxes_gives_them_back(scene):
    from lfd_sim.sim.model import load_model, refit_bvh

    model = load_model(scene)
    compiled = model.bvh_aabb.copy()
    for body in range(model.nbody):
        refit_bvh(model, body)
    assert np.allclose(model.bvh_aabb, compiled, rtol=0, atol=1e-12)


def test_resized_fits_a_boxs_and_a_cylinders_bounds_and_refuses_other_geoms():
    """Shrunk back to their compiled sizes, a stave (box) and the cup's bottom (cylinder) get their compiled
    bounding box and sphere back; a ball (a sphere) is refused, naming it, rather than left stale."""
    from lfd_sim.core.errors import ModelError
    from lfd_sim.sim.model import body_id, load_model, resized

    model = load_model("cup_trash")
    cup, ball = body_id(model, "cup"), body_id(model, "ball00")
    geoms = np.flatnonzero(model.geom_bodyid == cup)
    compiled = model.geom_aabb[geoms].copy(), model.geom_rbound[geoms].copy(), model.bvh_aabb.copy()
    model.geom_aabb[geoms] *= 2
    model.geom_rbound[geoms] *= 2
    resized(model, geoms)
    assert np.allclose(model.geom_aabb[geoms], compiled[0], rtol=0, atol=1e-12)
    assert np.allclose(model.geom_rbound[geoms], compiled[1], rtol=0, atol=1e-12)
    assert np.allclose(model.bvh_aabb, compiled[2], rtol=0, atol=1e-12)
    with pytest.raises(ModelError, match=r"geom \d+ is a mjGEOM_SPHERE; expected a box or a cylinder"):
        resized(model, model.body_geomadr[ball])


@pytest.mark.parametrize("scale", [1.05, 1.2])
def test_a_grown_cup_is_touched_at_its_wall_not_a_millimetre_inside(scale):
    """A ball set against the outside of a grown cup, 0.2 mm into a stave, makes a contact at once. With
    the collision tree's boxes left as compiled the cup's stood 1-7 mm inside its grown wall: nothing met
    it there, the pads closed through a stave and squeezed it with 200-280 N (drops, two blow-ups)."""
    import mujoco

    from lfd_sim.sim.model import body_id
    from lfd_sim.tasks.tabletop.objects import apply_objects

    model = copy.deepcopy(tasks.get("grasp-empty").model())
    apply_objects(model, {"cup_size_scale": scale})
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    cup, ball = body_id(model, "cup"), body_id(model, "ball00")
    outer = 0.031 * scale + 0.002  # a stave's outer face from the cup's axis [m]
    radius = float(model.geom_size[model.body_geomadr[ball]][0])
    axis = data.xpos[cup]
    jnt = model.body_jntadr[ball]
    # the first stave faces +x in the cup's frame: the ball on that line, at mid height, 0.2 mm in
    data.qpos[model.jnt_qposadr[jnt]:model.jnt_qposadr[jnt] + 3] = axis + data.xmat[cup].reshape(3, 3) @ [outer + radius - 2e-4, 0.0, 0.045]
    mujoco.mj_forward(model, data)
    staves = set(np.flatnonzero(model.geom_bodyid == cup))
    touching = [c for c in data.contact[:data.ncon] if model.body_geomadr[ball] in (c.geom1, c.geom2)
                and ({c.geom1, c.geom2} & staves)]
    assert touching and min(c.dist for c in touching) == pytest.approx(-2e-4, abs=5e-5)
