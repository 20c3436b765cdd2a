"""Cameras in the scenes and images in the environments: named in the MJCF, uint8 observations that
Gymnasium's check_env accepts, the same frames for the same seed, bad names and sizes refused."""

import numpy as np
import pytest

from lfd_sim import tasks
from lfd_sim.core.errors import InputError, ModelError
from lfd_sim.sim import render

envs = pytest.importorskip("lfd_sim.envs")
gymnasium = pytest.importorskip("gymnasium")
from gymnasium.utils.env_checker import check_env  # noqa: E402

CAMERAS = ("agentview", "wrist")
pytestmark = pytest.mark.usefixtures("gl_available")  # skip, saying why, without OpenGL




@pytest.mark.parametrize("name", tasks.names())
def test_every_tasks_image_environment_passes_check_env(name):
    env = gymnasium.make(envs.gym_ids()[name], cameras=CAMERAS, image_size=32)
    with pytest.warns(UserWarning):  # only advice: an unnormalised action box, unbounded observations
        check_env(env.unwrapped, skip_render_check=True)
    obs, _ = env.reset(seed=3)
    for c in CAMERAS:
        image = obs[f"{c}_image"]
        assert image.dtype == np.uint8 and image.shape == (32, 32, 3) and image.std() > 5  # a picture, not a blank
    assert obs["joints"].dtype == np.float64 and obs in env.observation_space  # the state stays beside them
    env.close()


def test_an_episodes_frames_are_identical_for_a_seed():
    def frames(seed):
        env = envs.load("pick-place", condition="random", seed=seed, cameras=CAMERAS, image_size=(48, 64))
        ts = env.reset()
        out = [ts.observation["agentview_image"], ts.observation["wrist_image"]]
        for k in range(5):
            ts = env.step(np.append(ts.observation["joints"] + 0.02 * k, 0.04))
            out += [ts.observation["agentview_image"], ts.observation["wrist_image"]]
        env.task.close()
        return np.stack(out)

    a, b = frames(4), frames(4)
    assert a.shape == (12, 48, 64, 3) and a.tobytes() == b.tobytes()
    assert not np.array_equal(a[0], a[-2])  # the arm moved in view
    assert not np.array_equal(frames(5)[0], a[0])  # another seed, another placement


def test_bad_cameras_and_sizes_are_named():
    with pytest.raises(ModelError, match="agentveiw"):
        envs.load("grasp-empty", cameras=("agentveiw",))
    with pytest.raises(InputError, match="image_size"):
        envs.load("grasp-empty", cameras=CAMERAS, image_size=4)
    with pytest.raises(InputError, match="a sequence of camera names"):
        envs.load("grasp-empty", cameras="wrist")


def test_intrinsics_follow_the_field_of_view():
    model = tasks.get("grasp-empty").model()
    k = render.intrinsics(model, "agentview", 84, 84)
    assert k[0, 0] == pytest.approx(42 / np.tan(np.deg2rad(22.5))) and k[0, 2] == k[1, 2] == 42
    assert render.intrinsics(model, "wrist", 128, 128)[0, 0] == pytest.approx(64 / np.tan(np.deg2rad(37.5)))


def test_a_steps_image_is_the_picture_of_the_state_after_it():
    """Not of the body poses the step's last mj_step began from (2 ms behind): the same picture an export
    draws of a stored state (mj_setState, mj_forward), so training images and live ones agree."""
    import mujoco

    from lfd_sim.sim.states import STATE_SPEC, get_state

    env = envs.load("grasp-empty", cameras=("wrist",), image_size=48)
    ts = env.reset()
    model = env.physics.model.ptr
    with render.Camera(model, "wrist", 48, 48) as cam:
        for k in range(3):
            ts = env.step(np.append(ts.observation["joints"] + 0.05, 0.02))
            scratch = mujoco.MjData(model)
            mujoco.mj_setState(model, scratch, get_state(model, env.physics.data.ptr), STATE_SPEC)
            mujoco.mj_forward(model, scratch)
            assert np.array_equal(ts.observation["wrist_image"], cam.render(scratch))
    env.task.close()
