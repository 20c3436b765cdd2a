"""Pick and place's scorer on constructed states (the success and each failure reason, without a rollout),
the wall's reach, and one end-to-end regression row per task of the thesis method at nominal."""

import mujoco
import numpy as np
import pytest
from rollouts import pose_free_body  # tests/rollouts.py

from lfd_sim.sim.model import geom_id, load_model
from lfd_sim.tasks.pick_place.scene import COASTER_TOP, FIXED_PLACEMENT, place_objects, place_wall
from lfd_sim.tasks.pick_place.score import DROP_FLOOR, PlaceMonitor, score

CUP_XY, COASTER_XY = FIXED_PLACEMENT.cup_xy, FIXED_PLACEMENT.coaster_xy


@pytest.fixture(scope="module")
def model():
    return load_model("cup_coaster")


def _state(model, xyz, tilt_deg=0.0, coaster_xy=COASTER_XY):
    """The cup at ``xyz`` (its base centre) tilted about x, the coaster at ``coaster_xy``, the arm at home."""
    data = mujoco.MjData(model)
    place_objects(model, data, FIXED_PLACEMENT._replace(coaster_xy=np.asarray(coaster_xy)))
    pose_free_body(model, data, "cup", xyz, tilt_deg)
    mujoco.mj_forward(model, data)
    return data


def _lifted(model):
    monitor = PlaceMonitor(model)
    monitor.max_held_height = 0.1
    return monitor


def _verdict(model, data, monitor, diverged=None):
    s = score(model, data, monitor, CUP_XY, COASTER_XY, diverged=diverged)
    return s.success, s.failure


def test_a_cup_upright_on_the_coaster_and_released_is_a_success(model):
    on = _state(model, [*(COASTER_XY + [0.01, 0.0]), COASTER_TOP])
    assert _verdict(model, on, _lifted(model)) == (True, None)
    assert _verdict(model, on, PlaceMonitor(model)) == (False, "missed grasp")  # never lifted
    assert _verdict(model, on, _lifted(model), diverged="bad qacc") == (False, "diverged")


@pytest.mark.parametrize("xyz, tilt, failure", [
    ((0.02, 0.0, COASTER_TOP), 0.0, "off target"),  # 2 cm from the centre, upright on the coaster
    ((0.0, 0.0, COASTER_TOP + 0.02), 0.0, "not resting"),  # in the air above it
    ((0.0, 0.0, COASTER_TOP + 0.006), 15.0, "tipped over"),
])
def test_the_final_state_names_what_went_wrong(model, xyz, tilt, failure):
    data = _state(model, [COASTER_XY[0] + xyz[0], COASTER_XY[1] + xyz[1], xyz[2]], tilt)
    assert _verdict(model, data, _lifted(model)) == (False, failure)


def test_a_cup_that_leaves_the_grip_in_the_air_is_dropped(model):
    monitor = _lifted(model)
    monitor._grasp_point = np.zeros(3)  # the grasp point at the cup's base centre
    data = _state(model, [*CUP_XY, DROP_FLOOR + 0.05])  # far from the tcp, well above the table
    monitor.observe(data)
    assert monitor.dropped is not None and "left the grip" in monitor.dropped
    assert _verdict(model, data, monitor)[1] == "dropped"
    low = _lifted(model)
    low._grasp_point = np.zeros(3)
    low.observe(_state(model, [*COASTER_XY, COASTER_TOP]))  # let go where it stands: no drop
    assert low.dropped is None
    tilted = _lifted(model)  # tilted 40 deg, its base's rim on the coaster: pushed in the grip, not fallen
    tilted._grasp_point = np.zeros(3)
    t, r = np.deg2rad(40.0), 0.033
    data = _state(model, [COASTER_XY[0], COASTER_XY[1] + r * np.cos(t), COASTER_TOP + r * np.sin(t) - 5e-4], 40.0)
    assert tilted.supported(data) and tilted.bottom_height(data) > DROP_FLOOR
    tilted.observe(data)
    assert tilted.dropped is None


def test_a_pad_on_the_coaster_is_a_collision_and_a_pad_on_the_cup_is_no_release(model):
    data = _state(model, [*COASTER_XY, COASTER_TOP])
    pad = data.geom_xpos[geom_id(model, "pad_left")].copy()
    moved = load_model("cup_coaster")
    moved_data = _state(moved, [*COASTER_XY, COASTER_TOP], coaster_xy=pad[:2])
    moved.body_pos[moved.body("coaster").id, 2] = pad[2] - COASTER_TOP / 2  # the disc around the pad
    mujoco.mj_forward(moved, moved_data)
    monitor = _lifted(moved)
    monitor.observe(moved_data)
    assert monitor.collision is not None and "coaster" in monitor.collision
    held = _state(model, [pad[0], pad[1] + 0.031, pad[2] - 0.045])  # a stave against the left pad
    assert _verdict(model, held, _lifted(model)) == (False, "not released")


def test_the_cup_on_the_wall_is_a_collision():
    model = load_model("cup_coaster_wall")
    data = _state(model, [*CUP_XY, 0.0])
    place_wall(model, np.array([CUP_XY[0], CUP_XY[1] + 0.03, 0.06]))  # through the cup's side
    mujoco.mj_forward(model, data)
    monitor = PlaceMonitor(model, obstacles=("wall",))
    monitor.observe(data)
    assert monitor.collision is not None and monitor.collision.startswith("cup touched wall"), monitor.collision


def test_a_demonstration_that_crosses_the_wall_off_its_centre_shows_it(recorded):
    """The wall's frame is its top centre, and the wall is 16 cm long: the registry tests' set (seed 2)
    crosses it 2.8 and 5.2 cm from that centre; the 5 cm rule for a point object refused the second as a
    demonstration that does not show the task (every trial a ``learn error``). Its reach is the half
    length more; a wall moved 30 cm away is still refused."""
    from dataclasses import replace

    from lfd_sim.core.errors import InputError
    from lfd_sim.data.demofile import load_demonstrations
    from lfd_sim.methods.gp_policy import REACH_TOLERANCE, check_reaches_objects
    from lfd_sim.tasks.pick_place.scene import WALL_HALF_LENGTH

    demos = load_demonstrations(recorded("pick-place-wall", 2, 2))
    frames = ("coaster", "cup", "wall")
    closest = [float(np.min(np.linalg.norm(d.tcp_pos[:, :2] - d.objects["wall"][:2], axis=1))) for d in demos.demos]
    assert closest[0] < REACH_TOLERANCE < closest[1] < REACH_TOLERANCE + WALL_HALF_LENGTH  # 2.8 and 5.2 cm
    check_reaches_objects(demos, frames)
    with pytest.raises(InputError, match="never comes within 5 cm of the wall"):
        check_reaches_objects(demos, frames, extents={})  # as a point, as before
    d = demos.demos[1]
    far = replace(d, objects={**d.objects, "wall": d.objects["wall"] + [0.0, 0.3, 0.0]})
    with pytest.raises(InputError, match="demonstration 1 never comes within 13 cm of the wall"):
        check_reaches_objects(replace(demos, demos=(demos.demos[0], far)), frames)


# --- end-to-end regression rows: the thesis method at nominal ---------------------------------------
# Measured: full at nominal 12/12 on pick-place and 12/12 over the wall ([the suite](docs/tasks/index.md),
# 3 sets x 4), and 6/6 on each on trials 0-5 of seed 2 learnt from the registry tests' two demonstrations
# (conftest's ``recorded(task, 2, 2)``, the set these rows read: `experiments/evaluate.py --task TASK
# --methods full --trials 6 --seed 2 --demos that.npz`; over the wall after its reach was the wall's
# length, see the test above; 6/6 on each again after the scenes took the implicit integrator). Here
# trials 0-2. Asserted: at least 2 of 3, a floor 33 points under the
# measured 100%: at a true rate of 90% one or none of 3 comes with probability 2.8%, a broken pipeline
# fails it.
PLACE_FLOOR = 2 / 3


@pytest.mark.slow
@pytest.mark.filterwarnings("ignore:only 2 demonstrations")
@pytest.mark.parametrize("name", ["pick-place", "pick-place-wall"])
def test_full_at_nominal_keeps_its_measured_rate(name, tmp_path, recorded):
    from lfd_sim.eval.harness import EvalConfig, evaluate

    result = evaluate(EvalConfig(task=name, methods=("full",), trials=3, seed=2, demos=str(recorded(name, 2, 2)),
                                 workers=1), tmp_path, plots=False, log=lambda s: None)
    full = result.summary["methods"]["full"]
    assert full["rate"] >= PLACE_FLOOR - 1e-9, full["failures"]
    assert all(r["released"] and r["offset_m"] < 0.015 for r in result.records if r["success"])
