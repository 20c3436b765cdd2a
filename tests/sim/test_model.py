"""Every MJCF asset loads, step with seeded random controls without warnings, and the scene rests."""

import importlib.util
from pathlib import Path

import mujoco
import numpy as np
import pytest

from lfd_sim.core.errors import ModelError
from lfd_sim.sim.model import ARM_JOINTS, arm_index, body_id, home_qpos, load_model


@pytest.mark.parametrize("name", ["katana", "cup_trash", "cup_coaster", "cup_coaster_wall", "figure_eight", "peg_hole", "two_cups"])
def test_model_steps_with_random_controls_without_warnings(name):
    model = load_model(name)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    rng = np.random.default_rng(0)
    lo, hi = model.actuator_ctrlrange.T
    ctrl = data.ctrl.copy()
    for step in range(int(1.0 / model.opt.timestep)):
        if step % 50 == 0:  # a new random target every 0.1 s, inside the control ranges
            ctrl = rng.uniform(lo, hi)
        data.ctrl[:] = ctrl
        mujoco.mj_step(model, data)
    assert [w.number for w in data.warning] == [0] * len(data.warning)
    assert np.all(np.isfinite(data.qpos))


def test_robot_structure():
    model = load_model("katana")
    index = arm_index(model)
    assert model.nu == 6 and len(index.qpos) == 5
    assert all(model.jnt_limited[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j)] for j in ARM_JOINTS)
    # total mass of the real arm is about 4.8 kg
    assert 4.5 < model.body_mass.sum() < 5.0
    q = home_qpos(model)
    assert np.all(q >= index.lower) and np.all(q <= index.upper)


def test_unknown_model_and_names_are_named_errors():
    with pytest.raises(ModelError, match="expected one of"):
        load_model("no_such_model")
    with pytest.raises(ModelError, match="available"):
        body_id(load_model("katana"), "cup")


def test_scene_rests():
    """Cup and balls stay put for 3 s at the home keyframe; no warnings."""
    model = load_model("cup_trash")
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    mujoco.mj_forward(model, data)
    cup = body_id(model, "cup")
    balls = [body_id(model, f"ball{i:02d}") for i in range(12)]
    cup0 = data.xpos[cup].copy()
    for _ in range(int(3.0 / model.opt.timestep)):
        mujoco.mj_step(model, data)
    assert [w.number for w in data.warning] == [0] * len(data.warning)
    assert np.linalg.norm(data.xpos[cup] - cup0) < 1e-3
    rel = data.xpos[balls] - data.xpos[cup]
    # every ball inside the cup's inner radius (29 mm less the ball's 8 mm) and below its rim
    assert np.all(np.hypot(rel[:, 0], rel[:, 1]) < 0.029 - 0.008 + 1e-3)
    assert np.all((rel[:, 2] > 0) & (rel[:, 2] < 0.09))


def _make_cup():
    """lfd_sim/assets/make_cup.py of this checkout (a development script: not shipped in the wheel)."""
    path = Path(__file__).resolve().parents[2] / "lfd_sim" / "assets" / "make_cup.py"
    spec = importlib.util.spec_from_file_location("make_cup", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_cup_and_balls_are_the_generators_output():
    """The cup's staves and its balls in cup_trash.xml (the cup alone in cup_coaster.xml) are exactly what
    make_cup.py writes."""
    make_cup = _make_cup()
    for scene, blocks in make_cup.SCENES.items():
        text = scene.read_text()
        assert make_cup.render(text, blocks, scene.name) == text, f"{scene.name} edited by hand: run python lfd_sim/assets/make_cup.py"
    assert make_cup.main(["--check"]) == 0
    assert len(make_cup.cup_block()) == 4 + make_cup.STAVES + 1
    assert len(make_cup.balls_block()) == 12


def test_cup_generator_refuses_a_file_without_its_markers():
    with pytest.raises(ValueError, match="no '<!-- generated"):
        _make_cup().render("<mujoco/>\n")
