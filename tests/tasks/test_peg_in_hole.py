"""Peg in hole's scorer on constructed states (the success and each failure reason, without a rollout),
its placements' bad input and determinism."""

import mujoco
import numpy as np
import pytest
from rollouts import pose_free_body  # tests/rollouts.py

from lfd_sim import InputError, tasks
from lfd_sim.sim.model import geom_id, load_model
from lfd_sim.tasks.peg_in_hole.scene import (BLOCK_TOP, FIXED_PLACEMENT, HOLE_RADIUS, Placement, check_placement,
                                     place_objects, trial_placements)
from lfd_sim.tasks.peg_in_hole.score import DROP_FLOOR, INSERT_DEPTH, PegMonitor, score

PEG_XY, BLOCK_XY = FIXED_PLACEMENT.peg_xy, FIXED_PLACEMENT.block_xy
YAW = 0.3  # [rad] the block turned, so that its frame is not the world's


@pytest.fixture(scope="module")
def model():
    return load_model("peg_hole")


def _state(model, xyz, tilt_deg=0.0, block_xy=BLOCK_XY, yaw=YAW):
    """The peg's bottom centre at ``xyz``, tilted about x; the block at ``block_xy`` turned by ``yaw``; the arm at home."""
    data = mujoco.MjData(model)
    place_objects(model, data, Placement(PEG_XY, np.asarray(block_xy, dtype=float), yaw))
    pose_free_body(model, data, "peg", xyz, tilt_deg)
    mujoco.mj_forward(model, data)
    return data


def _lifted(model):
    monitor = PegMonitor(model)
    monitor.max_held_height = 0.1
    return monitor


def _verdict(model, data, monitor, diverged=None):
    s = score(model, data, monitor, PEG_XY, BLOCK_XY, YAW, diverged=diverged)
    return s.success, s.failure


def _in_block(dx, dy, z):
    """A point ``(dx, dy)`` [m] from the hole's axis in the turned block's frame, at height ``z``."""
    c, s = np.cos(YAW), np.sin(YAW)
    return [BLOCK_XY[0] + c * dx - s * dy, BLOCK_XY[1] + s * dx + c * dy, z]


def test_a_peg_released_at_the_bottom_of_the_hole_is_a_success(model):
    down = _state(model, _in_block(0.001, 0.0, 0.0))
    assert _verdict(model, down, _lifted(model)) == (True, None)
    just = _state(model, _in_block(0.0, 0.0, BLOCK_TOP - INSERT_DEPTH - 1e-4))  # 2 cm in: the rule's edge
    assert _verdict(model, just, _lifted(model)) == (True, None)
    assert _verdict(model, down, PegMonitor(model)) == (False, "missed grasp")  # never lifted
    assert _verdict(model, down, _lifted(model), diverged="bad qacc") == (False, "diverged")


@pytest.mark.parametrize("where, tilt, failure", [
    ((0.0, 0.0, BLOCK_TOP - 0.01), 0.0, "jammed"),  # 1 cm in: stuck part way
    ((0.0, 0.018, BLOCK_TOP - 0.001), 6.0, "jammed"),  # on the chamfer, leaning
    ((0.031, 0.0, BLOCK_TOP), 0.0, "missed hole"),  # standing on the top face beside the mouth
    ((0.0, -0.03, BLOCK_TOP + 0.015), 90.0, "missed hole"),  # lying across the top face
    ((0.0, 0.12, 0.0), 0.0, "not inserted"),  # standing on the table beside the block
    ((0.0, 0.0, BLOCK_TOP + 0.03), 0.0, "not inserted"),  # in the air over the hole
])
def test_the_final_state_names_where_the_peg_ended(model, where, tilt, failure):
    data = _state(model, _in_block(*where), tilt)
    assert _verdict(model, data, _lifted(model)) == (False, failure)


def test_inserted_means_inside_the_hole_and_deep_enough(model):
    s = score(model, _state(model, _in_block(HOLE_RADIUS + 0.002, 0.0, 0.0)), _lifted(model), PEG_XY, BLOCK_XY, YAW)
    assert not s.success and s.offset_m > HOLE_RADIUS  # deep, but not in the hole (through the wall)
    s = score(model, _state(model, _in_block(0.0, 0.0, 0.0)), _lifted(model), PEG_XY, BLOCK_XY, YAW)
    assert s.depth_m == pytest.approx(BLOCK_TOP) and s.offset_m == pytest.approx(0.0, abs=1e-12)


def test_a_peg_that_leaves_the_grip_in_the_air_is_dropped(model):
    monitor = _lifted(model)
    monitor._grasp_point = np.zeros(3)  # the grasp point at the peg's bottom centre
    data = _state(model, [*PEG_XY, DROP_FLOOR + 0.05])  # far from the tcp, well above the block
    monitor.observe(data)
    assert monitor.dropped is not None and "left the grip" in monitor.dropped
    assert _verdict(model, data, monitor)[1] == "dropped"
    low = _lifted(model)  # let go in the mouth: it drops into the hole, not a drop
    low._grasp_point = np.zeros(3)
    low.observe(_state(model, _in_block(0.0, 0.0, BLOCK_TOP - 0.005)))
    assert low.dropped is None
    tipping = _lifted(model)  # set down on the top face, tipping off its edge: its centre 1.5 cm up, its rim not
    tipping._grasp_point = np.zeros(3)
    data = _state(model, _in_block(0.035, 0.0, BLOCK_TOP + 0.0148 + 0.002), 80.0)
    assert not tipping.supported(data) and data.xpos[model.body("peg").id][2] > DROP_FLOOR
    tipping.observe(data)
    assert tipping.dropped is None


def test_the_arm_on_the_block_is_a_collision_and_a_pad_on_the_peg_is_no_release():
    model = load_model("peg_hole")
    data = _state(model, _in_block(0.0, 0.0, 0.0), yaw=0.0)
    pad = data.geom_xpos[geom_id(model, "pad_left")].copy()
    data = _state(model, _in_block(0.0, 0.0, 0.0), block_xy=pad[:2] - [0.0, 0.03], yaw=0.0)
    model.body_pos[model.body("block").id, 2] = pad[2] - 0.02  # a frame box of the block around the pad
    mujoco.mj_forward(model, data)
    monitor = _lifted(model)
    monitor.observe(data)
    assert monitor.collision is not None and "block" in monitor.collision, monitor.collision
    held = load_model("peg_hole")
    d = _state(held, [0.0, 0.0, 0.0])
    pad = d.geom_xpos[geom_id(held, "pad_left")]
    d = _state(held, [pad[0], pad[1] + 0.015, pad[2] - 0.05])  # the peg's side against the left pad
    assert _verdict(held, d, _lifted(held)) == (False, "not released")


def test_placements_outside_the_regions_are_refused_by_name():
    check_placement(FIXED_PLACEMENT)
    with pytest.raises(InputError, match=r"peg position \[0\.1, 0\.0\] m is outside its region"):
        check_placement(FIXED_PLACEMENT._replace(peg_xy=np.array([0.1, 0.0])))
    with pytest.raises(InputError, match=r"block position \[0\.53, 0\.3\] m is outside its region.*yaw -45 to 45"):
        check_placement(FIXED_PLACEMENT._replace(block_xy=np.array([0.53, 0.3])))
    with pytest.raises(InputError, match="block yaw 60.0 deg is outside its range"):
        check_placement(FIXED_PLACEMENT._replace(block_yaw=np.deg2rad(60.0)))
    check_placement(FIXED_PLACEMENT._replace(block_yaw=np.deg2rad(60.0)), allow_outside=True)
    task = tasks.get("peg-in-hole")
    with pytest.raises(InputError, match="peg position"):
        task.check_condition(task.condition_at({"peg": [0.1, 0.0], "block": BLOCK_XY}))


def test_new_placements_are_seeded_and_turn_the_block():
    from lfd_sim.data.demofile import DemonstrationSet  # noqa: F401  (only the demos' objects are read)

    class _Demos:  # two demonstrated placements, as a set's objects and realised values hold them
        demos = [type("D", (), {"objects": {"peg": np.append(PEG_XY, 0.0), "block": np.append(BLOCK_XY, 0.0)},
                                "perturbation": {"block_yaw_rad": 0.0}})()]

    a, b, c = trial_placements(6, 0, _Demos), trial_placements(6, 0, _Demos), trial_placements(6, 1, _Demos)
    assert all(np.array_equal(p.peg_xy, q.peg_xy) and p.block_yaw == q.block_yaw for p, q in zip(a, b))
    assert any(not np.array_equal(p.block_xy, q.block_xy) for p, q in zip(a, c))
    assert len({round(p.block_yaw, 6) for p in a}) == 6 and all(abs(p.block_yaw) <= np.pi / 4 for p in a)
    assert all(np.linalg.norm(p.peg_xy - PEG_XY) >= 0.03 and np.linalg.norm(p.block_xy - BLOCK_XY) >= 0.03 for p in a)
