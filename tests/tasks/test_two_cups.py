"""Two cups: the scorer on constructed states (the success and each failure reason, without a rollout),
the placements' bad input, and one end-to-end regression row of the thesis method at nominal."""

import mujoco
import numpy as np
import pytest

from lfd_sim import tasks
from lfd_sim.core.errors import InputError
from lfd_sim.sim.model import load_model
from lfd_sim.tasks.two_cups.scene import (CUPS, FIXED_PLACEMENT, REGIONS, Placement, check_placement, place_objects,
                                          sample_placement, trial_placements)
from lfd_sim.tasks.two_cups.score import AT_CUP_M, CupsMonitor, score, score_record


@pytest.fixture(scope="module")
def model():
    return load_model("two_cups")


def _state(model, balls_in_bin=("cup_a", "cup_b"), cup_xyz=None, tilt_deg=None):
    """The objects at the fixed placement, the arm at home; the balls of each cup in ``balls_in_bin``
    moved into the bin (a row on its floor), a cup moved to ``cup_xyz[name]`` (its base centre) and
    tilted about x by ``tilt_deg[name]``."""
    data = mujoco.MjData(model)
    place_objects(model, data, FIXED_PLACEMENT)
    monitor = CupsMonitor(model)
    bin_xy = FIXED_PLACEMENT.trash_xy
    for k, name in enumerate(CUPS):
        ids = monitor.ids[name]
        if name in balls_in_bin:
            for j, adr in enumerate(ids.ball_qpos):
                data.qpos[adr:adr + 3] = [bin_xy[0] - 0.07 + 0.0125 * j, bin_xy[1] - 0.03 + 0.06 * k, 0.013]
        if cup_xyz and name in cup_xyz:
            data.qpos[ids.cup_qpos:ids.cup_qpos + 3] = cup_xyz[name]
        if tilt_deg and name in tilt_deg:
            t = np.deg2rad(tilt_deg[name])
            data.qpos[ids.cup_qpos + 3:ids.cup_qpos + 7] = [np.cos(t / 2), np.sin(t / 2), 0.0, 0.0]
    mujoco.mj_forward(model, data)
    return data


def _lifted(model, cups=CUPS):
    monitor = CupsMonitor(model)
    for name in cups:
        monitor.cups[name].max_held_height = 0.1
    return monitor


def _verdict(model, data, monitor, diverged=None):
    s = score(model, data, monitor, FIXED_PLACEMENT, diverged=diverged)
    return s.success, s.failure, s.failed_cup


def test_both_cups_emptied_and_set_down_is_a_success(model):
    data = _state(model)
    s = score(model, data, _lifted(model), FIXED_PLACEMENT)
    assert (s.success, s.failure) == (True, None)
    assert [c.balls_in_trash for c in s.cups.values()] == [12, 12]
    record = score_record(s)
    assert set(tasks.get("two-cups").record_fields) <= set(record)
    assert _verdict(model, data, _lifted(model), diverged="bad qacc") == (False, "diverged", None)


def test_a_cup_never_lifted_is_a_missed_grasp_named_by_its_cup(model):
    data = _state(model)
    assert _verdict(model, data, _lifted(model, cups=("cup_a",))) == (False, "missed grasp", "cup_b")
    assert _verdict(model, data, CupsMonitor(model)) == (False, "missed grasp", "cup_a")
    s = score(model, data, _lifted(model, cups=("cup_a",)), FIXED_PLACEMENT)
    assert s.detail.startswith("cup b: ")


def test_a_cup_whose_balls_stay_out_of_the_bin_is_a_spill_or_a_slip(model):
    data = _state(model, balls_in_bin=("cup_a",))  # cup b's balls still in cup b
    assert _verdict(model, data, _lifted(model)) == (False, "spill outside", "cup_b")
    monitor = _lifted(model)
    monitor.cups["cup_b"].released_after_lift = True
    assert _verdict(model, data, monitor) == (False, "slip", "cup_b")


def test_a_drop_comes_before_a_collision_and_a_collision_before_a_spill(model):
    data = _state(model, balls_in_bin=())
    monitor = _lifted(model)
    monitor.collision = "link4 knocked cup b at t = 3.00 s"
    assert _verdict(model, data, monitor) == (False, "collision", None)
    monitor.cups["cup_b"].dropped = "the cup left the grip"
    assert _verdict(model, data, monitor) == (False, "dropped", "cup_b")


@pytest.mark.parametrize("xyz, tilt, failure", [
    ((0.0, 0.0, 0.03), 0.0, "not resting"),  # held up in the air (no pad on it: the arm is at home)
    ((0.0, 0.0, 0.01), 20.0, "tipped over"),
])
def test_a_cup_not_set_back_down_names_what_is_wrong(model, xyz, tilt, failure):
    at = np.append(FIXED_PLACEMENT.cup_b_xy, 0.0) + np.asarray(xyz)
    data = _state(model, cup_xyz={"cup_b": at}, tilt_deg={"cup_b": tilt})
    assert _verdict(model, data, _lifted(model)) == (False, failure, "cup_b")


def test_the_cups_touching_and_the_arm_knocking_a_cup_away_from_the_tcp_are_collisions(model):
    # cup b moved against cup a: their staves touch
    a = FIXED_PLACEMENT.cup_a_xy
    data = _state(model, cup_xyz={"cup_b": [a[0] + 0.066, a[1], 0.0]})
    mujoco.mj_forward(model, data)
    monitor = _lifted(model)
    monitor.observe(data)
    assert monitor.collision is not None and "cups touched" in monitor.collision
    # the arm at the teacher's start posture, cup a around its forearm (link3), the tcp 36 cm away
    from lfd_sim.sim.playback import at_rest

    q, gap = tasks.get("two-cups").start({})
    data = at_rest(model, q, gap)
    place_objects(model, data, FIXED_PLACEMENT)
    forearm = next(data.geom_xpos[g].copy() for g in range(model.ngeom)
                   if model.geom_bodyid[g] == model.body("link3").id and model.geom_contype[g])
    ids = CupsMonitor(model).ids["cup_a"]
    data.qpos[ids.cup_qpos:ids.cup_qpos + 3] = forearm - [0.0, 0.0, 0.045]
    mujoco.mj_forward(model, data)
    monitor = _lifted(model)
    monitor.observe(data)
    assert monitor.collision is not None and "link3 knocked cup a" in monitor.collision, monitor.collision
    assert _verdict(model, _state(model), monitor) == (False, "collision", None)
    # the fingers at a cup (the tcp within AT_CUP_M of its axis) are the hand at work, not a knock
    tcp = data.site_xpos[model.site("tcp").id].copy()
    data = at_rest(model, q, gap)
    place_objects(model, data, FIXED_PLACEMENT)
    data.qpos[ids.cup_qpos:ids.cup_qpos + 3] = [tcp[0], tcp[1] + 0.02, tcp[2] - 0.045]
    mujoco.mj_forward(model, data)
    monitor = _lifted(model)
    monitor.observe(data)
    assert monitor.collision is None and AT_CUP_M > 0.02


def test_placements_are_in_their_regions_apart_and_reproducible():
    rng = np.random.default_rng(0)
    for _ in range(200):
        p = sample_placement(rng)
        check_placement(p)
        assert all(REGIONS[n].contains(getattr(p, f"{n}_xy")) for n in REGIONS)
        assert np.linalg.norm(p.cup_a_xy - p.cup_b_xy) > 0.4
    task = tasks.get("two-cups")
    c = task.fixed_condition()
    task.check_condition(c)
    assert task.condition_at({n: np.asarray(c[f"{n}_xy"]) for n in REGIONS}) == c


def test_bad_placements_raise_naming_the_value():
    outside = FIXED_PLACEMENT._replace(cup_a_xy=np.array([0.30, 0.30]))
    with pytest.raises(InputError, match=r"cup_a position \[0.3, 0.3\] m is outside its region"):
        check_placement(outside)
    check_placement(outside, allow_outside=True)
    near = Placement(np.array([0.5, 0.05]), np.array([0.5, -0.03]), FIXED_PLACEMENT.trash_xy)
    with pytest.raises(InputError, match=r"cups \[0.5, 0.05\] and \[0.5, -0.03\] m are 8.0 cm apart"):
        check_placement(near, allow_outside=True)


def test_a_level_draws_each_objects_perception_and_keeps_the_bin_clear_of_both_cups():
    from lfd_sim.tasks.conditions import level
    from lfd_sim.tasks.tabletop.objects import BIN_OUTER_HALF, CUP_RADIUS, square_distance

    task = tasks.get("two-cups")

    class Demos:
        demos = ()

    hard = level("hard")
    conds = task.conditions(20, 0, Demos(), hard)
    assert conds == task.conditions(20, 0, Demos(), hard)  # the same seed, the same conditions
    for c in conds:
        assert {f"perceived_{n}_xy" for n in task.objects} <= set(c)
        half = BIN_OUTER_HALF * c["bin_size_scale"]
        for cup in CUPS:
            assert square_distance(c[f"{cup}_xy"], c["trash_xy"], half, c["trash_yaw_rad"]) >= CUP_RADIUS * c["cup_size_scale"]
    model = task.play_model(conds[0])
    for cup in CUPS:  # both cups scaled alike
        assert model.body_mass[model.body(cup).id] == pytest.approx(0.06 * conds[0]["cup_mass_scale"])
    a, b = trial_placements(3, 1, Demos()), trial_placements(3, 1, Demos())
    assert all(np.array_equal(u, v) for p, q in zip(a, b) for u, v in zip(p, q))


# --- one end-to-end regression row: the thesis method at nominal ------------------------------------
# Measured (lfd_sim/tasks/two_cups/page.md): full at nominal 4/4 over 2 demonstration sets of 4 demonstrations
# (2 trials each; task-only also 4/4, gmr and joint-only 0/4); and 4/4 on trials 0-3 of seed 2 learnt
# from the registry tests' two demonstrations (conftest's ``recorded("two-cups", 2, 2)``, the set this row
# reads, so the suite records two-cups' 41 s demonstrations once: `experiments/evaluate.py --task
# two-cups --methods full --trials 4 --seed 2 --demos that.npz`). Here: its trials 0 and 1. Asserted: at
# least FULL_NOMINAL_FLOOR of them, a margin of 50 points under the measured 100%: on 2 trials one unlucky
# placement must not fail CI, both failing is a broken pipeline (a two-cups trial costs about 20 s of one
# core, so 2 trials are the row's budget).
FULL_NOMINAL_FLOOR = 0.5


@pytest.mark.slow
@pytest.mark.filterwarnings("ignore:only 2 demonstrations")
def test_full_at_nominal_keeps_its_measured_rate(tmp_path, recorded):
    from lfd_sim.eval.harness import EvalConfig, evaluate

    demos = str(recorded("two-cups", 2, 2))
    result = evaluate(EvalConfig(task="two-cups", methods=("full",), trials=2, seed=2, demos=demos, workers=1),
                      tmp_path, plots=False, log=lambda s: None)
    full = result.summary["methods"]["full"]
    assert full["rate"] >= FULL_NOMINAL_FLOOR, full["failures"]
    assert all(r["cup_a_lifted"] and r["cup_b_lifted"] for r in result.records if r["success"])
