"""States that replay: a trial's MuJoCo states saved at the sample rate, set back bit for bit, and
re-simulated from the first one to the same rest."""

import mujoco
import numpy as np
import pytest

from lfd_sim import tasks
from lfd_sim.eval.trials import TrialSpec, record_trial_states
from lfd_sim.core.errors import InputError
from lfd_sim.sim.states import StatesFileError, get_state, load_states, replay


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    """A figure-eight trial of the replay-ceiling method (its own demonstrations, from the condition)."""
    task = tasks.get("figure-eight")
    condition = task.conditions(1, 0, 2)[0]
    path = tmp_path_factory.mktemp("states") / "trial.npz"
    spec = TrialSpec(task="figure-eight", method="replay-ceiling", trial=0, seed=0, condition=condition)
    record = record_trial_states(spec, path)
    return path, spec, record


def test_saved_states_set_back_bit_for_bit(saved):
    from lfd_sim.eval.replay import scene_for

    path, spec, record = saved
    s = load_states(path)
    assert s.info["record"]["success"] == record["success"] and s.info["spec"]["method"] == "replay-ceiling"
    model, data = scene_for(s.info)
    for i in replay(model, data, s.states, s.spec):
        assert np.array_equal(get_state(model, data, s.spec), s.states[i])


def test_a_re_simulation_from_the_first_state_reproduces_the_rest(saved):
    """The trial played again from states[0] (a fresh MjData set to it) records the same states."""
    from lfd_sim.eval.replay import scene_for
    from lfd_sim.eval.trials import _demos, policy_for
    from lfd_sim import methods
    from lfd_sim.sim.plan import servo_trajectory
    from lfd_sim.sim.playback import play
    from lfd_sim.sim.states import StateRecorder

    path, spec, _ = saved
    s = load_states(path)
    task = tasks.get(spec.task)
    key, demos = _demos(task, spec)
    plan = policy_for(methods.get(spec.method), demos, key, spec.seed)(task.objects_for(spec.condition))
    model, data = scene_for(s.info)
    mujoco.mj_setState(model, data, s.states[0], s.spec)
    recorder = StateRecorder(model)
    play(model, data, servo_trajectory(plan), rate_hz=s.rate_hz, on_sample=recorder)
    assert np.array_equal(recorder.states, s.states)


def test_every_physics_steps_inputs_step_a_saved_state_on_bit_for_bit(saved):
    """The file keeps what each physics step was given: from any saved state those inputs alone (no
    plan, no controller) reproduce the next states, where the sample's control held for 5 steps does not."""
    from lfd_sim.eval.replay import scene_for

    s = load_states(saved[0])
    assert s.info["physics"] == {"integrator": "implicitfast", "timestep": 0.002}
    assert s.sample_step[0] == 0 and len(s.sample_step) == len(s.states) and len(s.inputs) == s.sample_step[-1]
    model, data = scene_for(s.info)
    i = len(s.states) // 2
    mujoco.mj_setState(model, data, s.states[i], s.spec)
    for j in range(i + 1, i + 6):
        for k in range(s.sample_step[j - 1], s.sample_step[j]):
            mujoco.mj_setState(model, data, s.inputs[k], s.input_spec)
            mujoco.mj_step(model, data)
        assert np.array_equal(get_state(model, data, s.spec), s.states[j])
    mujoco.mj_setState(model, data, s.states[i], s.spec)  # held: the plan moves within a sample's steps
    for _ in range(s.sample_step[i + 1] - s.sample_step[i]):
        mujoco.mj_step(model, data)
    assert not np.array_equal(get_state(model, data, s.spec), s.states[i + 1])


def test_a_replay_steps_with_the_integrator_the_file_records():
    from lfd_sim.eval.replay import scene_for
    from lfd_sim.tasks.grasp_empty.task import FIXED_PLACEMENT, placement_condition

    spec = {"task": "grasp-empty", "condition": placement_condition(FIXED_PLACEMENT)}
    model, _ = scene_for({"spec": spec, "physics": {"integrator": "RK4", "timestep": 0.001}})
    assert model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4 and model.opt.timestep == 0.001
    assert tasks.get("grasp-empty").model().opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICIT  # untouched (the scene sets implicit)
    model, _ = scene_for({"spec": spec})  # a file from before: the scene's own
    assert model.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICIT
    with pytest.raises(InputError, match=r"integrator 'verlet': expected one of \['Euler', 'RK4'"):
        scene_for({"spec": spec, "physics": {"integrator": "verlet", "timestep": 0.002}})


@pytest.mark.render
def test_replay_command_renders_a_video(saved, tmp_path):
    from lfd_sim.commands.replay import main
    from lfd_sim.sim import render

    try:
        render.ensure_available()
    except Exception as exc:  # noqa: BLE001
        pytest.skip(f"no OpenGL back end: {exc}")
    assert main([str(saved[0]), "--video", str(tmp_path / "t.mp4")]) == 0
    assert (tmp_path / "t.mp4").stat().st_size > 1000


def test_replay_command_shows_chosen_moments_side_by_side(saved, tmp_path):
    from lfd_sim.commands.replay import main
    from lfd_sim.core.cli import CliError
    from lfd_sim.core.errors import InputError
    from lfd_sim.eval.replay import render_frames
    from lfd_sim.sim import render

    try:
        render.ensure_available()
    except Exception as exc:  # noqa: BLE001
        pytest.skip(f"no OpenGL back end: {exc}")
    frames = render_frames(saved[0], [0.0, 1.0])
    assert [t for t, _ in frames] == [0.0, 1.0]
    assert frames[0][1].shape == (240, 320, 3) and not np.array_equal(frames[0][1], frames[1][1])
    assert main([str(saved[0]), "--frames", "0", "1", "--strip", str(tmp_path / "s.png")]) == 0
    assert (tmp_path / "s.png").read_bytes()[:4] == b"\x89PNG"
    with pytest.raises(InputError, match=r"times \[999.0\] s outside the trial's 0-"):
        render_frames(saved[0], [999.0])
    with pytest.raises(CliError, match="go together"):
        main([str(saved[0]), "--frames", "1"])


def test_bad_states_file_names_the_file(tmp_path):
    with pytest.raises(StatesFileError, match="missing.npz: no such file"):
        load_states(tmp_path / "missing.npz")
    np.savez(tmp_path / "other.npz", x=np.zeros(2))
    with pytest.raises(StatesFileError, match=r"other.npz: lacks the arrays \['states'"):
        load_states(tmp_path / "other.npz")
    np.savez(tmp_path / "steps.npz", states=np.zeros((3, 4)), state_spec=np.int64(0), rate_hz=np.float64(100),
             info=np.asarray("{}"), inputs=np.zeros((10, 2)), input_spec=np.int64(0), sample_step=np.array([0, 5, 11]))
    with pytest.raises(StatesFileError, match=r"steps.npz: array 'sample_step' must rise from 0 to at most 10"):
        load_states(tmp_path / "steps.npz")


def test_a_replay_draws_the_scene_as_the_trial_played_it():
    """A level's resized and turned bin is rendered as it was simulated, not as the nominal one."""
    from lfd_sim.eval.replay import scene_for
    from lfd_sim.sim.model import body_id
    from lfd_sim.tasks.grasp_empty.task import FIXED_PLACEMENT, placement_condition

    task = tasks.get("grasp-empty")
    nominal = task.model()
    before = nominal.geom_size.copy()
    condition = {**placement_condition(FIXED_PLACEMENT), "bin_size_scale": 1.1, "trash_yaw_rad": 0.3}
    model, data = scene_for({"spec": {"task": "grasp-empty", "condition": condition}})
    walls = np.flatnonzero(model.geom_bodyid == body_id(model, "trash"))
    assert model is not nominal  # the walls stand 1.1 times as far out and the bottom is 1.1 times as wide
    assert np.allclose(model.geom_pos[walls, :2], 1.1 * nominal.geom_pos[walls, :2])
    assert np.allclose(model.geom_size[walls[0], :2], 1.1 * nominal.geom_size[walls[0], :2])
    assert np.allclose(model.body_quat[body_id(model, "trash")], [np.cos(0.15), 0, 0, np.sin(0.15)])
    assert np.array_equal(nominal.geom_size, before)  # the task's own model untouched
    assert np.allclose(data.xpos[body_id(model, "trash")][:2], FIXED_PLACEMENT.trash_xy)
