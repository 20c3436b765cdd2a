"""lfd_sim.envs: every registered task as a dm_control and a Gymnasium environment.

A recorded demonstration's commands, played through the environment, give the states of lfd_sim's
own playback: bit for bit when both are driven by the same controls, within 3 mm of TCP when the
environment holds each 100 Hz action for its 5 physics steps while playback moves the reference
every step.
"""

import numpy as np
import pytest

from lfd_sim import InputError, tasks
from lfd_sim.sim.model import arm_index
from lfd_sim.sim.plan import Plan, servo_trajectory
from lfd_sim.tasks.conditions import HARD

envs = pytest.importorskip("lfd_sim.envs")
gymnasium = pytest.importorskip("gymnasium")
from gymnasium.utils.env_checker import check_env  # noqa: E402

TASKS = tasks.names()
ZOH_TCP_TOLERANCE = 3e-3  # [m] measured 1.2 mm (grasp-empty), 0.4 mm (figure-eight)


@pytest.mark.parametrize("name", TASKS)
def test_gymnasium_id_registered_and_check_env_passes(name):
    env_id = envs.gym_ids()[name]
    assert env_id in gymnasium.registry
    env = gymnasium.make(env_id)
    with pytest.warns(UserWarning):  # only advice: an unnormalised action box, unbounded observations
        check_env(env.unwrapped, skip_render_check=True)
    obs, info = env.reset(seed=5)
    assert all(v.dtype == np.float64 for v in obs.values()) and obs in env.observation_space
    assert {"success", "failure", "detail", "condition"} <= info.keys()


def test_gym_ids_are_derived_from_every_task_name():
    assert envs.gym_ids() == {"figure-eight": "lfd_sim/FigureEight-v0", "grasp-empty": "lfd_sim/GraspEmpty-v0",
                              "lasa-writing": "lfd_sim/LasaWriting-v0", "peg-in-hole": "lfd_sim/PegInHole-v0",
                              "pick-place": "lfd_sim/PickPlace-v0",
                              "pick-place-wall": "lfd_sim/PickPlaceWall-v0", "two-cups": "lfd_sim/TwoCups-v0"}


@pytest.mark.parametrize("name", TASKS)
def test_dm_control_environment_has_specs_and_same_seed_same_first_observation(name):
    from dm_control.rl import control

    a, b, c = (envs.load(name, condition="random", seed=s) for s in (3, 3, 4))
    assert isinstance(a, control.Environment)
    spec = a.observation_spec()
    assert {"joints", "joint_velocities", "gripper", "tcp_pos", "tcp_quat", "success"} <= spec.keys()
    assert all(f"{o}_pos" in spec for o in tasks.get(name).objects)
    assert a.action_spec().shape == (6,)
    oa, ob, oc = (e.reset().observation for e in (a, b, c))
    assert oa.keys() == spec.keys() and all(oa[k].shape == spec[k].shape for k in spec)
    assert all(np.array_equal(oa[k], ob[k]) for k in oa)  # bit for bit
    if tasks.get(name).objects:  # a different seed places the objects elsewhere
        assert not np.array_equal(oa[f"{tasks.get(name).objects[0]}_pos"], oc[f"{tasks.get(name).objects[0]}_pos"])


def test_gymnasium_reset_seed_is_deterministic_and_options_condition_is_used():
    env = gymnasium.make("lfd_sim/GraspEmpty-v0").unwrapped
    o1, _ = env.reset(seed=9)
    env.step(env.action_space.sample())
    o2, _ = env.reset(seed=9)
    assert all(np.array_equal(o1[k], o2[k]) for k in o1)
    cond = tasks.get("grasp-empty").fixed_condition()
    _, info = env.reset(options={"condition": cond})
    assert info["condition"] == cond


def test_bad_input_names_the_choices():
    with pytest.raises(InputError, match="condition 'sideways'.*nominal"):
        envs.load("grasp-empty", condition="sideways")
    with pytest.raises(InputError, match="task 'juggle'.*grasp-empty"):
        envs.load("juggle")
    env = envs.load("figure-eight")
    env.reset()
    with pytest.raises(InputError, match="action: expected 6"):
        env.step(np.zeros(5))
    env.task.options = {"state": np.zeros(3)}
    with pytest.raises(InputError, match=r"option state: expected \d+ finite numbers \(mj_getState with mjSTATE_INTEGRATION"):
        env.reset()


@pytest.mark.parametrize("name", TASKS)
def test_a_demonstration_played_through_the_environment_reproduces_playback(name, format_demo):
    task = tasks.get(name)
    demos = format_demo(name)  # the registry tests' first demonstration (two-cups': its first 20 s)
    d = demos[0]
    plan = Plan(d.time, d.joints, d.gripper)
    condition = task.demonstrated_conditions(demos)[0] if task.objects else task.nominal_condition()
    traj = servo_trajectory(plan)
    env = envs.load(task, condition=condition)
    hold = 1.5 if task.objects else 0.0  # grasp-empty's play settles 1.5 s before it counts the balls
    actions = envs.actions_for(traj, env.physics.model.ptr, hold=hold)
    env.task.options = {"joints": plan.joints[0], "gripper": float(traj.gripper[0])}
    path = [env.reset().observation["tcp_pos"]]
    for a in actions:
        path.append(env.step(a).observation["tcp_pos"])
    path = np.array(path)  # (n + 1, 3)
    result = env.task.result

    played = task.play(plan, condition, demos)  # lfd_sim's own playback: the reference moves every step
    n = min(len(path), len(played.log.tcp_pos))
    kin = task.kinematics()  # the environment observes the tool as the planner's kinematics of the joints
    believed = np.array([kin.fk(q) for q in played.log.joints[:n]])
    assert np.abs(path[:n] - believed).max() < ZOH_TCP_TOLERANCE
    if name == "grasp-empty":
        assert result["success"] and played.record["success"]

    step = [0]

    def same_controls(data):  # drive playback as the environment does: each action for 5 physics steps
        data.ctrl[:6] = actions[min(step[0] // 5, len(actions) - 1)]
        step[0] += 1

    same = task.play(plan, condition, demos, on_step=same_controls)
    n = len(same.log.tcp_pos)
    believed = np.array([kin.fk(q) for q in same.log.joints])
    assert np.array_equal(path[:n], believed)  # bit for bit
    assert all(same.record[k] == v for k, v in result.items())  # the task's scorer, the same verdict


def _quat(rotation):
    import mujoco

    q = np.empty(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(rotation).ravel())
    return q


@pytest.mark.parametrize("name", ["grasp-empty", "pick-place"])
def test_under_calibration_error_the_tool_is_observed_as_the_robot_believes_it(name):
    """At ``hard`` the observed tool pose is the planner's forward kinematics of the observed joints,
    never the played arm's true tool site (millimetres away under the drawn calibration error)."""
    task = tasks.get(name)
    cond = task.vary(task.fixed_condition(), HARD, np.random.default_rng(1))
    assert any(cond["link_length_error_m"]) and any(cond["joint_zero_error_rad"])
    env = envs.load(task, condition=cond)
    model, data = env.physics.model.ptr, env.physics.data.ptr
    obs = [env.reset().observation]
    hold = np.append(obs[0]["joints"], obs[0]["gripper"])
    obs += [env.step(hold).observation for _ in range(3)]
    kin = task.kinematics()  # the planner's (nominal) model, as a plan method is given
    tcp = arm_index(model).tcp
    mujoco = pytest.importorskip("mujoco")
    mujoco.mj_kinematics(model, data)  # the true tool site at the last observation's angles
    for o in obs:
        pose = kin.pose(o["joints"])
        assert np.array_equal(o["tcp_pos"], pose.position)
        assert np.array_equal(o["tcp_quat"], _quat(pose.rotation))
    gap = np.linalg.norm(obs[-1]["tcp_pos"] - data.site_xpos[tcp])
    assert gap > 1e-3, f"believed and true tool point only {gap * 1e3:.2f} mm apart under the calibration error"


def test_importing_the_environments_without_mujoco_gl_prints_no_glfw_warning():
    """Without MUJOCO_GL and without a display, dm_control would try GLFW and warn "DISPLAY missing";
    lfd_sim.envs chooses EGL first, as the command lines do."""
    import os
    import subprocess
    import sys

    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "DISPLAY", "PYOPENGL_PLATFORM")}
    proc = subprocess.run([sys.executable, "-c", "import lfd_sim.envs, os; print(os.environ['MUJOCO_GL'])"],
                          capture_output=True, text=True, env=env, timeout=120, check=True)
    assert "GLFW" not in proc.stderr and "DISPLAY" not in proc.stderr, proc.stderr
    assert proc.stdout.strip() in ("egl", "disable")  # egl, or disable where no EGL library loads
